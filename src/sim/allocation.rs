//! Thrust allocation: from a body wrench `w = [force_body_n; torque_body_nm]` (torque about the
//! CoM) to 12 nozzle thrusts.
//!
//! * [`QpAllocator`]: the quadratic program
//!   `min ||W (B u - w)||^2 + eps ||u||^2  s.t.  0 <= u_i <= u_max_i,  sum_{i in pmc} u_i/Cd_i <= L`
//!   solved with Clarabel. The problem is built once; each tick only `q = -2 B^T W^2 w` is
//!   updated. A request beyond capability gives the closest achievable (weighted) wrench.
//! * [`PlenumAllocator`]: the same least-squares QP over the thrusts the plenum will
//!   *deliver*, with limits from the plenum model instead of linear ones: each nozzle at most
//!   `2 Cd_i^2 A_max_i dp` (its FAM area fully open) where the PMC's pressure `dp` falls with the
//!   PMC's load `sum u_i / Cd_i` (an inner piecewise-linear bound of the FAM's pressure curve,
//!   through an auxiliary pressure variable per PMC), then the commands the FAM turns into those
//!   thrusts (PMC2's smaller leak area delivers a few per cent more than commanded). The result,
//!   passed through [`Propulsion::delivered_thrusts_n`], delivers the request when the model
//!   can, and the closest deliverable wrench otherwise.
//! * [`nasa_fam`]: NASA's FAM (`gnc/pmc/src/fam.cc`, numbers from NASA Astrobee flight software
//!   (Apache-2.0)): SVD pseudo-inverse, null-space shift per axis group, then the clamp to the
//!   nozzle range. It does not optimise; a saturated request is distorted.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, SMatrix, SVector, Vector6};

use super::propulsion::{NOZZLES, Propulsion, ThrustLimits, WrenchMatrix};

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
    /// The wrench these thrusts produce: `B u` for [`QpAllocator`] and [`nasa_fam`], the wrench
    /// the plenum model delivers for them (as the allocator predicts it) for [`PlenumAllocator`].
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

/// Upper triangle of the dense square `m` as an `n x n` CSC matrix (`n >= m.ncols()`; the
/// columns past `m` are empty).
fn dense_upper_csc(m: &DMatrix<f64>, n: usize) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        if j < m.ncols() {
            for i in 0..=j {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// The least-squares Hessian `2 (B^T W^2 B + eps I)` and `B^T W^2`.
fn least_squares(b: &WrenchMatrix, config: &QpConfig) -> (DMatrix<f64>, SMatrix<f64, NOZZLES, 6>) {
    let w2 = SMatrix::<f64, 6, 6>::from_diagonal(&Vector6::from(config.weights.map(|w| w * w)));
    let bt_w2 = b.transpose() * w2;
    let h = (bt_w2 * b) * 2.0 + SMatrix::<f64, NOZZLES, NOZZLES>::identity() * (2.0 * config.eps);
    (DMatrix::from_column_slice(NOZZLES, NOZZLES, h.as_slice()), bt_w2)
}

/// Clarabel settings for the per-tick QPs (see [`QpConfig::tolerance`]).
/// Solves an allocation QP for `wrench`: its linear term `-2 Bᵀ W² wrench` goes into the first
/// [`NOZZLES`] entries of `q` (any others, e.g. pressure variables, keep theirs). The solution
/// vector, or `None` when the wrench is not finite or the solver fails.
fn solve_for<'s>(
    solver: &'s mut DefaultSolver<f64>,
    q: &mut Vec<f64>,
    bt_w2: &SMatrix<f64, NOZZLES, 6>,
    wrench: &Vector6<f64>,
) -> Option<&'s [f64]> {
    if !wrench.iter().all(|v| v.is_finite()) {
        return None;
    }
    let linear = bt_w2 * wrench * -2.0;
    q[..NOZZLES].copy_from_slice(linear.as_slice());
    solver.update_q(q).ok()?;
    solver.solve();
    let sol = &solver.solution;
    matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved).then_some(sol.x.as_slice())
}

