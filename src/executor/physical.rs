//! A [`Plant`] that flies the robot in a physics simulator: at 62.5 Hz, NASA's controller gives
//! a body wrench, the QP allocates it to the 12 nozzles ([`PlenumAllocator`], whose limits come
//! from the plenum model), the FAM/plenum model turns the commanded thrusts into delivered ones,
//! and the simulator integrates them.
//!
//! Invariants: the robot never flies between modules that share no hatch ([`ExecError::NoPassage`]);
//! every tick it is inside the station's keep-in volume with its collision radius and touches
//! no wall in a simulator that models them ([`Simulator::contacts`]; otherwise
//! [`ExecError::Sim`]); every commanded thrust is within `0..=u_max` and the per-PMC limit.
//! The sensed region follows the 2.0 m rule of [`Station::sensed_module`].

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};

use super::{ExecError, Halt, Plant};
use crate::sim::BuiltinSim;
use crate::sim::RigidState;
use crate::sim::RobotModel;
use crate::sim::Simulator;
use crate::sim::Station;
use crate::sim::{AllocStatus, Allocation, PlenumAllocator, QpAllocator, QpConfig};
use crate::sim::{Controller, GncConfig, Reference, WaypointReference};
use crate::sim::{NOZZLES, Propulsion, ThrustLimits};

/// Options of a [`PhysicalPlant`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalConfig {
    /// Flight mode whose impeller speed and velocity/acceleration limits are used
    /// (default `nominal`, NASA's default).
    pub flight_mode: String,
    /// Pacing: 0 = as fast as possible (default); `s > 0` = `s` times real time (1 = real time).
    pub speed: f64,
    /// Pass commanded thrusts through NASA's FAM area step and plenum model before applying them
    /// (default true), and allocate with the plenum's limits ([`PlenumAllocator`]). Without it
    /// the simulator receives the commanded thrusts, allocated within the linear limits
    /// ([`QpAllocator`]).
    pub plenum_model: bool,
    /// Largest simulated time one `advance` may take before it fails \[s\] (default 900).
    pub max_advance_s: f64,
}

impl Default for PhysicalConfig {
    fn default() -> PhysicalConfig {
        PhysicalConfig {
            flight_mode: "nominal".into(),
            speed: 0.0,
            plenum_model: true,
            max_advance_s: 900.0,
        }
    }
}

/// One recorded control tick.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryRow {
    /// The state after the tick.
    pub state: RigidState,
    /// Thrusts the allocator commanded \[N\].
    pub commanded_n: [f64; NOZZLES],
    /// Thrusts applied to the simulator \[N\].
    pub applied_n: [f64; NOZZLES],
    /// The setpoint the controller tracked this tick (position, attitude and their rates).
    pub setpoint: Reference,
    /// Sensed region after the tick (last sensed region when between modules).
    pub region: String,
}

/// A change of the sensed region.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionChange {
    /// Simulated time \[s\].
    pub time_s: f64,
    /// The region sensed from then on.
    pub region: String,
}

/// Counters of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantStats {
    /// Control ticks flown.
    pub ticks: u64,
    /// Ticks where the QP could not produce the requested wrench.
    pub saturated_ticks: u64,
    /// Ticks where the QP solver failed (thrusters off that tick).
    pub failed_ticks: u64,
    /// Largest QP residual `|B u - w|` seen.
    pub max_residual: f64,
}

/// The physical plant over a simulator `S`.
pub struct PhysicalPlant<S: Simulator> {
    sim: S,
    station: Station,
    propulsion: Propulsion,
    controller: Controller,
    allocator: Allocator,
    reference: WaypointReference,
    limits: ThrustLimits,
    impeller_rad_s: f64,
    dt_s: f64,
    stop_vel_m_s: f64,
    stop_omega_rad_s: f64,
    settle_pos_m: f64,
    settle_att_rad: f64,
    goals: Vec<(String, Vector3<f64>)>,
    goal_attitudes: Vec<(String, UnitQuaternion<f64>)>,
    config: PhysicalConfig,
    location: String,
    trajectory: Vec<TrajectoryRow>,
    recorder: Option<Recorder>,
    /// Set by the operator's "stop" ([`Plant::watch_stop`]).
    stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    changes: Vec<RegionChange>,
    stats: PlantStats,
}

