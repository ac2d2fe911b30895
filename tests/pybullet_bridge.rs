//! The PyBullet adapter against a real bridge process. These tests need a Python with
//! pybullet: `SPECREPAIR_PYTHON="$(adapters/pybullet/setup.sh)" cargo test` (falls back to
//! `python3`). They never skip.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use nalgebra::{Matrix3, UnitQuaternion, Vector3, Vector6};
use specrepair::adapters::{PyBulletConfig, PyBulletSim, station_keepin_boxes};
use specrepair::sim::BuiltinSim;
use specrepair::sim::NOZZLES;
use specrepair::sim::Propulsion;
use specrepair::sim::RigidState;
use specrepair::sim::RobotModel;
use specrepair::sim::{Aabb, Station};
use specrepair::sim::{SimError, Simulator};
use specrepair::sim::{nasa_fam_unclamped, pseudo_inverse};

// Flight mass properties, numbers from NASA Astrobee flight software (Apache-2.0),
// astrobee/config/worlds/iss.config (world_inertia_*), via shared/reference/astrobee.json.
const MASS_KG: f64 = 9.583788668;
const COM_BODY_M: [f64; 3] = [0.003713818, -0.000326347, -0.002532192];
const INERTIA_DIAG: [f64; 3] = [0.153427995, 0.14271405, 0.162302759];
/// Control period, 62.5 Hz (astrobee/config/hw/pmc_actuator.config).
const DT_S: f64 = 0.016;

fn config() -> PyBulletConfig {
    PyBulletConfig::astrobee().expect("shipped Astrobee model")
}

fn start() -> PyBulletSim {
    start_with(&config())
}

fn start_with(config: &PyBulletConfig) -> PyBulletSim {
    match PyBulletSim::start(config) {
        Ok(sim) => sim,
        Err(e) => panic!(
            "PyBullet bridge did not start: {e}\n(run `export SPECREPAIR_PYTHON=\"$(adapters/pybullet/setup.sh)\"`)"
        ),
    }
}

fn com() -> Vector3<f64> {
    Vector3::from(COM_BODY_M)
}

fn inertia() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(INERTIA_DIAG))
}

fn com_iss(s: &RigidState) -> Vector3<f64> {
    s.position_iss + s.attitude_iss_from_body * com()
}

fn com_velocity_iss(s: &RigidState) -> Vector3<f64> {
    let omega_iss = s.attitude_iss_from_body * s.omega_body;
    s.velocity_iss + omega_iss.cross(&(s.attitude_iss_from_body * com()))
}

fn angular_momentum_iss(s: &RigidState) -> Vector3<f64> {
    s.attitude_iss_from_body * (inertia() * s.omega_body)
}

/// Nozzle thrusts for a body-frame wrench about the CoM: NASA's FAM without its clamp
/// (pseudo-inverse, then the null-space shift that makes every thrust >= 0).
fn allocate(force_body: Vector3<f64>, torque_body: Vector3<f64>) -> [f64; NOZZLES] {
    let propulsion = Propulsion::default_astrobee().unwrap();
    let b = propulsion.wrench_matrix(&com());
    let w = Vector6::new(
        force_body.x,
        force_body.y,
        force_body.z,
        torque_body.x,
        torque_body.y,
        torque_body.z,
    );
    let (_, thrusts) = nasa_fam_unclamped(&pseudo_inverse(&b), &w);
    assert!((propulsion.wrench(&thrusts, &com()) - w).norm() < 1e-12);
    assert!(thrusts.iter().all(|&u| u >= 0.0));
    thrusts
}

#[test]
fn handshake_reports_versions_and_mass_properties() {
    let sim = start();
    let info = sim.info();
    assert_eq!(info.pybullet_version, "3.2.7");
    assert!(info.python_version.starts_with('3'), "{info:?}");
    assert!((info.mass_kg - MASS_KG).abs() < 1e-12);
    assert!((info.com_body_m - com()).norm() < 1e-12);
    // URDF_USE_INERTIA_FROM_FILE: without it PyBullet would derive ~0.165 from the boxes.
    assert!((info.inertia_diag_kg_m2 - Vector3::from(INERTIA_DIAG)).norm() < 1e-12);
    assert_eq!(info.wall_slabs, 0);
    // reset() at start-up put the body origin at rest at the ISS origin.
    let s = sim.state();
    assert!(s.position_iss.norm() < 1e-12 && s.velocity_iss.norm() < 1e-12);
}

