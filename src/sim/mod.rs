//! Astrobee rigid-body dynamics, propulsion and thrust allocation (see ARCHITECTURE.md).

pub mod state;

pub use state::RigidState;
