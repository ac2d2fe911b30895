//! Position and attitude control with NASA's law and gains, and a waypoint reference that obeys
//! the flight mode's velocity and acceleration limits. Numbers from NASA Astrobee flight software
//! (Apache-2.0), read from `specs/robots/astrobee_gnc.json` (sources: `astrobee/config/worlds/iss.config`,
//! `gnc/ctl/src/ctl.cc`, `gnc/gnc_autocode/include/gnc_autocode/ctl.h`).
//!
//! Law (`ctl.cc`), per axis:
//! `v_err = v_ref + (pos_kp/vel_kd) e_p + I_p - v`, `F_body = sat_norm(m (vel_kd R v_err + R a_ref), 100 N)`;
//! `e_q = vec(conj(q) q_cmd)`, `w_err = w_ref + I_q + (att_kp/omega_kd) e_q - w`,
//! `tau_body = J alpha_ref + (omega_kd diag J) w_err + w x (J w)`.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, UnitQuaternion, Vector3, Vector6};
use serde::Deserialize;

use super::RigidState;
use super::dynamics::Drag;
use super::error::{LoadError, all_finite, parse_json, read_text};

/// Controller gains (identical in all five ISS flight modes).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct Gains {
    /// Attitude proportional gain per axis.
    pub att_kp: [f64; 3],
    /// Attitude integral gain per axis.
    pub att_ki: [f64; 3],
    /// Angular-rate derivative gain per axis.
    pub omega_kd: [f64; 3],
    /// Position proportional gain per axis.
    pub pos_kp: [f64; 3],
    /// Position integral gain per axis.
    pub pos_ki: [f64; 3],
    /// Velocity derivative gain per axis.
    pub vel_kd: [f64; 3],
}

/// One flight mode's limits (`iss.config` `world_flight_modes`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct FlightMode {
    /// Name (`off`, `nominal`, `difficult`, `quiet`, `precision`).
    pub name: String,
    /// Impeller speed command (0 off .. 3 aggressive).
    pub speed_cmd: usize,
    /// Velocity limit [m/s].
    pub hard_limit_vel_m_s: f64,
    /// Acceleration limit [m/s^2].
    pub hard_limit_accel_m_s2: f64,
    /// Angular-rate limit [rad/s].
    pub hard_limit_omega_rad_s: f64,
    /// Angular-acceleration limit [rad/s^2].
    pub hard_limit_alpha_rad_s2: f64,
    /// Position tolerance \[m\].
    pub tolerance_pos_m: f64,
    /// Attitude tolerance \[rad\].
    pub tolerance_att_rad: f64,
    /// Planning collision radius \[m\].
    pub collision_radius_m: f64,
}

#[derive(Deserialize)]
struct DragFile {
    drag_coefficient: f64,
    area_m2: f64,
    air_density_kg_m3: f64,
}

#[derive(Deserialize)]
struct GncFile {
    rate_hz: f64,
    gains: Gains,
    position_integrator_sat_m_s: f64,
    attitude_integrator_sat_rad_s: f64,
    linear_force_limit_n: f64,
    stopping_vel_thresh_m_s: f64,
    stopping_omega_thresh_rad_s: f64,
    default_flight_mode: String,
    flight_modes: Vec<FlightMode>,
    drag: DragFile,
}

/// GNC constants: control rate, gains, saturations, flight modes, drag.
#[derive(Clone, Debug, PartialEq)]
pub struct GncConfig {
    /// Control rate \[Hz\] (62.5).
    pub rate_hz: f64,
    /// Gains.
    pub gains: Gains,
    /// Position integrator clamp per axis [m/s].
    pub position_integrator_sat_m_s: f64,
    /// Attitude integrator clamp per axis [rad/s].
    pub attitude_integrator_sat_rad_s: f64,
    /// Norm limit of the commanded force \[N\].
    pub linear_force_limit_n: f64,
    /// Speed below which the robot counts as stopped [m/s].
    pub stopping_vel_thresh_m_s: f64,
    /// Rate below which the robot counts as stopped [rad/s].
    pub stopping_omega_thresh_rad_s: f64,
    /// Name of the default flight mode (`nominal`).
    pub default_flight_mode: String,
    /// All flight modes.
    pub flight_modes: Vec<FlightMode>,
    /// NASA's drag model.
    pub drag: Drag,
}

impl GncConfig {
    /// Repository path of the shipped GNC file (its text is embedded in the binary; errors in it
    /// name this path).
    pub fn default_path() -> PathBuf {
        PathBuf::from("specs/robots/astrobee_gnc.json")
    }

    /// Loads the shipped GNC constants.
    pub fn default_astrobee() -> Result<GncConfig, LoadError> {
        GncConfig::parse(
            include_str!("../../specs/robots/astrobee_gnc.json"),
            &GncConfig::default_path(),
        )
    }

    /// Loads a GNC JSON file (see `specs/robots/astrobee_gnc.json`).
    pub fn load(path: &Path) -> Result<GncConfig, LoadError> {
        GncConfig::parse(&read_text(path)?, path)
    }