fn qp_settings(config: &QpConfig) -> Result<clarabel::solver::DefaultSettings<f64>, AllocError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(100)
        .tol_gap_abs(config.tolerance)
        .tol_gap_rel(config.tolerance)
        .tol_feas(config.tolerance)
        .iterative_refinement_enable(false)
        .build()
        .map_err(|e| AllocError(e.to_string()))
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
        let (h, bt_w2) = least_squares(b, &config);
        let p = dense_upper_csc(&h, NOZZLES);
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
        let settings = qp_settings(&config)?;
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
        let Some(x) = solve_for(&mut self.solver, &mut self.q, &self.bt_w2, wrench) else {
            return finish(&self.b, [0.0; NOZZLES], wrench, AllocStatus::SolverFailed);
        };
        let mut u: [f64; NOZZLES] = std::array::from_fn(|i| x[i].clamp(0.0, self.limits.u_max_n[i]));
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

/// A function of a PMC's load `S = sum u_i / Cd_i` tabulated on `0..=s_max` (linear
/// interpolation, clamped at the ends).
#[derive(Clone, Debug, PartialEq)]
struct LoadTable {
    s_max: f64,
    values: Vec<f64>,
}

impl LoadTable {
    /// Table points of [`PlenumAllocator`]'s curves.
    const POINTS: usize = 257;

    fn new(s_max: f64, f: impl Fn(f64) -> f64) -> LoadTable {
        let n = Self::POINTS - 1;
        LoadTable {
            s_max,
            values: (0..=n).map(|k| f(s_max * k as f64 / n as f64)).collect(),
        }
    }

    fn load(&self, k: usize) -> f64 {
        self.s_max * k as f64 / (self.values.len() - 1) as f64
    }

    fn at(&self, s: f64) -> f64 {
        let n = self.values.len() - 1;
        let x = if s.is_finite() {
            (s / self.s_max).clamp(0.0, 1.0) * n as f64
        } else {
            0.0
        };
        let k = (x.floor() as usize).min(n - 1);
        let t = x - k as f64;
        self.values[k] * (1.0 - t) + self.values[k + 1] * t
    }
}

/// Linear interpolation of `(xs, ys)` at `x` (`xs` rising; clamped at the ends).
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs.partition_point(|v| *v <= x).clamp(1, xs.len() - 1);
    let t = ((x - xs[k - 1]) / (xs[k] - xs[k - 1])).clamp(0.0, 1.0);
    ys[k - 1] * (1.0 - t) + ys[k] * t
}

/// Chords of [`PlenumAllocator`]'s pressure bound per PMC.
const PRESSURE_CHORDS: usize = 4;

/// Thrust allocation that knows the plenum (see the module documentation): a Clarabel QP over
/// the 12 delivered thrusts `d` and one scaled pressure `z_p` per PMC,
///
/// `min ||W (B d - w)||^2 + eps ||d||^2` subject to `d >= 0`,
/// `d_i <= k_i dp_ref z_p` (`k_i = 2 Cd_i^2 A_max_i`: nozzle `i`'s FAM area at most fully open),
/// `dp_ref z_p <= chord_pt(S_p)` for the chords `t` of PMC `p`'s pressure curve, and
/// `S_p <= S_end_p` (the load of the FAM table's end),
///
/// where `S_p = sum_{i in p} d_i / Cd_i` is the PMC's delivered load. The pressure curve is the
/// plenum's pressure against the delivered load when the FAM commands it: `g dp_fam(S_u)` at
/// `S_p = g S_u`, `dp_fam` being the FAM's pressure for the commanded load `S_u` and `g` the
/// PMC's gain (the plenum's pressure over the FAM's: 1 for PMC1, whose leak area the FAM uses,
/// a few per cent above 1 for PMC2). The curve falls concavely, so its chords lie below it
/// (checked on the table when built, and lowered by any excess): every solution is deliverable.
/// The commands are `u_i = d_i / g(S_u)`.
///
/// The QP is built once for one impeller speed; each tick updates only `q`. It costs about a
/// third more than [`QpAllocator`]'s (14 variables, 34 rows against 12 and 26).
pub struct PlenumAllocator {
    solver: DefaultSolver<f64>,
    b: WrenchMatrix,
    bt_w2: SMatrix<f64, NOZZLES, 6>,
    limits: ThrustLimits,
    pmc_of: [usize; NOZZLES],
    inv_cd: [f64; NOZZLES],
    gain: [LoadTable; 2],
    q: Vec<f64>,
    weights: Vector6<f64>,
}

