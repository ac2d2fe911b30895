//! Realizability: the Piterman–Pnueli–Sa'ar fixpoint in slugs' transition form,
//!
//! ```text
//! W = νZ. ⋀_j μY. ⋁_i νX. cox( G_j ∧ Z' ∨ Y' ∨ ¬A_i ∧ X' )
//! ```
//!
//! where `cox(T) = ∀x'. (ρ_e → ∃y'. ρ_s ∧ T)`: the environment moves first and the system
//! answers having seen the move (Mealy). `G_j` are the system goals (liveness guarantees),
//! `A_i` the environment goals (liveness assumptions), `ρ_e`/`ρ_s` the transition relations.
//! With `cooperative`, slugs' `--cooperativeGR1Strategy` variant is computed instead: the
//! system may only use transitions after which the environment can still move, and it must
//! keep a way open for the environment to reach its own goals.

use super::bdd::ops::Ops;
use super::bdd::{Bdds, Exceeded, F, OrderHint, R};
use crate::spec::Spec;
use std::sync::Arc;
use std::time::Duration;

/// How initial states are quantified.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Semantics {
    /// slugs' default: `∀x0. θe(x0) → ∃y0. θs(x0,y0) ∧ W(x0,y0)`.
    #[default]
    Standard,
    /// `--sysInitRoboticsSemantics`: `∀x0 ∀y0. θe(x0) ∧ θs(x0,y0) → W(x0,y0)`.
    Robotics,
}

/// Solver configuration. `Options::default()` is slugs' default behaviour.
#[derive(Clone, Debug)]
pub struct Options {
    /// Initial-state semantics (default: [`Semantics::Standard`]).
    pub semantics: Semantics,
    /// slugs' `--cooperativeGR1Strategy` (default: false).
    pub cooperative: bool,
    /// Maximum number of BDD nodes (default: 2^25, about 1 GiB of node table).
    pub node_limit: usize,
    /// Wall-clock budget (default: none).
    pub time_limit: Option<Duration>,
    /// Variable reordering (default: [`Reordering::Auto`]).
    pub reordering: Reordering,
    /// The lines of ρe are merged into clusters of at most this many BDD nodes for the
    /// controllable predecessor when the whole relation is large (default:
    /// [`CLUSTER_NODES`]; 0 always partitions, one line per cluster).
    pub cluster_nodes: usize,
    /// How much work (BDD nodes created, and nodes moved by sifting) an attempt in a node
    /// table smaller than `node_limit` may do before it gives up and starts again in the next
    /// larger table (default: [`GROW_AFTER`]; see `gr1::with_growing_table`). Work, not time,
    /// so that the machine's load does not change the path a solve takes.
    pub grow_after: u64,
    /// Worker threads that share each BDD operation in the full-size node table (default 1;
    /// the smaller tables always run on one). Wall time against CPU time, measured on the
    /// 2-core box with 2 threads: moving_obstacle 64x64_27 13.1 → 9.2 s wall (12.2 → 13.8 s
    /// user), 96x96_44 decided in 187 s wall (353 s CPU; 244 s CPU on one thread), factory
    /// 5x5_2_10errors 7.6 → 7.7 s wall.
    pub threads: u32,
    /// Solve on the enumerated reachable states when there are few of them (default true;
    /// see the `gr1::enumerated` module). Not for the cooperative strategy.
    pub enumerate: bool,
    /// Specs with fewer variables (bits) than this are not enumerated (default
    /// [`ENUMERATE_MIN_VARIABLES`]): the symbolic solver is fast on them.
    pub enumerate_min_variables: usize,
    /// Set it (from another thread) to stop the solve as if its time limit had passed: the
    /// outcome is [`Exceeded::Time`], at the next check between BDD operations (default:
    /// none). For a caller that gives up on the result, e.g. a client gone mid-turn.
    pub cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
}

/// Default for [`Options::enumerate_min_variables`]. An enumeration that finds its game too
/// large gives up within 16 states and 64 transitions per variable, which costs next to
/// nothing: on the 71 corpus files that solve in under 20 s, 6.25 s in all with it and 6.48 s
/// without (every difference within noise). Tiny specs gain nothing either way.
pub const ENUMERATE_MIN_VARIABLES: usize = 16;

/// Default for [`Options::grow_after`]. A smaller table saves more than the setup of the full
/// one (its apply cache costs about 60 ms): mid-sized specs run faster in it (the 154 corpus
/// rows slugs decides within a minute: 31 s in all when every spec that outgrows 2^16 nodes
/// goes straight to the full table, 24 s with the 2^20 table between). But a spec that needs
/// the full table loses the time until the smaller attempt gives up. About 5 s of work suits
/// the dialogue, which solves many mid-sized specs (session 5: its 64-region chain world's
/// candidate checks ran 1–5 s in the 2^20 table; with 1 s, 15 s to the first question
/// instead of 7–9 s). Until session 10 this was CPU time, which a loaded machine inflates.
pub const GROW_AFTER: u64 = 5 * WORK_PER_SECOND;

/// [`Options::grow_after`] for `specrepair synth`, which solves one spec per process.
pub const GROW_AFTER_CLI: u64 = 2 * WORK_PER_SECOND;