    /// Parses the text of a GNC file; errors name `path`.
    pub fn parse(text: &str, path: &Path) -> Result<GncConfig, LoadError> {
        let f: GncFile = parse_json(text, path)?;
        let g = &f.gains;
        let gains_ok = [g.att_kp, g.att_ki, g.omega_kd, g.pos_kp, g.pos_ki, g.vel_kd]
            .iter()
            .all(|v| all_finite(v) && v.iter().all(|x| *x >= 0.0))
            && g.vel_kd.iter().chain(g.omega_kd.iter()).all(|x| *x > 0.0);
        if !gains_ok {
            return Err(LoadError::invalid(path, "gains must be finite, kd gains positive"));
        }
        if !(f.rate_hz.is_finite() && f.rate_hz > 0.0) {
            return Err(LoadError::invalid(path, "rate_hz must be positive"));
        }
        for m in &f.flight_modes {
            let v = [
                m.hard_limit_vel_m_s,
                m.hard_limit_accel_m_s2,
                m.hard_limit_omega_rad_s,
                m.hard_limit_alpha_rad_s2,
            ];
            if !all_finite(&v) || v.iter().any(|x| *x <= 0.0) {
                return Err(LoadError::invalid(
                    path,
                    format!("flight mode {}: limits must be positive", m.name),
                ));
            }
        }
        if !f.flight_modes.iter().any(|m| m.name == f.default_flight_mode) {
            return Err(LoadError::invalid(
                path,
                format!("default flight mode {} is not defined", f.default_flight_mode),
            ));
        }
        Ok(GncConfig {
            rate_hz: f.rate_hz,
            gains: f.gains,
            position_integrator_sat_m_s: f.position_integrator_sat_m_s,
            attitude_integrator_sat_rad_s: f.attitude_integrator_sat_rad_s,
            linear_force_limit_n: f.linear_force_limit_n,
            stopping_vel_thresh_m_s: f.stopping_vel_thresh_m_s,
            stopping_omega_thresh_rad_s: f.stopping_omega_thresh_rad_s,
            default_flight_mode: f.default_flight_mode,
            flight_modes: f.flight_modes,
            drag: Drag {
                drag_coefficient: f.drag.drag_coefficient,
                area_m2: f.drag.area_m2,
                air_density_kg_m3: f.drag.air_density_kg_m3,
            },
        })
    }

    /// A flight mode by name.
    pub fn flight_mode(&self, name: &str) -> Option<&FlightMode> {
        self.flight_modes.iter().find(|m| m.name == name)
    }

    /// The control period \[s\] (0.016).
    pub fn dt_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// Reference the controller tracks (trajectory setpoint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Body-origin position [m, ISS].
    pub position_iss: Vector3<f64>,
    /// Velocity [m/s, ISS].
    pub velocity_iss: Vector3<f64>,
    /// Acceleration feed-forward [m/s^2, ISS].
    pub accel_iss: Vector3<f64>,
    /// Commanded attitude (body to ISS).
    pub attitude_iss_from_body: UnitQuaternion<f64>,
    /// Angular-rate feed-forward [rad/s, body].
    pub omega_body: Vector3<f64>,
    /// Angular-acceleration feed-forward [rad/s^2, body].
    pub alpha_body: Vector3<f64>,
}

impl Reference {
    /// Hold still at a position with body axes aligned to the ISS frame.
    pub fn hold(position_iss: Vector3<f64>) -> Reference {
        Reference {
            position_iss,
            velocity_iss: Vector3::zeros(),
            accel_iss: Vector3::zeros(),
            attitude_iss_from_body: UnitQuaternion::identity(),
            omega_body: Vector3::zeros(),
            alpha_body: Vector3::zeros(),
        }
    }
}

/// NASA's position/attitude controller with its integrators.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    gains: Gains,
    mass_kg: f64,
    inertia_body_kg_m2: Matrix3<f64>,
    dt_s: f64,
    pos_sat: f64,
    att_sat: f64,
    force_limit_n: f64,
    integral_pos: Vector3<f64>,
    integral_att: Vector3<f64>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

impl Controller {
    /// A controller for a body of the given mass and inertia.
    pub fn new(gnc: &GncConfig, mass_kg: f64, inertia_body_kg_m2: Matrix3<f64>) -> Controller {
        Controller {
            gains: gnc.gains,
            mass_kg,
            inertia_body_kg_m2,
            dt_s: gnc.dt_s(),
            pos_sat: gnc.position_integrator_sat_m_s,
            att_sat: gnc.attitude_integrator_sat_rad_s,
            force_limit_n: gnc.linear_force_limit_n,
            integral_pos: Vector3::zeros(),
            integral_att: Vector3::zeros(),
        }
    }

    /// Clears the integrators.
    pub fn reset(&mut self) {
        self.integral_pos = Vector3::zeros();
        self.integral_att = Vector3::zeros();
    }