/// The plant's thrust allocation: within the plenum's limits when the plenum model is flown
/// (and the impeller turns), else within the linear ones.
enum Allocator {
    Linear(Box<QpAllocator>),
    Plenum(Box<PlenumAllocator>),
}

impl Allocator {
    fn allocate(&mut self, wrench: &nalgebra::Vector6<f64>) -> Allocation {
        match self {
            Allocator::Linear(a) => a.allocate(wrench),
            Allocator::Plenum(a) => a.allocate(wrench),
        }
    }
}

/// Where the trajectory CSV is streamed as the robot flies.
struct Recorder {
    name: String,
    out: Box<dyn Write + Send>,
}

impl Recorder {
    fn err(&self, e: std::io::Error) -> ExecError {
        ExecError::Record(format!("{}: {e}", self.name))
    }
}

fn sim_err(e: impl std::fmt::Display) -> ExecError {
    ExecError::Sim(e.to_string())
}

impl PhysicalPlant<BuiltinSim> {
    /// The built-in simulator with the shipped Astrobee and ISS models, at rest at the centroid
    /// of module `start` (id or synonym).
    pub fn builtin(start: &str, config: PhysicalConfig) -> Result<PhysicalPlant<BuiltinSim>, ExecError> {
        let robot = RobotModel::default_astrobee().map_err(sim_err)?;
        let propulsion = Propulsion::default_astrobee().map_err(sim_err)?;
        let gnc = GncConfig::default_astrobee().map_err(sim_err)?;
        let station = Station::default_iss().map_err(sim_err)?;
        let sim = BuiltinSim::new(&robot, &propulsion);
        PhysicalPlant::new(sim, station, &robot, propulsion, &gnc, start, config)
    }
}

impl<S: Simulator> PhysicalPlant<S> {
    /// A plant over `sim`, reset to rest at the centroid of module `start`.
    pub fn new(
        mut sim: S,
        station: Station,
        robot: &RobotModel,
        propulsion: Propulsion,
        gnc: &GncConfig,
        start: &str,
        config: PhysicalConfig,
    ) -> Result<PhysicalPlant<S>, ExecError> {
        let module = station
            .module(start)
            .ok_or_else(|| sim_err(format!("unknown start module {start:?}")))?;
        let location = module.id.clone();
        let centroid = module.centroid_iss;
        let mode = gnc
            .flight_mode(&config.flight_mode)
            .ok_or_else(|| sim_err(format!("unknown flight mode {:?}", config.flight_mode)))?
            .clone();
        let impeller_rad_s = propulsion
            .impeller_speed_rad_s(mode.speed_cmd)
            .ok_or_else(|| sim_err(format!("no impeller speed for command {}", mode.speed_cmd)))?;
        let limits = propulsion.limits(impeller_rad_s);
        let b = propulsion.wrench_matrix(&robot.com_body_m);
        let pmc_of: [usize; NOZZLES] = std::array::from_fn(|i| propulsion.nozzles[i].pmc);
        let cd: [f64; NOZZLES] = std::array::from_fn(|i| propulsion.nozzles[i].discharge_coeff);
        let allocator = if config.plenum_model && impeller_rad_s > 0.0 {
            Allocator::Plenum(Box::new(
                PlenumAllocator::new(&b, &propulsion, impeller_rad_s, QpConfig::default()).map_err(sim_err)?,
            ))
        } else {
            Allocator::Linear(Box::new(
                QpAllocator::new(&b, &limits, &pmc_of, &cd, QpConfig::default()).map_err(sim_err)?,
            ))
        };
        let start_state = RigidState::at_rest(centroid);
        sim.reset(&start_state).map_err(sim_err)?;
        Ok(PhysicalPlant {
            sim,
            controller: Controller::new(gnc, robot.mass_kg, robot.inertia_body_kg_m2),
            allocator,
            reference: WaypointReference::new(centroid, 0.0, mode.hard_limit_vel_m_s, mode.hard_limit_accel_m_s2)
                .with_turn_limits(mode.hard_limit_omega_rad_s, mode.hard_limit_alpha_rad_s2),
            limits,
            impeller_rad_s,
            dt_s: gnc.dt_s(),
            stop_vel_m_s: gnc.stopping_vel_thresh_m_s,
            stop_omega_rad_s: gnc.stopping_omega_thresh_rad_s,
            settle_pos_m: mode.tolerance_pos_m,
            settle_att_rad: mode.tolerance_att_rad,
            goals: Vec::new(),
            goal_attitudes: Vec::new(),
            config,
            changes: vec![RegionChange {
                time_s: 0.0,
                region: location.clone(),
            }],
            location,
            station,
            propulsion,
            trajectory: Vec::new(),
            recorder: None,
            stop: None,
            stats: PlantStats::default(),
        })
    }