impl PlenumAllocator {
    /// Builds the QP for wrench matrix `b` (of `propulsion`'s nozzles about the CoM) at impeller
    /// speed `omega_rad_s`. Fails for a speed that is not positive and finite.
    pub fn new(
        b: &WrenchMatrix,
        propulsion: &Propulsion,
        omega_rad_s: f64,
        config: QpConfig,
    ) -> Result<PlenumAllocator, AllocError> {
        if !(omega_rad_s.is_finite() && omega_rad_s > 0.0) {
            return Err(AllocError(format!("impeller speed {omega_rad_s} rad/s: need > 0")));
        }
        if propulsion.nozzles.len() != NOZZLES {
            return Err(AllocError(format!(
                "{} nozzles, need {NOZZLES}",
                propulsion.nozzles.len()
            )));
        }
        let limits = propulsion.limits(omega_rad_s);
        let s_max = limits.pmc_limit_n;
        let pmc_of: [usize; NOZZLES] = std::array::from_fn(|i| propulsion.nozzles[i].pmc);
        let inv_cd: [f64; NOZZLES] = std::array::from_fn(|i| 1.0 / propulsion.nozzles[i].discharge_coeff);
        if pmc_of.iter().any(|&p| p > 1) || !(s_max.is_finite() && s_max > 0.0) {
            return Err(AllocError("bad PMC of a nozzle or per-PMC limit".into()));
        }
        let gain: [LoadTable; 2] = std::array::from_fn(|p| {
            LoadTable::new(s_max, |s| {
                let fam = propulsion.fam_plenum_pressure_pa(s, omega_rad_s);
                let a_tot = propulsion.leak_area_m2[p] + s / (2.0 * fam);
                propulsion.plenum_pressure_pa(a_tot, omega_rad_s) / fam
            })
        });
        // Per PMC, the delivered pressure D against the delivered load S_d = g S_u, on the
        // commanded-load grid: D = g dp_fam(S_u).
        let curves: [(Vec<f64>, Vec<f64>); 2] = std::array::from_fn(|p| {
            (0..LoadTable::POINTS)
                .map(|k| {
                    let (s_u, g) = (gain[p].load(k), gain[p].values[k]);
                    (s_u * g, g * propulsion.fam_plenum_pressure_pa(s_u, omega_rad_s))
                })
                .unzip()
        });
        let dp_ref = curves.iter().flat_map(|c| c.1.iter().copied()).fold(0.0, f64::max);
        let usable = curves
            .iter()
            .all(|(x, y)| x.windows(2).all(|w| w[1] > w[0]) && y.iter().all(|v| v.is_finite() && *v > 0.0));
        if !(usable && dp_ref.is_finite()) {
            return Err(AllocError("the plenum model gives no positive, rising curve".into()));
        }
        // Chords between loads denser toward the limit, where the curve bends most; lowered by
        // any excess over the curve, so that they bound it from below.
        let chords: [Vec<(f64, f64)>; 2] = std::array::from_fn(|p| {
            let (x, y) = &curves[p];
            let s_end = x[x.len() - 1];
            let knots: Vec<(f64, f64)> = (0..=PRESSURE_CHORDS)
                .map(|t| {
                    let f = 1.0 - t as f64 / PRESSURE_CHORDS as f64;
                    let s = s_end * (1.0 - f * f);
                    (s, interpolate(x, y, s))
                })
                .collect();
            let lines: Vec<(f64, f64)> = knots
                .windows(2)
                .map(|k| {
                    let slope = (k[1].1 - k[0].1) / (k[1].0 - k[0].0);
                    (slope, k[0].1 - slope * k[0].0)
                })
                .collect();
            let bound = |s: f64| lines.iter().map(|(g, h)| h + g * s).fold(f64::INFINITY, f64::min);
            let excess = x.iter().zip(y).map(|(s, d)| bound(*s) - d).fold(0.0, f64::max);
            lines.into_iter().map(|(g, h)| (g, h - excess)).collect()
        });
        let (h, bt_w2) = least_squares(b, &config);
        let n = NOZZLES + 2;
        let p = dense_upper_csc(&h, n);
        // Rows: -d <= 0 (12), caps (12), chords (per PMC), PMC rows (2).
        let (cap0, chord0) = (NOZZLES, 2 * NOZZLES);
        let pmc0 = chord0 + 2 * PRESSURE_CHORDS;
        let m = pmc0 + 2;
        let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
        let mut bvec = vec![0.0; m];
        for i in 0..NOZZLES {
            let nz = &propulsion.nozzles[i];
            let k = 2.0 * nz.discharge_coeff * nz.discharge_coeff * propulsion.max_area_m2(i);
            ri.extend([i, cap0 + i, cap0 + i, pmc0 + pmc_of[i]]);
            ci.extend([i, i, NOZZLES + pmc_of[i], i]);
            vi.extend([-1.0, 1.0, -k * dp_ref, inv_cd[i]]);
        }
        for (pmc, lines) in chords.iter().enumerate() {
            for (t, (g, h0)) in lines.iter().enumerate() {
                let row = chord0 + PRESSURE_CHORDS * pmc + t;
                ri.push(row);
                ci.push(NOZZLES + pmc);
                vi.push(1.0);
                for i in (0..NOZZLES).filter(|&i| pmc_of[i] == pmc) {
                    ri.push(row);
                    ci.push(i);
                    vi.push(-g * inv_cd[i] / dp_ref);
                }
                bvec[row] = h0 / dp_ref;
            }
            let s_end = curves[pmc].0[LoadTable::POINTS - 1];
            bvec[pmc0 + pmc] = s_end;
        }
        let a = CscMatrix::new_from_triplets(m, n, ri, ci, vi);
        let q = vec![0.0; n];
        let solver = DefaultSolver::new(
            &p,
            &q,
            &a,
            &bvec,
            &[SupportedConeT::NonnegativeConeT(m)],
            qp_settings(&config)?,
        )
        .map_err(|e| AllocError(e.to_string()))?;
        Ok(PlenumAllocator {
            solver,
            b: *b,
            bt_w2,
            limits,
            pmc_of,
            inv_cd,
            gain,
            q,
            weights: Vector6::from(config.weights),
        })
    }

