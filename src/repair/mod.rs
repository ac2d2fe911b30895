//! Repair of unrealizable specifications by hypothetical worlds (the paper's "Reasoning Over
//! Hypothetical Worlds").
//!
//! When the specification of a command is unrealizable, candidate facts (connectivity
//! relations, and locations of the objects the command mentions, not yet known either way)
//! are added to copies of the world one at a time; each hypothetical world's specification is
//! synthesized, and the first realizable one is the question to ask. Beyond the paper: when
//! no single fact suffices, minimal sets of two or three facts are searched; when nothing can
//! help, a one-sentence reason is given.
//!
//! **Invariant:** repair does no IO; it only calls the solver on generated specs.

use crate::gr1::{self, Options, Semantics};
use crate::language::{Command, Target};
use crate::spec::Spec;
use crate::spec::robot::{self, Goal};
use crate::world::{Atom, Fact, Knowledge, World};

/// A command in context: what to do, and what to avoid while doing it.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// The person's command.
    pub command: Command,
    /// Regions the person said to avoid before this command.
    pub avoid: Vec<String>,
}

/// Solver options used for every robot specification: the paper's robotics initial
/// semantics and cooperative strategy.
pub fn solver_options() -> Options {
    Options {
        semantics: Semantics::Robotics,
        cooperative: true,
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
        Command::Avoid(r) => Goal::Stay(r.clone()),
    }
}

/// The specification of `task` in `world`, robot in `start`.
pub fn spec_for(world: &World, start: &str, task: &Task) -> Spec {
    robot::generate(world, start, &goal(world, &task.command), &task.avoid)
}

/// Whether `task` is realizable in `world`.
pub fn realizable(world: &World, start: &str, task: &Task) -> Result<bool, gr1::Exceeded> {
    gr1::realizable(&spec_for(world, start, task), &solver_options())
}

/// What repair found.
#[derive(Clone, Debug, PartialEq)]
pub enum Diagnosis {
    /// The specification is realizable as it is.
    Realizable,
    /// These facts, all added, make it realizable; ask about them one at a time, first first.
    Ask(Vec<Fact>),
    /// Nothing within reach of the search can repair it; the sentence says why.
    Hopeless(String),
}

/// Search limits and candidate ordering.
#[derive(Clone, Debug)]
pub struct Config {
    /// Largest set of facts searched (default 3).
    pub max_facts: usize,
    /// Most syntheses per diagnosis before giving up (default 5000).
    pub max_syntheses: usize,
    /// Order connections by the distance between module centroids when every region has a
    /// position (default true); otherwise the paper's order (world region order).
    pub physical_prior: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            max_facts: 3,
            max_syntheses: 5000,
            physical_prior: true,
        }
    }
}

fn objects_of(command: &Command) -> Vec<String> {
    let ts: Vec<&Target> = match command {
        Command::GoTo(t) => vec![t],
        Command::Visit(ts) | Command::Patrol(ts) => ts.iter().collect(),
        _ => vec![],
    };
    ts.into_iter()
        .filter_map(|t| match t {
            Target::Object(o) => Some(o.clone()),
            Target::Region(_) => None,
        })
        .collect()
}

/// The candidate queue: unknown connections (paper order, or nearest first with positions),
/// then unknown locations of the objects the command mentions.
pub fn candidates(world: &World, task: &Task, cfg: &Config) -> Vec<Atom> {
    let mut conns = world.unknown_connections();
    if uses_prior(world, cfg) {
        conns.sort_by(|a, b| cost(world, a).total_cmp(&cost(world, b)));
    }
    let objs = objects_of(&task.command);
    let mut out = conns;
    for o in &objs {
        for r in world.regions() {
            let a = Atom::object_in(o.clone(), r.id.clone());
            if world.knowledge(&a) == Ok(Knowledge::Unknown) {
                out.push(a);
            }
        }
    }
    // Removing from the path what the person said to avoid never helps.
    out.retain(|a| match a {
        Atom::Connected(x, y) => !task.avoid.contains(x) && !task.avoid.contains(y),
        Atom::ObjectIn(..) => true,
    });
    out
}

fn hypothetical(world: &World, facts: &[&Atom]) -> Option<World> {
    let mut w = world.clone();
    for a in facts {
        w.add_fact(&(*a).clone().holds()).ok()?;
    }
    Some(w)
}

/// Whether candidates are ordered by the physical prior: asked for, and every region has a
/// position.
fn uses_prior(world: &World, cfg: &Config) -> bool {
    cfg.physical_prior && world.regions().iter().all(|r| r.position_iss.is_some())
}

/// The prior cost of assuming `atom`: with positions, the squared distance between the two
/// modules' centroids (a connection between far modules is unlikely); 0 otherwise.
fn cost(world: &World, atom: &Atom) -> f64 {
    match atom {
        Atom::Connected(x, y) => match (
            world.region(x).and_then(|r| r.position_iss),
            world.region(y).and_then(|r| r.position_iss),
        ) {
            (Some(p), Some(q)) => (0..3).map(|k| (p[k] - q[k]).powi(2)).sum(),
            _ => 0.0,
        },
        Atom::ObjectIn(..) => 0.0,
    }
}

