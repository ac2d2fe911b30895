//! The GR(1) game solved on its reachable states, one by one, when there are few of them.
//!
//! A robot's navigation spec (one-hot regions, `in_<r>` inputs and `go_<r>` outputs) has a
//! few hundred reachable states, but its fixpoint needs one `μY` step per move of the route,
//! and symbolically every step is a controllable predecessor over relations of hundreds of
//! variables (a 128-region chain: 0.8 s to solve, 2 s more to extract the strategy).
//! Enumerated, the same fixpoint is a few passes over a few thousand transitions.
//!
//! [`solve`] walks the game's BDDs as decision DAGs ([`Bdds::dag`](super::bdd::Bdds::dag)):
//! from every initial state (`θe ∧ θs`) it lists the environment's moves (`ρe`) and, for
//! each, the system's answers (`ρs`), breadth first, until every reachable state is known —
//! or it gives up (returns `None`, and the symbolic solver runs) once the game outgrows
//! [`STATES_PER_VARIABLE`] or [`TRANSITIONS_PER_VARIABLE`] times the spec's variables, or
//! [`MAX_VISITS`] DAG node visits; relations of more than [`MAX_RELATION_NODES`] are not
//! walked at all. Those bounds count work, not time, so the choice between the two solvers
//! never depends on the machine's load. Specs with few variables are not tried at all
//! (`Options::enumerate_min_variables`).
//!
//! **Exact, not an approximation.** The controllable predecessor of a state depends only on
//! its successors, so the fixpoints of [`winning_standard`](super::solve::winning_standard)
//! restricted to a set closed under successors are the restrictions of its fixpoints. The
//! iteration here is the same one (`νZ. ∧_j μY. ∨_i νX. cox(g_j ∧ Z' ∨ Y' ∨ ¬a_i ∧ X')`), and
//! it records the same strategy data, the operand of each `νX` once it is reached, per goal
//! and `μY` step. The symbolic loops may run extra steps that change sets only outside the
//! reachable states; such steps add no case the strategy uses, so the strategy
//! [`Solution::strategy`] extracts is the one [`strategy::extract`](super::strategy::extract)
//! extracts, node for node (slugs' `determinize` picks the least valuation in declaration
//! order, false first; here that is a comparison of valuations).

use super::bdd::ops::Ops;
use super::bdd::{Dag, R};
use super::solve::{Game, Semantics};
use super::strategy::{Node, Strategy};
use std::collections::{HashMap, HashSet, VecDeque};

/// Most reachable states the enumeration keeps before it gives up.
pub const MAX_STATES: usize = 1 << 14;

/// Most transitions (a state, an environment move, a system answer).
pub const MAX_TRANSITIONS: usize = 1 << 18;

/// Most reachable states per variable (bit) of the spec (and at most [`MAX_STATES`]).
pub const STATES_PER_VARIABLE: usize = 16;

/// Most BDD nodes of `ρe` and `ρs` together: larger relations are not walked (their export
/// alone would cost time and memory in proportion; a robot's 128-region spec has 2,791).
pub const MAX_RELATION_NODES: usize = 1 << 17;

/// Most transitions per variable (bit) of the spec. The symbolic solver's cost grows with
/// the number of variables, the enumeration's with the transitions: a robot's 128-region
/// chain (256 variables, 1,396 transitions) solves 3x faster enumerated, while the corpus's
/// `networks` (19 variables, 160,576 transitions) solves 15x slower (0.17 s instead of
/// 0.012 s). Above this ratio the enumeration gives up early and cheaply.
pub const TRANSITIONS_PER_VARIABLE: usize = 64;

/// Most DAG node visits while listing moves (the work of the enumeration).
pub const MAX_VISITS: usize = 1 << 22;

/// A set of states or transitions.
#[derive(Clone, PartialEq, Eq)]
struct Bits(Vec<u64>);

impl Bits {
    fn empty(n: usize) -> Bits {
        Bits(vec![0; n.div_ceil(64)])
    }

    fn full(n: usize) -> Bits {
        let mut b = Bits(vec![u64::MAX; n.div_ceil(64)]);
        if !n.is_multiple_of(64)
            && let Some(last) = b.0.last_mut()
        {
            *last = (1u64 << (n % 64)) - 1;
        }
        b
    }

    fn get(&self, i: usize) -> bool {
        self.0[i / 64] >> (i % 64) & 1 == 1
    }

    fn set(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }

    fn or(&mut self, o: &Bits) {
        for (a, b) in self.0.iter_mut().zip(&o.0) {
            *a |= b;
        }
    }

