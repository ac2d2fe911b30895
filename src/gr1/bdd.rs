//! The one place that names the BDD library (oxidd, complement-edge BDDs). Everything else in
//! `gr1` works through [`Bdds`] and [`F`], so the backend can be swapped in one file.
//!
//! Variable order: the current copy `v` and the next copy `v'` of every declared variable
//! sit on adjacent levels `2r` and `2r+1` (interleaved, as slugs does). The rank `r` comes
//! from a static order heuristic ([`static_order`]): the bits of one integer variable
//! (`x@0.MIN.MAX`, `x@1`, …) stay together, most significant first, and the groups are arranged with the FORCE
//! heuristic so that the variables of each formula line lie close together (slugs gets a
//! similar effect from CUDD's dynamic reordering).
//!
//! Every operation returns `Result<F, Exceeded>`: running out of the node budget or the time
//! budget is an outcome, never a panic.

use crate::spec::{Expr, Spec};
use oxidd::bcdd::{BCDDFunction, BCDDManagerRef};
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, Function, FunctionSubst, Manager, ManagerRef, Subst,
};
use std::collections::HashMap;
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
    swap: Subst<F>,
    deadline: Option<Instant>,
    index: HashMap<String, usize>,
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

/// A static variable order: `order[r]` is the declared variable at rank `r`.
///
/// Variables are grouped by [`group_of`] (the bits of one integer stay adjacent, in declared
/// order). The groups are then placed by the FORCE heuristic (Aloul, Markov, Sakallah 2003):
/// every formula line is a hyperedge over the groups it mentions; each round moves every group
/// to the mean centre of gravity of its hyperedges; the arrangement with the least total
/// hyperedge span wins.
pub fn static_order(spec: &Spec) -> Vec<usize> {
    let (groups, arr) = force_groups(spec);
    flatten(&groups, &arr)
}

fn flatten(groups: &[Vec<usize>], arr: &[usize]) -> Vec<usize> {
    // Most significant bit first within a group (better for comparisons with constants).
    arr.iter().flat_map(|&g| groups[g].iter().rev().copied()).collect()
}

/// Size of the transition relations under the variable order `order`, or `None` when they
/// exceed `cap` nodes.
fn relation_size(spec: &Spec, order: &[usize], cap: usize, work: &mut usize) -> Option<usize> {
    let b = Bdds::with_order(spec, cap, 1 << 12, order, None).ok()?;
    let r = (|| {
        let e = b.conj(&spec.env_trans).ok()?;
        let s = b.conj(&spec.sys_trans).ok()?;
        Some(e.node_count() + s.node_count())
    })();
    *work += b.node_count().max(1);
    r
}

/// [`static_order`] refined by sifting whole groups: each group in turn is tried at every
/// position and kept where the transition relations are smallest (an order-level analogue of
/// CUDD's group sifting, which slugs runs dynamically). Each evaluation builds the relations
/// in a small scratch manager that gives up past four times the best size so far; the whole
/// search is bounded by 24 times the nodes of the first evaluation ; skipped when the first evaluation builds over 200k nodes, so it is deterministic.
pub fn sifted_order(spec: &Spec, node_limit: usize) -> Vec<usize> {
    const SIFT_MIN_WORK: usize = 500;
    // Many small groups (Boolean-heavy specs such as LTLMoP's) cost more evaluations than
    // sifting gains: fastslow_ICRA took 0.16 s unsifted and about 1 s sifted.
    const MAX_SIFT_GROUPS: usize = 24;
    let (groups, mut arr) = force_groups(spec);
    let start = Instant::now();
    let mut work = 0;
    // A scratch table of 2^18 nodes: creating a manager costs time in proportion to its
    // capacity, and relations that do not fit are too costly to sift anyway.
    let Some(mut best) = relation_size(spec, &flatten(&groups, &arr), node_limit.min(1 << 18), &mut work) else {
        return flatten(&groups, &arr);
    };
    // Deterministic budget: nodes built over all evaluations (plus a wall-clock safety cap).
    // Skipped when the relations are already large (one evaluation is then too costly) or
    // tiny (nothing to gain; small robot specs are solved many times during repair).
    if !(SIFT_MIN_WORK..=200_000).contains(&work) {
        return flatten(&groups, &arr);
    }
    let budget = work * 24;
    work = 0;
    let ng = arr.len();
    if !(3..=MAX_SIFT_GROUPS).contains(&ng) {
        return flatten(&groups, &arr);
    }
    let mut by_size: Vec<usize> = (0..ng).collect();
    by_size.sort_by_key(|&g| std::cmp::Reverse(groups[g].len()));
    'outer: for &g in &by_size {
        let from = arr.iter().position(|&x| x == g).unwrap_or(0);
        let mut base = arr.clone();
        base.remove(from);
        let mut best_at = from;
        for at in 0..ng {
            if at == from {
                continue;
            }
            if work > budget || start.elapsed() > Duration::from_secs(2) {
                break 'outer;
            }
            let mut cand = base.clone();
            cand.insert(at, g);
            let cap = (best * 4).max(1 << 14);
            if let Some(sz) = relation_size(spec, &flatten(&groups, &cand), cap, &mut work)
                && sz < best
            {
                best = sz;
                best_at = at;
            }
        }
        base.insert(best_at, g);
        arr = base;
    }
    flatten(&groups, &arr)
}

