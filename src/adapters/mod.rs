//! Simulator adapters: the [`Simulator`] trait that the executor flies, with the built-in
//! dynamics simulator and the out-of-process PyBullet bridge as implementations.

pub mod pybullet;

use crate::sim::RigidState;

/// Number of propulsion nozzles on Astrobee (6 per propulsion module).
pub const NOZZLES: usize = 12;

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

/// A physics engine that flies the robot. Allocation and control stay in Rust; an
/// implementation only integrates the dynamics.
pub trait Simulator {
    /// Puts the robot at rest-or-moving `state` and resets time to `state.time_s`.
    fn reset(&mut self, state: &RigidState) -> Result<(), SimError>;
    /// Applies the 12 nozzle thrusts [N] (each along its nozzle's force direction, at its
    /// position) for `dt_s` seconds and returns the state afterwards.
    fn step(&mut self, thrusts_n: &[f64; NOZZLES], dt_s: f64) -> Result<RigidState, SimError>;
    /// The current state.
    fn state(&self) -> RigidState;
}
pub mod builtin;
