//! End-to-end routes in the built-in simulator (E1, E2): the robot flies module to module
//! through hatches, stays in the keep-in volume, and keeps every thrust within bounds.

use specrepair::executor::{ExecError, Plant};
use specrepair::executor::{PhysicalConfig, PhysicalPlant};

mod routes;

/// What a route run reports, for snapshots.
#[derive(Debug, serde::Serialize)]
struct RouteReport {
    /// `advance` results in order.
    results: Vec<String>,
    /// Sensed-region changes (region ids in order).
    sensed_changes: Vec<String>,
}

/// Flies `route[0] -> route[1] -> ...` as the executor does: each move told where the robot
/// goes next (hatch to hatch), then settles at the goal. Checks the invariants on every tick
/// and that the robot ends at rest at the goal point, within the flight mode's tolerance.
fn fly(route: &[&str]) -> (PhysicalPlant<specrepair::sim::BuiltinSim>, RouteReport) {
    fly_plant(
        PhysicalPlant::builtin(route[0], PhysicalConfig::default()).unwrap(),
        route,
    )
}

/// [`fly`] with a plant made by the caller (at rest in `route[0]`).
fn fly_plant(
    mut plant: PhysicalPlant<specrepair::sim::BuiltinSim>,
    route: &[&str],
) -> (PhysicalPlant<specrepair::sim::BuiltinSim>, RouteReport) {
    let mut results = Vec::new();
    for (k, target) in route.iter().enumerate().skip(1) {
        let got = plant.advance_then(target, route.get(k + 1).copied()).unwrap();
        assert_eq!(&got, target);
        let c = plant.station().centroid(target).unwrap();
        assert!((plant.state().position_iss - c).norm() <= 2.0);
        results.push(got);
    }
    let goal = route[route.len() - 1];
    let crossed = plant.state();
    plant.settle().unwrap();
    results.push(plant.location());
    let c = plant.goal_of(goal).unwrap();
    let end = plant.state();
    assert!(
        (end.position_iss - c).norm() <= 0.2 && end.velocity_iss.norm() < 0.02,
        "settled {:?} vs {c:?}, speed {}",
        end.position_iss,
        end.velocity_iss.norm()
    );
    check_invariants(&plant);
    let st = plant.stats();
    let max_u = plant.trajectory().iter().flat_map(|r| r.applied_n).fold(0.0, f64::max);
    let min_margin = plant
        .trajectory()
        .iter()
        .map(|r| keepin_margin(plant.station(), &r.state.position_iss))
        .fold(f64::INFINITY, f64::min);
    let path_m: f64 = plant
        .trajectory()
        .windows(2)
        .map(|w| (w[1].state.position_iss - w[0].state.position_iss).norm())
        .sum();
    eprintln!(
        "{route:?}: goal sensed at {:.1} s ({:.3} m/s), settled at {:.1} s, path {:.2} m, {} ticks, \
         {} saturated, max QP residual {:.2e}, max thrust {:.4} N, end error {:.3} m, end speed {:.4} m/s, \
         smallest keep-in radius {:.3} m",
        crossed.time_s,
        crossed.velocity_iss.norm(),
        end.time_s,
        path_m,
        st.ticks,
        st.saturated_ticks,
        st.max_residual,
        max_u,
        (end.position_iss - c).norm(),
        end.velocity_iss.norm(),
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

/// How close the flight came to `p` \[m\].
fn closest_approach(plant: &PhysicalPlant<specrepair::sim::BuiltinSim>, p: nalgebra::Vector3<f64>) -> f64 {
    plant
        .trajectory()
        .iter()
        .map(|r| (r.state.position_iss - p).norm())
        .fold(f64::INFINITY, f64::min)
}

/// Largest radius (to 1 cm) for which the keep-in check still passes at `p`.
fn keepin_margin(st: &specrepair::sim::Station, p: &nalgebra::Vector3<f64>) -> f64 {
    let mut r = 0.25;
    while st.is_free(p, r + 0.01) && r < 2.0 {
        r += 0.01;
    }
    r
}

fn check_invariants(plant: &PhysicalPlant<specrepair::sim::BuiltinSim>) {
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
        let nozzles = specrepair::sim::Propulsion::default_astrobee().unwrap().nozzles;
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

/// The longest route of the station model: six modules, five hatches, four turns.
#[test]
fn kibo_to_cupola() {
    let route = ["kibo", "harmony", "destiny", "unity", "tranquility", "cupola"];
    let (plant, report) = fly(&route);
    assert_eq!(plant.stats().failed_ticks, 0);
    assert_eq!(report.sensed_changes, route);
}

/// A tour of sixteen modules (every hatch of the station model, each both ways, three
/// turn-backs): Cupola to the far end of the station and back. Each move enters the module it
/// names, every hatch on the way is passed within the position tolerance of its centre, and
/// the tour ends at rest at the goal.
#[test]
fn tour_of_sixteen_modules() {
    let route = routes::SIXTEEN_MODULE_TOUR;
    let (plant, report) = fly(&route);
    assert_eq!(plant.stats().failed_ticks, 0);
    assert_eq!(report.sensed_changes, route);
    let st = plant.station();
    for pair in route.windows(2) {
        let missed = closest_approach(&plant, st.hatch_between(pair[0], pair[1]).unwrap().centre_iss);
        assert!(missed < 0.2, "{pair:?} hatch missed by {missed} m");
    }
}

/// Hatch to hatch: crossing Harmony from Kibo to Columbus the robot never turns toward
/// Harmony's centroid; it passes each hatch centre within the position tolerance.
#[test]
fn intermediate_moves_fly_through_the_hatches() {
    let (plant, _) = fly(&["kibo", "harmony", "columbus"]);
    let st = plant.station();
    let harmony = st.centroid("harmony").unwrap();
    let nearest = |p| closest_approach(&plant, p);
    for (a, b) in [("kibo", "harmony"), ("harmony", "columbus")] {
        let h = st.hatch_between(a, b).unwrap();
        assert!(
            nearest(h.centre_iss) < 0.2,
            "{a}-{b} hatch missed by {}",
            nearest(h.centre_iss)
        );
    }
    // Harmony's centroid lies 1 m off the straight line through both hatches.
    assert!(
        nearest(harmony) > 0.5,
        "passed {} m from Harmony's centroid",
        nearest(harmony)
    );
}

/// A move whose next move comes straight back through the same hatch (a patrol's turn at the
/// end of a lap) flies into the module before it turns: Kibo → Harmony → Kibo → Harmony →
/// Columbus.
#[test]
fn moves_that_turn_back_enter_the_module_first() {
    let (_, report) = fly(&["kibo", "harmony", "kibo", "harmony", "columbus"]);
    assert_eq!(report.results, ["harmony", "kibo", "harmony", "columbus", "columbus"]);
}

/// Hold: told to hold at cruise speed, the robot stops under the same controller and limits
/// within the braking distance of the acceleration limit plus the position tolerance.
#[test]
fn hold_stops_from_cruise_speed() {
    let gnc = specrepair::sim::GncConfig::default_astrobee().unwrap();
    let mode = gnc.flight_mode(&PhysicalConfig::default().flight_mode).unwrap();
    let (v_max, a_max) = (mode.hard_limit_vel_m_s, mode.hard_limit_accel_m_s2);
    // Moves that pass through `to` toward `then` are at cruise speed when `to` is sensed.
    let cases = [
        ("kibo", "harmony", "columbus"),
        ("columbus", "harmony", "kibo"),
        ("unity", "destiny", "harmony"),
    ];
    for (from, to, then) in cases {
        let mut plant = PhysicalPlant::builtin(from, PhysicalConfig::default()).unwrap();
        plant.advance_then(to, Some(then)).unwrap();
        let v0 = plant.state().velocity_iss.norm();
        assert!(v0 > 0.95 * v_max, "{from}->{to}: not cruising ({v0} m/s)");
        let halt = (&mut plant as &mut dyn Plant).hold().unwrap();
        let end = plant.state();
        assert!(end.velocity_iss.norm() < 0.02 && end.omega_body.norm() < 0.02);
        let braking_m = v_max * v_max / (2.0 * a_max);
        assert!(
            halt.distance_m <= braking_m + mode.tolerance_pos_m && halt.duration_s >= 0.95 * v0 / a_max,
            "{from}->{to}: {halt:?}"
        );
        eprintln!(
            "{from}->{to}: hold from {v0:.3} m/s: {:.2} s, {:.3} m",
            halt.duration_s, halt.distance_m
        );
        check_invariants(&plant);
        // It holds there: the next move starts from the hold point.
        assert_eq!(plant.advance(to).unwrap(), to);
    }
}

/// A goal point replaces the centroid; one outside the module is refused.
#[test]
fn goal_points_are_where_moves_end() {
    let plant = PhysicalPlant::builtin("kibo", PhysicalConfig::default()).unwrap();
    let c = plant.station().centroid("columbus").unwrap();
    let goal = c + nalgebra::Vector3::new(0.0, 1.0, 0.0);
    let mut plant = plant.with_goal("columbus", goal).unwrap();
    plant.advance_then("harmony", Some("columbus")).unwrap();
    plant.advance("columbus").unwrap();
    plant.settle().unwrap();
    assert!((plant.state().position_iss - goal).norm() <= 0.2);
    for bad in [("columbus", c + nalgebra::Vector3::new(0.0, 9.0, 0.0)), ("mars", c)] {
        let plant = PhysicalPlant::builtin("kibo", PhysicalConfig::default()).unwrap();
        assert!(plant.with_goal(bad.0, bad.1).is_err(), "{bad:?}");
    }
}

/// A quaternion turning the body by `deg` about the ISS axis `axis` (from the ISS frame's axes).
fn turned(axis: nalgebra::Unit<nalgebra::Vector3<f64>>, deg: f64) -> nalgebra::UnitQuaternion<f64> {
    nalgebra::UnitQuaternion::from_axis_angle(&axis, deg.to_radians())
}

/// Attitude goals: a route that ends in a region with a goal attitude turns to it at the end
/// and settles within the flight mode's `tolerance_att` of it, below the angular stopping
/// threshold; the reference never exceeds the flight mode's angular-rate and -acceleration
/// limits; until the goal region is sensed the setpoint keeps the ISS frame's axes; the
/// keep-in and thrust checks hold on every tick. Prints flight time and end errors for
/// BENCHMARKS-sim.md.
#[test]
fn routes_end_at_the_goal_attitude() {
    use nalgebra::Vector3;
    let gnc = specrepair::sim::GncConfig::default_astrobee().unwrap();
    let mode = gnc.flight_mode(&PhysicalConfig::default().flight_mode).unwrap();
    let z = Vector3::z_axis();
    // (route, goal attitude of its last region)
    let cases = [
        (&["kibo", "harmony", "columbus"][..], turned(z, 90.0)),
        (&["columbus", "harmony", "kibo"][..], turned(z, -90.0)),
        (&["kibo", "harmony", "columbus"][..], turned(Vector3::x_axis(), 180.0)),
        (
            &["kibo", "harmony", "destiny", "unity", "tranquility", "cupola"][..],
            turned(z, 90.0),
        ),
        // Staying where it is: the settle turns in place.
        (&["harmony", "harmony"][..], turned(z, 90.0)),
    ];
    for (route, attitude) in cases {
        let goal = route[route.len() - 1];
        let plant = PhysicalPlant::builtin(route[0], PhysicalConfig::default())
            .unwrap()
            .with_goal_attitude(goal, attitude)
            .unwrap();
        assert_eq!(plant.goal_attitude_of(goal), Some(attitude));
        let (plant, report) = fly_plant(plant, route);
        assert_eq!(report.results.last().map(String::as_str), Some(goal));
        let end = plant.state();
        let error_rad = end.attitude_iss_from_body.angle_to(&attitude);
        assert!(error_rad <= mode.tolerance_att_rad, "{route:?}: {error_rad} rad off");
        assert!(end.omega_body.norm() < gnc.stopping_omega_thresh_rad_s);
        let rows = plant.trajectory();
        let (mut max_w, mut max_alpha, mut max_w_flown) = (0.0f64, 0.0f64, 0.0f64);
        for r in rows {
            max_w = max_w.max(r.setpoint.omega_body.norm());
            max_alpha = max_alpha.max(r.setpoint.alpha_body.norm());
            max_w_flown = max_w_flown.max(r.state.omega_body.norm());
        }
        assert!(max_w <= mode.hard_limit_omega_rad_s + 1e-12, "{route:?}: {max_w} rad/s");
        assert!(
            max_alpha <= mode.hard_limit_alpha_rad_s2 + 1e-12,
            "{route:?}: {max_alpha} rad/s^2"
        );
        // Intermediate moves keep the ISS frame's axes: the turn begins in the move that ends in
        // the goal region (which began when the region before it was sensed).
        let changes = plant.region_changes();
        let last_move = changes[changes.len().saturating_sub(2)].time_s;
        let first_turn = rows
            .iter()
            .find(|r| r.setpoint.attitude_iss_from_body.angle() > 1e-9)
            .unwrap()
            .state
            .time_s;
        assert!(first_turn >= last_move, "{route:?}: turned at {first_turn} s");
        let max_lag_m = rows
            .iter()
            .map(|r| (r.state.position_iss - r.setpoint.position_iss).norm())
            .fold(0.0, f64::max);
        let (plain, _) = fly(route);
        eprintln!(
            "{route:?} facing {:?}: settled at {:.1} s (without the goal attitude {:.1} s), turn began {:.1} s, \
             end attitude error {:.4} rad, end rate {:.4} rad/s, reference rate at most {:.4} rad/s \
             (robot {:.4}), {} saturated ticks, position lag at most {:.3} m",
            attitude
                .scaled_axis()
                .map(|a| (a.to_degrees() * 10.0).round() / 10.0)
                .as_slice(),
            end.time_s,
            plain.state().time_s,
            first_turn,
            error_rad,
            end.omega_body.norm(),
            max_w,
            max_w_flown,
            plant.stats().saturated_ticks,
            max_lag_m
        );
    }
}

/// A move that flies on from a region the robot faced a goal attitude in turns back to the ISS
/// frame's axes on the way: facing Harmony's goal attitude, flown on through Destiny to Unity,
/// the robot is aligned with the ISS frame when it reaches Unity.
#[test]
fn moves_that_fly_on_turn_back_to_the_iss_axes() {
    let gnc = specrepair::sim::GncConfig::default_astrobee().unwrap();
    let mode = gnc.flight_mode(&PhysicalConfig::default().flight_mode).unwrap();
    let facing = turned(nalgebra::Vector3::z_axis(), 90.0);
    let mut plant = PhysicalPlant::builtin("kibo", PhysicalConfig::default())
        .unwrap()
        .with_goal_attitude("harmony", facing)
        .unwrap();
    plant.advance("harmony").unwrap();
    plant.settle().unwrap();
    assert!(plant.state().attitude_iss_from_body.angle_to(&facing) <= mode.tolerance_att_rad);
    plant.advance_then("destiny", Some("unity")).unwrap();
    plant.advance("unity").unwrap();
    plant.settle().unwrap();
    let end = plant.state();
    assert!(end.attitude_iss_from_body.angle() <= mode.tolerance_att_rad, "{end:?}");
    check_invariants(&plant);
    let max_w = plant
        .trajectory()
        .iter()
        .map(|r| r.setpoint.omega_body.norm())
        .fold(0.0, f64::max);
    assert!(max_w <= mode.hard_limit_omega_rad_s + 1e-12);
    assert!(plant.with_goal_attitude("mars", facing).is_err());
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

/// The trajectory streams as the robot flies: every tick's row reaches the writer, and a
/// write error stops the flight with `ExecError::Record` naming the recorder.
#[test]
fn trajectory_streams_and_write_errors_stop_the_flight() {
    use std::sync::{Arc, Mutex};
    /// Accepts `room` bytes, then fails like a full disk.
    struct Limited {
        got: Arc<Mutex<Vec<u8>>>,
        room: usize,
    }
    impl std::io::Write for Limited {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let mut got = self.got.lock().unwrap();
            if got.len() + buf.len() > self.room {
                return Err(std::io::Error::other("no space left"));
            }
            got.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let got = Arc::new(Mutex::new(Vec::new()));
    let out = Limited {
        got: got.clone(),
        room: usize::MAX,
    };
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default())
        .unwrap()
        .with_recorder("memory", Box::new(out))
        .unwrap();
    plant.advance("columbus").unwrap();
    assert_eq!(String::from_utf8(got.lock().unwrap().clone()).unwrap(), plant.csv());
    let out = Limited {
        got: Arc::default(),
        room: 100_000,
    };
    let mut plant = PhysicalPlant::builtin("harmony", PhysicalConfig::default())
        .unwrap()
        .with_recorder("memory", Box::new(out))
        .unwrap();
    match plant.advance("columbus") {
        Err(ExecError::Record(why)) => assert!(why.starts_with("memory: no space left"), "{why}"),
        other => panic!("{other:?}"),
    }
    assert!(plant.trajectory().len() < 1000, "stopped at the first failed row");
}

/// A contact stops the flight (plant level): the built-in simulator with a wall across the
/// route, reporting a contact once the robot's collision sphere reaches it. The move fails with
/// the contact, on the first tick that touches; the recorded trajectory ends before the wall. The
/// same wall beside the route (behind the start) is never touched and the move completes.
#[test]
fn a_contact_stops_the_flight() {
    use nalgebra::Vector3;
    use specrepair::sim::{BuiltinSim, GncConfig, Propulsion, RigidState, RobotModel, SimError, Simulator, Station};
    /// `inner` with a plane wall: a contact when the robot's centre is within `radius_m` of the
    /// plane through `point` with normal `normal` (pointing into the wall), or beyond it.
    struct Walled {
        inner: BuiltinSim,
        point: Vector3<f64>,
        normal: Vector3<f64>,
        radius_m: f64,
    }
    impl Simulator for Walled {
        fn reset(&mut self, state: &RigidState) -> Result<(), SimError> {
            self.inner.reset(state)
        }
        fn step(&mut self, thrusts_n: &[f64; 12], dt_s: f64) -> Result<RigidState, SimError> {
            self.inner.step(thrusts_n, dt_s)
        }
        fn state(&self) -> RigidState {
            self.inner.state()
        }
        fn contacts(&self) -> usize {
            usize::from((self.inner.state().position_iss - self.point).dot(&self.normal) >= -self.radius_m)
        }
    }
    let (from, to) = ("kibo", "harmony");
    let robot = RobotModel::default_astrobee().unwrap();
    let propulsion = Propulsion::default_astrobee().unwrap();
    let gnc = GncConfig::default_astrobee().unwrap();
    let station = Station::default_iss().unwrap();
    let radius_m = station.robot_collision_radius_m;
    let (a, b) = (station.centroid(from).unwrap(), station.centroid(to).unwrap());
    let normal = (b - a).normalize();
    // Across the route halfway, and behind the start (1 m past Kibo's centroid, facing away).
    for (point, normal, blocks) in [((a + b) / 2.0, normal, true), (a - normal, -normal, false)] {
        let sim = Walled {
            inner: BuiltinSim::new(&robot, &propulsion),
            point,
            normal,
            radius_m,
        };
        let config = PhysicalConfig::default();
        let mut plant =
            PhysicalPlant::new(sim, station.clone(), &robot, propulsion.clone(), &gnc, from, config).unwrap();
        let got = plant.advance(to);
        let into_wall = |p: &Vector3<f64>| (p - point).dot(&normal) + radius_m;
        if !blocks {
            assert_eq!(got.unwrap(), to);
            assert!(
                plant
                    .trajectory()
                    .iter()
                    .all(|r| into_wall(&r.state.position_iss) < 0.0)
            );
            continue;
        }
        match got {
            Err(ExecError::Sim(msg)) => assert!(msg.contains("touched the station"), "{msg}"),
            other => panic!("flew through the wall: {other:?}"),
        }
        let last = plant.trajectory().last().unwrap().state.position_iss;
        assert!(into_wall(&last) < 0.0, "recorded a touching tick at {last:?}");
        let stopped = plant.state();
        assert!(into_wall(&stopped.position_iss) >= 0.0);
        assert!(into_wall(&stopped.position_iss) < 0.01, "flew on after the contact");
        eprintln!(
            "wall at {:.2} m from {from}: stopped at t = {:.2} s, {:.3} m/s",
            (point - a).norm(),
            stopped.time_s,
            stopped.velocity_iss.norm()
        );
    }
}