    /// One control tick: the body wrench `[force_body_n; torque_body_nm]` (torque about the CoM).
    pub fn step(&mut self, state: &RigidState, r: &Reference) -> Vector6<f64> {
        let g = &self.gains;
        let q = state.attitude_iss_from_body;
        let e_p = r.position_iss - state.position_iss;
        let ki_p = v3(g.pos_ki).component_div(&v3(g.vel_kd));
        self.integral_pos =
            (self.integral_pos + ki_p.component_mul(&e_p) * self.dt_s).map(|x| x.clamp(-self.pos_sat, self.pos_sat));
        let kp_p = v3(g.pos_kp).component_div(&v3(g.vel_kd));
        let v_err = r.velocity_iss + kp_p.component_mul(&e_p) + self.integral_pos - state.velocity_iss;
        let to_body = q.inverse();
        let mut force = (v3(g.vel_kd).component_mul(&(to_body * v_err)) + to_body * r.accel_iss) * self.mass_kg;
        if force.norm() > self.force_limit_n {
            force *= self.force_limit_n / force.norm();
        }
        let mut q_e = q.inverse() * r.attitude_iss_from_body;
        if q_e.w < 0.0 {
            q_e = UnitQuaternion::new_unchecked(-q_e.into_inner());
        }
        let e_q = q_e.imag();
        let ki_q = v3(g.att_ki).component_div(&v3(g.omega_kd));
        self.integral_att =
            (self.integral_att + ki_q.component_mul(&e_q) * self.dt_s).map(|x| x.clamp(-self.att_sat, self.att_sat));
        let kp_q = v3(g.att_kp).component_div(&v3(g.omega_kd));
        let w = state.omega_body;
        let w_err = r.omega_body + self.integral_att + kp_q.component_mul(&e_q) - w;
        let j = &self.inertia_body_kg_m2;
        let kd_j = v3(g.omega_kd).component_mul(&j.diagonal());
        let torque = j * r.alpha_body + kd_j.component_mul(&w_err) + w.cross(&(j * w));
        Vector6::new(force.x, force.y, force.z, torque.x, torque.y, torque.z)
    }
}

/// A one-dimensional profile that starts at speed `v0` (0 for rest-to-rest), speeds up at the
/// acceleration limit to at most the speed limit, and comes to rest after `length` with a
/// trapezoidal (or triangular) speed profile. Shared by the straight legs (metres) and the
/// turns (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Profile {
    v0: f64,
    accel_s: f64,
    cruise_s: f64,
    decel_s: f64,
    peak: f64,
    accel: f64,
}

impl Profile {
    /// `None` when the start speed `v0` cannot be brought to rest within `length`.
    fn new(length: f64, v0: f64, v_max: f64, a_max: f64) -> Option<Profile> {
        let v0 = v0.clamp(0.0, v_max);
        let stop = v0 * v0 / (2.0 * a_max);
        if length + 1e-9 < stop {
            return None;
        }
        let full = (v_max * v_max - v0 * v0) / (2.0 * a_max) + v_max * v_max / (2.0 * a_max);
        let (peak, cruise_s) = if length >= full {
            (v_max, (length - full) / v_max)
        } else {
            (((2.0 * a_max * length + v0 * v0) / 2.0).sqrt().max(v0), 0.0)
        };
        Some(Profile {
            v0,
            accel_s: (peak - v0) / a_max,
            cruise_s,
            decel_s: peak / a_max,
            peak,
            accel: a_max,
        })
    }

    fn duration_s(&self) -> f64 {
        self.accel_s + self.cruise_s + self.decel_s
    }

    /// Distance, speed and acceleration `t` seconds after the start (`t` within the profile).
    fn sample(&self, t: f64) -> (f64, f64, f64) {
        let t = t.max(0.0);
        let (a, ta, tc, v0, vp) = (self.accel, self.accel_s, self.cruise_s, self.v0, self.peak);
        let s_a = v0 * ta + 0.5 * a * ta * ta;
        if t < ta {
            (v0 * t + 0.5 * a * t * t, v0 + a * t, a)
        } else if t < ta + tc {
            (s_a + vp * (t - ta), vp, 0.0)
        } else {
            let td = t - ta - tc;
            (s_a + vp * tc + vp * td - 0.5 * a * td * td, (vp - a * td).max(0.0), -a)
        }
    }
}

/// One straight leg along a [`Profile`] within the velocity and acceleration limits.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Leg {
    from_iss: Vector3<f64>,
    to_iss: Vector3<f64>,
    start_s: f64,
    profile: Profile,
}

impl Leg {
    /// `None` when a start speed `v0` cannot be brought to rest within the leg's length.
    fn new(from_iss: Vector3<f64>, to_iss: Vector3<f64>, start_s: f64, v0: f64, v_max: f64, a_max: f64) -> Option<Leg> {
        let profile = Profile::new((to_iss - from_iss).norm(), v0, v_max, a_max)?;
        Some(Leg {
            from_iss,
            to_iss,
            start_s,
            profile,
        })
    }