/// About how much work ([`Options::grow_after`]) the solver does per second of CPU time on
/// the development box, to state the work budgets in familiar terms. It depends on the spec:
/// measured 1.3 M/s in moving_obstacle 24x24's fixpoint (quantifications that create few
/// nodes), 6–7 M/s in factory_assembly, 9.5 M/s in a sifting pass.
pub const WORK_PER_SECOND: u64 = 4_000_000;

/// When the solver sifts its variable order (moves groups of variables to their best levels).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Reordering {
    /// Sift the formula lines when they are not tiny, and reorder dynamically while the
    /// transition relations are conjoined.
    #[default]
    Auto,
    /// Keep the static order.
    Off,
    /// Sift before and after building the relations whatever their size (for tests).
    Always,
}

impl Options {
    /// Whether [`Options::cancel`] is set.
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            semantics: Semantics::Standard,
            cooperative: false,
            node_limit: 1 << 25,
            time_limit: None,
            reordering: Reordering::Auto,
            cluster_nodes: CLUSTER_NODES,
            grow_after: GROW_AFTER,
            threads: 1,
            enumerate: true,
            enumerate_min_variables: ENUMERATE_MIN_VARIABLES,
            cancel: None,
        }
    }
}

/// Specs whose formula lines (with goals and initial conditions) have fewer BDD nodes than
/// this start in the static order without a first sifting pass: it would cost more than it
/// saves (the dialogue's small robot specs are solved many times per repair).
const INITIAL_SIFT_MIN_NODES: usize = 2000;

/// The symbolic game built from a specification (crate-internal: its BDDs are the BDD
/// library's types, which are not public API).
pub(crate) struct Game {
    /// Manager and variable bookkeeping.
    pub b: Bdds,
    /// θe
    pub init_env: F,
    /// θs
    pub init_sys: F,
    /// ρe
    pub safety_env: F,
    /// ρs
    pub safety_sys: F,
    /// Environment goals (at least one).
    pub assumptions: Vec<F>,
    /// System goals (at least one; the cooperative variant appends one per assumption).
    pub guarantees: Vec<F>,
    /// The split of the relations that [`Game::cox`] works with (see there).
    step: Step,
}

/// The transition relations split for the controllable predecessor: the lines of a relation
/// that mention no next-state variable are state invariants, and pulling them out of the
/// quantified products keeps the intermediate results small (in moving_obstacle the
/// collision line of ρs, a comparison of two integers over current variables, otherwise
/// multiplies `∃y'. ρs ∧ T` by up to 30x).
struct Step {
    /// ρe's lines without next-state variables (`Ec`).
    env_now: F,
    /// The other lines of ρe (`Er`), as clusters in quantification order.
    env_parts: Vec<Part>,
    /// Cube of the next inputs that no line of `Er` mentions.
    env_free: F,
    /// The other lines of ρs (`Sr`).
    sys_next: F,
    /// `Sc ∨ ∀x'. ¬Er`, where `Sc` are ρs's lines without next-state variables.
    keep: F,
}

impl Game {
    /// Builds the BDDs of `spec`.
    #[cfg(test)]
    pub fn new(spec: &Spec, opts: &Options) -> R<Game> {
        Game::with_hint(spec, opts, Arc::default())
    }

    /// [`Game::new`], starting from the variable order an earlier attempt left in `hint`
    /// (and leaving the order it finds there).
    pub fn with_hint(spec: &Spec, opts: &Options, hint: Arc<OrderHint>) -> R<Game> {
        let t0 = std::time::Instant::now();
        let b = Bdds::new(
            spec,
            opts.node_limit,
            opts.threads,
            opts.time_limit,
            hint,
            opts.cancel.clone(),
        )?;
        let goals = |es: &[crate::spec::Expr]| -> R<Vec<F>> {
            if es.is_empty() {
                Ok(vec![b.t()])
            } else {
                es.iter().map(|e| b.expr(e)).collect()
            }
        };
        let assumptions = goals(&spec.env_liveness)?;
        let guarantees = goals(&spec.sys_liveness)?;
        let init_env = b.conj(&spec.env_init)?;
        let init_sys = b.conj(&spec.sys_init)?;
        let lines = |es: &[crate::spec::Expr]| -> R<Vec<F>> { es.iter().map(|e| b.expr(e)).collect() };
        let (env_now, env_whole, sys_now, sys_next) = if opts.reordering == Reordering::Off {
            // No sifting between building the lines and conjoining them, so each line is
            // conjoined as soon as it is built and dies: the 128 lines of ρe of a 128-region
            // robot spec hold 117k nodes all together (they outgrew the first node table,
            // and the solve started again in the next one), their conjunction 1,269.
            let (env_now, env_whole) = conjoin_split(&b, &spec.env_trans)?;
            let (sys_now, sys_next) = conjoin_split(&b, &spec.sys_trans)?;
            (env_now, env_whole, sys_now, sys_next)
        } else {
            let env_lines = lines(&spec.env_trans)?;
            let sys_lines = lines(&spec.sys_trans)?;
            // Sift the separate lines (cheap: small BDDs) before conjoining them: the static
            // order only guesses, and the relations are what every fixpoint step works on.
            let auto = opts.reordering == Reordering::Auto;
            let worth_sifting = b.node_count() >= INITIAL_SIFT_MIN_NODES;
            if opts.reordering == Reordering::Always || auto && !b.hinted && worth_sifting {
                b.reorder();
            }
            b.enable_reordering();
            let (env_now, env_next) = split_now(&b, env_lines)?;
            let env_whole = b.and_all(env_next.into_iter().map(Ok))?;
            let (sys_now, sys_next) = split_now(&b, sys_lines)?;
            let sys_next = b.and_all(sys_next.into_iter().map(Ok))?;
            (env_now, env_whole, sys_now, sys_next)
        };
        let safety_env = env_now.and(&env_whole)?;
        let safety_sys = sys_now.and(&sys_next)?;
        // Reordering during the fixpoint was measured to cost more than it gains (e.g.
        // moving_obstacle 24x24: 0.6 s without, 3.9 s with): the order that keeps the
        // relations small is the one every step needs.
        b.disable_reordering();
        let (env_free, env_parts) = if opts.cluster_nodes > 0 && b.size(&env_whole) <= PARTITION_MIN_NODES {
            let quantify = b.cube_post_in.clone();
            (
                b.t(),
                vec![Part {
                    rel: env_whole.clone(),
                    quantify,
                }],
            )
        } else {
            // The clusters start again from the separate lines of `Er`.
            let (_, env_next) = split_now(&b, lines(&spec.env_trans)?)?;
            schedule(&b, &env_next, opts.cluster_nodes)?
        };
        let keep = sys_now.or(&b.exists(&env_whole, &b.cube_post_in)?.not()?)?;
        let step = Step {
            env_now,
            env_parts,
            env_free,
            sys_next,
            keep,
        };
        if opts.reordering == Reordering::Always {
            b.reorder();
        }
        let game = Game {
            init_env,
            init_sys,
            safety_env,
            safety_sys,
            assumptions,
            guarantees,
            step,
            b,
        };
        tracing::debug!(
            seconds = t0.elapsed().as_secs_f64(),
            work = game.b.work(),
            nodes = game.b.node_count(),
            env_trans = game.b.size(&game.safety_env),
            sys_trans = game.b.size(&game.safety_sys),
            "game built"
        );
        game.b.tick()?;
        Ok(game)
    }
}

