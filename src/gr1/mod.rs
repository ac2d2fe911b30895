//! The symbolic GR(1) solver.
//!
//! **Architecture invariant:** `gr1` knows nothing of tokio, English, worlds or robots; it
//! takes a [`Spec`] and returns an [`Outcome`]. Only `gr1::bdd` names the BDD library.
//!
//! ```
//! use specrepair::{gr1, spec};
//! let s = spec::slugsin::parse("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ x' y'\n").unwrap();
//! let out = gr1::synthesize(&s, &gr1::Options::default());
//! assert!(out.is_realizable());
//! ```

mod bdd;
mod counter;
mod enumerated;
// A namespace of free functions over explicit states (`explicit::eval`), used as such.
pub mod explicit;
mod solve;
mod strategy;

pub use bdd::{Exceeded, work_clock};
pub use counter::CounterStrategy;
pub use solve::{
    CLUSTER_NODES, ENUMERATE_MIN_VARIABLES, GROW_AFTER, GROW_AFTER_CLI, Options, Reordering, Semantics, WORK_PER_SECOND,
};
pub use strategy::{Node, Strategy};

use crate::spec::Spec;
use bdd::OrderHint;
use std::sync::Arc;
use std::time::Instant;

/// A solved game, kept so that strategies can be extracted on demand.
pub struct Solved {
    /// The symbolic game.
    pub(crate) game: solve::Game,
    /// The system's winning region and preferred transitions.
    solution: Solution,
    semantics: Semantics,
    /// What it was solved from, to solve it again in a larger node table when an extraction
    /// outgrows this one.
    origin: Origin,
}

/// How a game was solved.
enum Solution {
    /// Symbolically: the winning region and slugs' strategy data as BDDs.
    Symbolic(solve::Winning),
    /// On its enumerated reachable states.
    Enumerated(enumerated::Solution),
}

/// The inputs of a solve, kept in [`Solved`].
struct Origin {
    spec: Arc<Spec>,
    /// The caller's options (`node_limit` is the caller's, not this table's).
    opts: Options,
    /// The caller's deadline.
    deadline: Option<Instant>,
    hint: Arc<OrderHint>,
    /// This solve's node table.
    capacity: usize,
}

/// How synthesis ended. Running out of budget is an outcome, not an error.
pub enum Outcome {
    /// Every admissible environment can be answered; a strategy can be extracted.
    Realizable(Solved),
    /// Some environment defeats every system; a counterstrategy can be extracted.
    Unrealizable(Solved),
    /// The node or time budget ran out first.
    BudgetExceeded {
        /// Which budget.
        exceeded: Exceeded,
        /// Live BDD nodes when it stopped (0 if unknown).
        nodes: usize,
        /// Seconds spent.
        seconds: f64,
    },
}

impl Outcome {
    /// Whether the verdict is "realizable".
    pub fn is_realizable(&self) -> bool {
        matches!(self, Outcome::Realizable(_))
    }

    /// `Some(true)` realizable, `Some(false)` unrealizable, `None` budget exceeded.
    pub fn verdict(&self) -> Option<bool> {
        match self {
            Outcome::Realizable(_) => Some(true),
            Outcome::Unrealizable(_) => Some(false),
            Outcome::BudgetExceeded { .. } => None,
        }
    }
}

/// Node tables tried in turn, up to `Options::node_limit`. Creating a manager costs time in
/// proportion to its apply cache, so small specs (the dialogue solves many) start small, and
/// mid-sized ones run in a table whose cache suits them (see [`GROW_AFTER`]). An
/// attempt that can still grow gives up as soon as its table stays 60% full after a garbage
/// collection: without that, a table that is almost big enough thrashes the collector before
/// it fails (moving_obstacle 32x32: 6.4 s lost in a 2^20 table, then 2.2 s in the full one);
/// or once it has run `Options::grow_after` (CPU time of the solving thread).
const CAPACITIES: [usize; 2] = [1 << 16, 1 << 20];

/// Runs `f` with growing node capacities, each larger than `above`, until it succeeds or the
/// node limit is reached. Each attempt starts from the variable order the previous one found
/// (`hint`) and gets the time left until `deadline`.
fn with_growing_table<T>(
    opts: &Options,
    deadline: Option<Instant>,
    above: usize,
    hint: &Arc<OrderHint>,
    mut f: impl FnMut(&Options, Arc<OrderHint>) -> bdd::R<T>,
) -> bdd::R<T> {
    let mut caps = CAPACITIES
        .iter()
        .copied()
        .filter(|&c| c > above && c < opts.node_limit)
        .chain([opts.node_limit]);
    let mut cap = caps.next().unwrap_or(opts.node_limit);
    loop {
        let mut o = opts.clone();
        o.node_limit = cap;
        o.time_limit = deadline.map(|d| d.saturating_duration_since(Instant::now()));
        if cap < opts.node_limit {
            o.threads = 1;
        }
        hint.set_give_up((cap < opts.node_limit).then_some(opts.grow_after));
        match f(&o, hint.clone()) {
            Err(Exceeded::Nodes) if cap < opts.node_limit => cap = caps.next().unwrap_or(opts.node_limit),
            r => return r,
        }
    }
}

/// Decides realizability of `spec` (and prepares strategy extraction).
pub fn synthesize(spec: &Spec, opts: &Options) -> Outcome {
    // A cancelled solve need not copy the spec first (a 576-region robot spec: 0.3 s).
    if opts.cancelled() {
        return Outcome::BudgetExceeded {
            exceeded: Exceeded::Time,
            nodes: 0,
            seconds: 0.0,
        };
    }
    let deadline = opts.time_limit.map(|d| Instant::now() + d);
    synthesize_above(
        &Arc::new(spec.clone()),
        opts,
        deadline,
        0,
        &Arc::new(OrderHint::default()),
    )
}