fn force_groups(spec: &Spec) -> (Vec<Vec<usize>>, Vec<usize>) {
    let names: Vec<&String> = spec.inputs.iter().chain(&spec.outputs).collect();
    let index: HashMap<String, usize> = names.iter().enumerate().map(|(k, n)| ((*n).clone(), k)).collect();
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
    let ng = groups.len();
    let mut edges: Vec<Vec<usize>> = Vec::new();
    let sections = [
        &spec.env_init,
        &spec.sys_init,
        &spec.env_trans,
        &spec.sys_trans,
        &spec.env_liveness,
        &spec.sys_liveness,
    ];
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
                            collect_vars(it, &index, &mut vs);
                            push(vs, &mut edges);
                            todo.push(it);
                        }
                    }
                    _ => {}
                }
            }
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
        if edges.is_empty() {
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

impl Bdds {
    /// Creates the manager for `spec`'s variables with room for `node_limit` inner nodes.
    pub fn new(spec: &Spec, node_limit: usize, time_limit: Option<Duration>) -> R<Bdds> {
        let deadline = time_limit.map(|d| Instant::now() + d);
        let order = sifted_order(spec, node_limit);
        Bdds::with_order(spec, node_limit, node_limit.clamp(1 << 12, 1 << 22), &order, deadline)
    }

    /// Creates the manager with the given variable order (`order[r]` is the declared variable
    /// at rank `r`) and apply-cache capacity.
    fn with_order(spec: &Spec, node_limit: usize, cache: usize, order: &[usize], deadline: Option<Instant>) -> R<Bdds> {
        let names: Vec<String> = spec.inputs.iter().chain(&spec.outputs).cloned().collect();
        let n = names.len();
        let mgr = oxidd::bcdd::new_manager(node_limit, cache, 1);
        let mut rank = vec![0usize; n];
        for (r, &k) in order.iter().enumerate() {
            rank[k] = r;
        }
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
        let cube = |vs: &[F]| -> R<F> {
            let mut c = t.clone();
            for v in vs.iter() {
                c = v.and(&c)?;
            }
            Ok(c)
        };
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
        let index = names.iter().enumerate().map(|(k, n)| (n.clone(), k)).collect();
        let swap = Subst::new(vars, repl);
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
            swap,
            deadline,
            index,
        })
    }

    /// Fails with [`Exceeded::Time`] once the time budget has passed.
    pub fn tick(&self) -> R<()> {
        match self.deadline {
            Some(d) if Instant::now() > d => Err(Exceeded::Time),
            _ => Ok(()),
        }
    }

    /// Number of live inner nodes in the manager.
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

    /// Evaluates `f` on an assignment given as (level, value) pairs.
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

    /// Translates a spec formula to a BDD.
    pub fn expr(&self, e: &Expr) -> R<F> {
        let mut stack: Vec<Vec<F>> = Vec::new();
        self.expr_in(e, &mut stack)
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
        let mut acc = self.t();
        for e in es {
            acc = acc.and(&self.expr(e)?)?;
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
