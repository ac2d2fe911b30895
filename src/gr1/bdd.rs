//! The one place that names the BDD library (oxidd, complement-edge BDDs). Everything else in
//! `gr1` works through [`Bdds`] and [`F`], so the backend can be swapped in one file.
//!
//! Variable order: the current copy `v` and the next copy `v'` of every declared variable
//! sit on adjacent levels `2r` and `2r+1` (interleaved, as slugs does). The rank `r` comes
//! from a static order heuristic: the bits of one integer variable
//! (`x@0.MIN.MAX`, `x@1`, …) stay together, most significant first, except that wide integers
//! compared or added with each other interleave their bits (`interleave_related`); the
//! groups are arranged with the FORCE heuristic so that the variables of each formula line lie
//! close together (slugs gets a similar effect from CUDD's dynamic reordering).
//!
//! Every operation returns `Result<F, Exceeded>`: running out of the node budget or the time
//! budget is an outcome, never a panic.

use crate::spec::{Expr, Spec};
use oxidd::bcdd::{BCDDFunction, BCDDManagerRef};
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, FunctionSubst, LevelNo, Manager, ManagerRef, Subst, VarNo,
};
use oxidd_core::LevelView;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A Boolean function over the game's variables.
pub type F = BCDDFunction;

/// A budget ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exceeded {
    /// The node table is full.
    Nodes,
    /// The time limit has passed.
    Time,
}

/// Result of a BDD operation.
pub type R<T> = Result<T, Exceeded>;

impl From<oxidd::error::OutOfMemory> for Exceeded {
    fn from(_: oxidd::error::OutOfMemory) -> Self {
        Exceeded::Nodes
    }
}

/// The manager and the variable bookkeeping of one game.
pub struct Bdds {
    mgr: BCDDManagerRef,
    /// Names of the declared variables (inputs first, then outputs).
    pub names: Vec<String>,
    /// Number of inputs among `names`.
    pub n_inputs: usize,
    /// Current-state variable functions, one per declared variable.
    pub pre: Vec<F>,
    /// Next-state variable functions.
    pub post: Vec<F>,
    /// Cube of the current inputs.
    pub cube_pre_in: F,
    /// Cube of the current outputs.
    pub cube_pre_out: F,
    /// Cube of all current variables.
    pub cube_pre: F,
    /// Cube of the next inputs.
    pub cube_post_in: F,
    /// Cube of the next outputs.
    pub cube_post_out: F,
    /// Cube of all next variables.
    pub cube_post: F,
    /// The current variables in declaration order ([`Spec::declaration_order`]): slugs picks
    /// concrete states variable by variable in that order.
    pub pre_declared: Vec<F>,
    /// The next variables in declaration order.
    pub post_declared: Vec<F>,
    /// Declaration order as indices into [`Bdds::names`].
    pub declared: Vec<usize>,
    swap: Subst<F>,
    deadline: Option<Instant>,
    /// Set from another thread to stop the solve as if its time had run out
    /// ([`Options::cancel`](super::Options::cancel)).
    cancel: Option<Arc<AtomicBool>>,
    index: HashMap<String, usize>,
    /// Inner-node capacity of the manager.
    capacity: usize,
    /// Reordering blocks, top to bottom (see [`Bdds::reorder`]).
    blocks: Mutex<Vec<Vec<VarNo>>>,
    /// Dynamic-reordering state.
    dynamic: Mutex<Dynamic>,
    /// Where [`Bdds::reorder`] leaves the order it found, for a later attempt.
    hint: Arc<OrderHint>,
    /// Whether the order came from an [`OrderHint`].
    pub hinted: bool,
    /// When a larger table follows this one: how much work ([`Bdds::work`]) this attempt may
    /// do before it gives up (see [`OrderHint::set_give_up`]).
    give_up: Option<u64>,
    /// Set once the solve is done: the work rule of `give_up` no longer applies.
    solved: AtomicBool,
    /// Apply-cache entries of the manager: each garbage collection clears the cache.
    cache: usize,
}

/// A variable order handed from one attempt at a spec to the next (the solver retries with a
/// larger node table when one fills up), whether and when the next attempt gives up, and the
/// state a fixpoint had reached when its attempt gave up (see [`Bdds::save_checkpoint`]).
#[derive(Default)]
pub struct OrderHint(
    Mutex<Option<Vec<Vec<VarNo>>>>,
    Mutex<Option<u64>>,
    Mutex<Option<Exported>>,
);

/// Functions taken out of one manager to be rebuilt in another ([`Bdds::export`],
/// [`Bdds::import`]): every distinct edge once, children before parents.
#[derive(Clone, Debug, Default)]
pub struct Exported {
    /// What the functions are, for the code that saved them (e.g. the shape of a fixpoint's
    /// memo); not interpreted here.
    pub meta: Vec<usize>,
    /// `(variable, then, else)`; a reference `r` is false (0), true (1) or `nodes[r - 2]`.
    nodes: Vec<(VarNo, u32, u32)>,
    /// The exported functions, as references.
    roots: Vec<u32>,
}

/// Functions as a decision DAG for evaluating them on explicit valuations ([`Bdds::dag`]).
/// A node tests a slot: `2k` is the current copy of declared variable `k` (in
/// [`Bdds::names`] order), `2k + 1` its next copy. References: 0 is false, 1 true, `r ≥ 2`
/// the node `nodes[r - 2]`; children come before their parents.
#[derive(Clone, Debug, Default)]
pub struct Dag {
    /// `(slot, then, else)`.
    pub nodes: Vec<(u32, u32, u32)>,
    /// The functions, as references, in the order given.
    pub roots: Vec<u32>,
}

impl Exported {
    /// Number of exported (edge-distinct) nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no inner node was exported.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

impl OrderHint {
    /// Tells the next attempt whether a larger table follows it (`Some`): such an attempt
    /// gives up early once its table stays more than `GIVE_UP_LIVE` full after a garbage
    /// collection, instead of thrashing the collector until an operation fails, or once it
    /// has done the given work (see [`Options::grow_after`](super::Options::grow_after)).
    pub fn set_give_up(&self, after: Option<u64>) {
        *self.1.lock().unwrap_or_else(|e| e.into_inner()) = after;
    }
}

/// Share of the node table that may stay live after a garbage collection in an attempt that
/// can be retried with a larger table (see [`OrderHint::set_give_up`]).
const GIVE_UP_LIVE: f64 = 0.6;

/// Table fill at which such an attempt collects garbage to look.
const GIVE_UP_CHECK: f64 = 0.8;

/// Whether a solve with this cancel flag and deadline must stop ([`Exceeded::Time`]).
fn passed(cancel: Option<&Arc<AtomicBool>>, deadline: Option<Instant>) -> bool {
    cancel.is_some_and(|c| c.load(Ordering::Relaxed)) || deadline.is_some_and(|d| Instant::now() > d)
}

/// When [`Bdds::tick`] reorders next, and the work done so far.
#[derive(Default)]
struct Dynamic {
    enabled: bool,
    /// Live nodes at which to reorder.
    grow_at: usize,
    /// Table size (live and dead nodes) at which to collect garbage and look.
    check_at: usize,
    /// The work done when the last pass ended, and the pass's own work.
    last_end: Option<u64>,
    last_work: u64,
    /// Work done in this manager (see [`Bdds::work`]).
    work: u64,
    /// The table size (live and dead nodes) when `work` was last brought up to date.
    seen: usize,
}

impl Dynamic {
    /// Sets the next thresholds from the live-node count `live` after a pass (or at start),
    /// in a manager whose apply cache has `cache` entries. Looking costs a garbage
    /// collection, which clears the apply cache: the next look waits for at least an eighth
    /// of the cache's size in new nodes, so that clearing a large cache is paid for (in the
    /// full table, looking every 4,096 nodes spent 84% of a 64-region navigation solve in
    /// clearing its 2^22-entry cache: 7.8 s against 0.9 s in the 2^20 table).
    fn rearm(&mut self, live: usize, cache: usize) {
        self.grow_at = (REORDER_GROWTH * live).max(REORDER_MIN_NODES);
        self.look_again(live, cache);
    }

    /// Sets the table size of the next look from the live-node count `live` (see
    /// [`Dynamic::rearm`]).
    fn look_again(&mut self, live: usize, cache: usize) {
        self.check_at = self
            .grow_at
            .min(live + live.max(REORDER_MIN_NODES))
            .max(live + cache / 8);
    }

