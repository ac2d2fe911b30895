//! Astrobee's propulsion: 12 nozzles on two propulsion modules (PMCs), each PMC a plenum fed by
//! one impeller. Numbers from NASA Astrobee flight software (Apache-2.0), read from
//! `specs/robots/astrobee_propulsion.json` (sources: `gnc/pmc/include/pmc/shared.h`,
//! `gnc/pmc/src/shared.cc`, `gnc/pmc/src/fam.cc`, `gnc/pmc/src/pmc_sim.cc`).
//!
//! The plenum model (`pmc_sim.cc`): for one PMC with open areas `A_i` and impeller speed
//! `omega`, `A_tot = A_leak + sum Cd_i A_i`, `CP = CP(A_tot)`, `dp = omega^2 CP D^2 rho`,
//! `F_i = 2 dp Cd_i^2 A_i`. `CP(A)` is found by inverting the analytic `A(CQ)` (bisection).
//! This model does **not** apply the 1.25 `thrust_error_scale_factor` of NASA's simulator: our
//! plant delivers what the plenum model gives for the FAM-commanded areas.

use std::path::{Path, PathBuf};

use nalgebra::{SMatrix, Vector3, Vector6};
use serde::Deserialize;

use super::error::{LoadError, all_finite, parse_json, read_text};

/// Number of propulsion nozzles on Astrobee (6 per propulsion module).
pub const NOZZLES: usize = 12;

/// The wrench matrix: column `i` is `[f_i; (r_i - com) x f_i]` for a unit thrust of nozzle `i`.
pub type WrenchMatrix = SMatrix<f64, 6, NOZZLES>;

/// One nozzle.
#[derive(Clone, Debug, PartialEq)]
pub struct Nozzle {
    /// NASA's name (e.g. `Rx+`).
    pub name: String,
    /// Propulsion module, 0 (PMC1, starboard) or 1 (PMC2, port).
    pub pmc: usize,
    /// Nozzle position in the body frame \[m\].
    pub position_body_m: Vector3<f64>,
    /// Unit direction of the force on the robot (opposite to the exhaust), body frame.
    pub force_dir_body: Vector3<f64>,
    /// Nozzle width \[m\].
    pub width_m: f64,
    /// Discharge coefficient (dimensionless, 'determined by test').
    pub discharge_coeff: f64,
}

/// Per-tick thrust limits for one impeller speed.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrustLimits {
    /// Upper bound of each nozzle's thrust \[N\]; the lower bound is 0.
    pub u_max_n: [f64; NOZZLES],
    /// Per-PMC plenum limit: `sum_{i in pmc} u_i / Cd_i <= pmc_limit_n` \[N\].
    pub pmc_limit_n: f64,
}

#[derive(Deserialize)]
struct NozzleFile {
    pmc: usize,
    name: String,
    position_body_m: [f64; 3],
    force_dir_body: [f64; 3],
    width_m: f64,
    discharge_coeff: f64,
}

#[derive(Deserialize)]
struct PmcFile {
    pmc: usize,
    zero_thrust_area_m2: f64,
}

#[derive(Deserialize)]
struct PropulsionFile {
    nozzles: Vec<NozzleFile>,
    pmcs: Vec<PmcFile>,
    flap_length_m: f64,
    intake_height_m: f64,
    flaps_per_nozzle: f64,
    min_open_angle_deg: f64,
    max_open_angle_deg: f64,
    impeller_diameter_m: f64,
    impeller_height_m: f64,
    air_density_kg_m3: f64,
    impeller_speeds_rpm: Vec<f64>,
    cp_polynomial_desc: Vec<f64>,
    cq_max: f64,
    fam_per_pmc_coefficient_s2_n: f64,
}