#[test]
fn missing_interpreter_is_unavailable() {
    let mut config = config();
    config.python = PathBuf::from("/nonexistent/bin/python3");
    match PyBulletSim::start(&config) {
        Err(SimError::Unavailable(m)) => {
            println!("{m}");
            assert!(m.contains("not found") && m.contains("/nonexistent/bin/python3"), "{m}")
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("started without an interpreter"),
    }
}

/// A temp directory that is removed at the end of the test.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("specrepair-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::File::create(&path)
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn pybullet_not_importable_is_unavailable_with_the_bridge_message() {
    // A `pybullet` module that fails to import shadows the real one.
    let dir = TempDir::new("noimport");
    dir.write("pybullet.py", "raise ImportError('no pybullet in this test')\n");
    let python = specrepair::adapters::python_from_env();
    let wrapper = dir.write(
        "python",
        &format!(
            "#!/bin/sh\nPYTHONPATH='{}' exec '{}' \"$@\"\n",
            dir.0.display(),
            python.display()
        ),
    );
    make_executable(&wrapper);
    let mut config = config();
    config.python = wrapper;
    match PyBulletSim::start(&config) {
        Err(SimError::Unavailable(m)) => {
            println!("{m}");
            assert!(
                m.contains("not importable") && m.contains("no pybullet in this test"),
                "{m}"
            )
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("started without pybullet"),
    }
}

fn make_executable(path: &PathBuf) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn protocol_violations_are_reported() {
    let dir = TempDir::new("protocol");
    let cases = [
        (
            "garbage.py",
            "print('hello there', flush=True)\nimport sys; sys.stdin.read()\n",
            "not JSON",
        ),
        (
            "future.py",
            "import json, sys\nfor l in sys.stdin:\n    print(json.dumps({'ok': True, 'protocol': 99}), flush=True)\n",
            "protocol 99, this build expects 1",
        ),
        (
            "crash.py",
            "import sys\nsys.stderr.write('bridge exploded\\n')\nsys.exit(7)\n",
            "exit status 7",
        ),
    ];
    let hang = (
        "hang.py",
        "import json, sys, time\nsys.stdin.readline()\n\
         print(json.dumps({'ok': True, 'protocol': 1}), flush=True)\ntime.sleep(60)\n",
        "no reply to `configure` within 300ms; killed by the adapter",
    );
    for (name, source, expect) in cases.into_iter().chain([hang]) {
        let mut config = config();
        config.reply_timeout = std::time::Duration::from_millis(300);
        config.bridge_script = Some(dir.write(name, source));
        match PyBulletSim::start(&config) {
            Err(SimError::Unavailable(m)) => {
                println!("{name}: {m}");
                assert!(m.contains(expect), "{name}: {m}")
            }
            Err(e) => panic!("{name}: wrong error: {e}"),
            Ok(_) => panic!("{name}: started"),
        }
    }
}

#[test]
fn bridge_killed_mid_run_gives_failed() {
    let mut sim = start();
    for _ in 0..5 {
        sim.step(&[0.01; NOZZLES], DT_S).unwrap();
    }
    let before = sim.state();
    let status = std::process::Command::new("kill")
        .arg("-9")
        .arg(sim.pid().to_string())
        .status()
        .unwrap();
    assert!(status.success());
    match sim.step(&[0.0; NOZZLES], DT_S) {
        Err(SimError::Failed(m)) => {
            println!("{m}");
            assert!(m.contains("died") && m.contains("signal 9"), "{m}")
        }
        other => panic!("expected Failed, got {other:?}"),
    }
    // Stays failed, and the last good state is still there.
    assert!(matches!(sim.step(&[0.0; NOZZLES], DT_S), Err(SimError::Failed(_))));
    assert_eq!(sim.state(), before);
}

#[test]
fn free_floating_conserves_momentum_with_zero_thrust() {
    let mut sim = start();
    let start_state = RigidState {
        time_s: 0.0,
        position_iss: Vector3::new(1.0, -0.5, 4.8),
        attitude_iss_from_body: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
        velocity_iss: Vector3::new(0.05, -0.02, 0.01),
        omega_body: Vector3::new(0.1, -0.2, 0.15),
    };
    sim.reset(&start_state).unwrap();
    let s0 = sim.state();
    assert!((s0.position_iss - start_state.position_iss).norm() < 1e-12);
    assert!((s0.velocity_iss - start_state.velocity_iss).norm() < 1e-12);
    assert!((s0.omega_body - start_state.omega_body).norm() < 1e-12);
    let (p0, v0, h0) = (com_iss(&s0), com_velocity_iss(&s0), angular_momentum_iss(&s0));
    let e0 = 0.5 * s0.omega_body.dot(&(inertia() * s0.omega_body));
    let (mut max_dv, mut max_dp, mut max_dh, mut max_de) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let steps = (10.0 / DT_S).round() as usize;
    for _ in 0..steps {
        let s = sim.step(&[0.0; NOZZLES], DT_S).unwrap();
        max_dv = max_dv.max((com_velocity_iss(&s) - v0).norm());
        max_dp = max_dp.max((com_iss(&s) - (p0 + v0 * s.time_s)).norm());
        max_dh = max_dh.max((angular_momentum_iss(&s) - h0).norm() / h0.norm());
        let e = 0.5 * s.omega_body.dot(&(inertia() * s.omega_body));
        max_de = max_de.max((e - e0).abs() / e0);
    }
    let s = sim.state();
    assert!((s.time_s - 10.0).abs() < 1e-9);
    println!(
        "zero thrust, 10 s: |dv_com| {max_dv:.2e} m/s, |dp_com| {max_dp:.2e} m, \
         |dH|/|H| {max_dh:.2e}, |dE|/E {max_de:.2e}"
    );
    assert!(max_dv < 1e-9, "CoM velocity drifted by {max_dv}");
    assert!(max_dp < 1e-8, "CoM left its straight line by {max_dp}");
    assert!(max_dh < 1e-2, "angular momentum drifted by {max_dh}");
    assert!(max_de < 1e-2, "rotational energy drifted by {max_de}");
}

#[test]
fn constant_force_through_the_com_matches_the_analytic_trajectory() {
    let mut sim = start();
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5);
    let (p0, v0) = (Vector3::new(2.0, 0.0, 4.8), Vector3::new(0.01, 0.0, -0.005));
    sim.reset(&RigidState {
        time_s: 0.0,
        position_iss: p0,
        attitude_iss_from_body: q,
        velocity_iss: v0,
        omega_body: Vector3::zeros(),
    })
    .unwrap();
    let force_body = Vector3::new(0.2, -0.05, 0.1);
    let thrusts = allocate(force_body, Vector3::zeros());
    let a = q * force_body / MASS_KG;
    let (mut max_dp, mut max_dv, mut max_rot) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..(10.0 / DT_S).round() as usize {
        let s = sim.step(&thrusts, DT_S).unwrap();
        let t = s.time_s;
        max_dp = max_dp.max((s.position_iss - (p0 + v0 * t + 0.5 * a * t * t)).norm());
        max_dv = max_dv.max((s.velocity_iss - (v0 + a * t)).norm());
        max_rot = max_rot.max(s.attitude_iss_from_body.angle_to(&q) + s.omega_body.norm());
    }
    println!("constant force, 10 s: |dp| {max_dp:.2e} m, |dv| {max_dv:.2e} m/s, rotation {max_rot:.2e}");
    // Semi-implicit Euler with h = 8 ms is off by a h t / 2 = 0.9 mm at 10 s.
    assert!(max_dp < 2e-3, "position off by {max_dp}");
    assert!(max_dv < 1e-9, "velocity off by {max_dv}");
    assert!(max_rot < 1e-9, "a force through the CoM rotated the body by {max_rot}");
}

#[test]
fn constant_torque_spins_about_the_com() {
    let mut sim = start();
    let p0 = Vector3::new(0.0, 0.0, 4.8);
    sim.reset(&RigidState::at_rest(p0)).unwrap();
    let com0 = com_iss(&sim.state());
    let tau = 0.01;
    let thrusts = allocate(Vector3::zeros(), Vector3::new(0.0, 0.0, tau));
    let alpha = tau / INERTIA_DIAG[2];
    let (mut max_dw, mut max_dth, mut max_dcom, mut max_dorigin) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..(5.0 / DT_S).round() as usize {
        let s = sim.step(&thrusts, DT_S).unwrap();
        let t = s.time_s;
        let expect_q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * alpha * t * t);
        max_dw = max_dw.max((s.omega_body - Vector3::new(0.0, 0.0, alpha * t)).norm());
        max_dth = max_dth.max(s.attitude_iss_from_body.angle_to(&expect_q));
        max_dcom = max_dcom.max((com_iss(&s) - com0).norm());
        // The body origin circles the fixed CoM: the frame conversion in the bridge.
        max_dorigin = max_dorigin.max((s.position_iss - (com0 - expect_q * com())).norm());
    }
    println!(
        "constant torque, 5 s: |dw| {max_dw:.2e} rad/s, |dtheta| {max_dth:.2e} rad, \
         |dCoM| {max_dcom:.2e} m, |d origin| {max_dorigin:.2e} m"
    );
    assert!(max_dw < 1e-9, "rate off by {max_dw}");
    assert!(max_dth < 2e-3, "angle off by {max_dth}");
    assert!(max_dcom < 1e-9, "CoM moved by {max_dcom}");
    assert!(max_dorigin < 1e-5, "origin off its circle by {max_dorigin}");
}

