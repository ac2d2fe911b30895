//! A [`Plant`] that flies the robot in a physics simulator: at 62.5 Hz, NASA's controller gives
//! a body wrench, the QP allocates it to the 12 nozzles, the FAM/plenum model turns the
//! commanded thrusts into delivered ones, and the simulator integrates them.
//!
//! Invariants: the robot never flies between modules that share no hatch ([`ExecError::NoPassage`]);
//! every tick it is inside the station's keep-in volume with its collision radius (otherwise
//! [`ExecError::Sim`]); every commanded thrust is within `0..=u_max` and the per-PMC limit.
//! The sensed region follows the 2.0 m rule of [`Station::sensed_module`].

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};

use super::{ExecError, Plant};
use crate::adapters::builtin::BuiltinSim;
use crate::adapters::{NOZZLES, Simulator};
use crate::sim::RigidState;
use crate::sim::allocation::{AllocStatus, QpAllocator, QpConfig};
use crate::sim::control::{Controller, GncConfig, WaypointReference};
use crate::sim::propulsion::{Propulsion, ThrustLimits};
use crate::sim::robot::RobotModel;
use crate::sim::station::Station;

/// Options of a [`PhysicalPlant`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalConfig {
    /// Flight mode whose impeller speed and velocity/acceleration limits are used
    /// (default `nominal`, NASA's default).
    pub flight_mode: String,
    /// Pacing: 0 = as fast as possible (default); `s > 0` = `s` times real time (1 = real time).
    pub speed: f64,
    /// Pass commanded thrusts through NASA's FAM area step and plenum model before applying them
    /// (default true). Without it the simulator receives the commanded thrusts.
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
    allocator: QpAllocator,
    reference: WaypointReference,
    limits: ThrustLimits,
    impeller_rad_s: f64,
    dt_s: f64,
    stop_vel_m_s: f64,
    stop_omega_rad_s: f64,
    settle_pos_m: f64,
    config: PhysicalConfig,
    location: String,
    trajectory: Vec<TrajectoryRow>,
    changes: Vec<RegionChange>,
    stats: PlantStats,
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
        let allocator = QpAllocator::new(&b, &limits, &pmc_of, &cd, QpConfig::default()).map_err(sim_err)?;
        let start_state = RigidState::at_rest(centroid);
        sim.reset(&start_state).map_err(sim_err)?;
        Ok(PhysicalPlant {
            sim,
            controller: Controller::new(gnc, robot.mass_kg, robot.inertia_body_kg_m2),
            allocator,
            reference: WaypointReference::new(centroid, 0.0, mode.hard_limit_vel_m_s, mode.hard_limit_accel_m_s2),
            limits,
            impeller_rad_s,
            dt_s: gnc.dt_s(),
            stop_vel_m_s: gnc.stopping_vel_thresh_m_s,
            stop_omega_rad_s: gnc.stopping_omega_thresh_rad_s,
            settle_pos_m: mode.tolerance_pos_m,
            config,
            changes: vec![RegionChange {
                time_s: 0.0,
                region: location.clone(),
            }],
            location,
            station,
            propulsion,
            trajectory: Vec::new(),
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
        self.trajectory.push(TrajectoryRow {
            state: next,
            commanded_n: alloc.thrusts_n,
            applied_n: applied,
            region: self.location.clone(),
        });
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

    fn settled_at(&self, s: &RigidState, goal: &Vector3<f64>) -> bool {
        s.time_s >= self.reference.end_s()
            && (s.position_iss - goal).norm() <= self.settle_pos_m
            && s.velocity_iss.norm() < self.stop_vel_m_s
            && s.omega_body.norm() < self.stop_omega_rad_s
    }

    /// The trajectory as CSV: time, position (ISS), quaternion (x y z w, body to ISS),
    /// velocity (ISS), body rate, the 12 applied thrusts and the sensed region.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "time_s,x_iss_m,y_iss_m,z_iss_m,qx,qy,qz,qw,vx_iss_m_s,vy_iss_m_s,vz_iss_m_s,wx_body_rad_s,wy_body_rad_s,wz_body_rad_s",
        );
        for i in 1..=NOZZLES {
            let _ = write!(out, ",u{i}_n");
        }
        out.push_str(",region\n");
        for r in &self.trajectory {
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
        out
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
        let from = self.location.clone();
        let no_passage = || ExecError::NoPassage {
            from: from.clone(),
            to: target.to_string(),
        };
        let goal = self.station.module(target).ok_or_else(no_passage)?.clone();
        let now = self.sim.state().time_s;
        let deadline = now + self.config.max_advance_s;
        if goal.id == from {
            self.reference.push(goal.centroid_iss, now);
            loop {
                let s = self.tick()?;
                if self.location != from {
                    return Ok(self.location.clone());
                }
                if self.settled_at(&s, &goal.centroid_iss) {
                    return Ok(from);
                }
                if s.time_s > deadline {
                    return Err(sim_err(format!(
                        "did not settle in {from} within {} s",
                        self.config.max_advance_s
                    )));
                }
            }
        }
        let route = self.station.route(&from, &goal.id).ok_or_else(no_passage)?;
        for p in route {
            self.reference.push(p, now);
        }
        loop {
            let s = self.tick()?;
            if self.location != from {
                return Ok(self.location.clone());
            }
            if s.time_s > deadline {
                return Err(sim_err(format!(
                    "did not reach {} within {} s",
                    goal.id, self.config.max_advance_s
                )));
            }
        }
    }
}
