//! Repair of unrealizable specifications by hypothetical worlds (the paper's "Reasoning Over
//! Hypothetical Worlds"), at station scale.
//!
//! [`diagnose`] owns "command → controller or question": it synthesizes the command's
//! specification when the world as known can do it, and otherwise finds a minimal set of
//! unknown facts (connections, object locations) that would make it realizable.
//!
//! The guided engine (default, [`Engine::Guided`]) does one analysis per command instead of
//! one synthesis per hypothesis: the goal is relaxed to a route problem on the region graph
//! ([`Graph`]), with every unknown fact an edge priced by the prior; the cheapest route,
//! stripped of every fact it does not need, is the candidate repair, and one synthesis of
//! that hypothetical world verifies it. The verified game is kept ([`Memory`]): when the
//! person has confirmed every fact, the world's specification is the verified one and the
//! plan needs no new fixpoint. A candidate that fails verification (the relaxation is exact
//! for the specifications `spec::robot` generates, so this is a guard) falls back to the
//! enumeration. There is no limit on the number of facts.
//!
//! The enumeration ([`Engine::Search`], `--repair search`) is the earlier engine, kept as a
//! baseline: sets of 1, 2 and 3 facts, each checked by a synthesis.
//!
//! **Invariant:** repair does no IO; it only generates specs and calls the solver. It says
//! nothing in English: a [`Reason`] is rendered by the dialogue from `grammar/generation.toml`.

mod route;
mod search;

pub use route::{Graph, Price, Shape, Stop};

use crate::gr1::{self, Options, Outcome, Semantics};
use crate::language::{Command, Target};
use crate::spec::Spec;
use crate::spec::robot::{self, Goal, Response};
use crate::world::{Atom, Fact, Knowledge, World};

/// A command in context: what to do, and what to avoid while doing it.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// The person's command.
    pub command: Command,
    /// Regions the person said to avoid before this command.
    pub avoid: Vec<String>,
    /// Facts the person was asked about and could not tell ("i don't know"): repair looks
    /// for a way that does not depend on them.
    pub undecided: Vec<Atom>,
    /// Standing conditional orders in force ("whenever you are in A, go to B").
    pub respond: Vec<Response>,
}

impl Task {
    /// A task with nothing to avoid and nothing undecided.
    pub fn new(command: Command) -> Task {
        Task {
            command,
            avoid: Vec::new(),
            undecided: Vec::new(),
            respond: Vec::new(),
        }
    }
}

/// Solver options used for every robot specification: the paper's robotics initial
/// semantics, slugs' standard (not cooperative) strategy, and the static variable order.
///
/// On these specs both choices are measured wins and change no plan (every dialogue
/// transcript and strategy snapshot is the same): the cooperative fixpoint costs 2–4x the
/// standard one (64-region chain: 436 → 108 ms to synthesize; 40-bay five-stop visit:
/// 1342 → 517 ms), and sifting never pays on them, since the static order already pairs each
/// `in_r` with its `go_r` (64-region chain, standard: 394 → 108 ms; 16-module six-stop
/// patrol: 26 → 16 ms).
pub fn solver_options() -> Options {
    Options {
        semantics: Semantics::Robotics,
        cooperative: false,
        reordering: gr1::Reordering::Off,
        ..Options::default()
    }
}

fn target_regions(world: &World, t: &Target) -> Vec<String> {
    match t {
        Target::Region(r) => vec![r.clone()],
        Target::Object(o) => robot::object_regions(world, o),
    }
}

/// The goal of `command` in `world` (objects resolved to the regions they are known to be in).
pub fn goal(world: &World, command: &Command) -> Goal {
    match command {
        Command::GoTo(t) => Goal::Reach(target_regions(world, t)),
        Command::Visit(ts) if ts.len() == 1 => Goal::Reach(target_regions(world, &ts[0])),
        Command::Visit(ts) => Goal::Sequence(ts.iter().map(|t| target_regions(world, t)).collect()),
        Command::Patrol(ts) => Goal::Patrol(ts.iter().flat_map(|t| target_regions(world, t)).collect()),
        Command::Stay(r) => Goal::Stay(r.clone()),
        // Not goals (the dialogue keeps them as avoid lists and standing orders); the closest
        // spec is staying.
        Command::Avoid(r) | Command::AvoidAlways(r) | Command::Allow(r) => Goal::Stay(r.clone()),
        Command::Whenever { target, .. } => Goal::Stay(target.clone()),
        Command::Forget(_) => Goal::Reach(Vec::new()),
    }
}