    fn end_s(&self) -> f64 {
        self.start_s + self.profile.duration_s()
    }

    fn sample(&self, t_s: f64) -> Reference {
        let dir = (self.to_iss - self.from_iss)
            .try_normalize(1e-12)
            .unwrap_or_else(Vector3::zeros);
        if t_s - self.start_s >= self.profile.duration_s() {
            return Reference::hold(self.to_iss);
        }
        let (s, v, acc) = self.profile.sample(t_s - self.start_s);
        let mut r = Reference::hold(self.from_iss + dir * s);
        r.velocity_iss = dir * v;
        r.accel_iss = dir * acc;
        r
    }
}

/// One turn about a fixed body axis along a [`Profile`] of the rotation angle, within the
/// angular-rate and angular-acceleration limits: the attitude at `t` is
/// `from * exp(θ(t) axis_body)`, so the body rate is `θ'(t) axis_body` and the angular
/// acceleration `θ''(t) axis_body`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Turn {
    from: UnitQuaternion<f64>,
    axis_body: Vector3<f64>,
    angle_rad: f64,
    start_s: f64,
    profile: Profile,
}

impl Turn {
    /// The shortest turn from `from` to `to` (at most π), starting at rate `w0` about that
    /// axis; `None` for no turn (the two within 1e-9 rad) or when `w0` cannot be brought to rest
    /// within the angle.
    fn new(
        from: UnitQuaternion<f64>,
        to: &UnitQuaternion<f64>,
        start_s: f64,
        w0: f64,
        w_max: f64,
        alpha_max: f64,
    ) -> Option<Turn> {
        let (axis, angle) = (from.inverse() * to).axis_angle()?;
        if angle < 1e-9 {
            return None;
        }
        Turn::about(from, axis.into_inner(), angle, start_s, w0, w_max, alpha_max)
    }

    /// A turn by `angle` about the unit `axis_body`.
    fn about(
        from: UnitQuaternion<f64>,
        axis_body: Vector3<f64>,
        angle: f64,
        start_s: f64,
        w0: f64,
        w_max: f64,
        alpha_max: f64,
    ) -> Option<Turn> {
        Some(Turn {
            from,
            axis_body,
            angle_rad: angle,
            start_s,
            profile: Profile::new(angle, w0, w_max, alpha_max)?,
        })
    }

    fn end_s(&self) -> f64 {
        self.start_s + self.profile.duration_s()
    }

    /// Attitude, body rate and angular acceleration at `t_s` (the start attitude before the
    /// start, the end attitude at rest after the end).
    fn sample(&self, t_s: f64) -> (UnitQuaternion<f64>, Vector3<f64>, Vector3<f64>) {
        let (angle, rate, accel) = if t_s >= self.end_s() {
            (self.angle_rad, 0.0, 0.0)
        } else if t_s < self.start_s {
            (0.0, 0.0, 0.0)
        } else {
            self.profile.sample(t_s - self.start_s)
        };
        let axis = nalgebra::Unit::new_unchecked(self.axis_body);
        (
            self.from * UnitQuaternion::from_axis_angle(&axis, angle),
            self.axis_body * rate,
            self.axis_body * accel,
        )
    }
}

/// A reference through waypoints: straight legs, speed and acceleration within the flight
/// mode's limits; attitude aligned with the ISS frame unless told to turn. A leg pushed with
/// [`WaypointReference::push`] starts at rest when the previous one has ended; the leg in
/// progress can be redirected without stopping ([`WaypointReference::redirect`]) or braked to a
/// stop ([`WaypointReference::brake`]). Turns ([`WaypointReference::turn_to`]) run beside the
/// legs, one after another, rest to rest about a fixed body axis within the angular-rate and
/// angular-acceleration limits ([`WaypointReference::with_turn_limits`]), with the body rate
/// and angular acceleration as feed-forward.
#[derive(Clone, Debug, PartialEq)]
pub struct WaypointReference {
    legs: Vec<Leg>,
    end_iss: Vector3<f64>,
    end_s: f64,
    v_max_m_s: f64,
    a_max_m_s2: f64,
    passed_iss: Vec<Vector3<f64>>,
    turns: Vec<Turn>,
    end_attitude_iss_from_body: UnitQuaternion<f64>,
    turn_end_s: f64,
    /// Angular-rate and angular-acceleration limits; `None`: no turns.
    turn_limits: Option<(f64, f64)>,
}

impl WaypointReference {
    /// Holding at `position_iss` from time `now_s`, with the given limits.
    pub fn new(position_iss: Vector3<f64>, now_s: f64, v_max_m_s: f64, a_max_m_s2: f64) -> WaypointReference {
        WaypointReference {
            legs: Vec::new(),
            end_iss: position_iss,
            end_s: now_s,
            v_max_m_s,
            a_max_m_s2,
            passed_iss: Vec::new(),
            turns: Vec::new(),
            end_attitude_iss_from_body: UnitQuaternion::identity(),
            turn_end_s: now_s,
            turn_limits: None,
        }
    }