    /// Counts the nodes the table gained since the last count: new nodes are the solver's
    /// work. `now` is the table size (live and dead).
    fn count(&mut self, now: usize) {
        self.work += now.saturating_sub(self.seen) as u64;
        self.seen = now;
    }
}

/// The solver's clock for its own decisions (when an attempt gives up for a larger table,
/// when a sifting pass has been paid for): the CPU time of the calling thread, which the
/// solver's loops run on, so that a second job on the machine does not change which path a
/// solve takes (issue 17: with wall time, a busy box gave up earlier and took a different,
/// much slower route). Budgets the user sets (`--timeLimit`) stay in wall time.
pub fn work_clock() -> Duration {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `clock_gettime` writes one `timespec` through the pointer, which is valid
        // and exclusive for the call; CLOCK_THREAD_CPUTIME_ID exists on Linux and macOS.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32);
        }
    }
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed()
}

/// The variable of `f`'s top node (`f` not constant).
fn top_var<G>(f: &G) -> VarNo
where
    G: oxidd::Function,
    for<'id> <G::Manager<'id> as Manager>::InnerNode: oxidd_core::HasLevel,
{
    f.with_manager_shared(|m, e| {
        let level = m.get_node(e).level();
        m.level_to_var(level)
    })
}

/// The level of `f`'s top node (`f` not constant).
fn top_level<G>(f: &G) -> LevelNo
where
    G: oxidd::Function,
    for<'id> <G::Manager<'id> as Manager>::InnerNode: oxidd_core::HasLevel,
{
    f.with_manager_shared(|m, e| m.get_node(e).level())
}

/// The conjunction of the variables `vs` (a cube for quantification), starting from `t`.
fn cube_of<'a>(t: &F, vs: impl IntoIterator<Item = &'a F>) -> R<F> {
    // Deepest variable first, so that each step adds one node on top (in any other order a
    // step may rebuild the whole cube: 256 variables, 12 ms per game for its six cubes).
    let mut vs: Vec<&F> = vs.into_iter().collect();
    vs.sort_by_cached_key(|v| std::cmp::Reverse(top_level(*v)));
    let mut c = t.clone();
    for v in vs {
        c = v.and(&c)?;
    }
    Ok(c)
}

/// The group (integer variable) a declared name belongs to: the part before `@`.
fn group_of(name: &str) -> &str {
    name.split('@').next().unwrap_or(name)
}

fn collect_vars(e: &Expr, index: &HashMap<String, usize>, out: &mut Vec<usize>) {
    match e {
        Expr::True | Expr::False | Expr::Recall(_) => {}
        Expr::Var { name, .. } => {
            if let Some(&k) = index.get(name) {
                out.push(k);
            }
        }
        Expr::Not(a) => collect_vars(a, index, out),
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
            collect_vars(a, index, out);
            collect_vars(b, index, out);
        }
        Expr::Memory(items) => items.iter().for_each(|i| collect_vars(i, index, out)),
    }
}

/// Calls `f` with the variables of every memory-buffer element in `e` (an element's own
/// variables, not those it recalls), outer elements first.
fn for_each_element(e: &Expr, index: &HashMap<String, usize>, mut f: impl FnMut(Vec<usize>)) {
    let mut todo = vec![e];
    while let Some(x) = todo.pop() {
        match x {
            Expr::Not(a) => todo.push(a),
            Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
                todo.push(a);
                todo.push(b);
            }
            Expr::Memory(items) => {
                for it in items {
                    let mut vs = Vec::new();
                    collect_vars(it, index, &mut vs);
                    f(vs);
                    todo.push(it);
                }
            }
            _ => {}
        }
    }
}

/// Integers that one memory-buffer element relates with at most this many others (a
/// comparison `x < y` or a sum `x + m` compiles to one such element) share a group.
const RELATED_MAX: usize = 3;

/// Integers are interleaved only where one of them is at least this many bits wide: below, a
/// relation between two blocks costs few nodes (2^w per level) and interleaving measured
/// slower (cinderella n6c2_13_by_6, 3- and 4-bit buckets: 0.25 s -> 6.2 s; factory_assembly
/// 5x4, 3-bit arms: 0.11 s -> 1.2 s).
const INTERLEAVE_MIN_BITS: usize = 6;

/// Merges the groups of integers that are compared or added bit by bit into one group whose
/// bits interleave, bits of equal significance side by side (slugs' compiler turns `x < y`
/// into one buffer element over the bits of both): `x` and `y` in separate blocks make a
/// relation between them exponential in the bits of the upper one, interleaved it is linear.
/// Boolean variables and integers that only meet in whole lines keep their own groups.
/// Returns the new groups (in order of their first member) and the group of every variable.
///
/// Measured on moving_obstacle (robot and obstacle coordinates compared, robot coordinate
/// plus move): 96x96_44glitches 244 s -> 59 s, 128x128_59glitches decided in 575 s.
fn interleave_related(
    groups: Vec<Vec<usize>>,
    var_group: Vec<usize>,
    sections: &[&Vec<Expr>],
    index: &HashMap<String, usize>,
) -> (Vec<Vec<usize>>, Vec<usize>) {
    let mut parent: Vec<usize> = (0..groups.len()).collect();
    fn root(parent: &mut [usize], mut g: usize) -> usize {
        while parent[g] != g {
            parent[g] = parent[parent[g]];
            g = parent[g];
        }
        g
    }
    for e in sections.iter().flat_map(|es| es.iter()) {
        for_each_element(e, index, |vs| {
            let mut gs: Vec<usize> = vs
                .into_iter()
                .map(|v| var_group[v])
                .filter(|&g| groups[g].len() > 1)
                .collect();
            gs.sort_unstable();
            gs.dedup();
            if gs.len() >= 2 && gs.len() <= RELATED_MAX && gs.iter().any(|&g| groups[g].len() >= INTERLEAVE_MIN_BITS) {
                for &g in &gs[1..] {
                    let (a, b) = (root(&mut parent, gs[0]), root(&mut parent, g));
                    parent[a.max(b)] = a.min(b);
                }
            }
        });
    }
    let mut new_id: HashMap<usize, usize> = HashMap::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for g in 0..groups.len() {
        let r = root(&mut parent, g);
        let id = *new_id.entry(r).or_insert_with(|| {
            members.push(Vec::new());
            members.len() - 1
        });
        members[id].push(g);
    }
    for ms in members.iter().filter(|ms| ms.len() > 1) {
        tracing::debug!(groups = ?ms, "interleaved");
    }
    let merged: Vec<Vec<usize>> = members
        .iter()
        .map(|ms| {
            let groups = &groups;
            let width = ms.iter().map(|&g| groups[g].len()).max().unwrap_or(0);
            (0..width)
                .flat_map(|bit| ms.iter().filter_map(move |&g| groups[g].get(bit).copied()))
                .collect()
        })
        .collect();
    let mut var_group = var_group;
    for (id, vs) in merged.iter().enumerate() {
        for &v in vs {
            var_group[v] = id;
        }
    }
    (merged, var_group)
}

