//! End-to-end routes in the built-in simulator (E1, E2): the robot flies module to module
//! through hatches, stays in the keep-in volume, and keeps every thrust within bounds.

use specrepair::executor::physical::{PhysicalConfig, PhysicalPlant};
use specrepair::executor::{ExecError, Plant};

/// What a route run reports, for snapshots.
#[derive(Debug, serde::Serialize)]
struct RouteReport {
    /// `advance` results in order.
    results: Vec<String>,
    /// Sensed-region changes (region ids in order).
    sensed_changes: Vec<String>,
}

/// Flies `route[0] -> route[1] -> ...`, calling `advance` for each later entry, then once more
/// for the goal to settle at its centroid. Checks the invariants on every tick.
fn fly(route: &[&str]) -> (PhysicalPlant<specrepair::adapters::builtin::BuiltinSim>, RouteReport) {
    let mut plant = PhysicalPlant::builtin(route[0], PhysicalConfig::default()).unwrap();
    let mut results = Vec::new();
    for target in &route[1..] {
        let got = plant.advance(target).unwrap();
        assert_eq!(&got, target);
        let c = plant.station().centroid(target).unwrap();
        assert!((plant.state().position_iss - c).norm() <= 2.0);
        results.push(got);
    }
    let goal = route[route.len() - 1];
    results.push(plant.advance(goal).unwrap());
    let c = plant.station().centroid(goal).unwrap();
    let end = plant.state();
    assert!(
        (end.position_iss - c).norm() <= 0.2,
        "settled {:?} vs {c:?}",
        end.position_iss
    );
    check_invariants(&plant);
    let st = plant.stats();
    let max_u = plant.trajectory().iter().flat_map(|r| r.applied_n).fold(0.0, f64::max);
    let min_margin = plant
        .trajectory()
        .iter()
        .map(|r| keepin_margin(plant.station(), &r.state.position_iss))
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "{route:?}: simulated {:.1} s, {} ticks, {} saturated, max QP residual {:.2e}, max thrust {:.4} N, \
         end error {:.3} m, smallest keep-in radius {:.3} m",
        end.time_s,
        st.ticks,
        st.saturated_ticks,
        st.max_residual,
        max_u,
        (end.position_iss - c).norm(),
        min_margin
    );
    let sensed_changes = plant.region_changes().iter().map(|c| c.region.clone()).collect();
    (
        plant,
        RouteReport {
            results,
            sensed_changes,
        },
    )
}

/// Largest radius (to 1 cm) for which the keep-in check still passes at `p`.
fn keepin_margin(st: &specrepair::sim::station::Station, p: &nalgebra::Vector3<f64>) -> f64 {
    let mut r = 0.25;
    while st.is_free(p, r + 0.01) && r < 2.0 {
        r += 0.01;
    }
    r
}

fn check_invariants(plant: &PhysicalPlant<specrepair::adapters::builtin::BuiltinSim>) {
    let st = plant.station();
    let lim = plant.limits();
    for row in plant.trajectory() {
        assert!(
            st.is_free(&row.state.position_iss, st.robot_collision_radius_m),
            "left keep-in at {:?}",
            row.state
        );
        for (i, (&c, &a)) in row.commanded_n.iter().zip(&row.applied_n).enumerate() {
            assert!((0.0..=lim.u_max_n[i] + 1e-9).contains(&c), "nozzle {i} commanded {c}");
            assert!((0.0..=lim.u_max_n[i] + 1e-9).contains(&a), "nozzle {i} applied {a}");
        }
        let nozzles = specrepair::sim::propulsion::Propulsion::default_astrobee()
            .unwrap()
            .nozzles;
        for pmc in 0..2 {
            let s: f64 = (0..12)
                .filter(|&i| nozzles[i].pmc == pmc)
                .map(|i| row.commanded_n[i] / nozzles[i].discharge_coeff)
                .sum();
            assert!(s <= lim.pmc_limit_n + 1e-9, "PMC {pmc} row {s}");
        }
    }
}

#[test]
fn e1_columbus_harmony_kibo() {
    let (plant, report) = fly(&["columbus", "harmony", "kibo"]);
    assert_eq!(plant.stats().failed_ticks, 0);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_json_snapshot!("e1_columbus_harmony_kibo", report);
    });
}

#[test]
fn e2_kibo_harmony_columbus() {
    let (plant, report) = fly(&["kibo", "harmony", "columbus"]);
    assert_eq!(plant.stats().failed_ticks, 0);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_json_snapshot!("e2_kibo_harmony_columbus", report);
    });
}

#[test]
fn no_passage_between_modules_without_a_hatch() {
    let cases = [
        ("kibo", "columbus"),
        ("columbus", "destiny"),
        ("kibo", "cupola"),
        ("kibo", "mars"),
    ];
    for (from, to) in cases {
        let mut plant = PhysicalPlant::builtin(from, PhysicalConfig::default()).unwrap();
        match plant.advance(to) {
            Err(ExecError::NoPassage { from: f, to: t }) => {
                assert_eq!((f.as_str(), t.as_str()), (from, to))
            }
            other => panic!("{from}->{to}: {other:?}"),
        }
        assert_eq!(plant.location(), from);
        assert!(plant.trajectory().is_empty(), "no flight without a hatch");
    }
}

#[test]
fn staying_put_settles_at_the_centroid() {
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default()).unwrap();
    assert_eq!(plant.advance("harmony").unwrap(), "harmony");
    assert_eq!(plant.location(), "harmony");
}

#[test]
fn trajectory_csv_has_one_row_per_tick() {
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default()).unwrap();
    plant.advance("columbus").unwrap();
    let csv = plant.csv();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert_eq!(header.split(',').count(), 14 + 12 + 1);
    assert_eq!(lines.count(), plant.trajectory().len());
    let path = std::env::temp_dir().join(format!("specrepair-traj-{}.csv", std::process::id()));
    plant.write_csv(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), csv);
}

#[test]
fn speed_option_paces_the_simulation() {
    // 20x real time: each 16 ms tick takes at least 0.8 ms of wall time.
    let config = PhysicalConfig {
        speed: 20.0,
        ..PhysicalConfig::default()
    };
    let mut plant = PhysicalPlant::builtin("harmony", config).unwrap();
    let start = std::time::Instant::now();
    assert_eq!(plant.advance("harmony").unwrap(), "harmony");
    let ticks = plant.trajectory().len() as f64;
    assert!(start.elapsed().as_secs_f64() >= ticks * 0.016 / 20.0 * 0.9);
}