/// Splits formula lines into the conjunction of those that mention no next-state variable
/// and the list of the others.
fn split_now(b: &Bdds, lines: Vec<F>) -> R<(F, Vec<F>)> {
    let mut now = Vec::new();
    let mut next = Vec::new();
    for l in lines {
        if b.exists(&l, &b.cube_post)? == l {
            now.push(l);
        } else {
            next.push(l);
        }
    }
    Ok((b.and_all(now.into_iter().map(Ok))?, next))
}

/// [`split_now`] and the conjunction of each part, one line at a time (each line's BDD is
/// dropped once conjoined; the conjunctions run in the lines' order, as there).
fn conjoin_split(b: &Bdds, es: &[crate::spec::Expr]) -> R<(F, F)> {
    let (mut now, mut next) = (b.t(), b.t());
    for e in es {
        b.tick()?;
        let l = b.expr(e)?;
        if b.exists(&l, &b.cube_post)? == l {
            now = now.and(&l)?;
        } else {
            next = next.and(&l)?;
        }
    }
    Ok((now, next))
}

/// One cluster of a conjunctively partitioned relation and the next-state inputs that no
/// later cluster mentions (quantified right after it is conjoined).
struct Part {
    rel: F,
    quantify: F,
}

/// Lines are conjoined into one cluster while it stays below this many nodes (the
/// threshold of Ranjan et al.'s IWLS'95 partitioned image computation).
pub const CLUSTER_NODES: usize = 5000;

/// ρe is partitioned only when the whole relation has more nodes than this; below, one pass
/// over the whole relation is cheaper (factory_assembly 7x3: the clusters, 2x the nodes of
/// the relation, overflowed the first node table and cost a restart, 0.07 s -> 1.2 s).
const PARTITION_MIN_NODES: usize = 50_000;

/// Orders and clusters the lines of `Er` for early quantification (Ranjan et al., IWLS'95):
/// greedily, the line with the most next-state inputs that no other remaining line mentions
/// comes next; consecutive lines are then merged while a cluster stays under `max_nodes`.
/// Returns the cube of the next inputs no line mentions and the clusters.
fn schedule(b: &Bdds, lines: &[F], max_nodes: usize) -> R<(F, Vec<Part>)> {
    let ni = b.n_inputs;
    let mut support: Vec<Vec<bool>> = Vec::with_capacity(lines.len());
    for l in lines {
        let mut s = Vec::with_capacity(ni);
        for v in &b.post[..ni] {
            s.push(b.exists(l, v)? != *l);
        }
        support.push(s);
    }
    let mut rest: Vec<usize> = (0..lines.len()).collect();
    let mut order = Vec::with_capacity(lines.len());
    while !rest.is_empty() {
        let mut count = vec![0usize; ni];
        for &k in &rest {
            for (c, &m) in count.iter_mut().zip(&support[k]) {
                *c += usize::from(m);
            }
        }
        let key = |k: usize| {
            let private = (0..ni).filter(|&v| support[k][v] && count[v] == 1).count();
            let total = support[k].iter().filter(|&&m| m).count();
            (private, std::cmp::Reverse(total), std::cmp::Reverse(k))
        };
        let at = (0..rest.len()).max_by_key(|&i| key(rest[i])).unwrap_or(0);
        order.push(rest.remove(at));
    }
    let mut clusters: Vec<(F, Vec<bool>)> = Vec::new();
    for k in order {
        b.tick()?;
        if let Some((rel, sup)) = clusters.last_mut() {
            let joined = rel.and(&lines[k])?;
            if b.size(&joined) <= max_nodes {
                *rel = joined;
                for (m, &n) in sup.iter_mut().zip(&support[k]) {
                    *m |= n;
                }
                continue;
            }
        }
        clusters.push((lines[k].clone(), support[k].clone()));
    }
    let cube = |vars: &mut dyn Iterator<Item = usize>| b.cube(vars.map(|v| &b.post[v]));
    let mut later = vec![false; ni];
    let mut parts = Vec::with_capacity(clusters.len());
    for (rel, sup) in clusters.into_iter().rev() {
        let quantify = cube(&mut (0..ni).filter(|&v| sup[v] && !later[v]))?;
        for (l, m) in later.iter_mut().zip(&sup) {
            *l |= m;
        }
        parts.push(Part { rel, quantify });
    }
    parts.reverse();
    let free = cube(&mut (0..ni).filter(|&v| !later[v]))?;
    Ok((free, parts))
}

