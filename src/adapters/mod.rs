//! Simulator adapters: the out-of-process PyBullet bridge (an implementation of
//! [`crate::sim::Simulator`]) and the factory that makes the dialogue's simulator
//! plants ([`SimPlantFactory`], an [`crate::executor::PlantFactory`]).

mod pybullet;

pub use pybullet::{
    BRIDGE_SOURCE, BridgeInfo, NozzleGeometry, PROTOCOL_VERSION, PYTHON_ENV, PyBulletConfig, PyBulletSim,
    python_from_env, read_state, station_keepin_boxes,
};

use crate::executor::{ExecError, Plant, PlantFactory};
use crate::executor::{PhysicalConfig, PhysicalPlant};
use crate::sim::Simulator;
use crate::world::World;
use nalgebra::{Quaternion, UnitQuaternion};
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

/// Makes simulator-backed plants for the dialogue; streams each plant's trajectory CSV to a
/// file as it flies and draws it (SVG) after every run.
pub struct SimPlantFactory {
    kind: SimKind,
    config: PhysicalConfig,
    trajectory: Option<PathBuf>,
    plot: Option<PathBuf>,
}

impl SimPlantFactory {
    /// A factory for `kind`, pacing runs at `speed` times real time (0 = as fast as possible)
    /// and streaming the trajectory CSV to `trajectory` (created, or truncated, for each new
    /// plant; a plant lives from its first command until one fails).
    pub fn new(kind: SimKind, speed: f64, trajectory: Option<PathBuf>) -> SimPlantFactory {
        SimPlantFactory {
            kind,
            config: PhysicalConfig {
                speed,
                ..PhysicalConfig::default()
            },
            trajectory,
            plot: None,
        }
    }

    /// Also draws the plant's whole trajectory ([`crate::sim::plot_svg`]) to `path`
    /// after every run.
    pub fn with_plot(mut self, path: PathBuf) -> SimPlantFactory {
        self.plot = Some(path);
        self
    }

    /// Gives the plant the world's goal points and attitudes and its recorder.
    fn prepare<S: Simulator>(&self, mut plant: PhysicalPlant<S>, world: &World) -> Result<PhysicalPlant<S>, ExecError> {
        for r in world.regions() {
            let in_region = |e: ExecError| match e {
                ExecError::Sim(why) => ExecError::Sim(format!("world region {}: {why}", r.id)),
                other => other,
            };
            if let Some(goal) = r.goal_iss {
                plant = plant.with_goal(&r.id, goal.into()).map_err(in_region)?;
            }
            if let Some([x, y, z, w]) = r.goal_attitude {
                // The world file's [x, y, z, w] is a unit quaternion (checked when it was read).
                let q = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
                plant = plant.with_goal_attitude(&r.id, q).map_err(in_region)?;
            }
        }
        let Some(path) = &self.trajectory else {
            return Ok(plant);
        };
        let file = std::fs::File::create(path).map_err(|e| ExecError::Record(format!("{}: {e}", path.display())))?;
        plant.with_recorder(&path.display().to_string(), Box::new(std::io::BufWriter::new(file)))
    }
}

fn sim_err(e: impl std::fmt::Display) -> ExecError {
    ExecError::Sim(e.to_string())
}

impl PlantFactory for SimPlantFactory {
    fn make(&mut self, start: &str, world: &World) -> Result<Box<dyn Plant + Send>, ExecError> {
        match &self.kind {
            SimKind::Builtin => Ok(Box::new(
                self.prepare(PhysicalPlant::builtin(start, self.config.clone())?, world)?,
            )),
            SimKind::PyBullet { python } => {
                use crate::sim::{GncConfig, Propulsion, RobotModel, Station};
                let robot = RobotModel::default_astrobee().map_err(sim_err)?;
                let propulsion = Propulsion::default_astrobee().map_err(sim_err)?;
                let gnc = GncConfig::default_astrobee().map_err(sim_err)?;
                let station = Station::default_iss().map_err(sim_err)?;
                let mut cfg = pybullet::PyBulletConfig::astrobee().map_err(sim_err)?;
                cfg.python = python.clone();
                cfg.walls = pybullet::station_keepin_boxes(&station);
                let sim = pybullet::PyBulletSim::start(&cfg).map_err(sim_err)?;
                let plant = PhysicalPlant::new(sim, station, &robot, propulsion, &gnc, start, self.config.clone())?;
                Ok(Box::new(self.prepare(plant, world)?))
            }
        }
    }

    fn after_run(&mut self, plant: &dyn Plant) -> Result<(), ExecError> {
        let (Some(path), Some(csv)) = (&self.plot, plant.trajectory_csv()) else {
            return Ok(());
        };
        let fail = |e: &dyn std::fmt::Display| ExecError::Record(format!("plot {}: {e}", path.display()));
        let station = crate::sim::Station::default_iss().map_err(|e| fail(&e))?;
        let svg = crate::sim::plot_svg(&station, &csv).map_err(|e| fail(&e))?;
        std::fs::write(path, svg).map_err(|e| fail(&e))
    }
}