/// [`synthesize`] in node tables larger than `above`.
fn synthesize_above(
    spec: &Arc<Spec>,
    opts: &Options,
    deadline: Option<Instant>,
    above: usize,
    hint: &Arc<OrderHint>,
) -> Outcome {
    let start = Instant::now();
    let run = |o: &Options, hint: Arc<OrderHint>| -> bdd::R<Outcome> {
        let mut game = solve::Game::with_hint(spec, o, hint.clone())?;
        let (ok, solution) = match solve_enumerated(&game, o)? {
            Some(e) => (e.realizable, Solution::Enumerated(e)),
            None => {
                // An unrealizable verdict needs no strategy data (counterstrategies come from
                // the environment's own fixpoint), so the standard fixpoint may stop as soon
                // as the verdict is known. The cooperative one runs to the end: the goals it
                // appends are part of the solved game.
                let winning = if o.cooperative {
                    solve::winning_cooperative(&mut game, None)?
                } else {
                    solve::winning_standard(&game, true, Some(o.semantics))?
                };
                let ok = solve::initially_winning(&game, &winning.positions, o.semantics)?;
                (ok, Solution::Symbolic(winning))
            }
        };
        game.b.mark_solved();
        let solved = Solved {
            game,
            solution,
            semantics: o.semantics,
            origin: Origin {
                spec: Arc::clone(spec),
                opts: opts.clone(),
                deadline,
                hint,
                capacity: o.node_limit,
            },
        };
        Ok(if ok {
            Outcome::Realizable(solved)
        } else {
            Outcome::Unrealizable(solved)
        })
    };
    match with_growing_table(opts, deadline, above, hint, run) {
        Ok(o) => o,
        Err(e) => Outcome::BudgetExceeded {
            exceeded: e,
            nodes: 0,
            seconds: start.elapsed().as_secs_f64(),
        },
    }
}

/// `game` solved on its enumerated states ([`enumerated`]), when `opts` let it be and it has
/// few enough of them.
fn solve_enumerated(game: &solve::Game, opts: &Options) -> bdd::R<Option<enumerated::Solution>> {
    if opts.enumerate && !opts.cooperative && game.b.names.len() >= opts.enumerate_min_variables {
        enumerated::solve(game, opts.semantics)
    } else {
        Ok(None)
    }
}

/// Decides realizability only (no strategy data kept; faster).
pub fn realizable(spec: &Spec, opts: &Options) -> Result<bool, Exceeded> {
    let deadline = opts.time_limit.map(|d| Instant::now() + d);
    with_growing_table(opts, deadline, 0, &Arc::new(OrderHint::default()), |opts, hint| {
        let mut game = solve::Game::with_hint(spec, opts, hint)?;
        if let Some(e) = solve_enumerated(&game, opts)? {
            return Ok(e.realizable);
        }
        let w = if opts.cooperative {
            solve::winning_cooperative(&mut game, Some(opts.semantics))?
        } else {
            solve::winning_standard(&game, false, Some(opts.semantics))?
        };
        solve::initially_winning(&game, &w.positions, opts.semantics)
    })
}

impl Solved {
    /// The explicit-state strategy (meaningful when realizable).
    pub fn strategy(&self) -> Result<Strategy, Exceeded> {
        self.in_larger_table(|s| match &s.solution {
            Solution::Symbolic(w) => strategy::extract(&s.game, w),
            Solution::Enumerated(e) => Ok(e.strategy(&s.game)),
        })
    }

    /// The size of the enumerated game (states, transitions) when it was solved on its
    /// reachable states (the `enumerated` module), `None` when symbolically.
    pub fn enumerated(&self) -> Option<(usize, usize)> {
        match &self.solution {
            Solution::Enumerated(e) => Some((e.states(), e.transitions())),
            Solution::Symbolic(_) => None,
        }
    }

    /// The explicit counterstrategy (meaningful when unrealizable). It is computed on the
    /// standard (non-cooperative) game, as slugs does.
    pub fn counterstrategy(&self) -> Result<CounterStrategy, Exceeded> {
        self.in_larger_table(|s| {
            let w = counter::env_winning(&s.game)?;
            counter::extract(&s.game, &w)
        })
    }

    /// Whether the environment's own fixpoint agrees that it wins (a self-check of the
    /// solver: always `!realizable` for a correct implementation).
    pub fn environment_wins(&self) -> Result<bool, Exceeded> {
        self.in_larger_table(|s| {
            let w = counter::env_winning(&s.game)?;
            counter::env_wins_initially(&s.game, &w.positions, s.semantics)
        })
    }

    /// Runs `f` on this solve; if it outgrows the node table (a strategy can need many more
    /// nodes than the fixpoint: cinderella n5c2_7_by_4 fits the 2^16 table to solve, not to
    /// extract), solves again in the next larger table, up to the caller's node limit, and
    /// runs `f` there.
    fn in_larger_table<T>(&self, f: impl Fn(&Solved) -> Result<T, Exceeded>) -> Result<T, Exceeded> {
        match f(self) {
            Err(Exceeded::Nodes) if self.origin.capacity < self.origin.opts.node_limit => {
                let o = &self.origin;
                // The fixpoint need not run again: the next attempt starts from its result.
                if let Solution::Symbolic(w) = &self.solution {
                    solve::restart_from(&self.game, w, o.opts.cooperative);
                }
                match synthesize_above(&o.spec, &o.opts, o.deadline, o.capacity, &o.hint) {
                    Outcome::Realizable(s) | Outcome::Unrealizable(s) => s.in_larger_table(f),
                    Outcome::BudgetExceeded { exceeded, .. } => Err(exceeded),
                }
            }
            r => r,
        }
    }
}