    fn and(&mut self, o: &Bits) {
        for (a, b) in self.0.iter_mut().zip(&o.0) {
            *a &= b;
        }
    }
}

/// The enumeration gave up: the game is too large for it.
struct TooLarge;

/// Walks a [`Dag`] under a partial valuation of its slots.
struct Walker<'a> {
    dag: &'a Dag,
    /// Per slot: -1 free, 0 or 1 fixed.
    fixed: Vec<i8>,
    /// Satisfiability memo per node, valid while `stamp[i] == generation`.
    stamp: Vec<u32>,
    memo: Vec<bool>,
    generation: u32,
    visits: usize,
}

impl<'a> Walker<'a> {
    fn new(dag: &'a Dag, slots: usize) -> Walker<'a> {
        Walker {
            dag,
            fixed: vec![-1; slots],
            stamp: vec![0; dag.nodes.len()],
            memo: vec![false; dag.nodes.len()],
            generation: 0,
            visits: 0,
        }
    }

    /// Whether `r` has a satisfying assignment of its free slots (under the current
    /// generation's fixed slots).
    fn sat(&mut self, r: u32) -> bool {
        if r < 2 {
            return r == 1;
        }
        let i = (r - 2) as usize;
        if self.stamp[i] == self.generation {
            return self.memo[i];
        }
        self.visits += 1;
        let (s, hi, lo) = self.dag.nodes[i];
        let v = match self.fixed[s as usize] {
            1 => self.sat(hi),
            0 => self.sat(lo),
            _ => self.sat(lo) || self.sat(hi),
        };
        self.stamp[i] = self.generation;
        self.memo[i] = v;
        v
    }

    /// The value of `r` when every slot it tests is fixed.
    fn eval(&mut self, mut r: u32) -> bool {
        while r >= 2 {
            self.visits += 1;
            let (s, hi, lo) = self.dag.nodes[(r - 2) as usize];
            r = if self.fixed[s as usize] == 1 { hi } else { lo };
        }
        r == 1
    }

    /// Every assignment of the slots `free` (all unfixed) that satisfies `r` with the fixed
    /// slots, each as values in `free`'s order; a slot `r` does not test on a path takes
    /// both values. At most `cap` of them.
    fn enumerate(&mut self, r: u32, free: &[u32], cap: usize) -> Result<Vec<Vec<bool>>, TooLarge> {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = u32::MAX);
        }
        let mut out = Vec::new();
        if self.sat(r) {
            self.walk(r, free, cap, &mut out)?;
        }
        for &s in free {
            self.fixed[s as usize] = -1;
        }
        Ok(out)
    }

    fn walk(&mut self, r: u32, free: &[u32], cap: usize, out: &mut Vec<Vec<bool>>) -> Result<(), TooLarge> {
        if self.visits > MAX_VISITS {
            return Err(TooLarge);
        }
        if r == 1 {
            let open: Vec<usize> = (0..free.len()).filter(|&k| self.fixed[free[k] as usize] < 0).collect();
            if open.len() >= 20 || out.len() + (1 << open.len()) > cap {
                return Err(TooLarge);
            }
            for bits in 0u32..1 << open.len() {
                let mut v: Vec<bool> = free.iter().map(|&s| self.fixed[s as usize] == 1).collect();
                for (j, &k) in open.iter().enumerate() {
                    v[k] = bits >> j & 1 == 1;
                }
                out.push(v);
            }
            return Ok(());
        }
        let (s, hi, lo) = self.dag.nodes[(r - 2) as usize];
        self.visits += 1;
        match self.fixed[s as usize] {
            1 => self.walk(hi, free, cap, out),
            0 => self.walk(lo, free, cap, out),
            _ => {
                for (val, child) in [(0, lo), (1, hi)] {
                    if self.sat(child) {
                        self.fixed[s as usize] = val;
                        let res = self.walk(child, free, cap, out);
                        self.fixed[s as usize] = -1;
                        res?;
                    }
                }
                Ok(())
            }
        }
    }
}

/// The slots the functions below `r` test.
fn support(dag: &Dag, r: u32) -> HashSet<u32> {
    let mut seen = HashSet::new();
    let mut slots = HashSet::new();
    let mut todo = vec![r];
    while let Some(r) = todo.pop() {
        if r >= 2 && seen.insert(r) {
            let (s, hi, lo) = dag.nodes[(r - 2) as usize];
            slots.insert(s);
            todo.push(hi);
            todo.push(lo);
        }
    }
    slots
}

