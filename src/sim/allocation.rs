//! Thrust allocation: from a body wrench `w = [force_body_n; torque_body_nm]` (torque about the
//! CoM) to 12 nozzle thrusts.
//!
//! * [`QpAllocator`]: the quadratic program
//!   `min ||W (B u - w)||^2 + eps ||u||^2  s.t.  0 <= u_i <= u_max_i,  sum_{i in pmc} u_i/Cd_i <= L`
//!   solved with Clarabel. The problem is built once; each tick only `q = -2 B^T W^2 w` is
//!   updated. A request beyond capability gives the closest achievable (weighted) wrench.
//! * [`nasa_fam`]: NASA's FAM (`gnc/pmc/src/fam.cc`, numbers from NASA Astrobee flight software
//!   (Apache-2.0)): SVD pseudo-inverse, null-space shift per axis group, then the clamp to the
//!   nozzle range. It does not optimise; a saturated request is distorted.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, SMatrix, SVector, Vector6};

use super::propulsion::{NOZZLES, ThrustLimits, WrenchMatrix};

/// How an allocation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocStatus {
    /// The requested wrench is produced (weighted residual below 1e-5).
    Exact,
    /// The request exceeds capability; the closest achievable wrench is produced.
    Saturated,
    /// The QP solver did not converge; all nozzles are commanded off.
    SolverFailed,
}

/// Result of one allocation.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocation {
    /// Nozzle thrusts \[N\], each within `0..=u_max_i`.
    pub thrusts_n: [f64; NOZZLES],
    /// The wrench these thrusts produce, `B u`.
    pub achieved: Vector6<f64>,
    /// Euclidean norm of `B u - w` (unweighted; N and N m mixed).
    pub residual: f64,
    /// Outcome.
    pub status: AllocStatus,
}

/// Tuning of the QP allocator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpConfig {
    /// Weights of the six wrench components in the residual. Default: 1 for forces and
    /// 1 / 0.1524 m for torques (0.1524 m = 6 in, the nozzles' lever arm), so a torque error of
    /// one nozzle's lever-arm worth counts as much as the same force error.
    pub weights: [f64; 6],
    /// Regularisation eps on `||u||^2` (default 1e-6): picks the least-thrust solution
    /// among exact ones without moving the wrench noticeably.
    pub eps: f64,
    /// Clarabel's absolute and relative gap and feasibility tolerance (default 1e-7; Clarabel's
    /// own default 1e-8 costs one or two more interior-point iterations per tick).
    pub tolerance: f64,
}

impl Default for QpConfig {
    fn default() -> QpConfig {
        let t = 1.0 / 0.1524;
        QpConfig {
            weights: [1.0, 1.0, 1.0, t, t, t],
            eps: 1e-6,
            tolerance: 1e-7,
        }
    }
}

/// Clarabel-based allocator, built once and updated every tick.
pub struct QpAllocator {
    solver: DefaultSolver<f64>,
    b: WrenchMatrix,
    bt_w2: SMatrix<f64, NOZZLES, 6>,
    limits: ThrustLimits,
    pmc_inv_cd: [[f64; NOZZLES]; 2],
    q: Vec<f64>,
    weights: Vector6<f64>,
}

/// Weighted residual below which an allocation counts as exact.
const EXACT_TOL: f64 = 1e-5;

/// Why an allocator could not be built.
#[derive(Debug, thiserror::Error)]
#[error("cannot build the allocation QP: {0}")]
pub struct AllocError(String);

fn dense_upper_csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let n = m.ncols();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(m[(i, j)]);
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

