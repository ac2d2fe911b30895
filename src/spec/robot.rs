//! Robot specifications generated from a world model and a command (the paper's
//! "Kripke structure to slugs" step).
//!
//! Propositions: inputs `in_<region>` (the region the robot is sensed in, exactly one true),
//! outputs `go_<region>` (the move it commands, exactly one true), for sequenced visits
//! one memory output `seen_<k>` per intermediate target, and for each standing conditional
//! order ("whenever you are in A, go to B", a [`Response`]) one memory output `owe_<k>`: the
//! robot has been in A and not yet in B since.
//!
//! - `[ENV_INIT]`: the robot is in its current region. `[SYS_INIT]`: it commands to stay
//!   there, no visit remembered.
//! - `[ENV_TRANS]`: exactly one region is sensed next; a commanded move `go_t` either is
//!   still under way (the robot is sensed where it was) or has completed (`in_t'`).
//! - `[SYS_TRANS]`: exactly one move is commanded; from the sensed region only permitted
//!   moves (Kripke successors, the region itself included); a completed move settles in the
//!   region before the next one; avoided regions are never commanded; memory outputs record
//!   visits.
//! - `[ENV_LIVENESS]`: every commanded move eventually completes.
//! - `[SYS_LIVENESS]`: the command's goals; a goal that ends (reach, stay, the last stop of a
//!   visit) holds only with nothing owed (`¬owe_k` for every response); a patrol has one more
//!   goal per response, `¬owe_k`. Together with `owe_k' ↔ (owe_k ∨ in_A') ∧ ¬in_B'` this is
//!   `□(in_A → ◇ in_B)`, and a run that ends owes nothing.
//!
//! Synthesis as in the paper with slugs: `--sysInitRoboticsSemantics` (the standard GR(1)
//! strategy; see `repair::solver_options` for why not `--cooperativeGR1Strategy`).

use super::ast::{Expr, Spec};
use crate::world::{Knowledge, World};

/// What the robot must achieve, with targets resolved to regions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Goal {
    /// Reach one of these regions and stay (more than one: an object's possible places).
    Reach(Vec<String>),
    /// Visit the stops in order; each stop is a set of alternative regions.
    Sequence(Vec<Vec<String>>),
    /// Visit each region infinitely often.
    Patrol(Vec<String>),
    /// Remain in (or get to and remain in) the region.
    Stay(String),
}

/// A standing conditional order: whenever the robot is in `trigger` it goes on to `target`
/// (`□(in_trigger → ◇ in_target)`; the robot's own region is the only thing it senses).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Response {
    /// The region whose being sensed starts the obligation.
    pub trigger: String,
    /// The region that discharges it.
    pub target: String,
}

/// The memory output of the `k`-th response: owed a visit to its target.
pub fn owed(k: usize) -> String {
    format!("owe_{k}")
}

/// The input proposition of a region.
pub fn input(region: &str) -> String {
    format!("in_{region}")
}

/// The output proposition of a region.
pub fn output(region: &str) -> String {
    format!("go_{region}")
}

fn exactly_one(names: &[String], next: bool) -> Expr {
    let v = |n: &String| {
        if next {
            Expr::next(n.clone())
        } else {
            Expr::var(n.clone())
        }
    };
    let some = Expr::any(names.iter().map(v));
    let pairs = (0..names.len()).flat_map(|i| (i + 1..names.len()).map(move |j| (i, j)));
    let at_most = Expr::all(pairs.map(|(i, j)| v(&names[i]).and(v(&names[j])).not()));
    some.and(at_most)
}

fn in_any(regions: &[String], next: bool) -> Expr {
    Expr::any(regions.iter().map(|r| {
        if next {
            Expr::next(input(r))
        } else {
            Expr::var(input(r))
        }
    }))
}