    /// The station flown in.
    pub fn station(&self) -> &Station {
        &self.station
    }

    /// Current simulator state.
    pub fn state(&self) -> RigidState {
        self.sim.state()
    }

    /// Thrust limits in force (impeller speed of the flight mode).
    pub fn limits(&self) -> &ThrustLimits {
        &self.limits
    }

    /// Recorded ticks.
    pub fn trajectory(&self) -> &[TrajectoryRow] {
        &self.trajectory
    }

    /// Changes of the sensed region, starting with the initial region at time 0.
    pub fn region_changes(&self) -> &[RegionChange] {
        &self.changes
    }

    /// Run counters.
    pub fn stats(&self) -> &PlantStats {
        &self.stats
    }

    /// One control tick: controller, allocation, plenum model, simulator step, checks.
    fn tick(&mut self) -> Result<RigidState, ExecError> {
        let started = std::time::Instant::now();
        let state = self.sim.state();
        let setpoint = self.reference.sample(state.time_s);
        let wrench = self.controller.step(&state, &setpoint);
        let alloc = self.allocator.allocate(&wrench);
        match alloc.status {
            AllocStatus::Exact => {}
            AllocStatus::Saturated => self.stats.saturated_ticks += 1,
            AllocStatus::SolverFailed => self.stats.failed_ticks += 1,
        }
        self.stats.max_residual = self.stats.max_residual.max(alloc.residual);
        let applied = if self.config.plenum_model {
            self.propulsion
                .delivered_thrusts_n(&alloc.thrusts_n, self.impeller_rad_s)
        } else {
            alloc.thrusts_n
        };
        let next = self.sim.step(&applied, self.dt_s).map_err(sim_err)?;
        self.stats.ticks += 1;
        let contacts = self.sim.contacts();
        if contacts > 0 {
            return Err(ExecError::Sim(format!(
                "touched the station at t = {:.3} s ({contacts} contact points), position {:?}",
                next.time_s,
                next.position_iss.as_slice()
            )));
        }
        if !self
            .station
            .is_free(&next.position_iss, self.station.robot_collision_radius_m)
        {
            return Err(ExecError::Sim(format!(
                "left the keep-in volume at t = {:.3} s, position {:?}",
                next.time_s,
                next.position_iss.as_slice()
            )));
        }
        if let Some(m) = self.station.sensed_module(&next.position_iss)
            && m.id != self.location
        {
            self.location = m.id.clone();
            self.changes.push(RegionChange {
                time_s: next.time_s,
                region: self.location.clone(),
            });
        }
        let row = TrajectoryRow {
            state: next,
            commanded_n: alloc.thrusts_n,
            applied_n: applied,
            setpoint,
            region: self.location.clone(),
        };
        if let Some(r) = &mut self.recorder {
            let mut line = String::new();
            csv_row(&mut line, &row);
            if let Err(e) = r.out.write_all(line.as_bytes()) {
                return Err(r.err(e));
            }
        }
        self.trajectory.push(row);
        if self.trajectory.len().is_multiple_of(64) {
            self.reference.prune(next.time_s);
        }
        if self.config.speed > 0.0 {
            let budget = std::time::Duration::from_secs_f64(self.dt_s / self.config.speed);
            if let Some(rest) = budget.checked_sub(started.elapsed()) {
                std::thread::sleep(rest);
            }
        }
        Ok(next)
    }