    /// With turns limited to `omega_max_rad_s` and `alpha_max_rad_s2` (a flight mode's
    /// `hard_limit_omega`/`hard_limit_alpha`). Default: none, and [`Self::turn_to`] refuses
    /// every turn (the attitude stays aligned with the ISS frame). Limits that are not finite
    /// and positive mean none.
    pub fn with_turn_limits(mut self, omega_max_rad_s: f64, alpha_max_rad_s2: f64) -> WaypointReference {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        self.turn_limits = (ok(omega_max_rad_s) && ok(alpha_max_rad_s2)).then_some((omega_max_rad_s, alpha_max_rad_s2));
        self
    }

    /// Appends a turn, rest to rest, from the attitude the last turn ends in to
    /// `attitude_iss_from_body` (the shortest way, about a fixed body axis), starting when the
    /// last turn ends or at `start_s` if that is later. Returns false, and changes nothing, when
    /// there is nothing to turn (within 1e-9 rad) or no turn limits are set.
    pub fn turn_to(&mut self, attitude_iss_from_body: UnitQuaternion<f64>, start_s: f64) -> bool {
        let Some((w_max, alpha_max)) = self.turn_limits else {
            return false;
        };
        let start = self.turn_end_s.max(start_s);
        let Some(turn) = Turn::new(
            self.end_attitude_iss_from_body,
            &attitude_iss_from_body,
            start,
            0.0,
            w_max,
            alpha_max,
        ) else {
            return false;
        };
        self.turn_end_s = turn.end_s();
        self.end_attitude_iss_from_body = attitude_iss_from_body;
        self.turns.push(turn);
        true
    }

    /// How long a turn from the attitude the last turn ends in to `attitude_iss_from_body`
    /// takes \[s\] (0 when there is nothing to turn or no turn limits are set).
    pub fn turn_duration_s(&self, attitude_iss_from_body: &UnitQuaternion<f64>) -> f64 {
        self.turn_limits
            .and_then(|(w, a)| Turn::new(self.end_attitude_iss_from_body, attitude_iss_from_body, 0.0, 0.0, w, a))
            .map_or(0.0, |t| t.end_s())
    }

    /// The attitude the last turn ends in (body to ISS).
    pub fn end_attitude_iss_from_body(&self) -> UnitQuaternion<f64> {
        self.end_attitude_iss_from_body
    }

    /// Time the last turn ends \[s\].
    pub fn turn_end_s(&self) -> f64 {
        self.turn_end_s
    }

    /// Time from which the setpoint is at rest: every leg and every turn has ended \[s\].
    pub fn rest_s(&self) -> f64 {
        self.end_s.max(self.turn_end_s)
    }

    /// Appends a leg from the current end point to `waypoint_iss`, starting at rest when the
    /// previous leg ends (or at `now_s` if that is later). Zero-length legs are skipped.
    pub fn push(&mut self, waypoint_iss: Vector3<f64>, now_s: f64) {
        self.push_past(waypoint_iss, now_s, &[]);
    }

    /// Like [`Self::push`], recording `passed_iss`: the waypoints the new leg flies past without
    /// stopping (kept for later redirects, see [`Self::passed_iss`]).
    pub fn push_past(&mut self, waypoint_iss: Vector3<f64>, now_s: f64, passed_iss: &[Vector3<f64>]) {
        if (waypoint_iss - self.end_iss).norm() < 1e-9 {
            return;
        }
        let start = self.end_s.max(now_s);
        let Some(leg) = Leg::new(self.end_iss, waypoint_iss, start, 0.0, self.v_max_m_s, self.a_max_m_s2) else {
            return;
        };
        self.end_s = leg.end_s();
        self.end_iss = waypoint_iss;
        self.legs.push(leg);
        self.passed_iss = passed_iss.to_vec();
    }

    /// True when the last leg is under way at `now_s` (started, not yet at rest at its end).
    pub fn in_progress(&self, now_s: f64) -> bool {
        self.legs
            .last()
            .is_some_and(|l| l.start_s <= now_s && now_s < l.end_s())
    }

    /// The waypoints the last leg flies past without stopping (set by [`Self::push_past`] and
    /// [`Self::redirect`]).
    pub fn passed_iss(&self) -> &[Vector3<f64>] {
        &self.passed_iss
    }

    /// Replaces the leg in progress at `now_s` by one from the current setpoint, at its speed,
    /// to `waypoint_iss`, recording `passed_iss`. The setpoint's position stays continuous; its
    /// velocity turns toward the new end (the caller checks that the turn is small). Returns
    /// false (and changes nothing) when no leg is in progress or the new end is too near to stop
    /// at from the current speed.
    pub fn redirect(&mut self, waypoint_iss: Vector3<f64>, now_s: f64, passed_iss: &[Vector3<f64>]) -> bool {
        if !self.in_progress(now_s) {
            return false;
        }
        let r = self.sample(now_s);
        let v0 = r.velocity_iss.norm();
        let Some(leg) = Leg::new(r.position_iss, waypoint_iss, now_s, v0, self.v_max_m_s, self.a_max_m_s2) else {
            return false;
        };
        self.legs.retain(|l| l.end_s() <= now_s);
        self.end_s = leg.end_s();
        self.end_iss = waypoint_iss;
        self.legs.push(leg);
        self.passed_iss = passed_iss.to_vec();
        true
    }

