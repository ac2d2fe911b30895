//! Module `world` (see ARCHITECTURE.md).
//!
//! The robot's world model: regions (ISS modules), objects, three-valued knowledge of
//! connectivity and object locations with where each known fact came from ([`Source`]), the
//! robot's region, and the Kripke structure of permitted moves that spec generation reads.
//! Loading from TOML lives in [`World::from_toml`]; nothing here does IO except
//! [`World::load`].

mod excerpt;
mod fact;
mod kripke;
mod load;
mod model;
// A namespace of free functions that build worlds (`topology::grid_toml`, `topology::hatches`).
pub mod topology;

pub use excerpt::{MAX_EXCERPT_CHARS, MAX_QUOTED_CHARS, excerpt, printable, shortened};
pub use fact::{Atom, Category, Fact, FactError, Knowledge, Source, Update};
pub use kripke::Kripke;
pub use load::{QUATERNION_NORM2_TOLERANCE, WorldError};
pub use model::{Object, Region, World};
