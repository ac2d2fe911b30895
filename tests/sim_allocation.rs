//! Thrust allocation: the Clarabel QP against NASA's pseudo-inverse FAM, on pure forces, a pure
//! torque, a saturated request, NASA's own test vectors, and a property test on bounds; the
//! plenum-aware allocation against what the plenum model delivers.

use nalgebra::Vector6;
use proptest::prelude::*;
use specrepair::sim::RobotModel;
use specrepair::sim::{
    AllocStatus, Allocation, PlenumAllocator, QpAllocator, QpConfig, nasa_fam, nasa_fam_unclamped, pseudo_inverse,
};
use specrepair::sim::{Propulsion, ThrustLimits, WrenchMatrix};

struct Setup {
    b: WrenchMatrix,
    limits: ThrustLimits,
    qp: QpAllocator,
    plenum: PlenumAllocator,
    propulsion: Propulsion,
    omega: f64,
    cd: [f64; 12],
    pmc: [usize; 12],
}

/// Nominal flight mode (speed command 2), torques about the flight CoM.
fn setup() -> Setup {
    let robot = RobotModel::default_astrobee().unwrap();
    let p = Propulsion::default_astrobee().unwrap();
    let b = p.wrench_matrix(&robot.com_body_m);
    let omega = p.impeller_speed_rad_s(2).unwrap();
    let limits = p.limits(omega);
    let pmc = std::array::from_fn(|i| p.nozzles[i].pmc);
    let cd = std::array::from_fn(|i| p.nozzles[i].discharge_coeff);
    let qp = QpAllocator::new(&b, &limits, &pmc, &cd, QpConfig::default()).unwrap();
    let plenum = PlenumAllocator::new(&b, &p, omega, QpConfig::default()).unwrap();
    Setup {
        b,
        limits,
        qp,
        plenum,
        propulsion: p,
        omega,
        cd,
        pmc,
    }
}

fn assert_within_bounds(s: &Setup, a: &Allocation) {
    for (i, u) in a.thrusts_n.iter().enumerate() {
        assert!(*u >= 0.0 && *u <= s.limits.u_max_n[i] + 1e-12, "nozzle {i}: {u}");
    }
    for pmc in 0..2 {
        let row: f64 = (0..12)
            .filter(|&i| s.pmc[i] == pmc)
            .map(|i| a.thrusts_n[i] / s.cd[i])
            .sum();
        assert!(row <= s.limits.pmc_limit_n + 1e-9, "PMC {pmc}: {row}");
    }
}

/// Data-driven check: (wrench, expected QP status, largest QP residual, largest NASA residual).
fn check(wrench: [f64; 6], status: AllocStatus, qp_max: f64, nasa_max: f64) {
    let mut s = setup();
    let w = Vector6::from(wrench);
    let qp = s.qp.allocate(&w);
    assert_within_bounds(&s, &qp);
    assert_eq!(qp.status, status, "{wrench:?}: {qp:?}");
    assert!(qp.residual <= qp_max, "{wrench:?}: QP residual {}", qp.residual);
    let pinv = pseudo_inverse(&s.b);
    let nasa = nasa_fam(&s.b, &pinv, &s.limits, &w);
    assert!(nasa.residual <= nasa_max, "{wrench:?}: NASA residual {}", nasa.residual);
    eprintln!(
        "{wrench:?}: QP residual {:.3e}, NASA residual {:.3e}",
        qp.residual, nasa.residual
    );
}