/// Merges two Boolean variables into one group (adjacent, and moved together by sifting)
/// when each is the other's strongest partner: counted over the conjunctions that join
/// exactly two variables, both as they are (`a ∧ b`, not under a negation, neither operand a
/// negated variable) or by `⊕`, a variable's partner is the one it is joined with most often,
/// strictly more than with any other. A command and the sensor that confirms it pair this way
/// (`⋁_t go_t ∧ in_t'`, "the commanded move completes"), while the members of an exactly-one
/// constraint (`¬(a ∧ b)`, `¬a ∧ ¬b`, `a ∨ b`) do not. Without it the lines that mention every
/// variable of both families hide the pairing from FORCE, and a relation such as
/// `⋁_t go_t ∧ in_t'` over two separated families needs a node per subset of one of them
/// (the 64-region robot spec: 8.5 M nodes in FORCE's order before sifting, 6,000 after;
/// LTLMoP-style navigation specs at 24 regions did not fit 2^25 nodes).
fn pair_partners(
    groups: Vec<Vec<usize>>,
    var_group: Vec<usize>,
    sections: &[&Vec<Expr>],
    index: &HashMap<String, usize>,
) -> (Vec<Vec<usize>>, Vec<usize>) {
    let ng = groups.len();
    let single = |g: usize| groups[g].len() == 1;
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    // The single-variable groups an expression mentions (up to three: more is "many"),
    // counting the pairs it joins on the way; `neg`: under an odd number of negations.
    fn walk(
        e: &Expr,
        neg: bool,
        index: &HashMap<String, usize>,
        var_group: &[usize],
        single: &dyn Fn(usize) -> bool,
        count: &mut HashMap<(usize, usize), usize>,
    ) -> Vec<usize> {
        let merge = |mut a: Vec<usize>, b: Vec<usize>| {
            for g in b {
                if !a.contains(&g) {
                    a.push(g);
                }
            }
            a.truncate(3);
            a
        };
        fn pair(l: &[usize], r: &[usize], count: &mut HashMap<(usize, usize), usize>) {
            if let ([x], [y]) = (l, r)
                && x != y
                && *x != usize::MAX
                && *y != usize::MAX
            {
                *count.entry(((*x).min(*y), (*x).max(*y))).or_insert(0) += 1;
            }
        }
        let negated_leaf = |e: &Expr| matches!(e, Expr::Not(x) if matches!(**x, Expr::Var { .. }));
        match e {
            Expr::Var { name, .. } => match index.get(name).map(|&v| var_group[v]) {
                Some(g) if single(g) => vec![g],
                // A variable of a wider group counts as "many".
                Some(_) => vec![usize::MAX; 3],
                None => vec![],
            },
            Expr::Not(a) => walk(a, !neg, index, var_group, single, count),
            Expr::And(a, b) => {
                let l = walk(a, neg, index, var_group, single, count);
                let r = walk(b, neg, index, var_group, single, count);
                if !neg && !negated_leaf(a) && !negated_leaf(b) {
                    pair(&l, &r, count);
                }
                merge(l, r)
            }
            Expr::Xor(a, b) => {
                let l = walk(a, neg, index, var_group, single, count);
                let r = walk(b, neg, index, var_group, single, count);
                pair(&l, &r, count);
                merge(l, r)
            }
            Expr::Or(a, b) => {
                let l = walk(a, neg, index, var_group, single, count);
                let r = walk(b, neg, index, var_group, single, count);
                merge(l, r)
            }
            Expr::Memory(items) => items
                .iter()
                .map(|i| walk(i, neg, index, var_group, single, count))
                .fold(Vec::new(), merge),
            Expr::True | Expr::False | Expr::Recall(_) => vec![],
        }
    }
    for e in sections.iter().flat_map(|es| es.iter()) {
        walk(e, false, index, &var_group, &single, &mut count);
    }
    // Each group's strongest partner, if strictly stronger than every other.
    let mut best: Vec<(usize, usize, usize)> = vec![(0, 0, usize::MAX); ng]; // (top, second, partner)
    for (&(a, b), &c) in &count {
        for (x, y) in [(a, b), (b, a)] {
            let e = &mut best[x];
            if c > e.0 {
                *e = (c, e.0, y);
            } else if c > e.1 {
                e.1 = c;
            }
        }
    }
    let partner = |g: usize| {
        let (top, second, p) = best[g];
        (top > second).then_some(p)
    };
    let mut merged_into: Vec<Option<usize>> = vec![None; ng];
    for a in 0..ng {
        if let Some(b) = partner(a)
            && a < b
            && partner(b) == Some(a)
        {
            merged_into[b] = Some(a);
        }
    }
    let mut new_groups: Vec<Vec<usize>> = Vec::new();
    let mut new_id = vec![usize::MAX; ng];
    for g in 0..ng {
        if merged_into[g].is_none() {
            new_id[g] = new_groups.len();
            new_groups.push(groups[g].clone());
        }
    }
    for g in 0..ng {
        if let Some(a) = merged_into[g] {
            new_id[g] = new_id[a];
            // `flatten` lists a group's members in reverse: the first member goes on top.
            new_groups[new_id[a]].insert(0, groups[g][0]);
        }
    }
    let var_group = var_group.into_iter().map(|g| new_id[g]).collect();
    (new_groups, var_group)
}

/// A static variable order: `order[r]` is the declared variable at rank `r`.
///
/// Variables are grouped by `group_of` (the bits of one integer stay adjacent, in declared
/// order). The groups are then placed by the FORCE heuristic (Aloul, Markov, Sakallah 2003):
/// every formula line is a hyperedge over the groups it mentions; each round moves every group
/// to the mean centre of gravity of its hyperedges; the arrangement with the least total
/// hyperedge span wins. ([`Bdds::new`] starts from the same arrangement; the tests compare
/// against this one.)
#[cfg(test)]
fn static_order(spec: &Spec) -> Vec<usize> {
    let (groups, arr) = force_groups(spec, &|| false);
    flatten(&groups, &arr)
}

fn flatten(groups: &[Vec<usize>], arr: &[usize]) -> Vec<usize> {
    // Most significant bit first within a group (better for comparisons with constants).
    arr.iter().flat_map(|&g| groups[g].iter().rev().copied()).collect()
}

/// The variable groups and their FORCE arrangement (see [`static_order`]). When `stop()` says
/// so (the solve's time limit has passed or it was cancelled) it returns early with the best
/// arrangement so far: the solve then fails at its first check anyway, and a large spec's
/// arrangement takes a while (a 576-region robot spec: 165,000 hyperedges).
fn force_groups(spec: &Spec, stop: &dyn Fn() -> bool) -> (Vec<Vec<usize>>, Vec<usize>) {
    let names: Vec<&String> = spec.inputs.iter().chain(&spec.outputs).collect();
    let index = spec.variable_index();
    let mut gid: HashMap<&str, usize> = HashMap::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut var_group = Vec::with_capacity(names.len());
    for (k, n) in names.iter().enumerate() {
        let g = *gid.entry(group_of(n)).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[g].push(k);
        var_group.push(g);
    }
    let sections = [
        &spec.env_init,
        &spec.sys_init,
        &spec.env_trans,
        &spec.sys_trans,
        &spec.env_liveness,
        &spec.sys_liveness,
    ];
    // Stopped early: the groups as they are, in their own order.
    let unarranged = |groups: Vec<Vec<usize>>| {
        let arr = (0..groups.len()).collect();
        (groups, arr)
    };
    if stop() {
        return unarranged(groups);
    }
    let (groups, var_group) = interleave_related(groups, var_group, &sections, &index);
    if stop() {
        return unarranged(groups);
    }
    let (groups, var_group) = pair_partners(groups, var_group, &sections, &index);
    if stop() {
        return unarranged(groups);
    }
    let ng = groups.len();
    let mut edges: Vec<Vec<usize>> = Vec::new();
    let push = |vs: Vec<usize>, edges: &mut Vec<Vec<usize>>| {
        let mut gs: Vec<usize> = vs.into_iter().map(|v| var_group[v]).collect();
        gs.sort_unstable();
        gs.dedup();
        if gs.len() > 1 {
            edges.push(gs);
        }
    };
    for es in sections {
        for e in es.iter() {
            // One hyperedge per line, and one per memory-buffer element (its own variables,
            // not those it recalls): the elements expose which integers are compared or added.
            let mut vs = Vec::new();
            collect_vars(e, &index, &mut vs);
            push(vs, &mut edges);
            for_each_element(e, &index, |vs| push(vs, &mut edges));
        }
    }
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); ng];
    for (ei, e) in edges.iter().enumerate() {
        for &g in e {
            incident[g].push(ei);
        }
    }
    let width: Vec<f64> = groups.iter().map(|g| g.len() as f64).collect();

    // Positions (centre of each group, in bit units) for an arrangement.
    let positions = |arr: &[usize]| -> Vec<f64> {
        let mut pos = vec![0.0; ng];
        let mut at = 0.0;
        for &g in arr {
            pos[g] = at + width[g] / 2.0;
            at += width[g];
        }
        pos
    };
    let span = |pos: &[f64]| -> f64 {
        edges
            .iter()
            .map(|e| {
                let (lo, hi) = e
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(lo, hi), &g| (lo.min(pos[g]), hi.max(pos[g])));
                hi - lo
            })
            .sum()
    };
    let mut arr: Vec<usize> = (0..ng).collect();
    let mut pos = positions(&arr);
    let mut best = (span(&pos), arr.clone());
    for _ in 0..50 {
        if edges.is_empty() || stop() {
            break;
        }
        let cog: Vec<f64> = edges
            .iter()
            .map(|e| e.iter().map(|&g| pos[g]).sum::<f64>() / e.len() as f64)
            .collect();
        let target: Vec<f64> = (0..ng)
            .map(|g| {
                if incident[g].is_empty() {
                    pos[g]
                } else {
                    incident[g].iter().map(|&e| cog[e]).sum::<f64>() / incident[g].len() as f64
                }
            })
            .collect();
        arr.sort_by(|&a, &b| target[a].total_cmp(&target[b]));
        pos = positions(&arr);
        let s = span(&pos);
        if s < best.0 {
            best = (s, arr.clone());
        } else if s >= best.0 && arr == best.1 {
            break;
        }
    }
    (groups, best.1)
}