    /// From `now_s` on, decelerates the setpoint from its current velocity at the acceleration
    /// limit along a straight line and then holds where it stopped; a turn under way is
    /// braked the same way about its axis at the angular-acceleration limit, and turns not
    /// yet begun are dropped. Returns the point where the setpoint stops.
    pub fn brake(&mut self, now_s: f64) -> Vector3<f64> {
        let r = self.sample(now_s);
        self.brake_turn(&r, now_s);
        let v0 = r.velocity_iss.norm();
        self.legs.clear();
        self.passed_iss.clear();
        self.end_s = now_s;
        self.end_iss = r.position_iss;
        if let Some(dir) = r.velocity_iss.try_normalize(1e-12) {
            let to = r.position_iss + dir * (v0 * v0 / (2.0 * self.a_max_m_s2));
            if let Some(leg) = Leg::new(r.position_iss, to, now_s, v0, self.v_max_m_s, self.a_max_m_s2) {
                self.end_s = leg.end_s();
                self.end_iss = to;
                self.legs.push(leg);
            }
        }
        self.end_iss
    }

    /// [`Self::brake`]'s part for the attitude, from the setpoint `r` at `now_s`.
    fn brake_turn(&mut self, r: &Reference, now_s: f64) {
        self.turns.clear();
        self.end_attitude_iss_from_body = r.attitude_iss_from_body;
        self.turn_end_s = now_s;
        let w0 = r.omega_body.norm();
        let (Some((w_max, alpha_max)), Some(axis)) = (self.turn_limits, r.omega_body.try_normalize(1e-12)) else {
            return;
        };
        let angle = w0 * w0 / (2.0 * alpha_max);
        if let Some(turn) = Turn::about(r.attitude_iss_from_body, axis, angle, now_s, w0, w_max, alpha_max) {
            self.turn_end_s = turn.end_s();
            self.end_attitude_iss_from_body = turn.sample(turn.end_s()).0;
            self.turns.push(turn);
        }
    }

    /// Final waypoint.
    pub fn end_iss(&self) -> Vector3<f64> {
        self.end_iss
    }

    /// Time the last leg ends \[s\].
    pub fn end_s(&self) -> f64 {
        self.end_s
    }

    /// The setpoint at time `t_s`.
    pub fn sample(&self, t_s: f64) -> Reference {
        // Legs and turns are few (< 10); finished ones are dropped by `prune`.
        let mut r = match self.legs.iter().find(|l| t_s < l.end_s()) {
            Some(l) => l.sample(t_s),
            None => Reference::hold(self.end_iss),
        };
        match self.turns.iter().find(|t| t_s < t.end_s()) {
            Some(t) => (r.attitude_iss_from_body, r.omega_body, r.alpha_body) = t.sample(t_s),
            None => r.attitude_iss_from_body = self.end_attitude_iss_from_body,
        }
        r
    }