/// The propulsion model: geometry of the nozzles and the PMC plenum model.
#[derive(Clone, Debug, PartialEq)]
pub struct Propulsion {
    /// The 12 nozzles in NASA's FAM order (PMC1 nozzles 0..6, PMC2 nozzles 6..12).
    pub nozzles: Vec<Nozzle>,
    /// Zero-thrust (leak) area of each PMC [m^2].
    pub leak_area_m2: [f64; 2],
    /// Flap length L \[m\].
    pub flap_length_m: f64,
    /// Intake height h \[m\].
    pub intake_height_m: f64,
    /// Flaps per nozzle.
    pub flaps_per_nozzle: f64,
    /// Flap angle when closed \[rad\].
    pub min_open_angle_rad: f64,
    /// Flap angle when fully open \[rad\].
    pub max_open_angle_rad: f64,
    /// Impeller diameter D \[m\].
    pub impeller_diameter_m: f64,
    /// Impeller height H \[m\].
    pub impeller_height_m: f64,
    /// Air density rho [kg/m^3] (1.2 as in the C++ PMC model).
    pub air_density_kg_m3: f64,
    /// Impeller speed per speed command 0..=3 [rad/s] (0 = off).
    pub impeller_speeds_rad_s: Vec<f64>,
    /// CP(CQ) polynomial, highest power first.
    pub cp_polynomial_desc: Vec<f64>,
    /// Largest flow coefficient of the CP(CQ) table.
    pub cq_max: f64,
    /// FAM per-PMC coefficient: `sum u_i / Cd_i <= coeff * omega^2` [N s^2].
    pub fam_per_pmc_coefficient_s2_n: f64,
}

