//! Simulated-time / wall-time of a 60 s flight at 62.5 Hz (3750 steps) in PyBullet, in free
//! space and inside the ISS keep-in walls, with the built-in simulator for comparison.
//! Needs a Python with pybullet: `SPECREPAIR_PYTHON="$(adapters/pybullet/setup.sh)" cargo bench
//! --bench pybullet`. Each iteration is one whole 60 s flight; divide 60 s by the reported time
//! for the ratio.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use specrepair::adapters::{PyBulletConfig, PyBulletSim, station_keepin_boxes};
use specrepair::sim::BuiltinSim;
use specrepair::sim::NOZZLES;
use specrepair::sim::Propulsion;
use specrepair::sim::RigidState;
use specrepair::sim::RobotModel;
use specrepair::sim::Simulator;
use specrepair::sim::Station;

/// Control period, 62.5 Hz (NASA astrobee/config/hw/pmc_actuator.config).
const DT_S: f64 = 0.016;
const STEPS: usize = 3750; // 60 s

fn flight(sim: &mut dyn Simulator, start: &RigidState) -> RigidState {
    sim.reset(start).unwrap();
    for k in 0..STEPS {
        let t = k as f64 * DT_S;
        let u: [f64; NOZZLES] = std::array::from_fn(|i| 0.02 * (1.0 + (0.5 * t + i as f64).sin()));
        sim.step(&u, DT_S).unwrap();
    }
    sim.state()
}

fn bench(c: &mut Criterion) {
    let station = Station::default_iss().unwrap();
    let start = RigidState::at_rest(station.centroid("us_lab").unwrap());
    let mut group = c.benchmark_group("flight_60s_62.5Hz");
    group.sample_size(10);

    let mut free = PyBulletSim::start(&PyBulletConfig::astrobee().unwrap()).unwrap();
    group.bench_function("pybullet_free_space", |b| {
        b.iter(|| black_box(flight(&mut free, &start)))
    });
    drop(free);

    let mut config = PyBulletConfig::astrobee().unwrap();
    config.walls = station_keepin_boxes(&station);
    let mut walled = PyBulletSim::start(&config).unwrap();
    group.bench_function("pybullet_iss_walls", |b| {
        b.iter(|| black_box(flight(&mut walled, &start)))
    });
    drop(walled);

    let mut builtin = BuiltinSim::new(
        &RobotModel::default_astrobee().unwrap(),
        &Propulsion::default_astrobee().unwrap(),
    );
    group.bench_function("builtin", |b| b.iter(|| black_box(flight(&mut builtin, &start))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