/// The specification of `task` in `world`, robot in `start`.
pub fn spec_for(world: &World, start: &str, task: &Task) -> Spec {
    robot::generate(world, start, &goal(world, &task.command), &task.avoid, &task.respond)
}

/// Whether `task` is realizable in `world`.
pub fn realizable(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<bool, gr1::Exceeded> {
    gr1::realizable(&spec_for(world, start, task), &cfg.solver())
}

/// A realizable specification and its solved game (strategies are extracted from it).
pub struct Solution {
    /// The specification.
    pub spec: Spec,
    /// Its solved game.
    pub solved: gr1::Solved,
}

/// What repair found.
pub enum Diagnosis {
    /// The specification is realizable as it is: here is its solved game.
    Realizable(Box<Solution>),
    /// These facts, all added, make it realizable (verified by synthesis); ask about them one
    /// at a time, first first.
    Ask(Vec<Fact>),
    /// Nothing can repair it, or a budget ran out; the reason says which.
    Hopeless(Reason),
}

impl std::fmt::Debug for Diagnosis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Diagnosis::Realizable(_) => write!(f, "Realizable"),
            Diagnosis::Ask(facts) => f.debug_tuple("Ask").field(facts).finish(),
            Diagnosis::Hopeless(r) => f.debug_tuple("Hopeless").field(r).finish(),
        }
    }
}

/// Why a command cannot be repaired (rendered into English by the dialogue).
#[derive(Clone, Debug, PartialEq)]
pub enum Reason {
    /// The object is known to be in none of the regions (every location known false).
    ObjectNowhere {
        /// The object's id.
        object: String,
    },
    /// No route to the target, even if every unknown connection existed.
    Unreachable {
        /// The region id that cannot be reached.
        target: String,
    },
    /// The target is a region the person said to avoid.
    TargetAvoided {
        /// The region id.
        target: String,
    },
    /// Every route to the target passes through a region the person said to avoid.
    AvoidedOnEveryRoute {
        /// The region id that cannot be reached.
        target: String,
        /// The regions to avoid.
        avoided: Vec<String>,
    },
    /// Every way needs facts the person said they do not know.
    NeedsUndecided {
        /// Those facts, as they would have to hold.
        facts: Vec<Fact>,
    },
    /// The enumeration found no set of at most `max` facts.
    TooManyFacts {
        /// The largest set tried.
        max: usize,
    },
    /// The enumeration ran out of syntheses.
    TooManyPossibilities {
        /// The synthesis budget.
        syntheses: usize,
    },
    /// The solver ran out of its node or time budget.
    Budget(gr1::Exceeded),
    /// The command ends in a region where a standing conditional order sends the robot on.
    EndsInTrigger {
        /// Where the command would end (the order's trigger).
        region: String,
        /// Where the order sends the robot from there.
        then: String,
    },
    /// The robot is in a conditional order's trigger, so it owes a visit to its target, and
    /// the person said to avoid that target.
    ConditionAvoided {
        /// The order's trigger.
        trigger: String,
        /// The avoided target.
        target: String,
    },
}

/// Which repair engine [`diagnose`] uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Engine {
    /// Route-guided: one candidate per diagnosis, verified by one synthesis (default).
    #[default]
    Guided,
    /// The enumeration of sets of up to `max_facts` facts (the earlier engine, a baseline).
    Search,
}