/// The game's reachable part, solved.
pub struct Solution {
    /// Whether the system wins from the initial states (under the semantics solved for).
    pub realizable: bool,
    /// Per state, the value of every declared variable.
    vals: Vec<Vec<bool>>,
    /// State `s`'s environment moves are `moves[s]..moves[s + 1]`.
    moves: Vec<usize>,
    /// Move `m`'s transitions are `succ[m]..succ[m + 1]`.
    succ: Vec<usize>,
    /// The state each transition leads to.
    dst: Vec<u32>,
    /// The initial states (`θe ∧ θs`).
    init: Vec<u32>,
    /// Per system goal, the transitions that satisfy it.
    guarantees: Vec<Bits>,
    /// The winning states.
    winning: Bits,
    /// slugs' strategy data: per goal and `μY` step, the transitions the strategy may take.
    data: Vec<(usize, Bits)>,
}

impl Solution {
    /// Number of reachable states.
    pub fn states(&self) -> usize {
        self.vals.len()
    }

    /// Number of transitions.
    pub fn transitions(&self) -> usize {
        self.dst.len()
    }

    fn move_range(&self, s: usize) -> std::ops::Range<usize> {
        self.moves[s]..self.moves[s + 1]
    }

    fn succ_range(&self, m: usize) -> std::ops::Range<usize> {
        self.succ[m]..self.succ[m + 1]
    }

    /// `cox(P)`: the states where every environment move has a system answer in `paths`.
    fn cox(&self, paths: &Bits) -> Bits {
        let mut out = Bits::empty(self.vals.len());
        for s in 0..self.vals.len() {
            if self.move_range(s).all(|m| self.succ_range(m).any(|t| paths.get(t))) {
                out.set(s);
            }
        }
        out
    }

    /// The transitions whose target is in `states`.
    fn entering(&self, states: &Bits) -> Bits {
        let mut out = Bits::empty(self.dst.len());
        for (t, &d) in self.dst.iter().enumerate() {
            if states.get(d as usize) {
                out.set(t);
            }
        }
        out
    }

    /// The standard GR(1) fixpoint (see the module documentation).
    fn fixpoint(&mut self, assumptions: &[Bits]) {
        let (ns, nt) = (self.vals.len(), self.dst.len());
        let not_a: Vec<Bits> = assumptions
            .iter()
            .map(|a| {
                let mut n = Bits::full(nt);
                for (w, x) in n.0.iter_mut().zip(&a.0) {
                    *w &= !x;
                }
                n
            })
            .collect();
        let mut z = Bits::full(ns);
        loop {
            let mut data = Vec::new();
            let mut next_z = Bits::full(ns);
            let z_in = self.entering(&z);
            for (j, gj) in self.guarantees.iter().enumerate() {
                let mut live = gj.clone();
                live.and(&z_in);
                let mut y = Bits::empty(ns);
                let mut first = true;
                loop {
                    let mut next_live = live.clone();
                    next_live.or(&self.entering(&y));
                    if !first && next_live == live {
                        break;
                    }
                    first = false;
                    live = next_live;
                    let mut good = y.clone();
                    for na in &not_a {
                        let mut x = Bits::full(ns);
                        let paths = loop {
                            let mut paths = self.entering(&x);
                            paths.and(na);
                            paths.or(&live);
                            let nx = self.cox(&paths);
                            if nx == x {
                                break paths;
                            }
                            x = nx;
                        };
                        data.push((j, paths));
                        good.or(&x);
                    }
                    if good == y {
                        break;
                    }
                    y = good;
                }
                next_z.and(&y);
            }
            if next_z == z {
                self.winning = z;
                self.data = data;
                return;
            }
            z = next_z;
        }
    }