/// Candidate sets of up to `max` facts, in the order they are tried: with the physical prior,
/// by total cost (likeliest first), else by size and then queue order (the paper's order).
/// For large queues, sets of two or three are drawn from the first `WIDE` candidates only.
fn candidate_sets(world: &World, cands: &[Atom], cfg: &Config) -> Vec<Vec<usize>> {
    const WIDE: usize = 40;
    let n = cands.len();
    let mut sets: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let m = n.min(WIDE);
    if cfg.max_facts >= 2 {
        for i in 0..m {
            for j in i + 1..m {
                sets.push(vec![i, j]);
            }
        }
    }
    if cfg.max_facts >= 3 {
        for i in 0..m {
            for j in i + 1..m {
                for k in j + 1..m {
                    sets.push(vec![i, j, k]);
                }
            }
        }
    }
    if uses_prior(world, cfg) {
        let c: Vec<f64> = cands.iter().map(|a| cost(world, a)).collect();
        // Stable: equal costs keep size-then-queue order.
        sets.sort_by(|a, b| {
            let ca: f64 = a.iter().map(|&i| c[i]).sum();
            let cb: f64 = b.iter().map(|&i| c[i]).sum();
            ca.total_cmp(&cb)
        });
    }
    sets
}

/// Node budget of the optimistic-world shortcut in [`diagnose`].
const OPTIMISTIC_NODES: usize = 1 << 22;

/// Diagnoses `task` in `world`: realizable, a minimal set of facts to ask about, or why not.
pub fn diagnose(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Diagnosis, gr1::Exceeded> {
    if realizable(world, start, task)? {
        return Ok(Diagnosis::Realizable);
    }
    repair(world, start, task, cfg)
}

/// [`diagnose`] for a task already known to be unrealizable in `world`: the facts to ask
/// about, or why nothing can help (never [`Diagnosis::Realizable`]).
pub fn repair(world: &World, start: &str, task: &Task, cfg: &Config) -> Result<Diagnosis, gr1::Exceeded> {
    let cands = candidates(world, task, cfg);
    // If even the world where every unknown fact holds does not work, nothing will. This is a
    // shortcut only: with many regions the all-connected world is the costliest to solve, so
    // it gets a smaller node budget and, past it, the search goes on.
    let optimistic = hypothetical(world, &cands.iter().collect::<Vec<_>>());
    let hopeful = match &optimistic {
        Some(w) => {
            let opts = Options {
                node_limit: solver_options().node_limit.min(OPTIMISTIC_NODES),
                ..solver_options()
            };
            match gr1::realizable(&spec_for(w, start, task), &opts) {
                Ok(r) => r,
                Err(gr1::Exceeded::Nodes) => true,
                Err(e) => return Err(e),
            }
        }
        None => false,
    };
    if !hopeful {
        return Ok(Diagnosis::Hopeless(why_not(world, start, task, &cands, false)));
    }
    let mut budget = cfg.max_syntheses;
    let mut exhausted = false;
    for set in candidate_sets(world, &cands, cfg) {
        if budget == 0 {
            exhausted = true;
            break;
        }
        budget -= 1;
        let atoms: Vec<&Atom> = set.iter().map(|&i| &cands[i]).collect();
        // Minimal by construction: every proper subset costs no more and, at equal cost, is
        // smaller, so it came earlier in the (stable) order and was not realizable.
        let Some(w) = hypothetical(world, &atoms) else { continue };
        if realizable(&w, start, task)? {
            let mut facts: Vec<Fact> = atoms.iter().map(|a| (*a).clone().holds()).collect();
            // Ask the likeliest fact first.
            facts.sort_by(|a, b| cost(world, &a.atom).total_cmp(&cost(world, &b.atom)));
            return Ok(Diagnosis::Ask(facts));
        }
    }
    Ok(Diagnosis::Hopeless(why_not(world, start, task, &cands, exhausted)))
}

fn why_not(world: &World, start: &str, task: &Task, cands: &[Atom], exhausted: bool) -> String {
    let name = |id: &str| world.region_name(id).unwrap_or(id).to_string();
    let here = name(start);
    let objs = objects_of(&task.command);
    let unknown_obj = objs.iter().find(|o| robot::object_regions(world, o).is_empty());
    if let Some(o) = unknown_obj {
        let oname = world.object_name(o).unwrap_or(o);
        if !cands.iter().any(|a| matches!(a, Atom::ObjectIn(x, _) if x == o)) {
            return format!("i cannot go to the {oname}: it is known to be in none of the places i know");
        }
    }
    // Is the goal reachable if every unknown connection were true?
    let optimistic = hypothetical(world, &cands.iter().collect::<Vec<_>>()).unwrap_or_else(|| world.clone());
    let g = goal(&optimistic, &task.command);
    let targets: Vec<String> = match &g {
        Goal::Reach(ts) => ts.clone(),
        Goal::Stay(r) => vec![r.clone()],
        Goal::Patrol(ts) => ts.clone(),
        Goal::Sequence(stops) => stops.iter().flatten().cloned().collect(),
    };
    let k = optimistic.kripke();
    let mut seen = vec![start.to_string()];
    let mut frontier = vec![start.to_string()];
    while let Some(r) = frontier.pop() {
        for s in k.successors(&r).unwrap_or_default() {
            if !seen.iter().any(|x| x == s) && !task.avoid.iter().any(|a| a == s) {
                seen.push(s.to_string());
                frontier.push(s.to_string());
            }
        }
    }
    if let Some(t) = targets.iter().find(|t| !seen.contains(t)) {
        return format!(
            "i cannot reach the {} from the {here}: every connection that could lead there is known not to exist{}",
            name(t),
            if task.avoid.is_empty() {
                String::new()
            } else {
                " or passes through a place i must avoid".to_string()
            }
        );
    }
    if exhausted {
        return format!("i cannot find a way from the {here}: too many possibilities to check");
    }
    format!("i cannot find a way from the {here}: it would take more than three facts i do not know")
}