/// The maximiser of `f` on `[lo, hi]` for `f` that rises, then falls (golden-section search).
fn argmax_unimodal(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fa, mut fb) = (f(a), f(b));
    // 40 steps narrow the bracket to 0.618^40 = 4e-9 of its width.
    for _ in 0..40 {
        if fa < fb {
            lo = a;
            (a, fa) = (b, fb);
            b = lo + g * (hi - lo);
            fb = f(b);
        } else {
            hi = b;
            (b, fb) = (a, fa);
            a = hi - g * (hi - lo);
            fa = f(a);
        }
    }
    0.5 * (lo + hi)
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64, target: f64) -> f64 {
    // f increasing on [lo, hi]; clamp outside.
    if target <= f(lo) {
        return lo;
    }
    if target >= f(hi) {
        return hi;
    }
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl Propulsion {
    /// Repository path of the shipped propulsion file (its text is embedded in the binary; errors in it
    /// name this path).
    pub fn default_path() -> PathBuf {
        PathBuf::from("specs/robots/astrobee_propulsion.json")
    }

    /// Loads the shipped Astrobee propulsion model.
    pub fn default_astrobee() -> Result<Propulsion, LoadError> {
        Propulsion::parse(
            include_str!("../../specs/robots/astrobee_propulsion.json"),
            &Propulsion::default_path(),
        )
    }

    /// Loads a propulsion JSON file (see `specs/robots/astrobee_propulsion.json`).
    pub fn load(path: &Path) -> Result<Propulsion, LoadError> {
        Propulsion::parse(&read_text(path)?, path)
    }

    /// Parses the text of a propulsion file; errors name `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Propulsion, LoadError> {
        let f: PropulsionFile = parse_json(text, path)?;
        if f.nozzles.len() != NOZZLES {
            return Err(LoadError::invalid(
                path,
                format!("expected {NOZZLES} nozzles, found {}", f.nozzles.len()),
            ));
        }
        let mut nozzles = Vec::with_capacity(NOZZLES);
        for (k, n) in f.nozzles.iter().enumerate() {
            let dir = Vector3::from(n.force_dir_body);
            let ok = (n.pmc == 1 || n.pmc == 2)
                && all_finite(&n.position_body_m)
                && all_finite(&n.force_dir_body)
                && (dir.norm() - 1.0).abs() < 1e-9
                && n.width_m > 0.0
                && n.discharge_coeff > 0.0
                && n.discharge_coeff <= 1.0;
            if !ok {
                return Err(LoadError::invalid(
                    path,
                    format!("nozzle {} ({}) is malformed", k + 1, n.name),
                ));
            }
            nozzles.push(Nozzle {
                name: n.name.clone(),
                pmc: n.pmc - 1,
                position_body_m: Vector3::from(n.position_body_m),
                force_dir_body: dir,
                width_m: n.width_m,
                discharge_coeff: n.discharge_coeff,
            });
        }
        let mut leak = [f64::NAN; 2];
        for p in &f.pmcs {
            if (p.pmc == 1 || p.pmc == 2) && p.zero_thrust_area_m2 > 0.0 {
                leak[p.pmc - 1] = p.zero_thrust_area_m2;
            }
        }
        if !all_finite(&leak) {
            return Err(LoadError::invalid(path, "need a positive leak area for PMC 1 and 2"));
        }
        let scalars = [
            f.flap_length_m,
            f.intake_height_m,
            f.flaps_per_nozzle,
            f.impeller_diameter_m,
            f.impeller_height_m,
            f.air_density_kg_m3,
            f.cq_max,
            f.fam_per_pmc_coefficient_s2_n,
        ];
        if !all_finite(&scalars) || scalars.iter().any(|&s| s <= 0.0) {
            return Err(LoadError::invalid(
                path,
                "geometry and blower constants must be positive",
            ));
        }
        if !(0.0..90.0).contains(&f.min_open_angle_deg)
            || !(f.min_open_angle_deg..=90.0).contains(&f.max_open_angle_deg)
        {
            return Err(LoadError::invalid(
                path,
                "open angles must satisfy 0 <= min <= max <= 90 deg",
            ));
        }
        if f.impeller_speeds_rpm.is_empty() || !all_finite(&f.impeller_speeds_rpm) {
            return Err(LoadError::invalid(path, "impeller_speeds_rpm must be finite"));
        }
        if f.cp_polynomial_desc.is_empty() || !all_finite(&f.cp_polynomial_desc) {
            return Err(LoadError::invalid(path, "cp_polynomial_desc must be finite"));
        }
        Ok(Propulsion {
            nozzles,
            leak_area_m2: leak,
            flap_length_m: f.flap_length_m,
            intake_height_m: f.intake_height_m,
            flaps_per_nozzle: f.flaps_per_nozzle,
            min_open_angle_rad: f.min_open_angle_deg.to_radians(),
            max_open_angle_rad: f.max_open_angle_deg.to_radians(),
            impeller_diameter_m: f.impeller_diameter_m,
            impeller_height_m: f.impeller_height_m,
            air_density_kg_m3: f.air_density_kg_m3,
            impeller_speeds_rad_s: f
                .impeller_speeds_rpm
                .iter()
                .map(|rpm| rpm * std::f64::consts::TAU / 60.0)
                .collect(),
            cp_polynomial_desc: f.cp_polynomial_desc,
            cq_max: f.cq_max,
            fam_per_pmc_coefficient_s2_n: f.fam_per_pmc_coefficient_s2_n,
        })
    }

    /// Impeller speed for a flight mode's speed command (0 off, 1 quiet, 2 nominal,
    /// 3 aggressive) [rad/s]; `None` for an unknown command.
    pub fn impeller_speed_rad_s(&self, speed_cmd: usize) -> Option<f64> {
        self.impeller_speeds_rad_s.get(speed_cmd).copied()
    }

    /// The wrench matrix about `com_body_m` (torques about the CoM, body frame).
    pub fn wrench_matrix(&self, com_body_m: &Vector3<f64>) -> WrenchMatrix {
        let mut b = WrenchMatrix::zeros();
        for (i, n) in self.nozzles.iter().enumerate() {
            let torque = (n.position_body_m - com_body_m).cross(&n.force_dir_body);
            b.fixed_view_mut::<3, 1>(0, i).copy_from(&n.force_dir_body);
            b.fixed_view_mut::<3, 1>(3, i).copy_from(&torque);
        }
        b
    }

    /// Body wrench `[force_body_n; torque_body_nm]` of the thrusts about `com_body_m`.
    pub fn wrench(&self, thrusts_n: &[f64; NOZZLES], com_body_m: &Vector3<f64>) -> Vector6<f64> {
        self.wrench_matrix(com_body_m) * nalgebra::SVector::<f64, NOZZLES>::from(*thrusts_n)
    }

    /// Open area of nozzle `i` at nozzle angle `theta_rad` (0 = closed) [m^2]:
    /// `A = flaps * w * (h - L cos(theta_min + theta))`.
    pub fn nozzle_area_m2(&self, i: usize, theta_rad: f64) -> f64 {
        self.flaps_per_nozzle
            * self.nozzles[i].width_m
            * (self.intake_height_m - self.flap_length_m * (self.min_open_angle_rad + theta_rad).cos())
    }

    /// Fully open area of nozzle `i` [m^2].
    pub fn max_area_m2(&self, i: usize) -> f64 {
        self.nozzle_area_m2(i, self.max_open_angle_rad - self.min_open_angle_rad)
    }

    /// Closed (leak) area of nozzle `i` [m^2].
    pub fn closed_area_m2(&self, i: usize) -> f64 {
        self.nozzle_area_m2(i, 0.0)
    }

    /// Plenum pressure coefficient CP at flow coefficient CQ (polynomial).
    pub fn cp_of_cq(&self, cq: f64) -> f64 {
        self.cp_polynomial_desc.iter().fold(0.0, |acc, c| acc * cq + c)
    }

    /// Effective open area at flow coefficient CQ: `CQ D H / sqrt(2 CP)` [m^2].
    pub fn area_of_cq(&self, cq: f64) -> f64 {
        cq * self.impeller_diameter_m * self.impeller_height_m / (2.0 * self.cp_of_cq(cq)).sqrt()
    }

    /// CP for an effective open area (inverse of [`Self::area_of_cq`], clamped at the table ends).
    pub fn cp_of_area(&self, area_m2: f64) -> f64 {
        let cq = bisect(0.0, self.cq_max, |q| self.area_of_cq(q), area_m2);
        self.cp_of_cq(cq)
    }

    /// Thrusts of one PMC's six nozzles for open areas `areas_m2` and impeller speed (NASA's
    /// `pmc_sim.cc` steady-state model, without the 1.25 factor) \[N\].
    pub fn plenum_thrusts_n(&self, pmc: usize, areas_m2: &[f64; 6], omega_rad_s: f64) -> [f64; 6] {
        let idx = 6 * pmc;
        let cd = |k: usize| self.nozzles[idx + k].discharge_coeff;
        let a_tot = self.leak_area_m2[pmc] + (0..6).map(|k| cd(k) * areas_m2[k]).sum::<f64>();
        let dp = self.plenum_pressure_pa(a_tot, omega_rad_s);
        std::array::from_fn(|k| 2.0 * dp * cd(k) * cd(k) * areas_m2[k])
    }

    /// Plenum over-pressure for an effective open area \[Pa\].
    pub fn plenum_pressure_pa(&self, a_tot_m2: f64, omega_rad_s: f64) -> f64 {
        omega_rad_s
            * omega_rad_s
            * self.cp_of_area(a_tot_m2)
            * self.impeller_diameter_m.powi(2)
            * self.air_density_kg_m3
    }

    /// Maximum thrust of nozzle `i` with it fully open and the other five of its PMC closed \[N\].
    pub fn single_open_max_thrust_n(&self, i: usize, omega_rad_s: f64) -> f64 {
        let pmc = self.nozzles[i].pmc;
        let areas: [f64; 6] = std::array::from_fn(|k| {
            let j = 6 * pmc + k;
            if j == i {
                self.max_area_m2(j)
            } else {
                self.closed_area_m2(j)
            }
        });
        self.plenum_thrusts_n(pmc, &areas, omega_rad_s)[i - 6 * pmc]
    }

    /// The FAM per-PMC limit `coeff * omega^2` \[N\].
    pub fn per_pmc_limit_n(&self, omega_rad_s: f64) -> f64 {
        self.fam_per_pmc_coefficient_s2_n * omega_rad_s * omega_rad_s
    }

    /// Thrust limits at an impeller speed: per-nozzle single-open maximum and the per-PMC row.
    pub fn limits(&self, omega_rad_s: f64) -> ThrustLimits {
        ThrustLimits {
            u_max_n: std::array::from_fn(|i| self.single_open_max_thrust_n(i, omega_rad_s)),
            pmc_limit_n: self.per_pmc_limit_n(omega_rad_s),
        }
    }

    /// FAM table value `b(CQ) = 2 CP D^2 rho (A(CQ) - A_leak_PM1)` (NASA uses PMC1's leak area for
    /// both PMCs) [N s^2].
    fn fam_b_of_cq(&self, cq: f64) -> f64 {
        2.0 * self.cp_of_cq(cq)
            * self.impeller_diameter_m.powi(2)
            * self.air_density_kg_m3
            * (self.area_of_cq(cq) - self.leak_area_m2[0])
    }

    /// Rising branch of the FAM table `b(CQ)`: from the leak area's coefficient up to the
    /// coefficient where `b` reaches the per-PMC limit. `b` rises to its peak (about CQ 0.3145,
    /// where NASA's table ends) and falls after it, so the search for the limit stays left of
    /// the peak: searched over the whole `0..=cq_max` it would land on the table's end, and
    /// every sum above `b(cq_max)` would get the pressure there, lower than anywhere on the
    /// rising branch (9.3 Pa against 23.3 Pa at the limit, at 2500 rpm).
    fn fam_cq_range(&self) -> (f64, f64) {
        let cq_lo = bisect(0.0, self.cq_max, |q| self.area_of_cq(q), self.leak_area_m2[0]);
        let peak = argmax_unimodal(cq_lo, self.cq_max, |q| self.fam_b_of_cq(q));
        let cq_hi = bisect(cq_lo, peak, |q| self.fam_b_of_cq(q), self.fam_per_pmc_coefficient_s2_n);
        (cq_lo, cq_hi)
    }

    fn fam_pressure_in_range(&self, cq_lo: f64, cq_hi: f64, sum_n: f64, omega_rad_s: f64) -> f64 {
        let cq = bisect(
            cq_lo,
            cq_hi,
            |q| self.fam_b_of_cq(q),
            sum_n / (omega_rad_s * omega_rad_s),
        );
        omega_rad_s * omega_rad_s * self.cp_of_cq(cq) * self.impeller_diameter_m.powi(2) * self.air_density_kg_m3
    }

    /// NASA's FAM step 3: the plenum pressure the FAM assumes for a PMC whose commanded thrusts
    /// sum to `sum_u_over_cd_n = sum_i u_i / Cd_i` (clamped to `0..=`[`Self::per_pmc_limit_n`]) \[Pa\].
    /// Decreasing in the sum: the more a PMC is asked for, the lower its pressure; 0 with the
    /// impeller off.
    pub fn fam_plenum_pressure_pa(&self, sum_u_over_cd_n: f64, omega_rad_s: f64) -> f64 {
        if !omega_rad_s.is_finite() || omega_rad_s <= 0.0 {
            return 0.0;
        }
        let (cq_lo, cq_hi) = self.fam_cq_range();
        let s = if sum_u_over_cd_n.is_finite() {
            sum_u_over_cd_n.max(0.0)
        } else {
            0.0
        };
        self.fam_pressure_in_range(cq_lo, cq_hi, s, omega_rad_s)
    }

    /// NASA's FAM steps 3-4: the nozzle areas that command `thrusts_n` at `omega_rad_s`
    /// (plenum pressure from `sum u_i/Cd_i`, then `A_i = u_i / (2 Cd_i^2 dp)` clamped to the
    /// nozzle's closed..open range) [m^2].
    pub fn fam_nozzle_areas_m2(&self, thrusts_n: &[f64; NOZZLES], omega_rad_s: f64) -> [f64; NOZZLES] {
        let mut areas = [0.0; NOZZLES];
        if omega_rad_s <= 0.0 {
            return std::array::from_fn(|i| self.closed_area_m2(i));
        }
        let (cq_lo, cq_hi) = self.fam_cq_range();
        for pmc in 0..2 {
            let s: f64 = (0..6)
                .map(|k| thrusts_n[6 * pmc + k].max(0.0) / self.nozzles[6 * pmc + k].discharge_coeff)
                .sum();
            let dp = self.fam_pressure_in_range(cq_lo, cq_hi, s, omega_rad_s);
            for k in 0..6 {
                let i = 6 * pmc + k;
                let cd = self.nozzles[i].discharge_coeff;
                let a = thrusts_n[i].max(0.0) / (2.0 * cd * cd * dp);
                areas[i] = if a.is_finite() {
                    a.clamp(self.closed_area_m2(i), self.max_area_m2(i))
                } else {
                    self.closed_area_m2(i)
                };
            }
        }
        areas
    }

    /// Thrusts the plenum model delivers for commanded thrusts: FAM areas, then the
    /// `pmc_sim.cc` plenum model \[N\]. Equal to the command when within limits (up to the
    /// closed-nozzle leakage and PMC2's different leak area).
    pub fn delivered_thrusts_n(&self, commanded_n: &[f64; NOZZLES], omega_rad_s: f64) -> [f64; NOZZLES] {
        let areas = self.fam_nozzle_areas_m2(commanded_n, omega_rad_s);
        let mut out = [0.0; NOZZLES];
        for pmc in 0..2 {
            let a: [f64; 6] = std::array::from_fn(|k| areas[6 * pmc + k]);
            let f = self.plenum_thrusts_n(pmc, &a, omega_rad_s);
            out[6 * pmc..6 * pmc + 6].copy_from_slice(&f);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> Propulsion {
        Propulsion::default_astrobee().unwrap()
    }

    #[test]
    fn max_areas_match_reference() {
        let p = p();
        assert!((p.max_area_m2(0) - 0.002720112).abs() < 1e-8);
        assert!((p.max_area_m2(2) - 0.001523263).abs() < 1e-8);
        assert!((p.closed_area_m2(0) - 1.32751e-07).abs() < 1e-10);
    }

    #[test]
    fn cp_table_ends_match_reference() {
        let p = p();
        assert!((p.cp_of_cq(0.0) - 0.0825).abs() < 1e-12);
        assert!((p.area_of_cq(0.333) - 0.0183811728).abs() < 1e-7);
        assert!((p.cp_of_area(1.0) - 0.0057914448).abs() < 1e-6);
    }

    #[test]
    fn impeller_speeds_and_pmc_limits_match_reference() {
        let p = p();
        let expect = [(1, 209.4395, 0.1933), (2, 261.7994, 0.3021), (3, 293.2153, 0.3789)];
        for (cmd, rad_s, limit) in expect {
            let w = p.impeller_speed_rad_s(cmd).unwrap();
            assert!((w - rad_s).abs() < 1e-4);
            assert!((p.per_pmc_limit_n(w) - limit).abs() < 1e-4);
        }
        assert_eq!(p.impeller_speed_rad_s(0), Some(0.0));
        assert_eq!(p.impeller_speed_rad_s(9), None);
    }

    #[test]
    fn single_open_thrust_matches_reference_capability() {
        // astrobee.json propulsion.capability_computed.by_speed_cmd.*.single_open_max_thrust_n
        let p = p();
        let nominal = [
            0.2138, 0.1592, 0.1573, 0.117, 0.1526, 0.1543, 0.2362, 0.1703, 0.1834, 0.1549, 0.1643, 0.1517,
        ];
        let aggressive = [
            0.2682, 0.1997, 0.1973, 0.1468, 0.1914, 0.1936, 0.2962, 0.2136, 0.2301, 0.1943, 0.206, 0.1903,
        ];
        for (cmd, table) in [(2, nominal), (3, aggressive)] {
            let w = p.impeller_speed_rad_s(cmd).unwrap();
            for (i, want) in table.iter().enumerate() {
                let got = p.single_open_max_thrust_n(i, w);
                assert!(
                    (got - want).abs() < 6e-4,
                    "speed {cmd} nozzle {}: {got} vs {want}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn max_pure_x_force_matches_reference() {
        // Only #2 and #7 (+x) fully open at 2800 rpm: 0.496 N (capability_computed).
        let p = p();
        let w = p.impeller_speed_rad_s(3).unwrap();
        let mut total = 0.0;
        for (pmc, open) in [(0, 1), (1, 0)] {
            let areas: [f64; 6] = std::array::from_fn(|k| {
                let j = 6 * pmc + k;
                if k == open {
                    p.max_area_m2(j)
                } else {
                    p.closed_area_m2(j)
                }
            });
            total += p.plenum_thrusts_n(pmc, &areas, w)[open];
        }
        assert!((total - 0.496).abs() < 2e-3, "{total}");
    }

    #[test]
    fn force_directions_oppose_exhaust_and_torques_about_com() {
        let p = p();
        assert_eq!(p.nozzles[0].force_dir_body, Vector3::new(-1.0, 0.0, 0.0));
        let b = p.wrench_matrix(&Vector3::zeros());
        // Rx+ at (0.1524, 0.101854, -0.039624) pushing -x: torque r x f.
        let t = Vector3::new(0.1524, 0.101854, -0.039624).cross(&Vector3::new(-1.0, 0.0, 0.0));
        assert!((b.fixed_view::<3, 1>(3, 0) - t).norm() < 1e-12);
    }

    #[test]
    fn fam_pressure_falls_continuously_up_to_the_per_pmc_limit() {
        // The FAM table is b's rising branch: the pressure falls smoothly with the sum and has no
        // jump where b(cq_max) (0.2587 N at 2500 rpm) is passed on the way to the limit.
        let p = p();
        let w = p.impeller_speed_rad_s(2).unwrap();
        let lim = p.per_pmc_limit_n(w);
        let n = 300;
        let dps: Vec<f64> = (0..=n)
            .map(|k| p.fam_plenum_pressure_pa(lim * k as f64 / n as f64, w))
            .collect();
        for (k, d) in dps.windows(2).enumerate() {
            assert!(
                d[1] < d[0] && d[0] - d[1] < 0.1 * d[0],
                "step {k}: {} -> {} Pa",
                d[0],
                d[1]
            );
        }
        assert_eq!(p.fam_plenum_pressure_pa(f64::NAN, w), dps[0]);
        assert_eq!(p.fam_plenum_pressure_pa(1.0, 0.0), 0.0);
    }

    #[test]
    fn delivered_equals_commanded_near_the_per_pmc_limit() {
        // sum u/Cd = 0.288 N on PMC1, above b(cq_max) w^2 and below the 0.3021 N limit, every
        // area within its range: the plenum delivers the command.
        let p = p();
        let w = p.impeller_speed_rad_s(2).unwrap();
        let mut cmd = [0.0; NOZZLES];
        cmd[1] = 0.08;
        cmd[2] = 0.07;
        cmd[4] = 0.07;
        cmd[5] = 0.03;
        let got = p.delivered_thrusts_n(&cmd, w);
        for i in [1, 2, 4, 5] {
            assert!((got[i] - cmd[i]).abs() < 1e-3, "nozzle {}: {got:?}", i + 1);
        }
    }

    #[test]
    fn delivered_equals_commanded_within_limits_for_pmc1() {
        let p = p();
        let w = p.impeller_speed_rad_s(2).unwrap();
        let mut cmd = [0.0; NOZZLES];
        cmd[1] = 0.05;
        cmd[2] = 0.03;
        let got = p.delivered_thrusts_n(&cmd, w);
        assert!((got[1] - 0.05).abs() < 1e-4, "{got:?}");
        assert!((got[2] - 0.03).abs() < 1e-4, "{got:?}");
        assert!(got.iter().all(|&f| f >= 0.0));
    }
}