#[test]
fn keepin_walls_stop_the_robot() {
    let walls = vec![
        Aabb {
            min_iss: Vector3::new(-1.0, -1.0, -1.0),
            max_iss: Vector3::new(1.0, 1.0, 1.0),
        },
        Aabb {
            min_iss: Vector3::new(1.0, -0.4, -0.4),
            max_iss: Vector3::new(2.0, 0.4, 0.4),
        },
    ];
    let mut config = config();
    config.walls = walls;
    let mut sim = start_with(&config);
    // The big box's +x face has a hole for the passage: 5 faces + 4 pieces, small box 5.
    assert_eq!(sim.info().wall_slabs, 14, "{:?}", sim.info());
    let mut s0 = RigidState::at_rest(Vector3::zeros());
    s0.velocity_iss = Vector3::new(0.0, 0.3, 0.0);
    sim.reset(&s0).unwrap();
    let mut touched = false;
    for _ in 0..(8.0 / DT_S) as usize {
        let s = sim.step(&[0.0; NOZZLES], DT_S).unwrap();
        touched |= sim.last_contacts() > 0;
        assert!(s.position_iss.y < 1.0, "went through the +y wall: {s:?}");
    }
    assert!(touched, "never touched the +y wall");
    // Through the passage (the +x opening) the robot reaches the small box.
    let mut s1 = RigidState::at_rest(Vector3::zeros());
    s1.velocity_iss = Vector3::new(0.3, 0.0, 0.0);
    sim.reset(&s1).unwrap();
    for _ in 0..(5.0 / DT_S) as usize {
        sim.step(&[0.0; NOZZLES], DT_S).unwrap();
    }
    let x = sim.state().position_iss.x;
    assert!(x > 1.2 && x < 2.0, "x = {x}");
}

