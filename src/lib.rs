//! specrepair: command a free-flying robot (NASA's Astrobee, inside the ISS) in structured
//! English, turn each command into a GR(1) specification in the slugs formats, solve it with a
//! symbolic GR(1) solver, and repair unrealizable specifications through dialogue.
//!
//! See `ARCHITECTURE.md` for the data flow and each module's invariants.

#![warn(missing_docs)]

pub mod adapters;
pub mod dialogue;
pub mod executor;
pub mod gr1;
pub mod language;
pub mod protocol;
pub mod repair;
pub mod sim;
pub mod spec;
pub mod world;