    /// The explicit strategy, as [`strategy::extract`](super::strategy::extract) builds it.
    pub fn strategy(&self, g: &Game) -> Strategy {
        let b = &g.b;
        // Each state's valuation in declaration order: `determinize` picks the least.
        let keys: Vec<Vec<bool>> = self
            .vals
            .iter()
            .map(|v| b.declared.iter().map(|&k| v[k]).collect())
            .collect();
        let key = |s: u32| &keys[s as usize];
        let n_goals = self.guarantees.len();
        // Per goal, the first data entry that answers each move, as the positional strategy
        // does (`new_cases ∧ ¬covered`).
        let n_moves = self.succ.len() - 1;
        let mut layer: Vec<Vec<Option<usize>>> = vec![vec![None; n_moves]; n_goals];
        for (e, (j, bits)) in self.data.iter().enumerate() {
            for (m, l) in layer[*j].iter_mut().enumerate() {
                if l.is_none() && self.succ_range(m).any(|t| bits.get(t)) {
                    *l = Some(e);
                }
            }
        }
        let mut init: Vec<u32> = self
            .init
            .iter()
            .copied()
            .filter(|&s| self.winning.get(s as usize))
            .collect();
        init.sort_by_key(|&s| key(s));
        let mut lookup: HashMap<(u32, usize), usize> = HashMap::new();
        let mut nodes: Vec<Node> = Vec::new();
        let mut state_of: Vec<u32> = Vec::new();
        let mut todo = VecDeque::new();
        for &s in &init {
            lookup.insert((s, 0), nodes.len());
            todo.push_back(nodes.len());
            nodes.push(Node {
                rank: 0,
                state: self.vals[s as usize].clone(),
                succ: Vec::new(),
            });
            state_of.push(s);
        }
        let initial = nodes.len();
        while let Some(id) = todo.pop_front() {
            let (s, rank) = (state_of[id] as usize, nodes[id].rank);
            // Per answered move, its least transition in the chosen layer; moves in the
            // order of those transitions' targets.
            let mut picks: Vec<(&[bool], usize)> = Vec::new();
            for m in self.move_range(s) {
                let Some(e) = layer[rank][m] else { continue };
                let bits = &self.data[e].1;
                let best = self
                    .succ_range(m)
                    .filter(|&t| bits.get(t))
                    .map(|t| (key(self.dst[t]).as_slice(), t))
                    .min();
                if let Some(p) = best {
                    picks.push(p);
                }
            }
            picks.sort();
            let mut succ = Vec::with_capacity(picks.len());
            for (_, t) in picks {
                let mut next = rank;
                let mut first = true;
                while (next != rank || first) && self.guarantees[next].get(t) {
                    next = (next + 1) % n_goals;
                    first = false;
                }
                let d = self.dst[t];
                let tn = *lookup.entry((d, next)).or_insert_with(|| {
                    nodes.push(Node {
                        rank: next,
                        state: self.vals[d as usize].clone(),
                        succ: Vec::new(),
                    });
                    state_of.push(d);
                    todo.push_back(nodes.len() - 1);
                    nodes.len() - 1
                });
                succ.push(tn);
            }
            nodes[id].succ = succ;
        }
        Strategy {
            variables: b.names.clone(),
            n_inputs: b.n_inputs,
            nodes,
            initial,
            order: b.declared.clone(),
        }
    }
}

/// Solves `g` (the standard, non-cooperative game) on its reachable states, or `None` when
/// it has too many of them (see the module documentation) or is of a form this solver does
/// not take: `ρe` reading next outputs, or, under the standard semantics, `θe` reading
/// outputs.
pub fn solve(g: &Game, sem: Semantics) -> R<Option<Solution>> {
    let t0 = std::time::Instant::now();
    let out = enumerate_and_solve(g, sem);
    if let Ok(None) = out {
        tracing::debug!(seconds = t0.elapsed().as_secs_f64(), "enumeration gave up");
    }
    out
}