#[test]
fn iss_walls_keep_the_robot_in_the_us_lab() {
    let station = Station::default_iss().unwrap();
    let mut config = config();
    config.walls = station_keepin_boxes(&station);
    let mut sim = start_with(&config);
    println!("ISS keep-in walls: {} slabs", sim.info().wall_slabs);
    assert!(sim.info().wall_slabs > config.walls.len());
    let lab = station.centroid("us_lab").unwrap();
    let mut s0 = RigidState::at_rest(lab);
    s0.velocity_iss = Vector3::new(0.0, 0.2, 0.1); // toward the starboard wall and deck
    sim.reset(&s0).unwrap();
    let mut contacts = 0;
    for _ in 0..(20.0 / DT_S) as usize {
        let s = sim.step(&[0.0; NOZZLES], DT_S).unwrap();
        contacts += sim.last_contacts().min(1);
        assert!(
            station.contains_point(&s.position_iss),
            "left the keep-in volume: {s:?}"
        );
    }
    assert!(contacts > 0, "never touched a wall");
}

#[test]
fn sixty_second_flight_runs_faster_than_real_time() {
    let mut sim = start();
    sim.reset(&RigidState::at_rest(Vector3::new(2.0, 0.0, 4.8))).unwrap();
    let thrusts = allocate(Vector3::new(0.05, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.002));
    let steps = (60.0 / DT_S).round() as usize;
    let t0 = Instant::now();
    for _ in 0..steps {
        sim.step(&thrusts, DT_S).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    let ratio = 60.0 / wall;
    println!(
        "60 s flight at 62.5 Hz ({steps} steps): {wall:.3} s wall, {:.1} us/step, sim/wall {ratio:.0}x",
        wall / steps as f64 * 1e6
    );
    assert!(ratio > 1.0, "slower than real time: {ratio}");
}

/// The same open-loop thrust sequence in the built-in simulator (RK4) and in PyBullet
/// (semi-implicit Euler) from the same spinning, moving start: the trajectories agree.
#[test]
fn builtin_and_pybullet_agree_open_loop_over_ten_seconds() {
    let robot = RobotModel::default_astrobee().unwrap();
    let propulsion = Propulsion::default_astrobee().unwrap();
    let start = RigidState {
        time_s: 0.0,
        position_iss: Vector3::new(2.0, 0.0, 4.8),
        attitude_iss_from_body: UnitQuaternion::from_euler_angles(0.1, 0.2, -0.4),
        velocity_iss: Vector3::new(0.02, -0.01, 0.0),
        omega_body: Vector3::new(0.02, -0.03, 0.05),
    };
    // Every nozzle on and off at its own rate, 0 .. 0.06 N.
    let thrusts = |k: usize| -> [f64; NOZZLES] {
        let t = k as f64 * DT_S;
        std::array::from_fn(|i| 0.03 * (1.0 + (0.7 * t * (1.0 + 0.3 * i as f64) + i as f64).sin()))
    };
    let run = |substep: f64| {
        let mut builtin = BuiltinSim::new(&robot, &propulsion);
        let mut config = config();
        config.max_substep_s = substep;
        let mut pyb = start_with(&config);
        builtin.reset(&start).unwrap();
        pyb.reset(&start).unwrap();
        let (mut dp, mut dv, mut dq, mut dw) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut travelled = 0.0f64;
        for k in 0..(10.0 / DT_S).round() as usize {
            let a = builtin.step(&thrusts(k), DT_S).unwrap();
            let b = pyb.step(&thrusts(k), DT_S).unwrap();
            assert!((a.time_s - b.time_s).abs() < 1e-9);
            dp = dp.max((a.position_iss - b.position_iss).norm());
            dv = dv.max((a.velocity_iss - b.velocity_iss).norm());
            dq = dq.max(a.attitude_iss_from_body.angle_to(&b.attitude_iss_from_body));
            dw = dw.max((a.omega_body - b.omega_body).norm());
            travelled = travelled.max((a.position_iss - start.position_iss).norm());
        }
        let turned = builtin
            .state()
            .attitude_iss_from_body
            .angle_to(&start.attitude_iss_from_body);
        println!(
            "cross-check, PyBullet substep {:.0} ms, 10 s: max |dp| {dp:.2e} m, |dv| {dv:.2e} m/s, \
             |dq| {dq:.2e} rad, |dw| {dw:.2e} rad/s (moved {travelled:.3} m, turned {turned:.3} rad)",
            substep * 1e3
        );
        (dp, dv, dq, dw)
    };
    let (dp, dv, dq, dw) = run(0.008);
    assert!(dp < 5e-4 && dv < 1e-4, "translation diverged: {dp} m, {dv} m/s");
    assert!(dq < 2e-3 && dw < 1e-4, "rotation diverged: {dq} rad, {dw} rad/s");
    // The difference is PyBullet's first-order integrator: it shrinks with the substep.
    let (dp1, _, dq1, _) = run(0.001);
    assert!(dp1 < dp / 4.0 && dq1 < dq / 4.0, "no convergence: {dp1} m, {dq1} rad");
}