/// How a candidate connection is priced from the modules' centroids (the prior cost of
/// assuming it; cheaper is likelier). Only the centroids are read, never a hatch list.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Prior {
    /// The squared distance between the two centroids (sessions 6–8).
    Distance,
    /// The squared distance, weighed by how modules dock (issue 12, session 9):
    ///
    /// - *alignment*: modules dock end to end along a station axis or on a radial port, so
    ///   the offset between two docked centroids lies along one axis (two of its components
    ///   under [`ALIGNED`] of the distance: ×[`AXIAL`]) or in one axis plane (one component:
    ///   ×1); an offset skewed to every axis plane is unlikely (×[`SKEWED`]);
    /// - *blocking*: a hatch does not pass through a third module, so each module whose
    ///   centroid lies within [`BLOCKING_RADIUS`] of the segment between the two centroids,
    ///   strictly between them, multiplies the price by 1 + [`BLOCKED`].
    ///
    /// On the 16-module station this takes a truthful person's questions over all 240
    /// start–goal pairs from 1,574 to 1,064, and on ten generated stations
    /// ([`crate::world::topology::grown`]) from 17,344 to 12,440 (BENCHMARKS.md, session 9;
    /// `cargo bench --bench dialogue`, parts `full` and `family`).
    #[default]
    Geometric,
}

/// [`Prior::Geometric`]: an offset component under this fraction of the distance counts as
/// zero (about 8.5°).
pub const ALIGNED: f64 = 0.15;
/// [`Prior::Geometric`]: the factor for an offset along one axis (end-to-end docking).
pub const AXIAL: f64 = 0.5;
/// [`Prior::Geometric`]: the factor for an offset in no axis plane.
pub const SKEWED: f64 = 3.0;
/// [`Prior::Geometric`]: metres from the segment within which a module's centroid blocks it
/// (a module's radius, 2.1 m on the ISS, and a margin).
pub const BLOCKING_RADIUS: f64 = 3.0;
/// [`Prior::Geometric`]: the added factor per blocking module.
pub const BLOCKED: f64 = 3.0;

/// Repair settings.
#[derive(Clone, Debug)]
pub struct Config {
    /// The engine (default guided).
    pub engine: Engine,
    /// Largest set of facts the enumeration searches (default 3; the guided engine has no
    /// limit).
    pub max_facts: usize,
    /// Most syntheses per diagnosis of the enumeration (default 5000).
    pub max_syntheses: usize,
    /// Price connections by the station's geometry when every region has a position (default
    /// true; [`Config::prior`] says how); otherwise every fact costs the same and ties go to
    /// the paper's order (world region order).
    pub physical_prior: bool,
    /// How connections are priced when the physical prior is used (default
    /// [`Prior::Geometric`]).
    pub prior: Prior,
    /// Node limit of each synthesis (default: the solver's).
    pub node_limit: Option<usize>,
    /// Set it (from another thread) to interrupt the syntheses of a diagnosis as if their
    /// time had run out ([`Options::cancel`]; default: none): the command is then refused as
    /// out of time.
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Config {
    /// The solver options of this configuration ([`solver_options`] with the node limit).
    pub fn solver(&self) -> Options {
        let mut o = solver_options();
        if let Some(n) = self.node_limit {
            o.node_limit = n;
        }
        o.cancel = self.cancel.clone();
        o
    }

    /// `Err(Exceeded::Time)` once [`Config::cancel`] is set: what the next synthesis would
    /// say at its first check. The loops of a diagnosis that walk every candidate fact (half a
    /// million in a 1,000-region world) and the route searches check it as they go, so that a
    /// cancelled turn ends promptly before any synthesis starts.
    pub fn check(&self) -> Result<(), gr1::Exceeded> {
        match &self.cancel {
            Some(c) if c.load(std::sync::atomic::Ordering::Relaxed) => Err(gr1::Exceeded::Time),
            _ => Ok(()),
        }
    }
}

/// Iterations of a loop over the candidate facts between two checks of the cancel flag
/// ([`Config::check`]): a few hundred microseconds of pricing at most.
const CHECK_EVERY: usize = 256;

impl Default for Config {
    fn default() -> Self {
        Config {
            engine: Engine::Guided,
            max_facts: 3,
            max_syntheses: 5000,
            physical_prior: true,
            prior: Prior::default(),
            node_limit: None,
            cancel: None,
        }
    }
}

/// What repair keeps between turns of one dialogue: the last verified hypothetical world's
/// solved game. When the person has confirmed its facts, the world's specification is that
/// specification, and [`diagnose`] returns it without solving again.
///
/// The kept game is found again by its [`SpecKey`], not by building the specification and
/// comparing it: at 128 regions building the spec alone is 11–18 ms, comparing two another
/// few, and the plan turn is otherwise extraction only.
#[derive(Default)]
pub struct Memory {
    verified: Option<(SpecKey, Solution)>,
}

/// Everything [`spec_for`] reads, in a form that is cheap to build and compare: the region
/// ids in world order, the start, the goal's regions, the avoided regions and the permitted
/// moves. Two tasks with equal keys have the same specification.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecKey {
    kripke: crate::world::Kripke,
    start: String,
    goal: Goal,
    avoid: Vec<String>,
    respond: Vec<Response>,
}