fn enumerate_and_solve(g: &Game, sem: Semantics) -> R<Option<Solution>> {
    let b = &g.b;
    let (n, ni) = (b.names.len(), b.n_inputs);
    if b.size(&g.safety_env) + b.size(&g.safety_sys) > MAX_RELATION_NODES {
        return Ok(None);
    }
    let init = g.init_env.and(&g.init_sys)?;
    let mut fs = vec![init, g.safety_env.clone(), g.safety_sys.clone(), g.init_env.clone()];
    fs.extend(g.guarantees.iter().cloned());
    fs.extend(g.assumptions.iter().cloned());
    let dag = b.dag(&fs);
    let (init_r, env_r, sys_r, env_init_r) = (dag.roots[0], dag.roots[1], dag.roots[2], dag.roots[3]);
    let post_out = |s: u32| s % 2 == 1 && (s / 2) as usize >= ni;
    if support(&dag, env_r).into_iter().any(post_out) || support(&dag, init_r).into_iter().any(|s| s % 2 == 1) {
        return Ok(None);
    }
    let pre_out = |s: u32| s.is_multiple_of(2) && (s / 2) as usize >= ni;
    if sem == Semantics::Standard && support(&dag, env_init_r).into_iter().any(pre_out) {
        return Ok(None);
    }
    let pre_slots: Vec<u32> = (0..n as u32).map(|k| 2 * k).collect();
    let post_in: Vec<u32> = (0..ni as u32).map(|k| 2 * k + 1).collect();
    let post_outs: Vec<u32> = (ni as u32..n as u32).map(|k| 2 * k + 1).collect();
    let max_transitions = MAX_TRANSITIONS.min(TRANSITIONS_PER_VARIABLE * n);
    let max_states = MAX_STATES.min(STATES_PER_VARIABLE * n);
    let mut w = Walker::new(&dag, 2 * n);
    let Ok(starts) = w.enumerate(init_r, &pre_slots, max_states) else {
        return Ok(None);
    };
    let mut sol = Solution {
        realizable: false,
        vals: Vec::new(),
        moves: vec![0],
        succ: vec![0],
        dst: Vec::new(),
        init: Vec::new(),
        guarantees: Vec::new(),
        winning: Bits::empty(0),
        data: Vec::new(),
    };
    let mut index: HashMap<Vec<bool>, u32> = HashMap::new();
    for v in starts {
        let id = sol.vals.len() as u32;
        index.insert(v.clone(), id);
        sol.vals.push(v);
        sol.init.push(id);
    }
    let mut s = 0;
    while s < sol.vals.len() {
        if s % 256 == 0 {
            b.tick()?;
        }
        for (k, &v) in sol.vals[s].iter().enumerate() {
            w.fixed[2 * k] = i8::from(v);
        }
        let Ok(envs) = w.enumerate(env_r, &post_in, max_transitions) else {
            return Ok(None);
        };
        for e in envs {
            for (k, &v) in e.iter().enumerate() {
                w.fixed[2 * k + 1] = i8::from(v);
            }
            let Ok(syss) = w.enumerate(sys_r, &post_outs, max_transitions) else {
                return Ok(None);
            };
            for o in syss {
                let mut v = e.clone();
                v.extend(o);
                let d = match index.get(&v) {
                    Some(&d) => d,
                    None => {
                        let d = sol.vals.len() as u32;
                        index.insert(v.clone(), d);
                        sol.vals.push(v);
                        d
                    }
                };
                sol.dst.push(d);
            }
            for k in 0..ni {
                w.fixed[2 * k + 1] = -1;
            }
            sol.succ.push(sol.dst.len());
        }
        sol.moves.push(sol.succ.len() - 1);
        if sol.vals.len() > max_states || sol.dst.len() > max_transitions || w.visits > MAX_VISITS {
            return Ok(None);
        }
        s += 1;
    }
    for k in 0..n {
        w.fixed[2 * k] = -1;
    }
    // Goals on the transitions: every slot fixed, a walk down one path each.
    let on_transitions = |w: &mut Walker, r: u32, sol: &Solution| -> Bits {
        let mut out = Bits::empty(sol.dst.len());
        for s in 0..sol.vals.len() {
            for (k, &v) in sol.vals[s].iter().enumerate() {
                w.fixed[2 * k] = i8::from(v);
            }
            for m in sol.move_range(s) {
                for t in sol.succ_range(m) {
                    for (k, &v) in sol.vals[sol.dst[t] as usize].iter().enumerate() {
                        w.fixed[2 * k + 1] = i8::from(v);
                    }
                    if w.eval(r) {
                        out.set(t);
                    }
                }
            }
        }
        out
    };
    let ng = g.guarantees.len();
    sol.guarantees = dag.roots[4..4 + ng]
        .iter()
        .map(|&r| on_transitions(&mut w, r, &sol))
        .collect();
    let assumptions: Vec<Bits> = dag.roots[4 + ng..]
        .iter()
        .map(|&r| on_transitions(&mut w, r, &sol))
        .collect();
    sol.fixpoint(&assumptions);
    sol.realizable = match sem {
        Semantics::Robotics => sol.init.iter().all(|&s| sol.winning.get(s as usize)),
        Semantics::Standard => {
            // ∀x. θe(x) → ∃y. θs(x, y) ∧ W(x, y): every input valuation θe allows must have a
            // winning initial state (the initial states are exactly θe ∧ θs).
            let won: HashSet<Vec<bool>> = sol
                .init
                .iter()
                .filter(|&&s| sol.winning.get(s as usize))
                .map(|&s| sol.vals[s as usize][..ni].to_vec())
                .collect();
            for k in 0..2 * n {
                w.fixed[k] = -1;
            }
            let pre_in: Vec<u32> = (0..ni as u32).map(|k| 2 * k).collect();
            let Ok(xs) = w.enumerate(env_init_r, &pre_in, MAX_STATES) else {
                return Ok(None);
            };
            xs.iter().all(|x| won.contains(x))
        }
    };
    tracing::debug!(
        states = sol.vals.len(),
        transitions = sol.dst.len(),
        visits = w.visits,
        realizable = sol.realizable,
        "enumerated game solved"
    );
    Ok(Some(sol))
}
