//! SVG top view of a flown route (snapshot of the rendered document).

use specrepair::executor::Plant;
use specrepair::executor::physical::{PhysicalConfig, PhysicalPlant};
use specrepair::sim::plot::plot_svg;

#[test]
fn plot_of_harmony_to_columbus_marks_module_changes() {
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default()).unwrap();
    plant.advance("columbus").unwrap();
    // Thin the CSV to every 50th tick so the snapshot stays readable.
    let csv = plant.csv();
    let thinned: String = csv
        .lines()
        .enumerate()
        .filter(|(k, _)| *k == 0 || k % 50 == 1)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let svg = plot_svg(plant.station(), &thinned).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("nearest module: columbus").count(), 1);
    assert_eq!(svg.matches("nearest module: harmony").count(), 1);
    assert_eq!(svg.matches("<rect").count(), 1 + 26);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("plot_harmony_to_columbus", svg);
    });
}