impl QpAllocator {
    /// Builds the QP for wrench matrix `b`, limits, nozzle PMC membership and discharge
    /// coefficients (`pmc_of[i]` in 0..2).
    pub fn new(
        b: &WrenchMatrix,
        limits: &ThrustLimits,
        pmc_of: &[usize; NOZZLES],
        discharge_coeff: &[f64; NOZZLES],
        config: QpConfig,
    ) -> Result<QpAllocator, AllocError> {
        if limits.u_max_n.iter().any(|u| !(u.is_finite() && *u >= 0.0))
            || !(limits.pmc_limit_n.is_finite() && limits.pmc_limit_n >= 0.0)
        {
            return Err(AllocError("limits must be finite and non-negative".into()));
        }
        let w2 = SMatrix::<f64, 6, 6>::from_diagonal(&Vector6::from(config.weights.map(|w| w * w)));
        let bt_w2 = b.transpose() * w2;
        let h = (bt_w2 * b) * 2.0 + SMatrix::<f64, NOZZLES, NOZZLES>::identity() * (2.0 * config.eps);
        let p = dense_upper_csc(&DMatrix::from_column_slice(NOZZLES, NOZZLES, h.as_slice()));
        let mut pmc_inv_cd = [[0.0; NOZZLES]; 2];
        for i in 0..NOZZLES {
            if pmc_of[i] > 1 || discharge_coeff[i].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(AllocError(format!("nozzle {i}: bad PMC or discharge coefficient")));
            }
            pmc_inv_cd[pmc_of[i]][i] = 1.0 / discharge_coeff[i];
        }
        // Constraint rows: -u <= 0 (12), u <= u_max (12), PMC rows (2).
        let m = 2 * NOZZLES + 2;
        let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..NOZZLES {
            ri.push(j);
            ci.push(j);
            vi.push(-1.0);
            ri.push(NOZZLES + j);
            ci.push(j);
            vi.push(1.0);
            ri.push(2 * NOZZLES + pmc_of[j]);
            ci.push(j);
            vi.push(1.0 / discharge_coeff[j]);
        }
        let a = CscMatrix::new_from_triplets(m, NOZZLES, ri, ci, vi);
        let mut bvec = vec![0.0; m];
        bvec[NOZZLES..2 * NOZZLES].copy_from_slice(&limits.u_max_n);
        bvec[2 * NOZZLES] = limits.pmc_limit_n;
        bvec[2 * NOZZLES + 1] = limits.pmc_limit_n;
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .max_iter(100)
            .tol_gap_abs(config.tolerance)
            .tol_gap_rel(config.tolerance)
            .tol_feas(config.tolerance)
            .iterative_refinement_enable(false)
            .build()
            .map_err(|e| AllocError(e.to_string()))?;
        let q = vec![0.0; NOZZLES];
        let solver = DefaultSolver::new(&p, &q, &a, &bvec, &[SupportedConeT::NonnegativeConeT(m)], settings)
            .map_err(|e| AllocError(e.to_string()))?;
        Ok(QpAllocator {
            solver,
            b: *b,
            bt_w2,
            limits: limits.clone(),
            pmc_inv_cd,
            q,
            weights: Vector6::from(config.weights),
        })
    }

    /// The thrust limits the QP enforces.
    pub fn limits(&self) -> &ThrustLimits {
        &self.limits
    }

    /// Allocates one wrench (updates `q`, solves).
    pub fn allocate(&mut self, wrench: &Vector6<f64>) -> Allocation {
        if !wrench.iter().all(|v| v.is_finite()) {
            return finish(&self.b, [0.0; NOZZLES], wrench, AllocStatus::SolverFailed);
        }
        let q = self.bt_w2 * wrench * -2.0;
        self.q.copy_from_slice(q.as_slice());
        if self.solver.update_q(&self.q).is_err() {
            return finish(&self.b, [0.0; NOZZLES], wrench, AllocStatus::SolverFailed);
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return finish(&self.b, [0.0; NOZZLES], wrench, AllocStatus::SolverFailed);
        }
        let mut u: [f64; NOZZLES] = std::array::from_fn(|i| sol.x[i].clamp(0.0, self.limits.u_max_n[i]));
        // Interior-point iterates may exceed a row by ~1e-9: scale the PMC back onto its limit.
        for row in &self.pmc_inv_cd {
            let s: f64 = (0..NOZZLES).map(|i| row[i] * u[i]).sum();
            if s > self.limits.pmc_limit_n && s > 0.0 {
                let k = self.limits.pmc_limit_n / s;
                for i in 0..NOZZLES {
                    if row[i] > 0.0 {
                        u[i] *= k;
                    }
                }
            }
        }
        let r = self.b * SVector::<f64, NOZZLES>::from(u) - wrench;
        let weighted = r.component_mul(&self.weights).norm();
        let status = if weighted < EXACT_TOL {
            AllocStatus::Exact
        } else {
            AllocStatus::Saturated
        };
        finish(&self.b, u, wrench, status)
    }
}

fn finish(b: &WrenchMatrix, u: [f64; NOZZLES], wrench: &Vector6<f64>, status: AllocStatus) -> Allocation {
    let achieved = b * SVector::<f64, NOZZLES>::from(u);
    let residual = (achieved - wrench).norm();
    Allocation {
        thrusts_n: u,
        achieved,
        residual,
        status,
    }
}

/// Axis groups of NASA's null-space shift (0-based): x {1,2,7,8}, y {3,4,9,10}, z {5,6,11,12}.
pub const FAM_AXIS_GROUPS: [[usize; 4]; 3] = [[0, 1, 6, 7], [2, 3, 8, 9], [4, 5, 10, 11]];

/// SVD pseudo-inverse of the wrench matrix (singular values below machine epsilon dropped).
pub fn pseudo_inverse(b: &WrenchMatrix) -> SMatrix<f64, NOZZLES, 6> {
    let d = DMatrix::from_column_slice(6, NOZZLES, b.as_slice());
    let pinv = d
        .pseudo_inverse(f64::EPSILON)
        .unwrap_or_else(|_| DMatrix::zeros(NOZZLES, 6));
    SMatrix::<f64, NOZZLES, 6>::from_column_slice(pinv.as_slice())
}

/// NASA's FAM steps 1-2: pseudo-inverse thrusts, then per axis group subtract the group's
/// minimum when negative. Returns (pinv thrusts, shifted thrusts) \[N\].
pub fn nasa_fam_unclamped(pinv: &SMatrix<f64, NOZZLES, 6>, wrench: &Vector6<f64>) -> ([f64; NOZZLES], [f64; NOZZLES]) {
    let t = pinv * wrench;
    let raw: [f64; NOZZLES] = std::array::from_fn(|i| t[i]);
    let mut shifted = raw;
    for g in FAM_AXIS_GROUPS {
        let min = g.iter().map(|&i| raw[i]).fold(f64::INFINITY, f64::min);
        if min < 0.0 {
            for &i in &g {
                shifted[i] -= min;
            }
        }
    }
    (raw, shifted)
}

/// NASA's FAM with its only saturation, the nozzle clamp `0 <= u_i <= u_max_i`.
pub fn nasa_fam(
    b: &WrenchMatrix,
    pinv: &SMatrix<f64, NOZZLES, 6>,
    limits: &ThrustLimits,
    wrench: &Vector6<f64>,
) -> Allocation {
    let (_, shifted) = nasa_fam_unclamped(pinv, wrench);
    let u: [f64; NOZZLES] = std::array::from_fn(|i| {
        let v = shifted[i];
        if v.is_finite() {
            v.clamp(0.0, limits.u_max_n[i])
        } else {
            0.0
        }
    });
    let clamped = u != shifted;
    let mut a = finish(b, u, wrench, AllocStatus::Exact);
    if clamped || a.residual > 1e-6 {
        a.status = AllocStatus::Saturated;
    }
    a
}