/// Builds the specification for `goal` in `world`, with the robot in `start`, the regions
/// in `avoid` forbidden and the standing conditional orders `responses` in force.
pub fn generate(world: &World, start: &str, goal: &Goal, avoid: &[String], responses: &[Response]) -> Spec {
    let regions: Vec<String> = world.regions().iter().map(|r| r.id.clone()).collect();
    let ins: Vec<String> = regions.iter().map(|r| input(r)).collect();
    let outs: Vec<String> = regions.iter().map(|r| output(r)).collect();
    let kripke = world.kripke();
    let mut spec = Spec {
        inputs: ins.clone(),
        outputs: outs.clone(),
        ..Spec::default()
    };

    // Initial state: where the robot is, commanding to stay.
    let only_start = |prop: fn(&str) -> String| -> Vec<Expr> {
        regions
            .iter()
            .map(|r| {
                if r == start {
                    Expr::var(prop(r))
                } else {
                    Expr::var(prop(r)).not()
                }
            })
            .collect()
    };
    spec.env_init = only_start(input);
    spec.sys_init = only_start(output);

    // Environment: one sensed region; commanded moves are under way or complete.
    spec.env_trans.push(exactly_one(&ins, true));
    // One line per target: a move commanded to `t` either is still under way (the robot is
    // sensed where it was, `⋁_r in_r ∧ in_r'`) or has completed (`in_t'`). On the one-hot
    // states the robot can be in this is `in_r ∧ go_t → in_r' ∨ in_t'` for every pair, in n
    // lines instead of n²: 64 regions, 4,500 lines → 450 (the strategies are byte-identical).
    let stays = Expr::any(regions.iter().map(|r| Expr::var(input(r)).and(Expr::next(input(r)))));
    for t in &regions {
        spec.env_trans
            .push(Expr::var(output(t)).implies(stays.clone().or(Expr::next(input(t)))));
    }
    // Environment goal: the commanded move completes.
    spec.env_liveness.push(Expr::any(
        regions.iter().map(|t| Expr::var(output(t)).and(Expr::next(input(t)))),
    ));

    // System: one command, only permitted moves from the sensed region.
    spec.sys_trans.push(exactly_one(&outs, true));
    for (i, r) in regions.iter().enumerate() {
        let allowed: Vec<Expr> = kripke
            .successor_indices(i)
            .iter()
            .filter(|&&k| !avoid.contains(&regions[k]) || regions[k] == *r)
            .map(|&k| Expr::next(output(&regions[k])))
            .collect();
        spec.sys_trans.push(Expr::next(input(r)).implies(Expr::any(allowed)));
    }
    // A completed move settles at the region's centre before the next move (as the paper's
    // robot does: `in_harmony go_harmony` before `in_harmony go_kibo`).
    for t in &regions {
        let arrived_now = Expr::var(output(t))
            .and(Expr::var(input(t)).not())
            .and(Expr::next(input(t)));
        spec.sys_trans.push(arrived_now.implies(Expr::next(output(t))));
    }
    for a in avoid {
        if regions.contains(a) {
            spec.sys_trans
                .push(Expr::next(output(a)).not().or(Expr::next(input(a))));
        }
    }

    // Standing conditional orders: owe_k is set when the robot is sensed in the trigger and
    // cleared when it is sensed in the target (in the start region it is owed at once).
    let mut nothing_owed = Vec::new();
    for (k, resp) in responses.iter().enumerate() {
        let name = owed(k);
        spec.outputs.push(name.clone());
        let owes = Expr::var(name.clone());
        spec.sys_init.push(if resp.trigger == start && resp.target != start {
            owes.clone()
        } else {
            owes.clone().not()
        });
        let becomes = owes
            .clone()
            .or(Expr::next(input(&resp.trigger)))
            .and(Expr::next(input(&resp.target)).not());
        spec.sys_trans.push(Expr::next(name).iff(becomes));
        nothing_owed.push(owes.not());
    }
    // A goal that ends holds only with nothing owed.
    let settled = |g: Expr| Expr::all(std::iter::once(g).chain(nothing_owed.iter().cloned()));

    match goal {
        Goal::Reach(targets) => {
            spec.sys_liveness.push(settled(arrived(targets)));
        }
        Goal::Stay(r) => {
            spec.sys_liveness.push(settled(arrived(std::slice::from_ref(r))));
            spec.sys_trans.push(
                Expr::var(input(r))
                    .and(Expr::var(output(r)))
                    .implies(Expr::next(output(r))),
            );
        }
        Goal::Patrol(rs) => {
            for r in rs {
                spec.sys_liveness.push(Expr::var(input(r)));
            }
            spec.sys_liveness.extend(nothing_owed);
        }
        Goal::Sequence(stops) => {
            // seen_k: stops 0..=k have been visited in order; the goal is the last stop
            // after all the others (an empty sequence is the unreachable goal 0).
            let Some((last, before)) = stops.split_last() else {
                spec.sys_liveness.push(Expr::False);
                return spec;
            };
            let mut seen = Expr::True;
            for (k, stop) in before.iter().enumerate() {
                let name = format!("seen_{k}");
                spec.outputs.push(name.clone());
                spec.sys_init.push(Expr::var(name.clone()).not());
                let prev = if k == 0 {
                    Expr::True
                } else {
                    Expr::next(format!("seen_{}", k - 1))
                };
                let becomes = Expr::var(name.clone()).or(prev.and(in_any(stop, true)));
                spec.sys_trans.push(Expr::next(name.clone()).iff(becomes));
                seen = Expr::var(name);
            }
            spec.sys_liveness.push(settled(if before.is_empty() {
                arrived(last)
            } else {
                arrived(last).and(seen)
            }));
        }
    }
    spec
}

/// "In one of the targets, commanding to stay there."
fn arrived(targets: &[String]) -> Expr {
    Expr::any(targets.iter().map(|t| Expr::var(input(t)).and(Expr::var(output(t)))))
}

/// The regions where `object` is known to be.
pub fn object_regions(world: &World, object: &str) -> Vec<String> {
    world
        .regions()
        .iter()
        .filter(|r| {
            world
                .knowledge(&crate::world::Atom::object_in(object, r.id.clone()))
                .map(|k| k == Knowledge::True)
                .unwrap_or(false)
        })
        .map(|r| r.id.clone())
        .collect()
}