impl Game {
    /// The controllable predecessor `cox(T) = ∀x'. ρe → ∃y'. ρs ∧ T` (`T` over current and
    /// next variables), computed on the split relations as
    /// `¬Ec ∨ (Sc ∨ ∀x'. ¬Er) ∧ ¬∃x'. Er ∧ ¬∃y'. Sr ∧ T`, which is equal because `Ec` and
    /// `Sc` mention no next-state variable; the `∃x'` runs over the clusters of `Er`, each
    /// input quantified as soon as no later cluster mentions it.
    pub fn cox(&self, t: &F) -> R<F> {
        let b = &self.b;
        let ex = b.and_exists(t, &self.step.sys_next, &b.cube_post_out)?;
        self.step
            .keep
            .and(&self.escape(&ex)?.not()?)?
            .or(&self.step.env_now.not()?)
    }

    /// `∀x'. ρe → q` (`q` over current variables and next inputs), as
    /// `¬Ec ∨ ¬∃x'. Er ∧ ¬q` over the clusters of `Er`.
    pub fn env_forall(&self, q: &F) -> R<F> {
        self.escape(q)?.not()?.or(&self.step.env_now.not()?)
    }

    /// `∃x'. Er ∧ ¬q`: the states where the environment has a move (allowed by `Er`) that
    /// leaves `q`, each next input quantified as soon as no later cluster mentions it.
    fn escape(&self, q: &F) -> R<F> {
        let b = &self.b;
        let mut out = b.exists(&q.not()?, &self.step.env_free)?;
        for p in &self.step.env_parts {
            out = b.and_exists(&out, &p.rel, &p.quantify)?;
        }
        Ok(out)
    }
}

/// The result of the fixpoint computation.
pub(crate) struct Winning {
    /// The winning positions `W` (over current variables).
    pub positions: F,
    /// slugs' `strategyDumpingData`: preferred transitions per goal, best first.
    pub data: Vec<(usize, F)>,
}

/// Standard GR(1) fixpoint. With `keep`, records the transitions for strategy extraction.
///
/// With `early`, stops as soon as the current `Z` (an over-approximation of `W`, since `νZ`
/// only shrinks) fails the initial-state check under that semantics: the verdict is then
/// already "unrealizable" and the returned positions fail the check too (an
/// over-approximation of `W`, and the strategy data is incomplete, so neither may be used for
/// anything but the verdict).
///
/// Fixpoint recycling (slugs' `--fixedPointRecycling`): the inner `νX` for goal `j`, `μY`
/// step `r` and assumption `i` starts from its value in the previous `Z` iteration instead of
/// from true. That value is a fixpoint of the previous (pointwise larger) operator, so it is
/// a post-fixpoint of the current one and lies above its greatest fixpoint; iterating from it
/// therefore descends to the same greatest fixpoint, usually in far fewer steps.
///
/// An attempt that runs out of nodes leaves its current `Z` and memo for the next attempt (in
/// a larger table), which continues from there: every `Z` the iteration passes lies above the
/// greatest fixpoint, so starting from one reaches the same fixpoint.
pub(crate) fn winning_standard(g: &Game, keep: bool, early: Option<Semantics>) -> R<Winning> {
    let (mut z, mut memo) = match Resume::take(g)? {
        Some(Resume::Standard(z, memo)) => (z, memo),
        _ => (g.b.t(), vec![Vec::new(); g.guarantees.len()]),
    };
    let out = standard_rounds(g, keep, early, &mut z, &mut memo);
    if matches!(out, Err(Exceeded::Nodes)) && g.b.can_grow() {
        Resume::Standard(z, memo).save(g);
    }
    out
}

/// A fixpoint's state, handed to the next attempt at the same game (in a larger table)
/// through the order hint ([`Bdds::save_checkpoint`]).
enum Resume {
    /// [`winning_standard`]'s `Z` and `νX` memo (`memo[j][r][i]`).
    Standard(F, Vec<Vec<Vec<F>>>),
    /// [`winning_cooperative`]'s `Z`.
    Cooperative(F),
}

/// Tags of the two kinds in [`Exported::meta`](super::bdd::Exported::meta): `[STANDARD, goals, assumptions, steps of
/// goal 0, …]` or `[COOPERATIVE]`.
const STANDARD_CHECKPOINT: usize = 1;
const COOPERATIVE_CHECKPOINT: usize = 2;