#[test]
fn pure_forces_pure_torques_and_saturation() {
    let (e, s) = (AllocStatus::Exact, AllocStatus::Saturated);
    check([0.1, 0.0, 0.0, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([-0.1, 0.0, 0.0, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, 0.1, 0.0, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, -0.1, 0.0, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, 0.0, 0.1, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, 0.0, -0.1, 0.0, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, 0.0, 0.0, 0.01, 0.0, 0.0], e, 1e-5, 1e-9);
    check([0.0, 0.0, 0.0, 0.0, 0.0, 0.01], e, 1e-5, 1e-9);
    // 1 N along +x is beyond the 0.3954 N the model allows at 2500 rpm.
    check([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], s, 0.7, 1.0);
}

#[test]
fn saturated_request_gives_closest_achievable_wrench() {
    let mut s = setup();
    let w = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.02);
    let qp = s.qp.allocate(&w);
    let pinv = pseudo_inverse(&s.b);
    let nasa = nasa_fam(&s.b, &pinv, &s.limits, &w);
    assert_eq!(qp.status, AllocStatus::Saturated);
    assert_eq!(nasa.status, AllocStatus::Saturated);
    assert!(
        qp.residual < nasa.residual,
        "QP {} vs NASA {}",
        qp.residual,
        nasa.residual
    );
    // The QP keeps the force along +x and (nearly) the requested torque.
    assert!(
        qp.achieved[0] > 0.3 && qp.achieved[1].abs() < 0.02 && qp.achieved[2].abs() < 1e-3,
        "{:?}",
        qp.achieved
    );
    eprintln!(
        "saturated: QP residual {:.4}, NASA residual {:.4}, QP Fx {:.4} N",
        qp.residual, nasa.residual, qp.achieved[0]
    );
}

#[test]
fn nasa_fam_matches_reference_test_vectors() {
    // astrobee.json propulsion.fam.test_vectors_iss_com (float64, ISS CoM).
    let s = setup();
    let pinv = pseudo_inverse(&s.b);
    let cases: [([f64; 6], [f64; 12]); 4] = [
        (
            [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
            [
                0.0, 0.0498931, 0.0, 7.55e-05, 0.0013943, 0.0013943, 0.0508177, 0.0007108, 0.0, 7.55e-05, 0.0, 0.0,
            ],
        ),
        (
            [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
            [
                0.001217, 0.0, 0.0, 0.0002733, 0.0, 0.0008298, 0.001217, 0.0, 0.0494144, 0.0508589, 0.0008298, 0.0,
            ],
        ),
        (
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.01],
            [
                0.0327689, 0.0, 0.0, 0.0231262, 0.0, 0.0, 0.0327689, 0.0, 0.0, 0.0231262, 0.0, 0.0,
            ],
        ),
        (
            [0.05, -0.03, 0.02, 0.002, -0.004, 0.006],
            [
                0.0057835, 0.0114338, 0.0194345, 0.0286558, 0.0168486, 0.0331321, 0.0443497, 0.0, 0.0, 0.0180902, 0.0,
                0.0037165,
            ],
        ),
    ];
    for (w, want) in cases {
        let (_, got) = nasa_fam_unclamped(&pinv, &Vector6::from(w));
        for i in 0..12 {
            assert!(
                (got[i] - want[i]).abs() < 2e-7,
                "{w:?} nozzle {}: {} vs {}",
                i + 1,
                got[i],
                want[i]
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn qp_never_violates_bounds(f in prop::array::uniform3(-1.0f64..1.0), t in prop::array::uniform3(-0.1f64..0.1)) {
        let mut s = setup();
        let w = Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2]);
        let a = s.qp.allocate(&w);
        prop_assert_ne!(a.status, AllocStatus::SolverFailed);
        assert_within_bounds(&s, &a);
        // Never worse than doing nothing, in the weighted norm the QP minimises.
        let wt = Vector6::from(QpConfig::default().weights);
        let r = (a.achieved - w).component_mul(&wt).norm();
        prop_assert!(r <= w.component_mul(&wt).norm() + 1e-6);
    }
}

/// Pure-axis capability of the plenum model at 2500 rpm, only the nozzles along the axis fully
/// open (astrobee.json `propulsion.capability_computed`): +x, -x, +y, -y, +z, -z \[N\].
const AXIS_MAX_N: [f64; 6] = [0.3954, 0.3841, 0.2513, 0.2099, 0.306, 0.3168];

/// The wrench the plenum model (FAM areas, `pmc_sim.cc`) delivers for an allocation's commands.
fn delivered(s: &Setup, a: &Allocation) -> Vector6<f64> {
    let d = s.propulsion.delivered_thrusts_n(&a.thrusts_n, s.omega);
    s.b * nalgebra::SVector::<f64, 12>::from(d)
}

/// Weighted norm of the QP (forces in N, torques over the 0.1524 m lever arm).
fn weighted(v: &Vector6<f64>) -> f64 {
    v.component_mul(&Vector6::from(QpConfig::default().weights)).norm()
}

/// Requests inside the achievable set: pure forces at 20-80 % of each axis's capability, pure
/// torques, NASA's mixed FAM test vector (and twice it), and a deterministic spread of mixed
/// wrenches up to 0.12 N and 0.008 N m.
fn achievable_requests() -> Vec<Vector6<f64>> {
    let mut out = Vec::new();
    for (k, max) in AXIS_MAX_N.iter().enumerate() {
        for frac in [0.2, 0.4, 0.6, 0.8] {
            let mut w = Vector6::zeros();
            w[k / 2] = if k % 2 == 0 { frac * max } else { -frac * max };
            out.push(w);
        }
    }
    for axis in 3..6 {
        for tau in [-0.02, 0.01, 0.02] {
            let mut w = Vector6::zeros();
            w[axis] = tau;
            out.push(w);
        }
    }
    let nasa = Vector6::new(0.05, -0.03, 0.02, 0.002, -0.004, 0.006);
    out.extend([nasa, nasa * 2.0]);
    out.extend((0..24).map(|k| {
        let a = k as f64 * 0.7;
        Vector6::new(
            0.12 * a.sin(),
            0.08 * (1.3 * a).cos(),
            0.1 * (0.7 * a).sin(),
            0.005 * a.cos(),
            0.004 * (2.1 * a).sin(),
            0.008 * (0.4 * a).cos(),
        )
    }));
    out
}

/// The requests (of `cases`) whose delivered wrench misses by more than 1 % of the request plus
/// 2e-4 (weighted), with the miss.
fn misses(s: &mut Setup, plenum: bool, cases: &[Vector6<f64>]) -> Vec<(Vector6<f64>, f64)> {
    let mut out = Vec::new();
    for w in cases {
        let a = if plenum { s.plenum.allocate(w) } else { s.qp.allocate(w) };
        let miss = weighted(&(delivered(s, &a) - w));
        if miss > 0.01 * weighted(w) + 2e-4 {
            out.push((*w, miss));
        }
    }
    out
}

/// Inside the achievable set, the plenum-aware allocation delivers what was requested through the
/// plenum model, says so (Exact), predicts the delivered wrench, and keeps the linear bounds.
#[test]
fn plenum_allocation_delivers_achievable_requests() {
    let mut s = setup();
    let cases = achievable_requests();
    assert_eq!(misses(&mut s, true, &cases), []);
    for w in &cases {
        let a = s.plenum.allocate(w);
        assert_eq!(a.status, AllocStatus::Exact, "{w:?}: {a:?}");
        assert_within_bounds(&s, &a);
        assert!(weighted(&(delivered(&s, &a) - a.achieved)) < 2e-4, "{w:?}: prediction");
    }
}

/// The linear-limits QP fails the same check: its thrusts, spread over all twelve nozzles,
/// lower the plenum pressure and PMC2 delivers more than commanded, so most requests miss.
#[test]
fn linear_allocation_misses_what_the_plenum_delivers() {
    let mut s = setup();
    let cases = achievable_requests();
    let missed = misses(&mut s, false, &cases);
    assert!(
        missed.len() > cases.len() / 2,
        "{} of {} missed",
        missed.len(),
        cases.len()
    );
}

/// Beyond capability (1.5 times each axis's maximum) the plenum-aware allocation delivers at least
/// 90 % of the axis's capability along it, under 5 % of the request across it, misses the
/// request by at most 2 % more than the linear-limits QP does (weighted, on what the plenum
/// delivers: the chords under the pressure curve give up a little capability, about 1 % along
/// +y where the linear QP's saturated thrusts happen to fit the plenum), and predicts what is
/// delivered; the linear-limits QP falls further short along some axis.
#[test]
fn beyond_capability_the_plenum_allocation_delivers_the_best_it_can() {
    let mut s = setup();
    let mut linear_worst: f64 = 1.0;
    for (k, max) in AXIS_MAX_N.iter().enumerate() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let mut w = Vector6::zeros();
        w[k / 2] = 1.5 * sign * max;
        let a = s.plenum.allocate(&w);
        assert_eq!(a.status, AllocStatus::Saturated, "{w:?}");
        assert_within_bounds(&s, &a);
        let got = delivered(&s, &a);
        assert!(sign * got[k / 2] >= 0.9 * max, "{w:?}: delivered {got:?}");
        let mut off = got;
        off[k / 2] = 0.0;
        assert!(
            off.fixed_rows::<3>(0).norm() < 0.05 * w.norm(),
            "{w:?}: off-axis {off:?}"
        );
        assert!(
            weighted(&(got - a.achieved)) < 1e-3,
            "{w:?}: predicted {:?}",
            a.achieved
        );
        let old = s.qp.allocate(&w);
        let linear = delivered(&s, &old);
        let (miss, linear_miss) = (weighted(&(got - w)), weighted(&(linear - w)));
        eprintln!(
            "{w:?}: along the axis {:.4} N (linear QP {:.4} N), weighted miss {miss:.4} (linear QP {linear_miss:.4})",
            sign * got[k / 2],
            sign * linear[k / 2]
        );
        assert!(miss <= 1.02 * linear_miss, "{w:?}: miss {miss} vs linear {linear_miss}");
        linear_worst = linear_worst.min(sign * linear[k / 2] / max);
    }
    assert!(
        linear_worst < 0.9,
        "linear QP delivered at least {linear_worst} of capability"
    );
}

#[test]
fn plenum_allocation_refuses_bad_input() {
    let s = setup();
    for omega in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(PlenumAllocator::new(&s.b, &s.propulsion, omega, QpConfig::default()).is_err());
    }
    let mut s = s;
    let a = s.plenum.allocate(&Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0));
    assert_eq!(a.status, AllocStatus::SolverFailed);
    assert_eq!(a.thrusts_n, [0.0; 12]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    #[test]
    fn plenum_allocation_keeps_bounds_and_predicts_delivery(
        f in prop::array::uniform3(-0.6f64..0.6),
        t in prop::array::uniform3(-0.05f64..0.05),
    ) {
        let mut s = setup();
        let w = Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2]);
        let a = s.plenum.allocate(&w);
        prop_assert_ne!(a.status, AllocStatus::SolverFailed);
        assert_within_bounds(&s, &a);
        let got = delivered(&s, &a);
        prop_assert!(weighted(&(got - a.achieved)) < 1e-3, "{:?} vs {:?}", got, a.achieved);
        // Never worse than doing nothing, measured on what the plenum delivers.
        prop_assert!(weighted(&(got - w)) <= weighted(&w) + 1e-3);
    }
}
