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
    /// The trajectory could not be written (the file named, and why).
    #[error("cannot write the trajectory {0}")]
    Record(String),
    /// The operator said "stop": the robot was brought to rest where it was
    /// ([`Plant::watch_stop`]).
    #[error("stopped by the operator")]
    Stopped,
}

/// How a plant came to a stop when told to hold ([`Plant::hold`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Halt {
    /// Time from the hold command until linear and angular speed were below the stopping
    /// thresholds \[s\].
    pub duration_s: f64,
    /// Distance flown in that time \[m\].
    pub distance_m: f64,
}

/// What the controller drives. Region names are world-model region ids (e.g. `kibo`).
pub trait Plant {
    /// The region whose `in_<region>` sensor is true now.
    fn location(&self) -> String;
    /// Carries out the output `go_<target>` until the sensed location changes, and returns the
    /// new location. With `target == location()` the robot settles at the region's goal point
    /// and the location is returned unchanged.
    fn advance(&mut self, target: &str) -> Result<String, ExecError>;
    /// Like [`Plant::advance`], knowing that once the robot is in `target` the controller will
    /// send it on to `then` (`None`: the plan may end there). A plant that flies can pass
    /// through `target` toward the hatch to `then` instead of turning at `target`'s goal point.
    /// The default ignores `then`.
    fn advance_then(&mut self, target: &str, then: Option<&str>) -> Result<String, ExecError> {
        let _ = then;
        self.advance(target)
    }
    /// Completes the last move: the robot comes to rest at its region's goal point (within the
    /// flight mode's position and attitude tolerance, below the stopping speeds). The default
    /// does nothing (a plant whose moves complete at once).
    fn settle(&mut self) -> Result<(), ExecError> {
        Ok(())
    }
    /// Brings the robot to rest where it is: velocity to zero under the plant's controller and
    /// limits, then holding that position. The default stops at once (a plant that does not
    /// move between calls).
    fn hold(&mut self) -> Result<Halt, ExecError> {
        Ok(Halt::default())
    }
    /// From now on, when `stop` is set the plant brings the robot to rest where it is
    /// ([`Plant::hold`]) within one control tick and the move fails with
    /// [`ExecError::Stopped`]. The default ignores it (a plant whose moves complete at once).
    fn watch_stop(&mut self, stop: std::sync::Arc<std::sync::atomic::AtomicBool>) {
        let _ = stop;
    }
    /// The recorded trajectory as CSV, for plants that record one.
    fn trajectory_csv(&self) -> Option<String> {
        None
    }
}

/// Makes the plant commands are executed on (a simulator, e.g. `adapters::SimPlantFactory`):
/// the dialogue asks for one at its first flight and keeps it.
pub trait PlantFactory: Send {
    /// A fresh plant with the robot in region `start` of `world` (e.g. for its regions'
    /// goal points).
    fn make(&mut self, start: &str, world: &World) -> Result<Box<dyn Plant + Send>, ExecError>;
    /// Called after each command's run with the plant, e.g. to draw its trajectory. An error
    /// is reported to the person as a `failure` reply; the dialogue goes on.
    fn after_run(&mut self, _plant: &dyn Plant) -> Result<(), ExecError> {
        Ok(())
    }
}

mod physical;

pub use physical::{PhysicalConfig, PhysicalPlant, PlantStats, RegionChange, TrajectoryRow, csv_header};

use crate::gr1::Strategy;
use crate::spec::Expr;
use crate::world::{Kripke, World};

/// The abstract plant of the paper's figures: the world model itself, where every permitted
/// move completes at once.
pub struct AbstractPlant {
    location: String,
    kripke: Kripke,
}

impl AbstractPlant {
    /// The robot in region `start` of a world whose permitted moves are `kripke`.
    pub fn new(start: &str, kripke: Kripke) -> AbstractPlant {
        AbstractPlant {
            location: start.to_string(),
            kripke,
        }
    }
}

impl Plant for AbstractPlant {
    fn location(&self) -> String {
        self.location.clone()
    }

    fn advance(&mut self, target: &str) -> Result<String, ExecError> {
        if target != self.location && !self.kripke.permits(&self.location, target) {
            return Err(ExecError::NoPassage {
                from: self.location.clone(),
                to: target.to_string(),
            });
        }
        self.location = target.to_string();
        Ok(self.location.clone())
    }
}

/// A state change of the running controller: the true input and output propositions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Event {
    /// True inputs, e.g. `["in_harmony"]`.
    pub inputs: Vec<String>,
    /// True outputs, e.g. `["go_kibo"]`.
    pub outputs: Vec<String>,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let all: Vec<&str> = self.inputs.iter().chain(&self.outputs).map(String::as_str).collect();
        f.write_str(&all.join(" "))
    }
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The plant failed to carry out a move.
    #[error(transparent)]
    Exec(#[from] ExecError),
    /// The strategy has no initial state for where the robot is.
    #[error("the controller has no initial state for region {0}")]
    NoInitial(String),
    /// The plant reported a location the controller did not expect.
    #[error("the controller has no move for the robot sensed in {0}")]
    Unexpected(String),
    /// The goals were not all reached within the step limit.
    #[error("the goal was not reached within {0} steps")]
    Steps(usize),
}

/// Most controller steps one run may take.
pub const MAX_STEPS: usize = 1000;

