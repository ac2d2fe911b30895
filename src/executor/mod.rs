//! Executes a synthesized controller against a plant: the abstract world model, or a
//! physical simulator through [`Plant`].

/// Why executing a move failed.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    /// The move is physically impossible: no hatch joins the two modules.
    #[error("cannot move from {from} to {to}: no hatch joins them")]
    NoPassage {
        /// Region the robot is in.
        from: String,
        /// Region it was told to go to.
        to: String,
    },
    /// The simulator failed (died, broke its protocol, or left the keep-in volume).
    #[error("simulator error: {0}")]
    Sim(String),
}

/// What the controller drives. Region names are world-model region ids (e.g. `kibo`).
pub trait Plant {
    /// The region whose `in_<region>` sensor is true now.
    fn location(&self) -> String;
    /// Carries out the output `go_<target>` until the sensed location changes, and returns the
    /// new location. With `target == location()` the robot settles at the region's centre and
    /// the location is returned unchanged.
    fn advance(&mut self, target: &str) -> Result<String, ExecError>;
}
pub mod physical;