/// No dynamic reordering below this many live nodes (CUDD's first threshold is 4004).
const REORDER_MIN_NODES: usize = 4096;

/// Dynamic reordering runs again once the live nodes have grown this many times over the
/// count after the last pass (CUDD uses 2; 3 measured best here together with
/// `SIFT_SHARE`: factory_assembly 7x3 0.61 s with 2 and no time share, 0.38 s now).
const REORDER_GROWTH: usize = 3;

/// Time the solver must work between dynamic passes, as a multiple of the last pass's time.
const SIFT_SHARE: f64 = 1.0;

/// Largest growth accepted while a block travels in one direction (CUDD's `maxGrowth`).
const MAX_GROWTH: f64 = 1.2;

/// A sifting pass stops after the densest `SIFT_PROBE_BLOCKS` blocks when
/// they have not brought the table below `SIFT_PROBE_GAIN` times its size at the start.
const SIFT_PROBE_BLOCKS: usize = 8;
const SIFT_PROBE_GAIN: f64 = 0.98;

/// Why a sifting pass stopped early.
struct Stop;

/// Swaps level `u` with the level below, if the table has room for the nodes a swap may
/// create (at most two per node on level `u`); a swap that ran out of room would abort.
fn swap_down<M: Manager>(m: &M, u: LevelNo, cap: usize, moved: &std::cell::Cell<u64>) -> Result<(), Stop>
where
    M::InnerNode: oxidd::HasLevel,
{
    // The swap rebuilds the nodes of both levels: that is its work.
    moved.set(moved.get() + (m.level(u).len() + m.level(u + 1).len()) as u64);
    let need = 2 * m.level(u).len() + 1024;
    let room = |m: &M| m.num_inner_nodes() + need < cap / 10 * 9;
    if !room(m) {
        m.gc();
        if !room(m) {
            return Err(Stop);
        }
    }
    // SAFETY: called inside `Manager::reorder` on a manager we hold exclusively, and
    // `u + 1 < num_levels` because every caller swaps inside the block list.
    unsafe { oxidd_reorder::level_down(m, u) };
    Ok(())
}

/// Moves the block of `wa` levels starting at level `start` below the `wb` levels under it,
/// keeping both blocks' internal order.
fn block_down<M: Manager>(
    m: &M,
    start: usize,
    wa: usize,
    wb: usize,
    cap: usize,
    moved: &std::cell::Cell<u64>,
) -> Result<(), Stop>
where
    M::InnerNode: oxidd::HasLevel,
{
    for i in (0..wa).rev() {
        for j in 0..wb {
            swap_down(m, (start + i + j) as LevelNo, cap, moved)?;
        }
    }
    Ok(())
}

/// The sifting pass of [`Bdds::reorder`] over `blocks` (top to bottom), inside `reorder`.
fn sift_blocks<M: Manager>(
    m: &mut M,
    blocks: &mut [Vec<VarNo>],
    cap: usize,
    stop: &dyn Fn() -> bool,
    moved: &std::cell::Cell<u64>,
) where
    M::InnerNode: oxidd::HasLevel,
{
    let m = &*m;
    let n = blocks.len();
    // Nodes per level decide the order in which blocks are sifted (densest first).
    let level_nodes = |b: &[VarNo]| -> usize { b.iter().map(|&v| m.level(m.var_to_level(v)).len()).sum() };
    let mut todo: Vec<(usize, Vec<VarNo>)> = blocks
        .iter()
        .map(|b| (level_nodes(b) / b.len().max(1), b.clone()))
        .collect();
    todo.sort_by_key(|(size, _)| std::cmp::Reverse(*size));
    let start_of = |blocks: &[Vec<VarNo>], p: usize| -> usize { blocks[..p].iter().map(Vec::len).sum() };
    // Moves the block at position p one position down (swapping it with the block below).
    let down = |blocks: &mut [Vec<VarNo>], p: usize| -> Result<(), Stop> {
        block_down(m, start_of(blocks, p), blocks[p].len(), blocks[p + 1].len(), cap, moved)?;
        blocks.swap(p, p + 1);
        Ok(())
    };
    let initial = m.num_inner_nodes();
    for (done, (_, key)) in todo.into_iter().enumerate() {
        if stop() {
            return;
        }
        // Densest blocks go first; when they have gained next to nothing the rest will not
        // either, and a pass over many blocks is dear (each travels through every position):
        // the 128-region robot spec spent 6.4 s on a pass that saved one node of 20,074.
        if done >= SIFT_PROBE_BLOCKS && m.num_inner_nodes() as f64 > SIFT_PROBE_GAIN * initial as f64 {
            return;
        }
        let Some(mut p) = blocks.iter().position(|b| *b == key) else {
            continue;
        };
        let mut best = (m.num_inner_nodes(), p);
        let limit = |best: usize| (best as f64 * MAX_GROWTH) as usize;
        let run = |blocks: &mut [Vec<VarNo>], p: &mut usize, best: &mut (usize, usize)| -> Result<(), Stop> {
            // Nearer end first, then the other end, then back to the best position.
            let up_first = *p < n / 2;
            for dir in [up_first, !up_first] {
                loop {
                    if dir {
                        if *p == 0 {
                            break;
                        }
                        down(blocks, *p - 1)?;
                        *p -= 1;
                    } else {
                        if *p + 1 == n {
                            break;
                        }
                        down(blocks, *p)?;
                        *p += 1;
                    }
                    let size = m.num_inner_nodes();
                    if size < best.0 {
                        *best = (size, *p);
                    } else if size > limit(best.0) {
                        break;
                    }
                }
            }
            while *p > best.1 {
                down(blocks, *p - 1)?;
                *p -= 1;
            }
            while *p < best.1 {
                down(blocks, *p)?;
                *p += 1;
            }
            Ok(())
        };
        if run(blocks, &mut p, &mut best).is_err() {
            return;
        }
        m.gc();
    }
}

/// oxidd's default stack for each worker thread of a manager: 1 GiB, reserved as virtual memory.
const OXIDD_DEFAULT_STACK: usize = 1 << 30;

/// The smallest worker stack [`worker_stack_fits`] falls back to. The operations recurse at
/// most once per variable level, a few hundred bytes a level.
const MIN_WORKER_STACK: usize = 4 << 20;

/// Whether a manager with `threads` workers can start its thread pool. oxidd gives each worker
/// `OXIDD_STACK_SIZE` bytes of stack (default 1 GiB of address space) and panics when the pool
/// cannot be built, e.g. under `ulimit -v`. This starts `threads` threads with that stack first;
/// if they cannot start, it halves the stack until they can (down to [`MIN_WORKER_STACK`]) and
/// sets `OXIDD_STACK_SIZE` to that size for oxidd. `false`: not even that fits (the caller
/// reports the memory budget as exceeded, as for a node table that cannot be allocated).
fn worker_stack_fits(threads: u32) -> bool {
    let configured = std::env::var("OXIDD_STACK_SIZE")
        .ok()
        .and_then(|s| s.parse::<usize>().ok());
    let mut size = configured.unwrap_or(OXIDD_DEFAULT_STACK);
    let starts = |size: usize| {
        let spawned: Vec<_> = (0..threads)
            .map(|_| std::thread::Builder::new().stack_size(size).spawn(|| {}))
            .collect();
        let mut ok = true;
        for h in spawned {
            ok &= h.map(|h| h.join().is_ok()).unwrap_or(false);
        }
        ok
    };
    loop {
        if starts(size) {
            if size != configured.unwrap_or(OXIDD_DEFAULT_STACK) {
                // The probe's stacks were just released; oxidd's pool, the node table and the
                // apply cache still need room next to them: with the stack that just fit, the
                // pool failed to start in 1 of 5 runs under `ulimit -v 600000` (EAGAIN).
                size = (size / 4).max(MIN_WORKER_STACK);
                // SAFETY: only reached when the stack oxidd would ask for cannot be had; Rust's
                // own environment accesses are serialised, and nothing in this process reads the
                // environment through libc.
                unsafe { std::env::set_var("OXIDD_STACK_SIZE", size.to_string()) };
            }
            return true;
        }
        if size <= MIN_WORKER_STACK {
            return false;
        }
        size = (size / 2).max(MIN_WORKER_STACK);
    }
}

