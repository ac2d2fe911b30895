//! Benchmarks of the built-in simulator: the allocation QPs per control tick (linear limits and
//! the plenum's, against NASA's pseudo-inverse FAM), the plenum model, and the E2 route
//! (kibo -> harmony -> columbus, then settle) with its simulated-time / wall-time ratio.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector6;
use specrepair::executor::{Halt, Plant};
use specrepair::executor::{PhysicalConfig, PhysicalPlant};
use specrepair::sim::Propulsion;
use specrepair::sim::RobotModel;
use specrepair::sim::{PlenumAllocator, QpAllocator, QpConfig, nasa_fam, pseudo_inverse};

#[path = "../tests/routes/mod.rs"]
mod routes;

fn wrenches() -> Vec<Vector6<f64>> {
    // Deterministic spread of feasible and saturated requests.
    (0..64)
        .map(|k| {
            let a = k as f64 * 0.7;
            Vector6::new(
                0.2 * a.sin(),
                0.15 * (1.3 * a).cos(),
                0.1 * (0.7 * a).sin(),
                0.01 * a.cos(),
                0.008 * (2.1 * a).sin(),
                0.012 * (0.4 * a).cos(),
            )
        })
        .collect()
}

/// Flies `route` as the executor does (each move told the next, hatch to hatch), settles at
/// the goal; returns simulated time, path length and wall time.
fn fly(route: &[&str]) -> (f64, f64, Duration) {
    let start = Instant::now();
    let mut plant = PhysicalPlant::builtin(route[0], PhysicalConfig::default()).expect("plant");
    for (k, t) in route.iter().enumerate().skip(1) {
        plant.advance_then(t, route.get(k + 1).copied()).expect("advance");
    }
    plant.settle().expect("settle");
    let path_m = plant
        .trajectory()
        .windows(2)
        .map(|w| (w[1].state.position_iss - w[0].state.position_iss).norm())
        .sum();
    (plant.state().time_s, path_m, start.elapsed())
}

fn e2() -> (f64, f64, Duration) {
    fly(&["kibo", "harmony", "columbus"])
}

/// Hold from cruise speed: moving through Harmony toward Columbus, told to hold.
fn hold() -> (f64, Halt) {
    let mut plant = PhysicalPlant::builtin("kibo", PhysicalConfig::default()).expect("plant");
    plant.advance_then("harmony", Some("columbus")).expect("advance");
    let v0 = plant.state().velocity_iss.norm();
    (v0, plant.hold().expect("hold"))
}

fn benches(c: &mut Criterion) {
    let robot = RobotModel::default_astrobee().expect("robot");
    let p = Propulsion::default_astrobee().expect("propulsion");
    let b = p.wrench_matrix(&robot.com_body_m);
    let limits = p.limits(p.impeller_speed_rad_s(2).expect("speed"));
    let pmc = std::array::from_fn(|i| p.nozzles[i].pmc);
    let cd = std::array::from_fn(|i| p.nozzles[i].discharge_coeff);
    let mut qp = QpAllocator::new(&b, &limits, &pmc, &cd, QpConfig::default()).expect("qp");
    let pinv = pseudo_inverse(&b);
    let ws = wrenches();
    let mut k = 0;
    c.bench_function("qp_allocate_per_tick", |bench| {
        bench.iter(|| {
            k = (k + 1) % ws.len();
            black_box(qp.allocate(black_box(&ws[k])))
        })
    });
    let w = p.impeller_speed_rad_s(2).expect("speed");
    let mut plenum = PlenumAllocator::new(&b, &p, w, QpConfig::default()).expect("plenum allocator");
    c.bench_function("plenum_allocate_per_tick", |bench| {
        bench.iter(|| {
            k = (k + 1) % ws.len();
            black_box(plenum.allocate(black_box(&ws[k])))
        })
    });
    c.bench_function("nasa_fam_per_tick", |bench| {
        bench.iter(|| {
            k = (k + 1) % ws.len();
            black_box(nasa_fam(&b, &pinv, &limits, black_box(&ws[k])))
        })
    });
    let mut cmd = [0.0; 12];
    cmd[1] = 0.05;
    cmd[9] = 0.03;
    c.bench_function("plenum_model_per_tick", |bench| {
        bench.iter(|| black_box(p.delivered_thrusts_n(black_box(&cmd), w)))
    });

    for route in [
        &["kibo", "harmony", "columbus"][..],
        &["columbus", "harmony", "kibo"],
        &["kibo", "harmony", "destiny", "unity", "tranquility", "cupola"],
        &routes::SIXTEEN_MODULE_TOUR,
    ] {
        let (sim_s, path_m, wall) = fly(route);
        println!(
            "route {route:?} (+settle): path {path_m:.2} m, simulated {sim_s:.1} s in {:.3} s wall, ratio {:.0}x, {:.1} us per tick",
            wall.as_secs_f64(),
            sim_s / wall.as_secs_f64(),
            wall.as_secs_f64() * 1e6 / (sim_s * 62.5)
        );
    }
    let (v0, halt) = hold();
    println!(
        "hold from {v0:.3} m/s: at rest after {:.2} s and {:.3} m",
        halt.duration_s, halt.distance_m
    );
    let mut g = c.benchmark_group("route");
    g.sample_size(10);
    g.bench_function("e2_kibo_harmony_columbus", |bench| bench.iter(|| black_box(e2())));
    g.finish();
}

criterion_group! {
    name = sim;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    targets = benches
}
criterion_main!(sim);