impl SpecKey {
    /// The key of `task`'s specification in `world` with the robot in `start`.
    pub fn new(world: &World, start: &str, task: &Task) -> SpecKey {
        SpecKey {
            kripke: world.kripke(),
            start: start.to_string(),
            goal: goal(world, &task.command),
            avoid: task.avoid.clone(),
            respond: task.respond.clone(),
        }
    }
}

impl Memory {
    fn take_if(&mut self, key: &SpecKey) -> Option<Solution> {
        if self.holds(key) {
            self.verified.take().map(|(_, s)| s)
        } else {
            None
        }
    }

    fn holds(&self, key: &SpecKey) -> bool {
        self.verified.as_ref().is_some_and(|(k, _)| k == key)
    }

    /// Forgets the kept game.
    pub fn clear(&mut self) {
        self.verified = None;
    }
}

fn objects_of(command: &Command) -> Vec<String> {
    targets_of(command)
        .into_iter()
        .filter_map(|t| match t {
            Target::Object(o) => Some(o.clone()),
            Target::Region(_) => None,
        })
        .collect()
}

fn targets_of(command: &Command) -> Vec<&Target> {
    match command {
        Command::GoTo(t) => vec![t],
        Command::Visit(ts) | Command::Patrol(ts) => ts.iter().collect(),
        _ => vec![],
    }
}

