//! The enumeration baseline (`--repair search`): candidate sets of 1, 2 and 3 facts, each
//! checked by a full synthesis, in the paper's order or by the prior. Kept so that the guided
//! engine's gain is measured side by side (`cargo bench --bench dialogue`), and as the
//! fallback when a guided candidate fails its verification.

use super::{
    Config, Diagnosis, Prices, Reason, Task, candidates, cost, hypothetical, realizable, spec_for, uses_prior,
};
use crate::gr1::{self, Options};
use crate::world::{Atom, Fact, World};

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
        let prices = Prices::new(world, cfg.prior);
        let c: Vec<f64> = cands.iter().map(|a| prices.cost(a)).collect();
        // Stable: equal costs keep size-then-queue order.
        sets.sort_by(|a, b| {
            let ca: f64 = a.iter().map(|&i| c[i]).sum();
            let cb: f64 = b.iter().map(|&i| c[i]).sum();
            ca.total_cmp(&cb)
        });
    }
    sets
}

/// Node budget of the optimistic-world shortcut in [`repair`].
const OPTIMISTIC_NODES: usize = 1 << 22;

/// The enumeration for a task known to be unrealizable in `world`: the facts to ask about,
/// or why nothing can help (never [`Diagnosis::Realizable`]). `hopeless` explains a task that
/// no set of facts can repair (`None`: some set could, beyond the search).
pub(super) fn repair(
    world: &World,
    start: &str,
    task: &Task,
    cfg: &Config,
    hopeless: &dyn Fn() -> Result<Option<Reason>, gr1::Exceeded>,
) -> Result<Diagnosis, gr1::Exceeded> {
    let cands = candidates(world, start, task, cfg)?;
    // If even the world where every unknown fact holds does not work, nothing will. This is a
    // shortcut only: with many regions the all-connected world is the costliest to solve, so
    // it gets a smaller node budget and, past it, the search goes on.
    let optimistic = hypothetical(world, &cands.iter().collect::<Vec<_>>());
    let hopeful = match &optimistic {
        Some(w) => {
            let opts = Options {
                node_limit: cfg.solver().node_limit.min(OPTIMISTIC_NODES),
                ..cfg.solver()
            };
            match gr1::realizable(&spec_for(w, start, task), &opts) {
                Ok(r) => r,
                Err(gr1::Exceeded::Nodes) => true,
                Err(e) => return Err(e),
            }
        }
        // The candidates contradict each other (an object in two places): no shortcut.
        None => true,
    };
    let too_many = Reason::TooManyFacts { max: cfg.max_facts };
    if !hopeful {
        return Ok(Diagnosis::Hopeless(hopeless()?.unwrap_or(too_many)));
    }
    let mut budget = cfg.max_syntheses;
    for set in candidate_sets(world, &cands, cfg) {
        if budget == 0 {
            return Ok(Diagnosis::Hopeless(Reason::TooManyPossibilities {
                syntheses: cfg.max_syntheses,
            }));
        }
        budget -= 1;
        let atoms: Vec<&Atom> = set.iter().map(|&i| &cands[i]).collect();
        // Minimal by construction: every proper subset costs no more and, at equal cost, is
        // smaller, so it came earlier in the (stable) order and was not realizable.
        let Some(w) = hypothetical(world, &atoms) else { continue };
        if realizable(&w, start, task, cfg)? {
            let mut facts: Vec<Fact> = atoms.iter().map(|a| (*a).clone().holds()).collect();
            // Ask the likeliest fact first.
            facts.sort_by(|a, b| cost(world, &a.atom, cfg.prior).total_cmp(&cost(world, &b.atom, cfg.prior)));
            return Ok(Diagnosis::Ask(facts));
        }
    }
    Ok(Diagnosis::Hopeless(hopeless()?.unwrap_or(too_many)))
}