    /// Drops legs and turns finished before `t_s` (keeps sampling O(1)).
    pub fn prune(&mut self, t_s: f64) {
        self.legs.retain(|l| l.end_s() > t_s);
        self.turns.retain(|t| t.end_s() > t_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gnc_file_has_nasa_numbers() {
        let g = GncConfig::default_astrobee().unwrap();
        assert_eq!(g.rate_hz, 62.5);
        assert!((g.dt_s() - 0.016).abs() < 1e-15);
        assert_eq!(g.gains.att_kp, [4.0; 3]);
        assert_eq!(g.gains.omega_kd, [3.2; 3]);
        assert_eq!(g.gains.pos_kp, [0.6; 3]);
        assert_eq!(g.gains.vel_kd, [1.2; 3]);
        let m = g.flight_mode("nominal").unwrap();
        assert_eq!(
            (m.speed_cmd, m.hard_limit_vel_m_s, m.hard_limit_accel_m_s2),
            (2, 0.2, 0.0175)
        );
        assert_eq!(g.drag.drag_coefficient, 1.05);
    }

    #[test]
    fn reference_respects_limits_and_arrives() {
        let mut r = WaypointReference::new(Vector3::zeros(), 0.0, 0.2, 0.0175);
        r.push(Vector3::new(5.0, 0.0, 0.0), 0.0);
        r.push(Vector3::new(5.0, 0.5, 0.0), 0.0);
        let mut t = 0.0;
        while t < r.end_s() + 1.0 {
            let s = r.sample(t);
            assert!(s.velocity_iss.norm() <= 0.2 + 1e-12);
            assert!(s.accel_iss.norm() <= 0.0175 + 1e-12);
            t += 0.016;
        }
        assert_eq!(r.sample(r.end_s() + 1.0).position_iss, Vector3::new(5.0, 0.5, 0.0));
        let mid = r.sample(0.5 * (r.legs[0].end_s()));
        assert!((mid.position_iss.x - 2.5).abs() < 1e-9);
    }

    /// Samples `r` every tick from `t0` to its end + 1 s: speed and acceleration within the
    /// limits, position continuous (no step larger than the speed limit allows).
    fn check_limits(r: &WaypointReference, t0: f64, v_max: f64, a_max: f64) {
        let mut t = t0;
        let mut last = r.sample(t).position_iss;
        while t < r.end_s() + 1.0 {
            let s = r.sample(t);
            assert!(
                s.velocity_iss.norm() <= v_max + 1e-12,
                "t {t}: {}",
                s.velocity_iss.norm()
            );
            assert!(s.accel_iss.norm() <= a_max + 1e-12);
            assert!((s.position_iss - last).norm() <= v_max * 0.016 + 1e-9, "t {t}: jump");
            last = s.position_iss;
            t += 0.016;
        }
        assert_eq!(r.sample(r.end_s() + 1.0).velocity_iss, Vector3::zeros());
    }

    #[test]
    fn redirect_keeps_the_setpoint_continuous() {
        let (v, a) = (0.2, 0.0175);
        // (first end, redirect time, new end, accepted)
        let cases = [
            (Vector3::new(5.0, 0.0, 0.0), 20.0, Vector3::new(9.0, 0.1, 0.0), true),
            (Vector3::new(5.0, 0.0, 0.0), 5.0, Vector3::new(1.0, 0.0, 0.0), true),
            // Too near to stop at from cruise speed (braking takes 1.14 m).
            (Vector3::new(5.0, 0.0, 0.0), 20.0, Vector3::new(3.3, 0.0, 0.0), false),
            // Nothing in progress any more.
            (Vector3::new(1.0, 0.0, 0.0), 60.0, Vector3::new(2.0, 0.0, 0.0), false),
        ];
        for (first, t, to, accepted) in cases {
            let mut r = WaypointReference::new(Vector3::zeros(), 0.0, v, a);
            r.push(first, 0.0);
            let before = r.sample(t);
            assert_eq!(r.redirect(to, t, &[first]), accepted, "{first:?} at {t} -> {to:?}");
            let after = r.sample(t);
            assert!((after.position_iss - before.position_iss).norm() < 1e-9);
            assert_eq!(r.end_iss(), if accepted { to } else { first });
            check_limits(&r, 0.0, v, a);
            assert_eq!(r.sample(r.end_s()).position_iss, r.end_iss());
        }
    }

    #[test]
    fn brake_stops_within_the_braking_distance() {
        let (v, a) = (0.2, 0.0175);
        for t in [2.0, 30.0, 60.0, 200.0] {
            let mut r = WaypointReference::new(Vector3::zeros(), 0.0, v, a);
            r.push(Vector3::new(10.0, 0.0, 0.0), 0.0);
            let s = r.sample(t);
            let stop = r.brake(t);
            let speed = s.velocity_iss.norm();
            assert!(((stop - s.position_iss).norm() - speed * speed / (2.0 * a)).abs() < 1e-9);
            assert!((r.end_s() - t - speed / a).abs() < 1e-9, "t {t}");
            check_limits(&r, t, v, a);
            assert_eq!(r.sample(r.end_s() + 5.0).position_iss, stop);
        }
    }

    /// Samples the turns of `r` every tick from `t0` to their end + 1 s: body rate and
    /// angular acceleration within the limits, the rate the derivative of the attitude (to
    /// the tick's finite difference), the attitude continuous; at rest after the end.
    fn check_turn_limits(r: &WaypointReference, t0: f64, w_max: f64, alpha_max: f64) {
        let dt = 0.016;
        let mut t = t0;
        while t < r.turn_end_s() + 1.0 {
            let (a, b) = (r.sample(t), r.sample(t + dt));
            assert!(a.omega_body.norm() <= w_max + 1e-12, "t {t}: {}", a.omega_body.norm());
            assert!(a.alpha_body.norm() <= alpha_max + 1e-12, "t {t}");
            let step = a.attitude_iss_from_body.angle_to(&b.attitude_iss_from_body);
            assert!(step <= w_max * dt + 1e-9, "t {t}: jump {step}");
            // Body rate: the attitude advances by exp(mean rate * dt) in the body frame (exact
            // while the rate is linear in time; across a kink where its slope changes by up to
            // 2 alpha, off by at most alpha dt^2 / 4).
            let w_mid = (a.omega_body + b.omega_body) / 2.0;
            let predicted = a.attitude_iss_from_body * UnitQuaternion::from_scaled_axis(w_mid * dt);
            let miss = predicted.angle_to(&b.attitude_iss_from_body);
            assert!(miss <= alpha_max * dt * dt / 4.0 + 1e-12, "t {t}: {miss}");
            t += dt;
        }
        let end = r.sample(r.turn_end_s() + 1.0);
        assert_eq!((end.omega_body, end.alpha_body), (Vector3::zeros(), Vector3::zeros()));
    }

    #[test]
    fn turns_respect_the_limits_and_arrive() {
        let (w, a) = (0.1745, 0.1745);
        let yaw = |deg: f64| UnitQuaternion::from_euler_angles(0.0, 0.0, deg.to_radians());
        // (goal attitudes in order, total time of the turns)
        let quarter = 1.0 + (std::f64::consts::FRAC_PI_2 - w) / w + 1.0; // ramp, cruise, ramp
        let cases = [
            (vec![yaw(90.0)], quarter),
            (vec![yaw(-90.0)], quarter),
            // Small: a triangular profile, 2 sqrt(angle / alpha).
            (vec![yaw(1.0)], 2.0 * (1f64.to_radians() / a).sqrt()),
            (vec![yaw(90.0), UnitQuaternion::identity()], 2.0 * quarter),
            (vec![UnitQuaternion::from_euler_angles(0.3, -0.4, 2.5)], f64::NAN),
        ];
        for (goals, total_s) in cases {
            let mut r = WaypointReference::new(Vector3::zeros(), 0.0, 0.2, 0.0175).with_turn_limits(w, a);
            r.push(Vector3::new(2.0, 0.0, 0.0), 0.0);
            for g in &goals {
                let d = r.turn_duration_s(g);
                assert!(r.turn_to(*g, 3.0));
                assert!(d > 0.0);
            }
            if total_s.is_finite() {
                assert!(
                    (r.turn_end_s() - 3.0 - total_s).abs() < 1e-9,
                    "{goals:?}: {}",
                    r.turn_end_s()
                );
            }
            check_turn_limits(&r, 0.0, w, a);
            // The position is untouched by the turns, the attitude held from 0 to 3 s.
            assert_eq!(r.sample(1.5).attitude_iss_from_body, UnitQuaternion::identity());
            assert_eq!(r.sample(r.rest_s() + 1.0).position_iss, Vector3::new(2.0, 0.0, 0.0));
            let last = *goals.last().unwrap();
            assert!(r.sample(r.rest_s()).attitude_iss_from_body.angle_to(&last) < 1e-12);
            assert_eq!(r.rest_s(), r.end_s().max(r.turn_end_s()));
        }
        // Nothing to turn, or no limits: refused.
        let mut r = WaypointReference::new(Vector3::zeros(), 0.0, 0.2, 0.0175);
        assert!(!r.turn_to(yaw(90.0), 0.0));
        assert_eq!(r.turn_duration_s(&yaw(90.0)), 0.0);
        let mut r = r.with_turn_limits(w, a);
        assert!(!r.turn_to(UnitQuaternion::identity(), 0.0));
        assert!(
            !WaypointReference::new(Vector3::zeros(), 0.0, 0.2, 0.0175)
                .with_turn_limits(f64::NAN, a)
                .turn_to(yaw(90.0), 0.0)
        );
    }

    #[test]
    fn brake_stops_a_turn_at_the_acceleration_limit() {
        let (w, a) = (0.1745, 0.1745);
        let goal = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI * 0.9);
        for t in [0.5, 5.0, 20.0] {
            let mut r = WaypointReference::new(Vector3::zeros(), 0.0, 0.2, 0.0175).with_turn_limits(w, a);
            assert!(r.turn_to(goal, 0.0));
            let s = r.sample(t);
            r.brake(t);
            let rate = s.omega_body.norm();
            assert!((r.turn_end_s() - t - rate / a).abs() < 1e-9, "t {t}");
            let after = r.sample(t);
            assert!(after.attitude_iss_from_body.angle_to(&s.attitude_iss_from_body) < 1e-12);
            check_turn_limits(&r, t, w, a);
            let stop = r.sample(r.rest_s() + 5.0).attitude_iss_from_body;
            let braked = s.attitude_iss_from_body.angle_to(&stop);
            assert!((braked - rate * rate / (2.0 * a)).abs() < 1e-9, "t {t}: {braked}");
        }
    }

    #[test]
    fn controller_pushes_toward_the_setpoint() {
        let g = GncConfig::default_astrobee().unwrap();
        let mut c = Controller::new(
            &g,
            9.583788668,
            Matrix3::from_diagonal(&Vector3::new(0.153, 0.143, 0.162)),
        );
        let s = RigidState::at_rest(Vector3::zeros());
        let w = c.step(&s, &Reference::hold(Vector3::new(1.0, 0.0, 0.0)));
        // F = m vel_kd (pos_kp/vel_kd) e = m pos_kp e (+ tiny integral).
        assert!((w[0] - 9.583788668 * 0.6).abs() < 1e-3);
        let mut r = Reference::hold(Vector3::zeros());
        r.attitude_iss_from_body = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.2);
        let w = c.step(&s, &r);
        assert!(w[5] > 0.0 && w[3].abs() < 1e-9);
    }
}