    /// With `goal_iss` as the goal point of module `region` (id or synonym) instead of its
    /// centroid: where a move that ends there comes to rest. An unknown module or a point
    /// outside the module's keep-in volume (for the robot's collision radius) is an error.
    pub fn with_goal(mut self, region: &str, goal_iss: Vector3<f64>) -> Result<PhysicalPlant<S>, ExecError> {
        let r = self.station.robot_collision_radius_m;
        let m = self
            .station
            .module(region)
            .ok_or_else(|| sim_err(format!("goal for unknown module {region:?}")))?;
        let inside = m.keepin_boxes.iter().any(|b| b.contains(&goal_iss)) && self.station.is_free(&goal_iss, r);
        if !inside || self.station.sensed_module(&goal_iss).map(|s| &s.id) != Some(&m.id) {
            return Err(sim_err(format!(
                "goal {:?} of {} is not free space sensed in that module",
                goal_iss.as_slice(),
                m.id
            )));
        }
        set_for(&mut self.goals, m.id.clone(), goal_iss);
        Ok(self)
    }

    /// The goal point of a module: the one given by [`Self::with_goal`], else its centroid.
    pub fn goal_of(&self, region: &str) -> Option<Vector3<f64>> {
        let m = self.station.module(region)?;
        Some(get_for(&self.goals, &m.id).unwrap_or(m.centroid_iss))
    }

    /// With `attitude_iss_from_body` (body to ISS) as the goal attitude of module `region` (id
    /// or synonym) instead of the ISS frame's axes: what a move that ends there turns to
    /// before it comes to rest ([`Self::goal_attitude_of`]). An unknown module is an error.
    pub fn with_goal_attitude(
        mut self,
        region: &str,
        attitude_iss_from_body: UnitQuaternion<f64>,
    ) -> Result<PhysicalPlant<S>, ExecError> {
        let id = self
            .station
            .module(region)
            .ok_or_else(|| sim_err(format!("goal attitude for unknown module {region:?}")))?
            .id
            .clone();
        set_for(&mut self.goal_attitudes, id, attitude_iss_from_body);
        Ok(self)
    }

    /// The goal attitude of a module (body to ISS): the one given by
    /// [`Self::with_goal_attitude`], else aligned with the ISS frame (identity). A move that
    /// ends in the module turns to it with a reference within the flight mode's angular-rate and
    /// angular-acceleration limits, timed to end with the last leg where that leg is long
    /// enough; moves that fly on (toward another module) turn back to the ISS frame's axes.
    pub fn goal_attitude_of(&self, region: &str) -> Option<UnitQuaternion<f64>> {
        let m = self.station.module(region)?;
        Some(get_for(&self.goal_attitudes, &m.id).unwrap_or_else(UnitQuaternion::identity))
    }

    /// Turns the setpoint to `attitude` so that the turn ends when the last leg does (or at
    /// once from `now_s`, when the turn takes longer than what is left of the legs), after any
    /// turn already under way.
    fn turn_on_arrival(&mut self, attitude: UnitQuaternion<f64>, now_s: f64) {
        let start = self.reference.end_s() - self.reference.turn_duration_s(&attitude);
        self.reference.turn_to(attitude, start.max(now_s));
    }

    /// Arrived: the setpoint is at rest (every leg and turn ended), the robot within the
    /// flight mode's position and attitude tolerance of the goal point and attitude, and
    /// slower than the stopping thresholds.
    fn settled_at(&self, s: &RigidState, goal: &Vector3<f64>, attitude: &UnitQuaternion<f64>) -> bool {
        s.time_s >= self.reference.rest_s()
            && (s.position_iss - goal).norm() <= self.settle_pos_m
            && s.attitude_iss_from_body.angle_to(attitude) <= self.settle_att_rad
            && s.velocity_iss.norm() < self.stop_vel_m_s
            && s.omega_body.norm() < self.stop_omega_rad_s
    }