impl Resume {
    /// Leaves this state for the next attempt.
    fn save(self, g: &Game) {
        let (roots, meta) = match self {
            Resume::Standard(z, memo) => {
                let mut meta = vec![STANDARD_CHECKPOINT, g.guarantees.len(), g.assumptions.len()];
                meta.extend(memo.iter().map(Vec::len));
                let roots: Vec<F> = std::iter::once(z).chain(memo.into_iter().flatten().flatten()).collect();
                (roots, meta)
            }
            Resume::Cooperative(z) => (vec![z], vec![COOPERATIVE_CHECKPOINT]),
        };
        let e = g.b.export(&roots, meta);
        tracing::debug!(nodes = e.len(), "fixpoint state saved for the next attempt");
        g.b.save_checkpoint(e);
    }

    /// The state the last attempt left for this game, if it fits the game's goals and
    /// assumptions. A table too small to rebuild it leaves it to the next one.
    fn take(g: &Game) -> R<Option<Resume>> {
        let Some(c) = g.b.take_checkpoint() else {
            return Ok(None);
        };
        let (n_g, n_a) = (g.guarantees.len(), g.assumptions.len());
        let standard = c.meta.len() == 3 + n_g && c.meta[..3] == [STANDARD_CHECKPOINT, n_g, n_a];
        if !standard && c.meta != [COOPERATIVE_CHECKPOINT] {
            return Ok(None);
        }
        let fs = match g.b.import(&c) {
            Ok(fs) => fs,
            Err(e) => {
                g.b.save_checkpoint(c);
                return Err(e);
            }
        };
        let mut it = fs.into_iter();
        let Some(z) = it.next() else { return Ok(None) };
        tracing::debug!(nodes = c.len(), z_nodes = g.b.size(&z), "fixpoint resumed");
        if !standard {
            return Ok(Some(Resume::Cooperative(z)));
        }
        let memo = c.meta[3..]
            .iter()
            .map(|&steps| (0..steps).map(|_| it.by_ref().take(n_a).collect()).collect())
            .collect();
        Ok(Some(Resume::Standard(z, memo)))
    }
}

/// Makes the next attempt at this game (in a larger table) start its fixpoint from `w`'s
/// positions (the winning region, or an over-approximation of it), as if an attempt had
/// stopped there.
pub(crate) fn restart_from(g: &Game, w: &Winning, cooperative: bool) {
    let z = w.positions.clone();
    if cooperative {
        Resume::Cooperative(z).save(g);
    } else {
        Resume::Standard(z, vec![Vec::new(); g.guarantees.len()]).save(g);
    }
}

/// The rounds of [`winning_standard`] from `z` and `memo` (`memo[j][r][i]`: the `νX` of goal
/// `j`, step `r`, assumption `i` in the previous round), both kept up to date.
fn standard_rounds(g: &Game, keep: bool, early: Option<Semantics>, z: &mut F, memo: &mut [Vec<Vec<F>>]) -> R<Winning> {
    let b = &g.b;
    let not_a: Vec<F> = g.assumptions.iter().map(|a| a.not()).collect::<R<_>>()?;
    let t0 = std::time::Instant::now();
    let mut round = 0usize;
    loop {
        b.tick()?;
        let mut data = Vec::new();
        let mut next_z = b.t();
        let z_post = b.swap(z)?;
        for (j, gj) in g.guarantees.iter().enumerate() {
            let mut live = gj.and(&z_post)?;
            let mut y = b.f();
            let prev = memo[j].clone();
            let mut cur: Vec<Vec<F>> = Vec::with_capacity(prev.len());
            loop {
                b.tick()?;
                let next_live = live.or(&b.swap(&y)?)?;
                // Same paths as in the last round: every νX below would come out as it did
                // then, so `good` would equal `y`.
                if !cur.is_empty() && next_live == live {
                    break;
                }
                live = next_live;
                let mut good = y.clone();
                let r = cur.len();
                let start = prev.get(r).or(prev.last());
                let mut xs = Vec::with_capacity(not_a.len());
                for (i, na) in not_a.iter().enumerate() {
                    let mut x = start.map_or_else(|| b.t(), |v| v[i].clone());
                    let mut last_paths = None;
                    // The operand of the step that reproduced `x`: the paths of the fixpoint.
                    let paths = loop {
                        b.tick()?;
                        let paths = if b.sat(na) {
                            live.or(&b.swap(&x)?.and(na)?)?
                        } else {
                            live.clone()
                        };
                        // Same operand as the step that produced `x` (e.g. `A_i` is true):
                        // the step would give `x` again.
                        if last_paths.as_ref() == Some(&paths) {
                            break paths;
                        }
                        let nx = g.cox(&paths)?;
                        if nx == x {
                            break paths;
                        }
                        x = nx;
                        last_paths = Some(paths);
                    };
                    if keep {
                        data.push((j, paths.and(&g.safety_sys)?));
                    }
                    good = good.or(&x)?;
                    xs.push(x);
                }
                cur.push(xs);
                if good == y {
                    break;
                }
                y = good;
            }
            memo[j] = cur;
            next_z = next_z.and(&y)?;
        }
        round += 1;
        tracing::debug!(
            round,
            seconds = t0.elapsed().as_secs_f64(),
            z_nodes = b.size(&next_z),
            live_nodes = b.node_count(),
            work = b.work(),
            "Z iteration"
        );
        if next_z == *z {
            return Ok(Winning {
                positions: next_z,
                data,
            });
        }
        if let Some(sem) = early
            && !initially_winning(g, &next_z, sem)?
        {
            return Ok(Winning {
                positions: next_z,
                data,
            });
        }
        *z = next_z;
    }
}

