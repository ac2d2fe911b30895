//! 6-DOF rigid-body dynamics in zero g: quaternion attitude, Euler's equations with the full
//! inertia tensor about the CoM, and forces applied at the nozzle positions (so an offset CoM
//! turns thrust into torque). Fixed-step classical Runge-Kutta (RK4) on
//! (CoM position, CoM velocity, attitude quaternion, body rate), quaternion renormalised.
//!
//! Optional air drag per NASA's Gazebo drag plugin (numbers from NASA Astrobee flight software
//! (Apache-2.0), `model_drag.urdf.xacro`): `F = -0.5 Cd A rho |v|^2 v_hat`, in the body frame,
//! applied at the CoM.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::RigidState;
use super::robot::RobotModel;

/// Quadratic air drag parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drag {
    /// Drag coefficient Cd (NASA: 1.05).
    pub drag_coefficient: f64,
    /// Reference area A [m^2] (NASA: 1 ft^2 = 0.092903).
    pub area_m2: f64,
    /// Air density rho [kg/m^3] (NASA drag plugin: 1.225).
    pub air_density_kg_m3: f64,
}

impl Drag {
    /// Drag force for a velocity, in the same frame as the velocity \[N\].
    pub fn force_n(&self, velocity_m_s: &Vector3<f64>) -> Vector3<f64> {
        -0.5 * self.drag_coefficient * self.area_m2 * self.air_density_kg_m3 * velocity_m_s.norm() * velocity_m_s
    }
}

/// Mass properties and environment of a free rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// CoM in the body frame \[m\].
    pub com_body_m: Vector3<f64>,
    /// Inertia about the CoM in body axes [kg m^2].
    pub inertia_body_kg_m2: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    /// Air drag; `None` for vacuum (default).
    pub drag: Option<Drag>,
}

/// Internal integration state: CoM motion and attitude.
#[derive(Clone, Copy, Debug)]
struct Y {
    com_iss: Vector3<f64>,
    v_com_iss: Vector3<f64>,
    q: Quaternion<f64>,
    omega_body: Vector3<f64>,
}

impl Y {
    fn add(&self, k: &Y, h: f64) -> Y {
        Y {
            com_iss: self.com_iss + k.com_iss * h,
            v_com_iss: self.v_com_iss + k.v_com_iss * h,
            q: self.q + k.q * h,
            omega_body: self.omega_body + k.omega_body * h,
        }
    }
}

impl RigidBody {
    /// A body with the mass properties of a robot model, no drag.
    pub fn from_model(model: &RobotModel) -> RigidBody {
        RigidBody::new(model.mass_kg, model.com_body_m, model.inertia_body_kg_m2)
    }

    /// A body from mass \[kg\], CoM [m, body] and inertia about the CoM [kg m^2]. The inertia
    /// must be invertible (the URDF loader checks positive definiteness).
    pub fn new(mass_kg: f64, com_body_m: Vector3<f64>, inertia_body_kg_m2: Matrix3<f64>) -> RigidBody {
        let inertia_inv = inertia_body_kg_m2.try_inverse().unwrap_or_else(Matrix3::zeros);
        RigidBody {
            mass_kg,
            com_body_m,
            inertia_body_kg_m2,
            inertia_inv,
            drag: None,
        }
    }

    /// With air drag.
    pub fn with_drag(mut self, drag: Drag) -> RigidBody {
        self.drag = Some(drag);
        self
    }

    fn to_y(&self, s: &RigidState) -> Y {
        let r = s.attitude_iss_from_body;
        Y {
            com_iss: s.position_iss + r * self.com_body_m,
            v_com_iss: s.velocity_iss + r * s.omega_body.cross(&self.com_body_m),
            q: *r.quaternion(),
            omega_body: s.omega_body,
        }
    }

    fn state_from_y(&self, y: &Y, time_s: f64) -> RigidState {
        let r = UnitQuaternion::from_quaternion(y.q);
        RigidState {
            time_s,
            position_iss: y.com_iss - r * self.com_body_m,
            attitude_iss_from_body: r,
            velocity_iss: y.v_com_iss - r * y.omega_body.cross(&self.com_body_m),
            omega_body: y.omega_body,
        }
    }

    fn deriv(&self, y: &Y, force_body_n: &Vector3<f64>, torque_body_nm: &Vector3<f64>) -> Y {
        let r = UnitQuaternion::from_quaternion(y.q);
        let mut f_body = *force_body_n;
        if let Some(d) = &self.drag {
            f_body += d.force_n(&(r.inverse() * y.v_com_iss));
        }
        let w = y.omega_body;
        let jw = self.inertia_body_kg_m2 * w;
        Y {
            com_iss: y.v_com_iss,
            v_com_iss: (r * f_body) / self.mass_kg,
            q: y.q * Quaternion::from_imag(w) * 0.5,
            omega_body: self.inertia_inv * (torque_body_nm - w.cross(&jw)),
        }
    }