    /// Sends the setpoint along `points` from where the reference ends now. A leg in progress
    /// is redirected without stopping to the farthest point it can reach in a straight line;
    /// after that, consecutive points are joined into one straight leg while every point in
    /// between lies within the flight mode's position tolerance of it. A redirect or a joined
    /// leg must be free space for the robot's collision radius; a redirect must also turn the
    /// setpoint's velocity by less than the stopping speed threshold. The robot stops (at rest)
    /// only where two legs meet at a corner.
    fn fly_path(&mut self, points: &[Vector3<f64>], now_s: f64) {
        let radius = self.station.robot_collision_radius_m;
        let tol = self.settle_pos_m;
        let near = |q: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>| distance_to_segment(q, a, b) <= tol;
        let mut i = 0;
        if self.reference.in_progress(now_s) {
            let sp = self.reference.sample(now_s);
            let heading = sp.velocity_iss.try_normalize(1e-12);
            let mut ahead: Vec<Vector3<f64>> = self
                .reference
                .passed_iss()
                .iter()
                .copied()
                .filter(|q| heading.is_none_or(|h| (q - sp.position_iss).dot(&h) > 0.0))
                .collect();
            ahead.push(self.reference.end_iss());
            for j in (0..points.len()).rev() {
                let to = points[j];
                let Some(dir) = (to - sp.position_iss).try_normalize(1e-9) else {
                    continue;
                };
                let turn = (sp.velocity_iss - dir * sp.velocity_iss.norm()).norm();
                let skipped: Vec<Vector3<f64>> = ahead.iter().chain(&points[..j]).copied().collect();
                if turn < self.stop_vel_m_s
                    && skipped.iter().all(|q| near(q, &sp.position_iss, &to))
                    && self.station.segment_free(&sp.position_iss, &to, radius)
                    && self.reference.redirect(to, now_s, &skipped)
                {
                    i = j + 1;
                    break;
                }
            }
        }
        while i < points.len() {
            let a = self.reference.end_iss();
            let j = (i..points.len())
                .rev()
                .find(|&k| {
                    points[i..k].iter().all(|q| near(q, &a, &points[k]))
                        && self.station.segment_free(&a, &points[k], radius)
                })
                .unwrap_or(i);
            self.reference.push_past(points[j], now_s, &points[i..j]);
            i = j + 1;
        }
    }

    /// Flies to the goal point of the current region, turns to its goal attitude, and waits
    /// until the robot has settled there; returns early with the new region when the sensed
    /// region changes on the way (only when `may_leave`; otherwise that is an error).
    fn settle_in_place(&mut self, may_leave: bool) -> Result<String, ExecError> {
        let here = self.location.clone();
        let (goal, attitude) = self
            .goal_of(&here)
            .zip(self.goal_attitude_of(&here))
            .ok_or_else(|| sim_err(format!("no goal point for {here}")))?;
        let now = self.sim.state().time_s;
        let deadline = now + self.config.max_advance_s;
        if (self.reference.end_iss() - goal).norm() > 1e-9 {
            self.fly_path(&[goal], now);
        }
        self.turn_on_arrival(attitude, now);
        loop {
            let s = self.tick()?;
            self.stop_if_told()?;
            if self.location != here {
                if may_leave {
                    return Ok(self.location.clone());
                }
                return Err(sim_err(format!(
                    "left {here} for {} while settling at t = {:.3} s",
                    self.location, s.time_s
                )));
            }
            if self.settled_at(&s, &goal, &attitude) {
                return Ok(here);
            }
            if s.time_s > deadline {
                return Err(sim_err(format!(
                    "did not settle in {here} within {} s",
                    self.config.max_advance_s
                )));
            }
        }
    }