/// slugs' cooperative variant (`extensionCooperativeGR1Strategy`). Appends one goal per
/// assumption to `g.guarantees` (as slugs does), weakened at the end so that it is satisfied
/// whenever the environment leaves the paths towards its goal.
///
/// With `early`, stops as [`winning_standard`] does once the current `Z` fails the initial
/// check (`νZ` only shrinks here too, and both initial checks are monotone in `W`); the
/// game is then left without the appended goals, so only for realizability checks.
///
/// Like [`winning_standard`], an attempt that runs out of nodes leaves its current `Z` for the
/// next one, which continues from it.
pub(crate) fn winning_cooperative(g: &mut Game, early: Option<Semantics>) -> R<Winning> {
    let mut z = match Resume::take(g)? {
        Some(Resume::Cooperative(z)) => z,
        _ => g.b.t(),
    };
    let out = cooperative_rounds(g, early, &mut z);
    if matches!(out, Err(Exceeded::Nodes)) && g.b.can_grow() {
        Resume::Cooperative(z).save(g);
    }
    let (winning, towards) = out?;
    let Some(towards) = towards else {
        // Stopped early: the game keeps its goals.
        return Ok(winning);
    };
    let extra: Vec<F> = g
        .assumptions
        .iter()
        .zip(&towards)
        .map(|(a, t)| a.or(&t.not()?))
        .collect::<R<_>>()?;
    g.guarantees.extend(extra);
    Ok(winning)
}

/// The rounds of [`winning_cooperative`] from `z` (kept up to date): the winning data and,
/// unless it stopped early, the paths towards each assumption.
fn cooperative_rounds(g: &Game, early: Option<Semantics>, z: &mut F) -> R<(Winning, Option<Vec<F>>)> {
    let b = &g.b;
    let n_g = g.guarantees.len();
    let n_a = g.assumptions.len();
    let env_can_move = b.swap(&b.exists(&g.safety_env, &b.cube_post)?)?;
    let nde_sys = g.safety_sys.and(&env_can_move)?;
    let nde_env = nde_sys.and(&g.safety_env)?;
    let not_a: Vec<F> = g.assumptions.iter().map(|a| a.not()).collect::<R<_>>()?;
    let mut towards: Vec<F> = vec![b.f(); n_a];
    let mut data;
    loop {
        b.tick()?;
        data = Vec::new();
        let mut next_z = b.t();
        let z_post = b.swap(z)?;
        for j in 0..n_g {
            let mut live = g.guarantees[j].and(&z_post)?;
            let mut y = b.f();
            // For a verdict only (no strategy data): the cooperative `μ` of the `k`-th `νX`
            // step of assumption `i` in the previous `μY` step, to start the next one from.
            // Within one `Z` round everything grows with `Y` (`live`, and by induction the
            // `k`-th `X`), so the old least fixpoint lies below the new one and iterating from
            // it reaches the same fixpoint: one step per `Y` layer instead of a walk from
            // false each time (the 64-region robot spec: n² steps become n).
            let mut warm: Vec<Vec<F>> = vec![Vec::new(); not_a.len()];
            loop {
                b.tick()?;
                live = live.or(&b.swap(&y)?)?;
                let mut good = y.clone();
                for (i, na) in not_a.iter().enumerate() {
                    let mut x = b.t();
                    let mut found;
                    let mut progress;
                    let mut k = 0;
                    loop {
                        b.tick()?;
                        let mut coop = match early {
                            Some(_) => warm[i].get(k).cloned().unwrap_or_else(|| b.f()),
                            None => b.f(),
                        };
                        progress = vec![live.clone()];
                        loop {
                            b.tick()?;
                            found = live.or(&b.swap(&x.and(&coop)?)?.and(na)?)?.and(&nde_env)?;
                            if early.is_none() {
                                progress.push(found.clone());
                            }
                            let nc = b.and_exists(&g.safety_env, &found, &b.cube_post)?;
                            if nc == coop {
                                break;
                            }
                            coop = nc;
                        }
                        if early.is_some() {
                            if k < warm[i].len() {
                                warm[i][k] = coop;
                            } else {
                                warm[i].push(coop);
                            }
                        }
                        k += 1;
                        let nx = g.env_forall(&b.exists(&found, &b.cube_post_out)?)?;
                        if nx == x {
                            break;
                        }
                        x = nx;
                    }
                    good = good.or(&x)?;
                    if early.is_none() {
                        for p in &progress {
                            data.push((j, found.and(p)?));
                        }
                    }
                }
                if good == y {
                    break;
                }
                y = good;
            }
            next_z = next_z.and(&y)?;
        }
        for (k, a) in g.assumptions.iter().enumerate() {
            let j = n_g + k;
            let mut mu = b.f();
            let nz_post = b.swap(&next_z)?;
            let mut good = a.and(&nde_env)?.and(&next_z)?.and(&nz_post)?;
            loop {
                b.tick()?;
                data.push((j, good.clone()));
                let ws = b.exists(&good, &b.cube_post)?;
                good = good.or(&b.swap(&ws)?.and(&nde_env)?.and(&next_z)?)?;
                let nm = ws.or(&mu)?;
                if nm == mu {
                    break;
                }
                mu = nm;
            }
            next_z = next_z.and(&mu)?;
            towards[k] = good;
            data.push((j, nde_sys.and(&z_post)?));
        }
        if next_z == *z {
            break;
        }
        if let Some(sem) = early
            && !initially_winning(g, &next_z, sem)?
        {
            return Ok((
                Winning {
                    positions: next_z,
                    data,
                },
                None,
            ));
        }
        *z = next_z;
    }
    Ok((
        Winning {
            positions: z.clone(),
            data,
        },
        Some(towards),
    ))
}