impl Bdds {
    /// Creates the manager for `spec`'s variables with room for `node_limit` inner nodes, in
    /// a static order (the FORCE arrangement of the variables' groups); [`Bdds::reorder`]
    /// later refines it in place.
    /// `threads` worker threads share each operation (oxidd's parallel apply; 1 = sequential).
    /// `cancel` being set (from another thread) stops the solve as its time limit does
    /// ([`Exceeded::Time`]): here already, and then at every check between operations.
    pub fn new(
        spec: &Spec,
        node_limit: usize,
        threads: u32,
        time_limit: Option<Duration>,
        hint: Arc<OrderHint>,
        cancel: Option<Arc<AtomicBool>>,
    ) -> R<Bdds> {
        let deadline = time_limit.map(|d| Instant::now() + d);
        let past = || passed(cancel.as_ref(), deadline);
        if past() {
            return Err(Exceeded::Time);
        }
        let (groups, arr) = force_groups(spec, &past);
        if past() {
            return Err(Exceeded::Time);
        }
        let mut b = Bdds::with_order(spec, node_limit, threads, &groups, &arr, deadline)?;
        b.cancel = cancel;
        // An order found by an earlier attempt on the same spec (with a smaller table) is
        // taken over while the manager holds nothing but the variables, which is cheap.
        let found = hint.0.lock().unwrap_or_else(|e| e.into_inner()).clone();
        if let Some(found) = found {
            let flat: Vec<VarNo> = found.iter().flatten().copied().collect();
            let mut sorted = flat.clone();
            sorted.sort_unstable();
            if sorted.iter().copied().eq(0..(2 * b.names.len()) as VarNo) {
                b.mgr
                    .with_manager_exclusive(|m| oxidd_reorder::set_var_order_seq(m, &flat));
                b.blocks = Mutex::new(found);
                b.hinted = true;
            }
        }
        b.give_up = *hint.1.lock().unwrap_or_else(|e| e.into_inner());
        b.hint = hint;
        Ok(b)
    }

    /// Creates the manager with the variable groups `groups` arranged as `arr` (see
    /// [`force_groups`]); variable numbers equal the levels at creation.
    fn with_order(
        spec: &Spec,
        node_limit: usize,
        threads: u32,
        groups: &[Vec<usize>],
        arr: &[usize],
        deadline: Option<Instant>,
    ) -> R<Bdds> {
        let names: Vec<String> = spec.inputs.iter().chain(&spec.outputs).cloned().collect();
        let n = names.len();
        if !worker_stack_fits(threads.max(1)) {
            return Err(Exceeded::Nodes);
        }
        let cache = node_limit.clamp(1 << 12, 1 << 22);
        let mgr = oxidd::bcdd::new_manager(node_limit, cache, threads.max(1));
        let mut rank = vec![0usize; n];
        for (r, k) in flatten(groups, arr).into_iter().enumerate() {
            rank[k] = r;
        }
        // Blocks of variable numbers that move together when reordering: every bit of one
        // integer, current and next copy, in the created order.
        let blocks: Vec<Vec<VarNo>> = arr
            .iter()
            .map(|&g| {
                groups[g]
                    .iter()
                    .rev()
                    .flat_map(|&k| [(2 * rank[k]) as VarNo, (2 * rank[k] + 1) as VarNo])
                    .collect()
            })
            .collect();
        let (pre, post, t) = mgr.with_manager_exclusive(|m| -> R<(Vec<F>, Vec<F>, F)> {
            m.add_vars((2 * n) as u32);
            let mut pre = Vec::with_capacity(n);
            let mut post = Vec::with_capacity(n);
            for &r in &rank {
                pre.push(F::var(m, (2 * r) as u32)?);
                post.push(F::var(m, (2 * r + 1) as u32)?);
            }
            Ok((pre, post, F::t(m)))
        })?;
        let cube = |vs: &[F]| cube_of(&t, vs);
        let ni = spec.inputs.len();
        let cube_pre_in = cube(&pre[..ni])?;
        let cube_pre_out = cube(&pre[ni..])?;
        let cube_pre = cube(&pre)?;
        let cube_post_in = cube(&post[..ni])?;
        let cube_post_out = cube(&post[ni..])?;
        let cube_post = cube(&post)?;
        let mut vars = Vec::with_capacity(2 * n);
        let mut repl = Vec::with_capacity(2 * n);
        for k in 0..n {
            vars.push((2 * rank[k]) as u32);
            repl.push(post[k].clone());
            vars.push((2 * rank[k] + 1) as u32);
            repl.push(pre[k].clone());
        }
        let index = spec.variable_index();
        let swap = Subst::new(vars, repl);
        let declared = spec.declaration_order();
        let pre_declared = declared.iter().map(|&k| pre[k].clone()).collect();
        let post_declared = declared.iter().map(|&k| post[k].clone()).collect();
        Ok(Bdds {
            mgr,
            names,
            n_inputs: ni,
            pre,
            post,
            cube_pre_in,
            cube_pre_out,
            cube_pre,
            cube_post_in,
            cube_post_out,
            cube_post,
            pre_declared,
            post_declared,
            declared,
            swap,
            deadline,
            cancel: None,
            index,
            capacity: node_limit,
            blocks: Mutex::new(blocks),
            dynamic: Mutex::new(Dynamic::default()),
            hint: Arc::default(),
            hinted: false,
            give_up: None,
            solved: AtomicBool::new(false),
            cache,
        })
    }

    /// Whether the time budget has passed (or the solve was cancelled).
    fn past_deadline(&self) -> bool {
        passed(self.cancel.as_ref(), self.deadline)
    }

    /// Fails with [`Exceeded::Time`] once the time budget has passed. Between operations it
    /// is also where dynamic reordering happens (see [`Bdds::enable_reordering`]).
    pub fn tick(&self) -> R<()> {
        if self.past_deadline() {
            return Err(Exceeded::Time);
        }
        let mut st = self.dynamic.lock().unwrap_or_else(|e| e.into_inner());
        // Nothing to decide (the full table's fixpoint): the work is counted later, from the
        // table's growth since the last count.
        if self.give_up.is_none() && !st.enabled {
            return Ok(());
        }
        let size = self.node_count();
        st.count(size);
        if let Some(after) = self.give_up
            && (st.work > after && !self.solved.load(Ordering::Relaxed)
                || size as f64 > GIVE_UP_CHECK * self.capacity as f64 && {
                    let live = self.collect_garbage();
                    st.seen = live;
                    live as f64 > GIVE_UP_LIVE * self.capacity as f64
                })
        {
            return Err(Exceeded::Nodes);
        }
        if !st.enabled || size <= st.check_at {
            return Ok(());
        }
        let live = self.collect_garbage();
        st.seen = live;
        // Sifting is paid for by the work it saves: no pass until the solver has done at
        // least as much work since the last one as that pass did.
        if live > st.grow_at
            && st
                .last_end
                .is_none_or(|e| (st.work - e) as f64 >= st.last_work as f64 * SIFT_SHARE)
        {
            drop(st);
            self.reorder();
        } else {
            st.look_again(live, self.cache);
        }
        Ok(())
    }

    /// Marks the solve as done. What runs next (strategy extraction) gains nothing from a
    /// larger table's cache that would pay for solving again, so an attempt that may grow
    /// then gives up only when its table is full (see [`OrderHint::set_give_up`]).
    pub fn mark_solved(&self) {
        self.solved.store(true, Ordering::Relaxed);
    }

    /// Turns dynamic reordering off again.
    pub fn disable_reordering(&self) {
        self.dynamic.lock().unwrap_or_else(|e| e.into_inner()).enabled = false;
    }