/// The candidate queue: unknown connections (paper order, or nearest first with positions),
/// then unknown locations of the objects the command mentions. Connections to regions the
/// person said to avoid are left out (they never help), except those of the region the robot
/// starts in, which it may leave. `Err(Exceeded::Time)` when [`Config::cancel`] is set.
pub fn candidates(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Vec<Atom>, gr1::Exceeded> {
    Ok(priced_candidates(world, start, task, cfg)?
        .into_iter()
        .map(|(a, _)| a)
        .collect())
}

/// [`candidates`], each with its prior cost ([`prior_cost`] with the prior in use, else 1).
fn priced_candidates(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Vec<(Atom, f64)>, gr1::Exceeded> {
    let conns = world.unknown_connections();
    let prior = uses_prior(world, cfg);
    let prices = Prices::new(world, cfg.prior);
    // Each price is computed once (the geometric one walks every region).
    let mut out = Vec::with_capacity(conns.len());
    for (k, a) in conns.into_iter().enumerate() {
        if k.is_multiple_of(CHECK_EVERY) {
            cfg.check()?;
        }
        let c = if prior { prices.cost(&a) } else { 1.0 };
        out.push((a, c));
    }
    if prior {
        // Stable: equal prices keep the paper's order.
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
    }
    let connections = out.len();
    for o in &objects_of(&task.command) {
        for r in world.regions() {
            let a = Atom::object_in(o.clone(), r.id.clone());
            // Only object locations can equal an object location: the connections need no look.
            if world.knowledge(&a) == Ok(Knowledge::Unknown) && !out[connections..].iter().any(|(b, _)| *b == a) {
                let c = if prior { prices.cost(&a) } else { 1.0 };
                out.push((a, c));
            }
        }
    }
    cfg.check()?;
    let avoided = |r: &String| r != start && task.avoid.contains(r);
    out.retain(|(a, _)| {
        !task.undecided.contains(a)
            && match a {
                Atom::Connected(x, y) => !avoided(x) && !avoided(y),
                Atom::ObjectIn(..) => true,
            }
    });
    Ok(out)
}

fn hypothetical(world: &World, facts: &[&Atom]) -> Option<World> {
    let mut w = world.clone();
    for a in facts {
        w.add_fact(&(*a).clone().holds()).ok()?;
    }
    Some(w)
}

/// Whether candidates are priced by the physical prior: asked for, and every region has a
/// position.
fn uses_prior(world: &World, cfg: &Config) -> bool {
    cfg.physical_prior && world.regions().iter().all(|r| r.position_iss.is_some())
}

/// The prior cost of assuming `atom` (see [`Prior`]): with positions, a connection between far
/// or badly placed modules is unlikely; 0 for an object's location, or without positions.
pub fn prior_cost(world: &World, atom: &Atom, cfg: &Config) -> f64 {
    cost(world, atom, cfg.prior)
}

fn cost(world: &World, atom: &Atom, prior: Prior) -> f64 {
    Prices::new(world, prior).cost(atom)
}

/// The prior of one world, with its regions' positions by index and the ids looked up once:
/// pricing every unknown connection of a large world walks every region for each of them.
struct Prices {
    index: std::collections::HashMap<String, usize>,
    positions: Vec<Option<[f64; 3]>>,
    prior: Prior,
}

impl Prices {
    fn new(world: &World, prior: Prior) -> Prices {
        let regions = world.regions();
        let mut index = std::collections::HashMap::with_capacity(regions.len());
        for (i, r) in regions.iter().enumerate() {
            // The first region of an id, as `World::region` finds it.
            index.entry(r.id.clone()).or_insert(i);
        }
        Prices {
            index,
            positions: regions.iter().map(|r| r.position_iss).collect(),
            prior,
        }
    }

    /// [`prior_cost`] of `atom`.
    fn cost(&self, atom: &Atom) -> f64 {
        let Atom::Connected(x, y) = atom else {
            return 0.0;
        };
        let (Some(&i), Some(&j)) = (self.index.get(x), self.index.get(y)) else {
            return 0.0;
        };
        let (Some(p), Some(q)) = (self.positions[i], self.positions[j]) else {
            return 0.0;
        };
        let delta: [f64; 3] = std::array::from_fn(|k| q[k] - p[k]);
        let d2: f64 = delta.iter().map(|v| v * v).sum();
        if self.prior == Prior::Distance || d2 == 0.0 {
            return d2;
        }
        let d = d2.sqrt();
        let alignment = match delta.iter().filter(|v| v.abs() < ALIGNED * d).count() {
            0 => SKEWED,
            1 => 1.0,
            _ => AXIAL,
        };
        let blockers = self
            .positions
            .iter()
            .enumerate()
            .filter(|&(k, _)| k != i && k != j)
            .filter_map(|(_, c)| *c)
            .filter(|c| {
                let t = (0..3).map(|k| (c[k] - p[k]) * delta[k]).sum::<f64>() / d2;
                let off: f64 = (0..3).map(|k| (c[k] - p[k] - t * delta[k]).powi(2)).sum();
                t > 0.0 && t < 1.0 && off < BLOCKING_RADIUS * BLOCKING_RADIUS
            })
            .count();
        d2 * alignment * (1.0 + BLOCKED * blockers as f64)
    }
}

/// The route problem of a task: the region graph with the candidate facts as priced edges.
struct Problem {
    graph: Graph,
    /// The graph without the avoided regions forbidden (to tell "avoided" from "unreachable").
    unrestricted: Graph,
    start: usize,
    shape: Shape,
    /// The stops' target region ids, for reasons.
    stop_targets: Vec<Vec<String>>,
    cands: Vec<Atom>,
}

impl Problem {
    /// The route problem, `Ok(None)` if the task names a region the world lacks, or
    /// `Err(Exceeded::Time)` when [`Config::cancel`] is set.
    fn new(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Option<Problem>, gr1::Exceeded> {
        let (cands, costs): (Vec<Atom>, Vec<f64>) = priced_candidates(world, start, task, cfg)?.into_iter().unzip();
        let mut index = std::collections::HashMap::with_capacity(world.regions().len());
        for (i, r) in world.regions().iter().enumerate() {
            index.entry(r.id.as_str()).or_insert(i);
        }
        let ix = |id: &str| index.get(id).copied();
        let mut graph = Graph::new(world.regions().len(), &costs).with_cancel(cfg.cancel.clone());
        let k = world.kripke();
        for i in 0..world.regions().len() {
            for &j in k.successor_indices(i) {
                if i < j {
                    graph.edge(i, j, None);
                }
            }
        }
        for (f, a) in cands.iter().enumerate() {
            if f.is_multiple_of(CHECK_EVERY) {
                cfg.check()?;
            }
            if let Atom::Connected(x, y) = a {
                let (Some(i), Some(j)) = (ix(x), ix(y)) else {
                    return Ok(None);
                };
                graph.edge(i, j, Some(f));
            }
        }
        Ok(Problem::finish(graph, cands, world, start, task, &ix))
    }

    /// The rest of [`Problem::new`]: the avoided regions and the stops.
    fn finish(
        mut graph: Graph,
        cands: Vec<Atom>,
        world: &World,
        start: &str,
        task: &Task,
        ix: &dyn Fn(&str) -> Option<usize>,
    ) -> Option<Problem> {
        let unrestricted = graph.clone();
        let start_ix = ix(start)?;
        // An avoided start region can be stayed in or left, never entered again.
        for a in &task.avoid {
            if let Some(i) = ix(a) {
                graph.forbid(i);
            }
        }
        let stop = |t: &Target| -> Option<(Stop, Vec<String>)> {
            match t {
                Target::Region(r) => Some((vec![(ix(r)?, None)], vec![r.clone()])),
                Target::Object(o) => {
                    let known = robot::object_regions(world, o);
                    if !known.is_empty() {
                        let s = known
                            .iter()
                            .map(|r| ix(r).map(|i| (i, None)))
                            .collect::<Option<Stop>>()?;
                        return Some((s, known));
                    }
                    let mut s = Stop::new();
                    let mut names = Vec::new();
                    for (f, a) in cands.iter().enumerate() {
                        if let Atom::ObjectIn(x, r) = a
                            && x == o
                        {
                            s.push((ix(r)?, Some(f)));
                            names.push(r.clone());
                        }
                    }
                    Some((s, names))
                }
            }
        };
        let named: Vec<(Stop, Vec<String>)> = match &task.command {
            Command::Stay(r)
            | Command::Avoid(r)
            | Command::AvoidAlways(r)
            | Command::Allow(r)
            | Command::Whenever { target: r, .. } => vec![stop(&Target::Region(r.clone()))?],
            Command::Forget(_) => vec![stop(&Target::Region(start.to_string()))?],
            c => targets_of(c).into_iter().map(stop).collect::<Option<Vec<_>>>()?,
        };
        let (stops, stop_targets): (Vec<Stop>, Vec<Vec<String>>) =
            with_responses(named, start, &task.respond, &ix).into_iter().unzip();
        let shape = match &task.command {
            Command::Patrol(_) => Shape::All(stops),
            _ => Shape::Ordered(stops),
        };
        Some(Problem {
            graph,
            unrestricted,
            start: start_ix,
            shape,
            stop_targets,
            cands,
        })
    }

    /// Why no set of facts can help, if the graph has no route even with every candidate.
    fn why_not(&self, world: &World, task: &Task) -> Result<Option<Reason>, gr1::Exceeded> {
        for o in objects_of(&task.command) {
            if robot::object_regions(world, &o).is_empty()
                && !self.cands.iter().any(|a| matches!(a, Atom::ObjectIn(x, _) if *x == o))
            {
                return Ok(Some(Reason::ObjectNowhere { object: o }));
            }
        }
        let stops = match &self.shape {
            Shape::Ordered(s) | Shape::All(s) => s,
        };
        let all = |_: usize| true;
        for (stop, names) in stops.iter().zip(&self.stop_targets) {
            let one = Shape::Ordered(vec![stop.clone()]);
            if self.graph.route(self.start, &one, &all)?.is_none() {
                let target = names.first().cloned().unwrap_or_default();
                return Ok(Some(if task.avoid.contains(&target) {
                    Reason::TargetAvoided { target }
                } else if self.unrestricted.route(self.start, &one, &all)?.is_some() {
                    Reason::AvoidedOnEveryRoute {
                        target,
                        avoided: task.avoid.clone(),
                    }
                } else {
                    Reason::Unreachable { target }
                }));
            }
        }
        // Each stop alone is reachable; together they are not only when the robot would
        // have to come back to the avoided region it starts in.
        let start = &world.regions()[self.start].id;
        if task.avoid.contains(start) && self.graph.route(self.start, &self.shape, &all)?.is_none() {
            return Ok(Some(Reason::TargetAvoided { target: start.clone() }));
        }
        Ok(None)
    }
}

/// The route relaxation of standing conditional orders (a guide: synthesis verifies the
/// candidate): the robot owes a visit to a response's target after every stop that is its
/// trigger alone, and first of all when it starts there; the target is inserted as a stop
/// right after (chains of responses followed a bounded number of times). Each stop comes
/// with its target region ids.
fn with_responses(
    stops: Vec<(Stop, Vec<String>)>,
    start: &str,
    respond: &[Response],
    ix: &dyn Fn(&str) -> Option<usize>,
) -> Vec<(Stop, Vec<String>)> {
    if respond.is_empty() {
        return stops;
    }
    let owed_after = |at: &str| -> Vec<(Stop, Vec<String>)> {
        respond
            .iter()
            .filter(|r| r.trigger == at)
            .filter_map(|r| Some((vec![(ix(&r.target)?, None)], vec![r.target.clone()])))
            .collect()
    };
    let mut out = owed_after(start);
    out.extend(stops);
    let (mut k, mut inserted) = (0, 0);
    while k < out.len() && inserted <= 4 * respond.len() {
        if let [one] = out[k].1.as_slice() {
            let more: Vec<_> = owed_after(one)
                .into_iter()
                .filter(|s| out.get(k + 1) != Some(s))
                .collect();
            inserted += more.len();
            for (j, s) in more.into_iter().enumerate() {
                out.insert(k + 1 + j, s);
            }
        }
        k += 1;
    }
    out
}

/// A command that ends in a conditional order's trigger (the order sends the robot on from
/// there: it cannot end there), or a start in a trigger whose target is avoided: refused
/// before any synthesis.
fn conflicting_response(world: &World, start: &str, task: &Task) -> Option<Reason> {
    // Where the command may end: a region, or the regions an object is known to be in.
    let ends: Vec<String> = match &task.command {
        Command::Stay(r) => vec![r.clone()],
        Command::GoTo(t) => target_regions(world, t),
        Command::Visit(ts) => ts.last().map(|t| target_regions(world, t)).unwrap_or_default(),
        _ => Vec::new(),
    };
    let triggers = |r: &String| task.respond.iter().find(|c| c.trigger == *r);
    if let Some(first) = ends.first()
        && let Some(resp) = triggers(first)
        && ends.iter().all(|r| triggers(r).is_some())
    {
        return Some(Reason::EndsInTrigger {
            region: first.clone(),
            then: resp.target.clone(),
        });
    }
    for resp in &task.respond {
        if resp.trigger == start && task.avoid.contains(&resp.target) {
            return Some(Reason::ConditionAvoided {
                trigger: resp.trigger.clone(),
                target: resp.target.clone(),
            });
        }
    }
    None
}

/// A region the command names that the person said to avoid: a contradiction, refused
/// before any synthesis (even where staying in the avoided start would satisfy both).
fn avoided_target(task: &Task) -> Option<String> {
    let named: Vec<&String> = match &task.command {
        Command::Stay(r) => vec![r],
        c => targets_of(c)
            .into_iter()
            .filter_map(|t| match t {
                Target::Region(r) => Some(r),
                Target::Object(_) => None,
            })
            .collect(),
    };
    named.into_iter().find(|r| task.avoid.contains(r)).cloned()
}

/// With no route that avoids the undecided facts: the undecided facts on the cheapest route
/// that may use them, if there is one (what the robot would need to know).
fn undecided_route(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Option<Vec<Fact>>, gr1::Exceeded> {
    if task.undecided.is_empty() {
        return Ok(None);
    }
    let open = Task {
        undecided: Vec::new(),
        ..task.clone()
    };
    let Some(p) = Problem::new(world, start, &open, cfg)? else {
        return Ok(None);
    };
    let Some(facts) = p.graph.minimal_route(p.start, &p.shape, &|_| true)? else {
        return Ok(None);
    };
    let needed: Vec<Fact> = facts
        .iter()
        .map(|&f| &p.cands[f])
        .filter(|a| task.undecided.contains(a))
        .map(|a| a.clone().holds())
        .collect();
    Ok((!needed.is_empty()).then_some(needed))
}

/// Synthesizes `spec`: `Ok(Some(solved))` if realizable, `Ok(None)` if not.
fn solve(spec: &Spec, cfg: &Config) -> Result<Option<gr1::Solved>, gr1::Exceeded> {
    match gr1::synthesize(spec, &cfg.solver()) {
        Outcome::Realizable(s) => Ok(Some(s)),
        Outcome::Unrealizable(_) => Ok(None),
        Outcome::BudgetExceeded { exceeded, .. } => Err(exceeded),
    }
}

/// Diagnoses `task` in `world` with the robot in `start`: its solved game if realizable, a
/// minimal set of facts to ask about, or why not. `memory` carries the last verified
/// hypothesis from one turn to the next.
pub fn diagnose(world: &World, start: &str, task: &Task, cfg: &Config, memory: &mut Memory) -> Diagnosis {
    match diagnose_inner(world, start, task, cfg, memory) {
        Ok(d) => d,
        Err(e) => Diagnosis::Hopeless(Reason::Budget(e)),
    }
}

fn diagnose_inner(
    world: &World,
    start: &str,
    task: &Task,
    cfg: &Config,
    memory: &mut Memory,
) -> Result<Diagnosis, gr1::Exceeded> {
    if let Some(target) = avoided_target(task) {
        return Ok(Diagnosis::Hopeless(Reason::TargetAvoided { target }));
    }
    if let Some(why) = conflicting_response(world, start, task) {
        return Ok(Diagnosis::Hopeless(why));
    }
    if let Some(s) = memory.take_if(&SpecKey::new(world, start, task)) {
        return Ok(Diagnosis::Realizable(Box::new(s)));
    }
    let problem = Problem::new(world, start, task, cfg)?;
    let why = || match &problem {
        Some(p) => p.why_not(world, task),
        None => Ok(None),
    };
    // The guided engine synthesizes the world as known only when the relaxation has a route
    // without new facts; the enumeration always does.
    let known_route = match (&problem, cfg.engine) {
        (Some(p), Engine::Guided) => p.graph.route(p.start, &p.shape, &|_| false)?.is_some(),
        _ => true,
    };
    if known_route {
        let spec = spec_for(world, start, task);
        // Building a large world's spec takes a while (0.2 s at 576 regions).
        cfg.check()?;
        if let Some(solved) = solve(&spec, cfg)? {
            return Ok(Diagnosis::Realizable(Box::new(Solution { spec, solved })));
        }
    }
    let Some(p) = problem.as_ref().filter(|_| cfg.engine == Engine::Guided) else {
        return search::repair(world, start, task, cfg, &why);
    };
    let Some(mut facts) = p.graph.minimal_route(p.start, &p.shape, &|_| true)? else {
        if let Some(facts) = undecided_route(world, start, task, cfg)? {
            return Ok(Diagnosis::Hopeless(Reason::NeedsUndecided { facts }));
        }
        // No route with every candidate: some stop is out of reach on its own, or the route
        // would enter the avoided start again (`why_not` tells which).
        let target = p.stop_targets.iter().flatten().next().cloned().unwrap_or_default();
        return Ok(Diagnosis::Hopeless(why()?.unwrap_or(Reason::Unreachable { target })));
    };
    // Ask the least likely fact first: every fact of the set must be confirmed before the
    // plan, and a "no" to any of them ends the set, so the doubtful ones go first (with no
    // prior every fact is as likely and the paper's queue order decides).
    facts.sort_by(|&a, &b| p.graph.cost(b).total_cmp(&p.graph.cost(a)).then(a.cmp(&b)));
    let atoms: Vec<&Atom> = facts.iter().map(|&f| &p.cands[f]).collect();
    let ask = || Diagnosis::Ask(atoms.iter().map(|a| (*a).clone().holds()).collect());
    let Some(hyp) = hypothetical(world, &atoms) else {
        return search::repair(world, start, task, cfg, &why);
    };
    let hkey = SpecKey::new(&hyp, start, task);
    if memory.holds(&hkey) {
        return Ok(ask());
    }
    let hspec = spec_for(&hyp, start, task);
    cfg.check()?;
    match solve(&hspec, cfg)? {
        Some(solved) => {
            memory.verified = Some((hkey, Solution { spec: hspec, solved }));
            Ok(ask())
        }
        None => {
            tracing::warn!(?atoms, "route candidate failed verification; enumerating");
            search::repair(world, start, task, cfg, &why)
        }
    }
}