    /// The linear limits every command stays within (per-nozzle single-open maximum and the
    /// per-PMC row); the plenum limits inside them are tighter.
    pub fn limits(&self) -> &ThrustLimits {
        &self.limits
    }

    /// Allocates one wrench: the thrusts to command, and in [`Allocation::achieved`] the wrench
    /// the plenum model delivers for them.
    pub fn allocate(&mut self, wrench: &Vector6<f64>) -> Allocation {
        let Some(x) = solve_for(&mut self.solver, &mut self.q, &self.bt_w2, wrench) else {
            return finish(&self.b, [0.0; NOZZLES], wrench, AllocStatus::SolverFailed);
        };
        let delivered: [f64; NOZZLES] = std::array::from_fn(|i| x[i].max(0.0));
        // Commands: per PMC the load S_u with S_u g(S_u) = S_d (a contraction: g is within a
        // few per cent of 1 and flat), then u_i = d_i / g(S_u).
        let mut u = [0.0; NOZZLES];
        for pmc in 0..2 {
            let s_d: f64 = (0..NOZZLES)
                .filter(|&i| self.pmc_of[i] == pmc)
                .map(|i| delivered[i] * self.inv_cd[i])
                .sum();
            let mut g = self.gain[pmc].at(s_d);
            for _ in 0..3 {
                g = self.gain[pmc].at(s_d / g);
            }
            let mut s_u = 0.0;
            for i in (0..NOZZLES).filter(|&i| self.pmc_of[i] == pmc) {
                u[i] = (delivered[i] / g).clamp(0.0, self.limits.u_max_n[i]);
                s_u += u[i] * self.inv_cd[i];
            }
            // Interior-point iterates may exceed a row by ~1e-9: back onto the per-PMC limit.
            if s_u > self.limits.pmc_limit_n {
                let k = self.limits.pmc_limit_n / s_u;
                for i in (0..NOZZLES).filter(|&i| self.pmc_of[i] == pmc) {
                    u[i] *= k;
                }
            }
        }
        let achieved = self.b * SVector::<f64, NOZZLES>::from(delivered);
        let r = achieved - wrench;
        let status = if r.component_mul(&self.weights).norm() < EXACT_TOL {
            AllocStatus::Exact
        } else {
            AllocStatus::Saturated
        };
        Allocation {
            thrusts_n: u,
            achieved,
            residual: r.norm(),
            status,
        }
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