    /// The trajectory as CSV: time, position (ISS), quaternion (x y z w, body to ISS),
    /// velocity (ISS), body rate, the 12 applied thrusts and the sensed region.
    pub fn csv(&self) -> String {
        let mut out = csv_header();
        for r in &self.trajectory {
            csv_row(&mut out, r);
        }
        out
    }

    /// Streams the trajectory to `out` as the robot flies ([`Self::csv`]'s format: the header
    /// now, each tick's row as it is flown, flushed when a move, settle or hold ends); `name`
    /// (e.g. the file's path) names it in errors. A write error stops the flight with
    /// [`ExecError::Record`].
    pub fn with_recorder(mut self, name: &str, out: Box<dyn Write + Send>) -> Result<PhysicalPlant<S>, ExecError> {
        let mut r = Recorder {
            name: name.to_string(),
            out,
        };
        if let Err(e) = r.out.write_all(self.csv().as_bytes()).and_then(|_| r.out.flush()) {
            return Err(r.err(e));
        }
        self.recorder = Some(r);
        Ok(self)
    }

    /// Flushes the recorder, if any.
    fn flush(&mut self) -> Result<(), ExecError> {
        match &mut self.recorder {
            Some(r) => r.out.flush().map_err(|e| r.err(e)),
            None => Ok(()),
        }
    }

    /// Writes [`Self::csv`] to `path`.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.csv())
    }
}

impl<S: Simulator> Plant for PhysicalPlant<S> {
    fn location(&self) -> String {
        self.location.clone()
    }

    fn trajectory_csv(&self) -> Option<String> {
        Some(self.csv())
    }

    /// Unknown target names count as unreachable ([`ExecError::NoPassage`]).
    fn advance(&mut self, target: &str) -> Result<String, ExecError> {
        self.advance_then(target, None)
    }

    /// Flies hatch to hatch ([`Station::passage`]): into `target` through the hatch joining it
    /// to the current region, then on toward the hatch to `then`, or to `target`'s goal point.
    /// Returns when the sensed region changes (the paper's 2.0 m rule); the setpoint flies on.
    /// Staying where the robot is settles at the goal point, unless the robot will move on
    /// (`then` given): then it returns at once and the flight goes on.
    fn advance_then(&mut self, target: &str, then: Option<&str>) -> Result<String, ExecError> {
        let result = self.fly_move(target, then);
        self.flush()?;
        result
    }

    fn settle(&mut self) -> Result<(), ExecError> {
        let result = self.settle_in_place(false).map(|_| ());
        self.flush()?;
        result
    }

    /// Brakes the setpoint at the flight mode's acceleration limit, and a turn under way at
    /// its angular-acceleration limit ([`WaypointReference::brake`]), and flies until it is at
    /// rest and the robot is slower than the stopping thresholds.
    fn hold(&mut self) -> Result<Halt, ExecError> {
        let result = self.brake_to_rest();
        self.flush()?;
        result
    }

    fn watch_stop(&mut self, stop: std::sync::Arc<std::sync::atomic::AtomicBool>) {
        self.stop = Some(stop);
    }
}

impl<S: Simulator> PhysicalPlant<S> {
    /// [`Plant::advance_then`] without the final flush.
    fn fly_move(&mut self, target: &str, then: Option<&str>) -> Result<String, ExecError> {
        let from = self.location.clone();
        let no_passage = || ExecError::NoPassage {
            from: from.clone(),
            to: target.to_string(),
        };
        let goal = self.station.module(target).ok_or_else(no_passage)?.id.clone();
        if goal == from {
            if then.is_some() {
                // A step of staying before moving on: keep flying, nothing to settle.
                return Ok(from);
            }
            return self.settle_in_place(true);
        }
        let goal_iss = self.goal_of(&goal).ok_or_else(no_passage)?;
        let radius = self.station.robot_collision_radius_m;
        let mut points = self
            .station
            .passage(&from, &goal, then, goal_iss, radius)
            .ok_or_else(no_passage)?;
        let now = self.sim.state().time_s;
        let deadline = now + self.config.max_advance_s;
        let start = if self.reference.in_progress(now) {
            self.reference.sample(now).position_iss
        } else {
            self.reference.end_iss()
        };
        if !self.station.segment_free(&start, &points[0], radius)
            && let Some(home) = self.goal_of(&from)
        {
            points.insert(0, home);
        }
        self.fly_path(&points, now);
        match then {
            None => {
                let attitude = self.goal_attitude_of(&goal).ok_or_else(no_passage)?;
                self.turn_on_arrival(attitude, now);
            }
            // Flying on: the ISS frame's axes, as between modules.
            Some(_) => {
                self.reference.turn_to(UnitQuaternion::identity(), now);
            }
        }
        loop {
            let s = self.tick()?;
            self.stop_if_told()?;
            if self.location != from {
                return Ok(self.location.clone());
            }
            if s.time_s > deadline {
                return Err(sim_err(format!(
                    "did not reach {goal} within {} s",
                    self.config.max_advance_s
                )));
            }
        }
    }

