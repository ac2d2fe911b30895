//! The [`Simulator`] trait that the executor flies: a physics engine that integrates the
//! robot's dynamics under the 12 nozzle thrusts. Implementations: [`super::builtin::BuiltinSim`]
//! (in process) and `adapters::PyBulletSim` (a child process).

use super::RigidState;
use super::propulsion::NOZZLES;

/// Why a simulator could not carry out a request.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The simulator process or library is not available (e.g. Python or pybullet missing).
    #[error("simulator unavailable: {0}")]
    Unavailable(String),
    /// The simulator died or broke its protocol mid-run.
    #[error("simulator failed: {0}")]
    Failed(String),
}

/// Rejects a step request every simulator refuses: a non-positive or non-finite step length,
/// or a negative or non-finite nozzle thrust.
pub fn check_step(thrusts_n: &[f64; NOZZLES], dt_s: f64) -> Result<(), SimError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(SimError::Failed(format!("step length {dt_s} s is not positive")));
    }
    if let Some(i) = thrusts_n.iter().position(|u| !(u.is_finite() && *u >= 0.0)) {
        return Err(SimError::Failed(format!(
            "nozzle {} thrust {} N is negative or not finite",
            i + 1,
            thrusts_n[i]
        )));
    }
    Ok(())
}

/// A physics engine that flies the robot. Allocation and control stay in Rust; an
/// implementation only integrates the dynamics.
pub trait Simulator {
    /// Puts the robot at rest-or-moving `state` and resets time to `state.time_s`.
    fn reset(&mut self, state: &RigidState) -> Result<(), SimError>;
    /// Applies the 12 nozzle thrusts \[N\] (each along its nozzle's force direction, at its
    /// position) for `dt_s` seconds and returns the state afterwards.
    fn step(&mut self, thrusts_n: &[f64; NOZZLES], dt_s: f64) -> Result<RigidState, SimError>;
    /// The current state.
    fn state(&self) -> RigidState;
    /// Contact points between the robot and the station's walls after the last step. The
    /// default, 0, is for simulators without a collision model (the keep-in check stands in).
    fn contacts(&self) -> usize {
        0
    }
}
