//! SVG top and side views: snapshot of a fixed path (harmony -> columbus waypoints) and
//! structural checks on the plot of a flown route (its floats vary with solver tolerances, so
//! no snapshot).

use specrepair::executor::Plant;
use specrepair::executor::{PhysicalConfig, PhysicalPlant};
use specrepair::sim::Station;
use specrepair::sim::plot_svg;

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
    // Without a region column, events are changes of the nearest module; one per view.
    assert_eq!(svg.matches("sensed: columbus").count(), 2);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("plot_fixed_harmony_to_columbus", svg);
    });
}

#[test]
fn plot_of_a_flown_route_marks_region_events_with_times() {
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default()).unwrap();
    plant.advance("columbus").unwrap();
    plant.settle().unwrap();
    let svg = plot_svg(plant.station(), &plant.csv()).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let st = plant.station();
    let boxes: usize = st.modules.iter().map(|m| m.keepin_boxes.len()).sum();
    let count = |s: &str| svg.matches(s).count();
    // Two views, each with every keep-in box, every hatch, axes, scale bar, start and end.
    assert_eq!(count(r#"<g id="top">"#), 1);
    assert_eq!(count(r#"<g id="side">"#), 1);
    assert_eq!(count("keep-in box</title>"), 2 * boxes);
    assert_eq!(count(r#"class="hatch""#), 2 * st.hatches.len());
    assert_eq!(count(r#"<g id="scale-bar">"#), 2);
    assert_eq!(count(r#"class="start""#), 2);
    assert_eq!(count(r#"class="end""#), 2);
    assert_eq!(count("x [m] (ISS)"), 2);
    assert_eq!(count("y [m] (ISS)"), 1);
    assert_eq!(count("z [m] (ISS)"), 1);
    // Each sensed-region change is labelled with its time, in both views.
    for c in plant.region_changes() {
        let label = format!(">in_{} {:.1} s</text>", c.region, c.time_s);
        assert_eq!(count(&label), 2, "{label}");
    }
    let end = plant.trajectory().last().unwrap().state.time_s;
    assert_eq!(count(&format!(">end {end:.1} s</text>")), 2);
    assert_eq!(count("<path d=\"M"), 2 + 2 * st.hatches.len());
}