    /// Advances `state` by one RK4 step of `dt_s` under a constant body-frame force and torque
    /// about the CoM (both body frame).
    pub fn step(
        &self,
        state: &RigidState,
        force_body_n: &Vector3<f64>,
        torque_body_nm: &Vector3<f64>,
        dt_s: f64,
    ) -> RigidState {
        let y = self.to_y(state);
        let k1 = self.deriv(&y, force_body_n, torque_body_nm);
        let k2 = self.deriv(&y.add(&k1, dt_s / 2.0), force_body_n, torque_body_nm);
        let k3 = self.deriv(&y.add(&k2, dt_s / 2.0), force_body_n, torque_body_nm);
        let k4 = self.deriv(&y.add(&k3, dt_s), force_body_n, torque_body_nm);
        let mut next = y;
        let h6 = dt_s / 6.0;
        next.com_iss += (k1.com_iss + 2.0 * k2.com_iss + 2.0 * k3.com_iss + k4.com_iss) * h6;
        next.v_com_iss += (k1.v_com_iss + 2.0 * k2.v_com_iss + 2.0 * k3.v_com_iss + k4.v_com_iss) * h6;
        next.q += (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * h6;
        next.q = next.q.normalize();
        next.omega_body += (k1.omega_body + 2.0 * k2.omega_body + 2.0 * k3.omega_body + k4.omega_body) * h6;
        self.state_from_y(&next, state.time_s + dt_s)
    }

    /// Kinetic energy (translational of the CoM + rotational about it) \[J\].
    pub fn kinetic_energy_j(&self, state: &RigidState) -> f64 {
        let y = self.to_y(state);
        0.5 * self.mass_kg * y.v_com_iss.norm_squared()
            + 0.5 * y.omega_body.dot(&(self.inertia_body_kg_m2 * y.omega_body))
    }

    /// Angular momentum about the CoM in the ISS frame [kg m^2/s].
    pub fn angular_momentum_iss(&self, state: &RigidState) -> Vector3<f64> {
        state.attitude_iss_from_body * (self.inertia_body_kg_m2 * state.omega_body)
    }

    /// Linear momentum in the ISS frame [kg m/s].
    pub fn linear_momentum_iss(&self, state: &RigidState) -> Vector3<f64> {
        self.to_y(state).v_com_iss * self.mass_kg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> RigidBody {
        RigidBody::from_model(&RobotModel::default_astrobee().unwrap())
    }

    fn tumbling() -> RigidState {
        RigidState {
            time_s: 0.0,
            position_iss: Vector3::new(10.0, 0.0, 4.8),
            attitude_iss_from_body: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
            velocity_iss: Vector3::new(0.05, -0.02, 0.01),
            // Spin near the intermediate axis (y): the hardest case for an integrator.
            omega_body: Vector3::new(0.05, 0.6, 0.08),
        }
    }

    #[test]
    fn torque_free_motion_conserves_energy_and_momentum() {
        let b = body();
        let s0 = tumbling();
        let (e0, l0, p0) = (
            b.kinetic_energy_j(&s0),
            b.angular_momentum_iss(&s0),
            b.linear_momentum_iss(&s0),
        );
        let mut s = s0;
        for _ in 0..(100.0 / 0.016) as usize {
            s = b.step(&s, &Vector3::zeros(), &Vector3::zeros(), 0.016);
        }
        let de = (b.kinetic_energy_j(&s) - e0).abs() / e0;
        let dl = (b.angular_momentum_iss(&s) - l0).norm() / l0.norm();
        let dp = (b.linear_momentum_iss(&s) - p0).norm() / p0.norm();
        assert!(de < 1e-8, "energy drift {de:e}");
        assert!(dl < 1e-8, "angular momentum drift {dl:e}");
        assert!(dp < 1e-12, "linear momentum drift {dp:e}");
        assert!((s.time_s - 100.0).abs() < 1e-9);
    }

    #[test]
    fn constant_force_gives_constant_acceleration() {
        let b = body();
        let mut s = RigidState::at_rest(Vector3::zeros());
        let f = Vector3::new(0.1, 0.0, 0.0);
        for _ in 0..625 {
            s = b.step(&s, &f, &Vector3::zeros(), 0.016);
        }
        let a = 0.1 / 9.583788668;
        assert!((s.velocity_iss.x - a * 10.0).abs() < 1e-9);
        assert!((s.position_iss.x - 0.5 * a * 100.0).abs() < 1e-9);
    }

    #[test]
    fn drag_opposes_velocity() {
        let d = Drag {
            drag_coefficient: 1.05,
            area_m2: 0.092903,
            air_density_kg_m3: 1.225,
        };
        let f = d.force_n(&Vector3::new(0.2, 0.0, 0.0));
        assert!((f.x + 0.5 * 1.05 * 0.092903 * 1.225 * 0.04).abs() < 1e-15);
        let b = body().with_drag(d);
        let mut s = RigidState::at_rest(Vector3::zeros());
        s.velocity_iss = Vector3::new(0.2, 0.0, 0.0);
        let e0 = b.kinetic_energy_j(&s);
        s = b.step(&s, &Vector3::zeros(), &Vector3::zeros(), 1.0);
        assert!(b.kinetic_energy_j(&s) < e0);
    }
}