    /// Enables dynamic reordering from [`Bdds::tick`] (off until this is called): a sifting
    /// pass runs once the live nodes exceed `REORDER_GROWTH` times the count after the last
    /// pass (and `REORDER_MIN_NODES`), as CUDD's automatic reordering does, which slugs
    /// relies on; but not before the solver has worked `SIFT_SHARE` times as long as the
    /// last pass took, so sifting never takes much more than half the time.
    pub fn enable_reordering(&self) {
        let mut st = self.dynamic.lock().unwrap_or_else(|e| e.into_inner());
        st.count(self.node_count());
        let live = self.collect_garbage();
        *st = Dynamic {
            enabled: true,
            work: st.work,
            seen: live,
            ..Dynamic::default()
        };
        st.rearm(live, self.cache);
    }

    /// The work this manager has done: the BDD nodes it has created (counted between
    /// operations, from the table's growth between garbage collections) plus the nodes that
    /// sifting moved. Unlike time, it does not depend on the machine's load, so the solver's
    /// own decisions (when an attempt gives up for a larger table, when a sifting pass has
    /// been paid for) take the same path on a busy machine as on a quiet one (issue 17).
    pub fn work(&self) -> u64 {
        let mut st = self.dynamic.lock().unwrap_or_else(|e| e.into_inner());
        st.count(self.node_count());
        st.work
    }

    /// Collects garbage and returns the live-node count.
    fn collect_garbage(&self) -> usize {
        self.mgr.with_manager_shared(|m| {
            m.gc();
            m.num_inner_nodes()
        })
    }

    /// Group sifting in place (Rudell's sifting over blocks, as CUDD's `CUDD_REORDER_GROUP_SIFT`
    /// with the current/next copies and the bits of one integer kept together): each block in
    /// turn, densest (nodes per level) first, moves through every position by adjacent level
    /// swaps and stays where the table was smallest. A direction is abandoned once the table
    /// grows past 1.2 times the best size. Stops early, leaving a valid order, at the time limit
    /// or when the node table is too full to swap safely.
    pub fn reorder(&self) {
        let mut blocks = self.blocks.lock().unwrap_or_else(|e| e.into_inner());
        let n_blocks = blocks.len();
        let cap = self.capacity;
        let stop = || self.past_deadline();
        let t0 = Instant::now();
        let mut before = 0;
        let moved = std::cell::Cell::new(0u64);
        {
            let mut st = self.dynamic.lock().unwrap_or_else(|e| e.into_inner());
            st.count(self.node_count());
        }
        let live = self.mgr.with_manager_exclusive(|m| {
            m.gc();
            before = m.num_inner_nodes();
            if blocks.len() >= 2 {
                m.reorder(|m| sift_blocks(m, &mut blocks, cap, &stop, &moved));
                m.gc();
            }
            m.num_inner_nodes()
        });
        *self.hint.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(blocks.clone());
        drop(blocks);
        let mut st = self.dynamic.lock().unwrap_or_else(|e| e.into_inner());
        st.last_work = moved.get();
        st.work += moved.get();
        st.seen = live;
        st.last_end = Some(st.work);
        st.rearm(live, self.cache);
        drop(st);
        tracing::debug!(
            blocks = n_blocks,
            before,
            after = live,
            moved = moved.get(),
            seconds = t0.elapsed().as_secs_f64(),
            "sifted"
        );
    }

