//! SVG top view: snapshot of a fixed path (harmony -> columbus waypoints) and structural checks
//! on the plot of a flown route (its floats vary with solver tolerances, so no snapshot).

use specrepair::executor::Plant;
use specrepair::executor::physical::{PhysicalConfig, PhysicalPlant};
use specrepair::sim::plot::plot_svg;
use specrepair::sim::station::Station;

#[test]
fn plot_of_a_fixed_path_is_stable() {
    let station = Station::default_iss().unwrap();
    let mut csv = String::from("time_s,x_iss_m,y_iss_m,z_iss_m\n");
    let route = station.route("harmony", "columbus").unwrap();
    for (k, w) in route.windows(2).enumerate() {
        for i in 0..4 {
            let p = w[0] + (w[1] - w[0]) * (i as f64 / 4.0);
            csv.push_str(&format!("{},{},{},{}\n", k * 4 + i, p.x, p.y, p.z));
        }
    }
    let svg = plot_svg(&station, &csv).unwrap();
    assert_eq!(svg.matches("nearest module: columbus").count(), 1);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("plot_fixed_harmony_to_columbus", svg);
    });
}

#[test]
fn plot_of_a_flown_route_marks_module_changes() {
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default()).unwrap();
    plant.advance("columbus").unwrap();
    let svg = plot_svg(plant.station(), &plant.csv()).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("nearest module: columbus").count(), 1);
    assert_eq!(svg.matches("nearest module: harmony").count(), 1);
    assert_eq!(svg.matches("<rect").count(), 1 + 26);
    assert_eq!(svg.matches("<path").count(), 1);
}