/// Whether the initial condition is inside the winning region, under `sem`.
pub(crate) fn initially_winning(g: &Game, w: &F, sem: Semantics) -> R<bool> {
    let b = &g.b;
    let r = match sem {
        Semantics::Standard => {
            let sys = b.and_exists(w, &g.init_sys, &b.cube_pre_out)?;
            b.imp_forall(&g.init_env, &sys, &b.cube_pre_in)?
        }
        Semantics::Robotics => {
            let both = g.init_env.and(&g.init_sys)?;
            b.imp_forall(&both, w, &b.cube_pre)?
        }
    };
    Ok(b.valid(&r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gr1::bdd::ops::Ops;

    /// A game whose fixpoint takes many rounds and several `μY` steps: the environment may
    /// push `p` up (at most 20 times, and not forever), the system must keep `p` below 60 and
    /// return to 0 infinitely often.
    const PUSH: &str = "[INPUT]\nw\nc:0...20\n[OUTPUT]\np:0...63\n\
                        [ENV_INIT]\nc = 0\n[ENV_TRANS]\nw' -> c' = c + 1\n!w' -> c' = c\n\
                        [ENV_LIVENESS]\n!w\n[SYS_INIT]\np = 0\n\
                        [SYS_TRANS]\nw' -> p' = p + 1\n!w' -> (p' + 1 = p | p' = p)\np' < 60\n\
                        [SYS_LIVENESS]\np = 0\n";

    fn game(opts: &Options, hint: Arc<OrderHint>) -> Game {
        let spec = crate::spec::structured::parse(PUSH).expect("spec");
        Game::with_hint(&spec, opts, hint).expect("game")
    }

    /// `f` (of `from`) as a function of `to`.
    fn carry(from: &Game, to: &Game, f: &F) -> F {
        to.b.import(&from.b.export(std::slice::from_ref(f), Vec::new()))
            .expect("import")
            .remove(0)
    }

    /// The solver's own decisions (sifting passes, giving up a table) run on work, not time:
    /// the same solve does the same work and stops at the same point whether or not other
    /// threads load the machine (issue 17: with time, a busy box took another, slower path).
    #[test]
    fn work_does_not_depend_on_load() {
        // Embedded: the test reads nothing from the build tree at run time.
        let text = include_str!("../../tests/data/slugs/benchmarks/factory_assembly_5x3_1_0errors.slugsin");
        let spec = crate::spec::slugsin::parse(text).expect("spec");
        // (work when the game was built, work at the end, outcome) of a solve that may do
        // `budget` work before it gives up.
        let run = |budget: Option<u64>| {
            let hint = Arc::new(OrderHint::default());
            hint.set_give_up(budget);
            let g = Game::with_hint(&spec, &Options::default(), hint).expect("game");
            let built = g.b.work();
            let won = winning_standard(&g, false, None).map(|w| g.b.size(&w.positions));
            (built, g.b.work(), won)
        };
        let quiet = run(None);
        assert!(quiet.2.is_ok(), "solved");
        assert!(quiet.1 > quiet.0, "the fixpoint works");
        // Gives up halfway through the fixpoint.
        let halfway = Some((quiet.0 + quiet.1) / 2);
        let stopped = run(halfway);
        assert_eq!(stopped.2, Err(Exceeded::Nodes), "gave up");
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let burners: Vec<_> = (0..3)
            .map(|_| {
                let stop = stop.clone();
                std::thread::spawn(move || {
                    let mut x = 1u64;
                    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                        x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
                    }
                })
            })
            .collect();
        let busy = (run(None), run(halfway));
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        for b in burners {
            b.join().expect("burner");
        }
        assert_eq!(busy, (quiet, stopped));
    }

    /// Functions survive export and import into a manager with another variable order.
    #[test]
    fn export_import_round_trip() {
        let g1 = game(&Options::default(), Arc::default());
        let w1 = winning_standard(&g1, false, None).expect("solved").positions;
        let sifted = Options {
            reordering: Reordering::Always,
            ..Options::default()
        };
        let g2 = game(&sifted, Arc::default());
        let there = carry(&g1, &g2, &w1);
        assert!(g2.b.size(&there) > 1, "not a constant");
        assert!(carry(&g2, &g1, &there) == w1);
    }

    /// The fixpoint continues from a saved state: from an over-approximation of the winning
    /// region with no memo, and from what an attempt in a too small table left behind.
    #[test]
    fn fixpoint_resumes_from_a_checkpoint() {
        let g1 = game(&Options::default(), Arc::default());
        let w1 = winning_standard(&g1, false, None).expect("solved").positions;
        let above = w1.or(&g1.b.pre[0]).expect("or");
        assert!(above != w1);
        let hint = Arc::new(OrderHint::default());
        let g2 = game(&Options::default(), hint.clone());
        let meta = vec![STANDARD_CHECKPOINT, 1, 1, 0];
        g2.b.save_checkpoint(g1.b.export(&[above], meta));
        let w2 = winning_standard(&g2, false, None).expect("solved").positions;
        assert!(carry(&g2, &g1, &w2) == w1);

        // Smallest tables first: the first one the game fits in but the fixpoint does not
        // leaves a checkpoint; the next attempt finishes from it.
        let mut resumed = 0;
        for bits in 8..16 {
            let hint = Arc::new(OrderHint::default());
            hint.set_give_up(Some(u64::MAX));
            let small = Options {
                node_limit: 1 << bits,
                ..Options::default()
            };
            let spec = crate::spec::structured::parse(PUSH).expect("spec");
            let Ok(g3) = Game::with_hint(&spec, &small, hint.clone()) else {
                continue;
            };
            let first = winning_standard(&g3, false, None);
            drop(g3);
            if first.is_ok() {
                break;
            }
            hint.set_give_up(None);
            let g4 = game(&Options::default(), hint);
            let Some(saved) = g4.b.take_checkpoint() else {
                panic!("table 2^{bits}: no state saved");
            };
            let rounds_done = !saved.is_empty();
            g4.b.save_checkpoint(saved);
            let w4 = winning_standard(&g4, false, None).expect("solved").positions;
            assert!(carry(&g4, &g1, &w4) == w1, "table 2^{bits}");
            resumed += usize::from(rounds_done);
        }
        assert!(resumed > 0, "some table was too small for the fixpoint only");
    }

    /// The cooperative fixpoint continues from an over-approximation of its `Z` and appends
    /// the same goals.
    #[test]
    fn cooperative_fixpoint_resumes_from_a_checkpoint() {
        let mut g1 = game(&Options::default(), Arc::default());
        let w1 = winning_cooperative(&mut g1, None).expect("solved").positions;
        let above = w1.or(&g1.b.pre[0]).expect("or");
        let mut g2 = game(&Options::default(), Arc::default());
        g2.b.save_checkpoint(g1.b.export(&[above], vec![COOPERATIVE_CHECKPOINT]));
        let w2 = winning_cooperative(&mut g2, None).expect("solved").positions;
        assert!(g2.b.take_checkpoint().is_none(), "taken");
        assert!(carry(&g2, &g1, &w2) == w1);
        assert_eq!(g1.guarantees.len(), g2.guarantees.len());
        for (a, b) in g1.guarantees.iter().zip(&g2.guarantees) {
            assert!(carry(&g2, &g1, b) == *a);
        }
    }

    mod split {
        use super::*;
        use crate::spec::Expr;
        use proptest::prelude::*;

        /// A random formula over `vars` (name, primed).
        fn expr(vars: Vec<(&'static str, bool)>) -> impl Strategy<Value = Expr> {
            let leaf = proptest::sample::select(vars).prop_map(|(n, next)| Expr::Var {
                name: n.to_string(),
                next,
            });
            leaf.prop_recursive(3, 10, 2, |inner| {
                prop_oneof![
                    inner.clone().prop_map(Expr::not),
                    (inner.clone(), inner.clone()).prop_map(|(a, b)| a.and(b)),
                    (inner.clone(), inner.clone()).prop_map(|(a, b)| a.or(b)),
                    (inner.clone(), inner).prop_map(|(a, b)| a.xor(b)),
                ]
            })
        }

        /// The variables (name, primed) of ρs; ρe's are the first six (no primed outputs).
        const ALL: [(&str, bool); 8] = [
            ("x0", false),
            ("x1", false),
            ("y0", false),
            ("y1", false),
            ("x0", true),
            ("x1", true),
            ("y0", true),
            ("y1", true),
        ];

        proptest! {
            /// The controllable predecessor on the split relations (one cluster per line of
            /// ρe, and the default clustering) equals the monolithic
            /// `∀x'. ρe → ∃y'. ρs ∧ T`.
            #[test]
            fn split_controllable_predecessor_equals_the_monolithic_one(
                env_trans in proptest::collection::vec(expr(ALL[..6].to_vec()), 0..=3),
                sys_trans in proptest::collection::vec(expr(ALL.to_vec()), 0..=2),
                t in expr(ALL.to_vec()),
            ) {
                let spec = Spec {
                    inputs: vec!["x0".into(), "x1".into()],
                    outputs: vec!["y0".into(), "y1".into()],
                    env_trans,
                    sys_trans,
                    ..Spec::default()
                };
                for cluster_nodes in [0, CLUSTER_NODES] {
                    let opts = Options { node_limit: 1 << 14, cluster_nodes, ..Options::default() };
                    let g = Game::new(&spec, &opts).expect("small spec");
                    let b = &g.b;
                    let t = b.expr(&t).expect("small formula");
                    let ex = b.and_exists(&t, &g.safety_sys, &b.cube_post_out).unwrap();
                    let whole = b.imp_forall(&g.safety_env, &ex, &b.cube_post_in).unwrap();
                    prop_assert!(g.cox(&t).unwrap() == whole);
                }
            }
        }
    }
}
