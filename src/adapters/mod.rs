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
}
pub mod builtin;

use crate::dialogue::PlantFactory;
use crate::executor::physical::{PhysicalConfig, PhysicalPlant};
use crate::executor::{ExecError, Plant};
use std::path::PathBuf;

/// Which physics engine flies the robot.
#[derive(Clone, Debug, PartialEq)]
pub enum SimKind {
    /// The built-in Rust simulator.
    Builtin,
    /// PyBullet through the bridge, with this Python interpreter.
    PyBullet {
        /// Interpreter that has pybullet installed.
        python: PathBuf,
    },
}

/// Makes simulator-backed plants for the dialogue, and writes each run's trajectory.
pub struct SimPlantFactory {
    kind: SimKind,
    config: PhysicalConfig,
    trajectory: Option<PathBuf>,
}

impl SimPlantFactory {
    /// A factory for `kind`, pacing runs at `speed` times real time (0 = as fast as possible)
    /// and writing the trajectory CSV to `trajectory` after every run.
    pub fn new(kind: SimKind, speed: f64, trajectory: Option<PathBuf>) -> SimPlantFactory {
        SimPlantFactory {
            kind,
            config: PhysicalConfig {
                speed,
                ..PhysicalConfig::default()
            },
            trajectory,
        }
    }
}

fn sim_err(e: impl std::fmt::Display) -> ExecError {
    ExecError::Sim(e.to_string())
}

impl PlantFactory for SimPlantFactory {
    fn make(&mut self, start: &str) -> Result<Box<dyn Plant + Send>, ExecError> {
        match &self.kind {
            SimKind::Builtin => Ok(Box::new(PhysicalPlant::builtin(start, self.config.clone())?)),
            SimKind::PyBullet { python } => {
                use crate::sim::{control::GncConfig, propulsion::Propulsion, robot::RobotModel, station::Station};
                let robot = RobotModel::default_astrobee().map_err(sim_err)?;
                let propulsion = Propulsion::default_astrobee().map_err(sim_err)?;
                let gnc = GncConfig::default_astrobee().map_err(sim_err)?;
                let station = Station::default_iss().map_err(sim_err)?;
                let mut cfg = pybullet::PyBulletConfig::astrobee().map_err(sim_err)?;
                cfg.python = python.clone();
                cfg.walls = pybullet::station_keepin_boxes(&station);
                let sim = pybullet::PyBulletSim::start(&cfg).map_err(sim_err)?;
                Ok(Box::new(PhysicalPlant::new(
                    sim,
                    station,
                    &robot,
                    propulsion,
                    &gnc,
                    start,
                    self.config.clone(),
                )?))
            }
        }
    }

    fn after_run(&mut self, plant: &dyn Plant) {
        if let (Some(path), Some(csv)) = (&self.trajectory, plant.trajectory_csv())
            && let Err(e) = std::fs::write(path, csv)
        {
            tracing::warn!("cannot write trajectory {}: {e}", path.display());
        }
    }
}
