//! Thrust allocation: the Clarabel QP against NASA's pseudo-inverse FAM, on pure forces, a pure
//! torque, a saturated request, NASA's own test vectors, and a property test on bounds.

use nalgebra::Vector6;
use proptest::prelude::*;
use specrepair::sim::RobotModel;
use specrepair::sim::{AllocStatus, Allocation, QpAllocator, QpConfig, nasa_fam, nasa_fam_unclamped, pseudo_inverse};
use specrepair::sim::{Propulsion, ThrustLimits, WrenchMatrix};

struct Setup {
    b: WrenchMatrix,
    limits: ThrustLimits,
    qp: QpAllocator,
    cd: [f64; 12],
    pmc: [usize; 12],
}

/// Nominal flight mode (speed command 2), torques about the flight CoM.
fn setup() -> Setup {
    let robot = RobotModel::default_astrobee().unwrap();
    let p = Propulsion::default_astrobee().unwrap();
    let b = p.wrench_matrix(&robot.com_body_m);
    let limits = p.limits(p.impeller_speed_rad_s(2).unwrap());
    let pmc = std::array::from_fn(|i| p.nozzles[i].pmc);
    let cd = std::array::from_fn(|i| p.nozzles[i].discharge_coeff);
    let qp = QpAllocator::new(&b, &limits, &pmc, &cd, QpConfig::default()).unwrap();
    Setup { b, limits, qp, cd, pmc }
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
