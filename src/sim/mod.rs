//! Astrobee rigid-body dynamics, propulsion and thrust allocation (see ARCHITECTURE.md).

pub mod state;

pub use state::RigidState;
pub mod allocation;
pub mod builtin;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod plot;
pub mod propulsion;
pub mod robot;
pub mod simulator;
pub mod station;