    /// The cube of the variables `vs` (each one of [`Bdds::pre`] or [`Bdds::post`]).
    pub fn cube<'a>(&self, vs: impl IntoIterator<Item = &'a F>) -> R<F> {
        cube_of(&self.t(), vs)
    }

    /// Number of nodes of `f` (for diagnostics).
    pub fn size(&self, f: &F) -> usize {
        oxidd::Function::node_count(f)
    }

    /// Takes `fs` out of this manager (see [`Bdds::import`]). Allocates no BDD nodes, so it
    /// also works in a full table.
    // `F` hashes and compares by its edge (node and complement tag), which does not change
    // while the function is alive; the interior mutability clippy sees is the manager handle.
    #[allow(clippy::mutable_key_type)]
    pub fn export(&self, fs: &[F], meta: Vec<usize>) -> Exported {
        fn walk(f: &F, memo: &mut HashMap<F, u32>, nodes: &mut Vec<(VarNo, u32, u32)>) -> u32 {
            if let Some(&r) = memo.get(f) {
                return r;
            }
            let r = match f.cofactors() {
                None => u32::from(f.valid()),
                Some((hi, lo)) => {
                    let var = top_var(f);
                    let (h, l) = (walk(&hi, memo, nodes), walk(&lo, memo, nodes));
                    nodes.push((var, h, l));
                    (nodes.len() + 1) as u32
                }
            };
            memo.insert(f.clone(), r);
            r
        }
        let mut memo = HashMap::new();
        let mut nodes = Vec::new();
        let roots = fs.iter().map(|f| walk(f, &mut memo, &mut nodes)).collect();
        Exported { meta, nodes, roots }
    }

    /// `fs` as a plain decision DAG over variable slots, for explicit evaluation (see
    /// [`Dag`]). Allocates no BDD nodes.
    pub fn dag(&self, fs: &[F]) -> Dag {
        let mut slot = HashMap::new();
        for (k, (p, q)) in self.pre.iter().zip(&self.post).enumerate() {
            slot.insert(top_var(p), 2 * k as u32);
            slot.insert(top_var(q), 2 * k as u32 + 1);
        }
        let e = self.export(fs, Vec::new());
        let nodes = e.nodes.iter().map(|&(v, h, l)| (slot[&v], h, l)).collect();
        Dag { nodes, roots: e.roots }
    }

    /// Rebuilds functions exported from a manager over the same variables (any order).
    pub fn import(&self, e: &Exported) -> R<Vec<F>> {
        let mut built: Vec<F> = Vec::with_capacity(e.nodes.len());
        let (t, f) = (self.t(), self.f());
        let get = |built: &[F], r: u32| match r {
            0 => f.clone(),
            1 => t.clone(),
            k => built[k as usize - 2].clone(),
        };
        for (k, &(var, hi, lo)) in e.nodes.iter().enumerate() {
            if k % 4096 == 0 {
                self.tick()?;
            }
            let x = self.mgr.with_manager_shared(|m| F::var(m, var))?;
            let node = x.ite(&get(&built, hi), &get(&built, lo))?;
            built.push(node);
        }
        Ok(e.roots.iter().map(|&r| get(&built, r)).collect())
    }

    /// Whether a larger table follows this one when it runs out of nodes.
    pub fn can_grow(&self) -> bool {
        self.give_up.is_some()
    }

    /// Leaves `e` for the next attempt at this spec (in a larger table), which continues
    /// from it instead of starting over.
    pub fn save_checkpoint(&self, e: Exported) {
        *self.hint.2.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
    }

    /// What the last attempt left with [`Bdds::save_checkpoint`], if anything (taken).
    pub fn take_checkpoint(&self) -> Option<Exported> {
        self.hint.2.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// Number of inner nodes in the manager (live and not yet collected).
    pub fn node_count(&self) -> usize {
        self.mgr.with_manager_shared(|m| m.num_inner_nodes())
    }

    /// The constant true function.
    pub fn t(&self) -> F {
        self.mgr.with_manager_shared(|m| F::t(m))
    }

    /// The constant false function.
    pub fn f(&self) -> F {
        self.mgr.with_manager_shared(|m| F::f(m))
    }

    /// Swaps current and next copies of every variable (slugs' `SwapVariables(pre, post)`).
    pub fn swap(&self, f: &F) -> R<F> {
        Ok(f.substitute(&self.swap)?)
    }

    /// `∃ cube. f ∧ g` in one pass.
    pub fn and_exists(&self, f: &F, g: &F, cube: &F) -> R<F> {
        Ok(f.apply_exists(BooleanOperator::And, g, cube)?)
    }

    /// `∀ cube. f → g` in one pass.
    pub fn imp_forall(&self, f: &F, g: &F, cube: &F) -> R<F> {
        Ok(f.apply_forall(BooleanOperator::Imp, g, cube)?)
    }

    /// `∃ cube. f`
    pub fn exists(&self, f: &F, cube: &F) -> R<F> {
        Ok(f.exists(cube)?)
    }

    /// `∀ cube. f`
    pub fn forall(&self, f: &F, cube: &F) -> R<F> {
        Ok(f.forall(cube)?)
    }

    /// Whether `f` has a satisfying assignment.
    pub fn sat(&self, f: &F) -> bool {
        f.satisfiable()
    }

    /// Whether `f` is the constant true.
    pub fn valid(&self, f: &F) -> bool {
        f.valid()
    }

    /// Evaluates `f` on an assignment given as (variable number, value) pairs.
    #[cfg(test)]
    pub fn eval(&self, f: &F, assignment: &[(u32, bool)]) -> bool {
        f.eval(assignment.iter().copied())
    }

    /// slugs' `determinize`: the single assignment to `vars` (in order, preferring false)
    /// that is compatible with `f`, conjoined with `f`.
    pub fn determinize(&self, f: &F, vars: &[F]) -> R<F> {
        let mut cur = f.clone();
        for v in vars {
            let neg = cur.and(&v.not()?)?;
            cur = if neg.satisfiable() { neg } else { cur.and(v)? };
        }
        Ok(cur)
    }

    /// A conjunction of `¬(a ∧ b)` over every pair of a set of variables (all current or all
    /// next copies; at least 3 of them) — the pairwise "at most one" of a one-hot encoding —
    /// built directly, bottom up in the variable order, with two operations per variable
    /// (see [`Bdds::expr`] for where it is tried).
    /// Conjoined pair by pair it takes `n²/2` operations on growing BDDs: 8,128 for the
    /// 128 regions of a robot spec, and most of the time to build its game. `None` when `e`
    /// is not such a conjunction.
    fn at_most_one(&self, e: &Expr) -> R<Option<F>> {
        let mut todo = vec![e];
        let mut pairs: Vec<(&str, &str)> = Vec::new();
        let mut next = None;
        while let Some(e) = todo.pop() {
            let pair = match e {
                Expr::And(a, b) => {
                    todo.push(b);
                    todo.push(a);
                    continue;
                }
                Expr::Not(x) => match &**x {
                    Expr::And(a, b) => (&**a, &**b),
                    _ => return Ok(None),
                },
                _ => return Ok(None),
            };
            let (Expr::Var { name: a, next: na }, Expr::Var { name: b, next: nb }) = pair else {
                return Ok(None);
            };
            if na != nb || a == b || next.is_some_and(|n| n != *na) {
                return Ok(None);
            }
            next = Some(*na);
            pairs.push((a.as_str(), b.as_str()));
        }
        let mut vars: Vec<&str> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        vars.sort_unstable();
        vars.dedup();
        let mut distinct: Vec<(&str, &str)> = pairs.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
        distinct.sort_unstable();
        distinct.dedup();
        let n = vars.len();
        if n < 3 || distinct.len() != n * (n - 1) / 2 {
            return Ok(None);
        }
        let copies = if next == Some(true) { &self.post } else { &self.pre };
        let mut fs: Vec<F> = Vec::with_capacity(n);
        for v in vars {
            match copies.get(self.index(v)) {
                Some(f) => fs.push(f.clone()),
                None => return Ok(None),
            }
        }
        let mut by_level: Vec<(LevelNo, F)> = self
            .mgr
            .with_manager_shared(|m| fs.into_iter().map(|f| (m.var_to_level(top_var(&f)), f)).collect());
        by_level.sort_unstable_by_key(|(l, _)| std::cmp::Reverse(*l));
        let (mut none, mut amo) = (self.t(), self.t());
        for (_, v) in by_level {
            amo = v.ite(&none, &amo)?;
            none = v.not()?.and(&none)?;
        }
        Ok(Some(amo))
    }

    /// Translates a spec formula to a BDD.
    ///
    /// A line that is, or conjoins at its top, a complete pairwise "at most one" (a one-hot
    /// encoding's; `Bdds::at_most_one`) has it built directly. Only the line and the two
    /// sides of its top conjunction are looked at, so that the check stays linear in the line
    /// (at every `∧` of a deep chain it would walk the chain again) and out of the recursion.
    pub fn expr(&self, e: &Expr) -> R<F> {
        let mut stack: Vec<Vec<F>> = Vec::new();
        let Expr::And(a, b) = e else {
            return self.expr_in(e, &mut stack);
        };
        if let Some(f) = self.at_most_one(e)? {
            return Ok(f);
        }
        let mut side = |x: &Expr| -> R<F> {
            match self.at_most_one(x)? {
                Some(f) => Ok(f),
                None => self.expr_in(x, &mut stack),
            }
        };
        let a = side(a)?;
        if self.past_deadline() {
            return Err(Exceeded::Time);
        }
        Ok(a.and(&side(b)?)?)
    }

    fn index(&self, name: &str) -> usize {
        // Parsers reject undeclared names; one that slips through maps past the end, which
        // `expr_in` turns into the constant false instead of panicking.
        self.index.get(name).copied().unwrap_or(usize::MAX)
    }

    fn expr_in(&self, e: &Expr, stack: &mut Vec<Vec<F>>) -> R<F> {
        Ok(match e {
            Expr::True => self.t(),
            Expr::False => self.f(),
            Expr::Var { name, next } => {
                let k = self.index(name);
                let vs = if *next { &self.post } else { &self.pre };
                match vs.get(k) {
                    Some(v) => v.clone(),
                    None => self.f(),
                }
            }
            Expr::Not(a) => self.expr_in(a, stack)?.not()?,
            // One formula line can hold thousands of operations (and take minutes): the
            // deadline is checked before each binary one.
            Expr::And(..) | Expr::Or(..) | Expr::Xor(..) if self.past_deadline() => return Err(Exceeded::Time),
            Expr::And(a, b) => self.expr_in(a, stack)?.and(&self.expr_in(b, stack)?)?,
            Expr::Or(a, b) => self.expr_in(a, stack)?.or(&self.expr_in(b, stack)?)?,
            Expr::Xor(a, b) => self.expr_in(a, stack)?.xor(&self.expr_in(b, stack)?)?,
            Expr::Memory(items) => {
                stack.push(Vec::with_capacity(items.len()));
                let mut last = self.t();
                for it in items {
                    last = self.expr_in(it, stack)?;
                    if let Some(top) = stack.last_mut() {
                        top.push(last.clone());
                    }
                }
                stack.pop();
                last
            }
            Expr::Recall(i) => match stack.last().and_then(|top| top.get(*i)) {
                Some(f) => f.clone(),
                None => self.f(),
            },
        })
    }

    /// The conjunction of several formulas.
    pub fn conj(&self, es: &[Expr]) -> R<F> {
        self.and_all(es.iter().map(|e| self.expr(e)))
    }

    /// The conjunction of several functions, with a [`Bdds::tick`] (time limit, dynamic
    /// reordering) before each step.
    pub fn and_all(&self, fs: impl IntoIterator<Item = R<F>>) -> R<F> {
        let mut acc = self.t();
        for f in fs {
            self.tick()?;
            acc = acc.and(&f?)?;
        }
        Ok(acc)
    }

    /// The value of every current variable in a function that fixes them all.
    pub fn pre_values(&self, f: &F) -> R<Vec<bool>> {
        self.pre.iter().map(|v| Ok(f.and(v)?.satisfiable())).collect()
    }

    /// The value of every next variable in a function that fixes them all.
    pub fn post_values(&self, f: &F) -> R<Vec<bool>> {
        self.post.iter().map(|v| Ok(f.and(v)?.satisfiable())).collect()
    }

    /// The conjunction of literals fixing the current variables to `values`.
    pub fn pre_minterm(&self, values: &[bool]) -> R<F> {
        let mut acc = self.t();
        for (v, &b) in self.pre.iter().zip(values).rev() {
            acc = if b { v.and(&acc)? } else { v.not()?.and(&acc)? };
        }
        Ok(acc)
    }
}

/// Boolean helpers on [`F`] used by the solver, so it need not import oxidd.
pub mod ops {
    use super::{F, R};
    use oxidd::BooleanFunction;

    /// Fallible Boolean connectives.
    pub trait Ops: Sized {
        /// `a ∧ b`
        fn and(&self, b: &Self) -> R<Self>;
        /// `a ∨ b`
        fn or(&self, b: &Self) -> R<Self>;
        /// `¬a`
        fn not(&self) -> R<Self>;
        /// `a → b`
        fn imp(&self, b: &Self) -> R<Self>;
    }

