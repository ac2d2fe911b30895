//! Astrobee rigid-body dynamics, propulsion and thrust allocation (see ARCHITECTURE.md).

mod allocation;
mod builtin;
mod control;
mod dynamics;
mod error;
mod plot;
mod propulsion;
mod robot;
mod simulator;
mod state;
mod station;

pub use allocation::{
    AllocError, AllocStatus, Allocation, FAM_AXIS_GROUPS, PlenumAllocator, QpAllocator, QpConfig, nasa_fam,
    nasa_fam_unclamped, pseudo_inverse,
};
pub use builtin::BuiltinSim;
pub use control::{Controller, FlightMode, Gains, GncConfig, Reference, WaypointReference};
pub use dynamics::{Drag, RigidBody};
pub use error::LoadError;
pub use plot::{PlotError, plot_svg};
pub use propulsion::{NOZZLES, Nozzle, Propulsion, ThrustLimits, WrenchMatrix};
pub use robot::{BodyBox, RobotModel};
pub use simulator::{SimError, Simulator, check_step};
pub use state::RigidState;
pub use station::{Aabb, Hatch, Module, SENSOR_RADIUS_M, Station};
