//! The built-in simulator: [`RigidBody`] dynamics driven by the 12 nozzle forces, applied at the
//! nozzle positions (torque about the CoM). Pure computation, no IO.

use nalgebra::{SVector, Vector3};

use super::RigidState;
use super::dynamics::RigidBody;
use super::propulsion::{NOZZLES, Propulsion, WrenchMatrix};
use super::robot::RobotModel;
use super::simulator::{SimError, Simulator, check_step};

/// Built-in rigid-body simulator.
#[derive(Clone, Debug)]
pub struct BuiltinSim {
    body: RigidBody,
    wrench_matrix: WrenchMatrix,
    state: RigidState,
    max_substep_s: f64,
}

impl BuiltinSim {
    /// A simulator for the robot and propulsion models, at rest at the ISS origin. Integrates
    /// with RK4 in substeps of at most `max_substep_s` (default 0.008 s, Gazebo's physics step).
    pub fn new(robot: &RobotModel, propulsion: &Propulsion) -> BuiltinSim {
        BuiltinSim {
            body: RigidBody::from_model(robot),
            wrench_matrix: propulsion.wrench_matrix(&robot.com_body_m),
            state: RigidState::at_rest(Vector3::zeros()),
            max_substep_s: 0.008,
        }
    }

    /// With a different rigid body (e.g. with drag enabled).
    pub fn with_body(mut self, body: RigidBody) -> BuiltinSim {
        self.body = body;
        self
    }

    /// With a different largest integration substep \[s\].
    pub fn with_max_substep_s(mut self, max_substep_s: f64) -> BuiltinSim {
        self.max_substep_s = max_substep_s;
        self
    }

    /// The rigid body integrated.
    pub fn body(&self) -> &RigidBody {
        &self.body
    }
}

impl Simulator for BuiltinSim {
    fn reset(&mut self, state: &RigidState) -> Result<(), SimError> {
        let finite = state.time_s.is_finite()
            && state
                .position_iss
                .iter()
                .chain(state.velocity_iss.iter())
                .chain(state.omega_body.iter())
                .all(|v| v.is_finite())
            && state.attitude_iss_from_body.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(SimError::Failed("reset state is not finite".into()));
        }
        self.state = *state;
        Ok(())
    }

    fn step(&mut self, thrusts_n: &[f64; NOZZLES], dt_s: f64) -> Result<RigidState, SimError> {
        check_step(thrusts_n, dt_s)?;
        let w = self.wrench_matrix * SVector::<f64, NOZZLES>::from(*thrusts_n);
        let force = Vector3::new(w[0], w[1], w[2]);
        let torque = Vector3::new(w[3], w[4], w[5]);
        let n = (dt_s / self.max_substep_s).ceil().max(1.0) as usize;
        let h = dt_s / n as f64;
        let t_end = self.state.time_s + dt_s;
        for _ in 0..n {
            self.state = self.body.step(&self.state, &force, &torque, h);
        }
        self.state.time_s = t_end;
        Ok(self.state)
    }

    fn state(&self) -> RigidState {
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim() -> BuiltinSim {
        BuiltinSim::new(
            &RobotModel::default_astrobee().unwrap(),
            &Propulsion::default_astrobee().unwrap(),
        )
    }

    #[test]
    fn plus_x_nozzles_push_plus_x() {
        let mut s = sim();
        let mut u = [0.0; NOZZLES];
        u[1] = 0.05; // Rx- exhausts -x, pushes +x
        u[6] = 0.05; // Lx-
        for _ in 0..62 {
            s.step(&u, 0.016).unwrap();
        }
        let st = s.state();
        assert!(st.velocity_iss.x > 0.0);
        assert!(st.velocity_iss.y.abs() < 1e-3 * st.velocity_iss.x);
        assert!((st.time_s - 0.992).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let mut s = sim();
        let mut u = [0.0; NOZZLES];
        u[3] = -0.1;
        assert!(s.step(&u, 0.016).is_err());
        assert!(s.step(&[0.0; NOZZLES], 0.0).is_err());
        assert!(s.step(&[f64::NAN; NOZZLES], 0.016).is_err());
    }
}