    impl Ops for F {
        fn and(&self, b: &Self) -> R<Self> {
            Ok(BooleanFunction::and(self, b)?)
        }
        fn or(&self, b: &Self) -> R<Self> {
            Ok(BooleanFunction::or(self, b)?)
        }
        fn not(&self) -> R<Self> {
            Ok(BooleanFunction::not(self)?)
        }
        fn imp(&self, b: &Self) -> R<Self> {
            Ok(BooleanFunction::imp(self, b)?)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gr1::solve::{Game, Options, Reordering};

    /// The direct "at most one" construction builds the same function as the pairs conjoined
    /// one by one (written as `¬a ∨ ¬b`, which it does not recognise), for current and next
    /// copies, in any pair order, with the variables spread over the order; and it leaves
    /// alone conjunctions that are not complete sets of pairs.
    #[test]
    fn at_most_one_is_the_conjunction_of_its_pairs() {
        let names: Vec<String> = (0..7).map(|i| format!("v{i}")).collect();
        let mut text = String::from("[INPUT]\n");
        for n in &names[..4] {
            text.push_str(&format!("{n}\nother_{n}\n"));
        }
        text.push_str("[OUTPUT]\n");
        for n in &names[4..] {
            text.push_str(&format!("{n}\n"));
        }
        let spec = crate::spec::slugsin::parse(&text).expect("spec");
        let b = Bdds::new(&spec, 1 << 16, 1, None, Arc::default(), None).expect("manager");
        let var = |n: &str, next: bool| if next { Expr::next(n) } else { Expr::var(n) };
        for next in [false, true] {
            let mut pairs: Vec<(usize, usize)> = (0..7).flat_map(|i| (i + 1..7).map(move |j| (i, j))).collect();
            pairs.reverse();
            pairs.swap(0, 5);
            let direct = Expr::all(
                pairs
                    .iter()
                    .map(|&(i, j)| var(&names[j], next).and(var(&names[i], next)).not()),
            );
            let plain = Expr::all(
                pairs
                    .iter()
                    .map(|&(i, j)| var(&names[i], next).not().or(var(&names[j], next).not())),
            );
            assert!(b.at_most_one(&direct).expect("ok").is_some());
            assert!(b.at_most_one(&plain).expect("ok").is_none());
            assert!(b.expr(&direct).expect("ok") == b.expr(&plain).expect("ok"));
            // One pair missing, or two copies mixed: not recognised, still right.
            let partial = Expr::all(
                pairs[1..]
                    .iter()
                    .map(|&(i, j)| var(&names[i], next).and(var(&names[j], next)).not()),
            );
            assert!(b.at_most_one(&partial).expect("ok").is_none());
            let mixed = var(&names[0], next)
                .and(var(&names[1], !next))
                .not()
                .and(direct.clone());
            assert!(b.at_most_one(&mixed).expect("ok").is_none());
        }
    }

    /// After sifting, every block still occupies consecutive levels (current copy above the
    /// next copy), the blocks tile the levels in their recorded order, and the functions
    /// built before the reordering still mean the same.
    #[test]
    fn sifting_keeps_blocks_contiguous_and_functions_intact() {
        let src = "[INPUT]\nx:0...7\ne\n[OUTPUT]\ny:0...7\nz:0...3\nf\n\
                   [SYS_TRANS]\ny' = x'\nz' != z\nf' -> (y' < 5)\n[ENV_TRANS]\ne' -> x' > x\n\
                   [SYS_LIVENESS]\ny = 3\n";
        let spec = crate::spec::structured::parse(src).expect("spec");
        let build = |reordering| {
            Game::new(
                &spec,
                &Options {
                    reordering,
                    ..Options::default()
                },
            )
            .expect("game")
        };
        let before = build(Reordering::Off);
        let game = build(Reordering::Always);
        let b = &game.b;
        let levels = b.mgr.with_manager_shared(|m| {
            let blocks = b.blocks.lock().expect("lock");
            blocks
                .iter()
                .map(|bl| bl.iter().map(|&v| m.var_to_level(v)).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        });
        let flat: Vec<LevelNo> = levels.iter().flatten().copied().collect();
        let vars: Vec<VarNo> = b.blocks.lock().expect("lock").iter().flatten().copied().collect();
        assert!(
            vars.windows(2).any(|w| w[0] > w[1]),
            "sifting moved something: {vars:?}"
        );
        assert_eq!(
            flat,
            (0..flat.len() as LevelNo).collect::<Vec<_>>(),
            "blocks tile the levels: {levels:?}"
        );
        // Both games number the variables alike (same static order), so the relations must
        // agree on every assignment; check a few thousand pseudo-random ones.
        let n = 2 * b.names.len() as u32;
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..4000 {
            let asg: Vec<(u32, bool)> = (0..n)
                .map(|v| {
                    seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (v, seed >> 63 == 1)
                })
                .collect();
            assert_eq!(before.b.eval(&before.safety_sys, &asg), b.eval(&game.safety_sys, &asg));
            assert_eq!(before.b.eval(&before.safety_env, &asg), b.eval(&game.safety_env, &asg));
        }
    }

    /// Wide integers compared or added in one buffer element share an interleaved block
    /// (most significant bits first, equal significance side by side); narrow ones that
    /// meet only narrow ones and integers that meet only in a whole line keep their own; and
    /// the relations built in the interleaved order mean what the formulas say.
    #[test]
    fn wide_related_integers_interleave() {
        let src = "[INPUT]\na:0...63\nb:0...63\nc:0...7\nd:0...7\nw:0...63\n[OUTPUT]\nm:0...2\n\
                   [ENV_TRANS]\na' <= a + m\nc' < d'\n(a < b) | (w = 3)\n[SYS_TRANS]\nb' != a'\n";
        let spec = crate::spec::structured::parse(src).expect("spec");
        let names: Vec<&String> = spec.inputs.iter().chain(&spec.outputs).collect();
        let order: Vec<&str> = static_order(&spec).iter().map(|&k| names[k].as_str()).collect();
        let pos = |n: &str| {
            order
                .iter()
                .position(|o| *o == n)
                .unwrap_or_else(|| panic!("{n} in {order:?}"))
        };
        // a, b (compared) and m (added to a) interleave: b@5 a@5 b@4 a@4 … m@1 b@1 a@1 m@0 b@0 a@0.
        let a: Vec<usize> = (0..6).map(|i| pos(&spec.inputs[i])).collect();
        let b: Vec<usize> = (0..6).map(|i| pos(&spec.inputs[6 + i])).collect();
        for i in 0..6 {
            assert_eq!(b[i].abs_diff(a[i]), 1, "a@{i} and b@{i} side by side: {order:?}");
            if i > 0 {
                assert!(a[i] < a[i - 1] && b[i] < b[i - 1], "most significant first: {order:?}");
                // Only m's bit may sit between two pairs.
                assert!(
                    a[i - 1].min(b[i - 1]) <= a[i].max(b[i]) + 2,
                    "pairs adjacent: {order:?}"
                );
            }
        }
        let m0 = pos(&spec.outputs[0]);
        assert!(
            m0 > a[1].min(b[1]) && m0 < a[0].max(b[0]) + 2,
            "m@0 among the low bits: {order:?}"
        );
        // c and d (3 bits) stay blocks; so does w (it meets a and b only in a whole line).
        for (lo, len) in [(12, 3), (15, 3), (18, 6)] {
            let ps: Vec<usize> = (lo..lo + len).map(|i| pos(&spec.inputs[i])).collect();
            assert_eq!(
                ps.iter().max().unwrap() - ps.iter().min().unwrap(),
                len - 1,
                "{order:?}"
            );
        }
        let game = Game::new(&spec, &Options::default()).expect("game");
        let mut rank = vec![0; names.len()];
        for (r, k) in static_order(&spec).into_iter().enumerate() {
            rank[k] = r;
        }
        let idx = spec.variable_index();
        let n = names.len();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..4000 {
            let mut bits = || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                seed >> 63 == 1
            };
            let cur: Vec<bool> = (0..n).map(|_| bits()).collect();
            let next: Vec<bool> = (0..n).map(|_| bits()).collect();
            // Variable numbers are the levels at creation: 2r (current) and 2r+1 (next).
            let asg: Vec<(u32, bool)> = (0..n)
                .flat_map(|k| [((2 * rank[k]) as u32, cur[k]), ((2 * rank[k] + 1) as u32, next[k])])
                .collect();
            let holds = |es: &[Expr]| es.iter().all(|e| crate::gr1::explicit::eval(e, &idx, &cur, &next));
            assert_eq!(game.b.eval(&game.safety_env, &asg), holds(&spec.env_trans));
            assert_eq!(game.b.eval(&game.safety_sys, &asg), holds(&spec.sys_trans));
        }
    }
}