/// Runs `strategy` on `plant` until every goal in `goals` (formulas over current
/// propositions) has held at least once, calling `on_event` at the start and whenever the true
/// propositions change; then the plant settles ([`Plant::settle`]), so the run ends with the
/// robot at rest at its region's goal point. Moves are read from the `go_<region>` outputs; the
/// sensed region from the plant sets the `in_<region>` inputs. Each move tells the plant where
/// the controller will send the robot next ([`Plant::advance_then`]), read from the strategy's
/// successor for the move's target.
pub fn run(
    strategy: &Strategy,
    plant: &mut dyn Plant,
    goals: &[Expr],
    on_event: &mut dyn FnMut(&Event),
) -> Result<(), RunError> {
    drive(strategy, plant, goals, on_event, &mut |_, _| false).map(|_| ())
}

/// Most laps one patrol ([`patrol`]) flies before it ends by itself.
pub const MAX_LAPS: usize = 1000;

/// Runs `strategy` on `plant` lap after lap, as [`run`] runs it to its goals once: a lap ends
/// each time every goal in `goals` has held at least once since the last lap ended (the first
/// lap: since the start). After each lap `on_lap(lap, location)` says whether to go on (laps
/// are numbered from 1). The patrol ends, with the robot settled, when `on_lap` says no or
/// after [`MAX_LAPS`] laps, and returns the number of laps flown; a plant watching a stop
/// flag ([`Plant::watch_stop`]) ends it with [`ExecError::Stopped`] in the middle of a lap.
pub fn patrol(
    strategy: &Strategy,
    plant: &mut dyn Plant,
    goals: &[Expr],
    on_event: &mut dyn FnMut(&Event),
    on_lap: &mut dyn FnMut(usize, &str) -> bool,
) -> Result<usize, RunError> {
    drive(strategy, plant, goals, on_event, &mut |lap, at| {
        lap < MAX_LAPS && on_lap(lap, at)
    })
}

/// [`run`] and [`patrol`]: after each lap, `more(lap, location)` says whether to start
/// another. Returns the number of laps.
fn drive(
    strategy: &Strategy,
    plant: &mut dyn Plant,
    goals: &[Expr],
    on_event: &mut dyn FnMut(&Event),
    more: &mut dyn FnMut(usize, &str) -> bool,
) -> Result<usize, RunError> {
    let idx: std::collections::HashMap<String, usize> = strategy
        .variables
        .iter()
        .enumerate()
        .map(|(k, n)| (n.clone(), k))
        .collect();
    let input_of = |node: usize| -> Option<String> {
        let st = &strategy.nodes[node].state;
        strategy.variables[..strategy.n_inputs]
            .iter()
            .zip(st)
            .find(|(n, v)| **v && n.starts_with("in_"))
            .map(|(n, _)| n.trim_start_matches("in_").to_string())
    };
    let event = |node: usize| -> Event {
        let names = strategy.true_names(node);
        let (i, o): (Vec<&str>, Vec<&str>) = names.into_iter().partition(|n| idx[*n] < strategy.n_inputs);
        Event {
            inputs: i.into_iter().map(str::to_string).collect(),
            outputs: o
                .into_iter()
                .filter(|n| n.starts_with("go_"))
                .map(str::to_string)
                .collect(),
        }
    };
    let start = plant.location();
    let mut node = (0..strategy.initial)
        .find(|&k| input_of(k).as_deref() == Some(start.as_str()))
        .ok_or_else(|| RunError::NoInitial(start.clone()))?;
    let mut reached = vec![false; goals.len()];
    let check = |node: usize, reached: &mut Vec<bool>| {
        let st = &strategy.nodes[node].state;
        for (g, r) in goals.iter().zip(reached.iter_mut()) {
            *r |= crate::gr1::explicit::eval(g, &idx, st, st);
        }
        reached.iter().all(|r| *r)
    };
    let mut last = event(node);
    on_event(&last);
    let mut laps = 0;
    // Moves since the last lap ended. After a lap, the region it ended in counts for the next
    // lap only once the robot has left it (not while it settles there); a first lap without
    // a move is a goal that holds by staying put, and ends the run as a goal that ends.
    let mut moves = 0;
    let mut steps = 0;
    loop {
        if (laps == 0 || moves > 0) && check(node, &mut reached) {
            laps += 1;
            if moves == 0 || !more(laps, &plant.location()) {
                plant.settle()?;
                return Ok(laps);
            }
            reached.fill(false);
            (moves, steps) = (0, 0);
        }
        if steps == MAX_STEPS {
            return Err(RunError::Steps(MAX_STEPS));
        }
        steps += 1;
        let ev = event(node);
        let target = ev
            .outputs
            .first()
            .map(|o| o.trim_start_matches("go_").to_string())
            .unwrap_or_else(|| plant.location());
        // Where the controller sends the robot once it is in `target` (if the run goes on):
        // the first other region its outputs name while the robot stays there.
        let then = {
            let mut at = node;
            let mut r = reached.clone();
            let mut next = None;
            for _ in 0..strategy.nodes.len() {
                let Some(s) = strategy.nodes[at]
                    .succ
                    .iter()
                    .copied()
                    .find(|&s| input_of(s).as_deref() == Some(target.as_str()))
                else {
                    break;
                };
                if check(s, &mut r) {
                    break;
                }
                match event(s).outputs.first().map(|o| o.trim_start_matches("go_")) {
                    Some(t) if t != target => {
                        next = Some(t.to_string());
                        break;
                    }
                    _ => at = s,
                }
            }
            next
        };
        let was = plant.location();
        let now = plant.advance_then(&target, then.as_deref())?;
        if now != was {
            moves += 1;
        }
        node = strategy.nodes[node]
            .succ
            .iter()
            .copied()
            .find(|&s| input_of(s).as_deref() == Some(now.as_str()))
            .ok_or_else(|| RunError::Unexpected(now.clone()))?;
        let ev = event(node);
        if ev != last {
            on_event(&ev);
            last = ev;
        }
    }
}