    /// After a tick of a move or a settle: when the operator has said "stop", brakes to rest
    /// and fails the move with [`ExecError::Stopped`].
    fn stop_if_told(&mut self) -> Result<(), ExecError> {
        if self
            .stop
            .as_ref()
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
        {
            self.brake_to_rest()?;
            return Err(ExecError::Stopped);
        }
        Ok(())
    }

    /// [`Plant::hold`] without the final flush.
    fn brake_to_rest(&mut self) -> Result<Halt, ExecError> {
        let s0 = self.sim.state();
        self.reference.brake(s0.time_s);
        let deadline = s0.time_s + self.config.max_advance_s;
        loop {
            let s = self.tick()?;
            if s.time_s >= self.reference.rest_s()
                && s.velocity_iss.norm() < self.stop_vel_m_s
                && s.omega_body.norm() < self.stop_omega_rad_s
            {
                return Ok(Halt {
                    duration_s: s.time_s - s0.time_s,
                    distance_m: (s.position_iss - s0.position_iss).norm(),
                });
            }
            if s.time_s > deadline {
                return Err(sim_err(format!("did not stop within {} s", self.config.max_advance_s)));
            }
        }
    }
}

/// The header line of [`PhysicalPlant::csv`].
pub fn csv_header() -> String {
    let mut out = String::from(
        "time_s,x_iss_m,y_iss_m,z_iss_m,qx,qy,qz,qw,vx_iss_m_s,vy_iss_m_s,vz_iss_m_s,wx_body_rad_s,wy_body_rad_s,wz_body_rad_s",
    );
    for i in 1..=NOZZLES {
        let _ = write!(out, ",u{i}_n");
    }
    out.push_str(",region\n");
    out
}

fn csv_row(out: &mut String, r: &TrajectoryRow) {
    let s = &r.state;
    let q: &UnitQuaternion<f64> = &s.attitude_iss_from_body;
    let _ = write!(
        out,
        "{:.3},{:.6},{:.6},{:.6},{:.8},{:.8},{:.8},{:.8},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
        s.time_s,
        s.position_iss.x,
        s.position_iss.y,
        s.position_iss.z,
        q.i,
        q.j,
        q.k,
        q.w,
        s.velocity_iss.x,
        s.velocity_iss.y,
        s.velocity_iss.z,
        s.omega_body.x,
        s.omega_body.y,
        s.omega_body.z
    );
    for u in &r.applied_n {
        let _ = write!(out, ",{u:.6}");
    }
    let _ = writeln!(out, ",{}", r.region);
}

/// Distance from `q` to the segment `a`-`b` \[m\].
fn distance_to_segment(q: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((q - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q - (a + ab * t)).norm()
}

/// Sets module `id`'s entry of a per-module list (goal points, goal attitudes).
fn set_for<T>(list: &mut Vec<(String, T)>, id: String, value: T) {
    list.retain(|(g, _)| *g != id);
    list.push((id, value));
}

/// Module `id`'s entry of a per-module list, if it has one.
fn get_for<T: Copy>(list: &[(String, T)], id: &str) -> Option<T> {
    list.iter().find(|(g, _)| g == id).map(|(_, v)| *v)
}
