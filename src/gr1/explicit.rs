//! An independent explicit-state GR(1) solver and strategy checker, for specs with few
//! variables. It evaluates the spec's formulas directly (no BDDs) and is used by the tests to
//! cross-check the symbolic solver and every strategy it extracts.

use super::solve::Semantics;
use super::strategy::Strategy;
use crate::spec::{Expr, Spec};
use std::collections::HashMap;

/// Largest number of variables (inputs + outputs) the brute-force solver accepts.
pub const MAX_VARS: usize = 12;

/// Largest number of variables the strategy checker accepts (it enumerates inputs and
/// initial states, not the whole game).
pub const MAX_CHECK_VARS: usize = 22;

/// Evaluates `e` with current values `pre` and next values `post` (indexed like `idx`).
pub fn eval(e: &Expr, idx: &HashMap<String, usize>, pre: &[bool], post: &[bool]) -> bool {
    fn go(e: &Expr, idx: &HashMap<String, usize>, pre: &[bool], post: &[bool], mem: &mut Vec<Vec<bool>>) -> bool {
        match e {
            Expr::True => true,
            Expr::False => false,
            Expr::Var { name, next } => {
                let k = idx.get(name).copied().unwrap_or(usize::MAX);
                let v = if *next { post } else { pre };
                v.get(k).copied().unwrap_or(false)
            }
            Expr::Not(a) => !go(a, idx, pre, post, mem),
            Expr::And(a, b) => {
                let x = go(a, idx, pre, post, mem);
                let y = go(b, idx, pre, post, mem);
                x && y
            }
            Expr::Or(a, b) => {
                let x = go(a, idx, pre, post, mem);
                let y = go(b, idx, pre, post, mem);
                x || y
            }
            Expr::Xor(a, b) => go(a, idx, pre, post, mem) ^ go(b, idx, pre, post, mem),
            Expr::Memory(items) => {
                mem.push(Vec::new());
                let mut last = true;
                for it in items {
                    last = go(it, idx, pre, post, mem);
                    if let Some(top) = mem.last_mut() {
                        top.push(last);
                    }
                }
                mem.pop();
                last
            }
            Expr::Recall(i) => mem.last().and_then(|t| t.get(*i)).copied().unwrap_or(false),
        }
    }
    go(e, idx, pre, post, &mut Vec::new())
}

/// The explicit game graph of a small spec.
pub struct Explicit {
    n: usize,
    ni: usize,
    idx: HashMap<String, usize>,
    spec: Spec,
}

fn bits(v: usize, n: usize) -> Vec<bool> {
    (0..n).map(|k| v >> k & 1 == 1).collect()
}

fn all(es: &[Expr], idx: &HashMap<String, usize>, pre: &[bool], post: &[bool]) -> bool {
    es.iter().all(|e| eval(e, idx, pre, post))
}

impl Explicit {
    /// Builds the explicit game; `None` if the spec has more than [`MAX_CHECK_VARS`] variables.
    pub fn new(spec: &Spec) -> Option<Explicit> {
        let names: Vec<&String> = spec.inputs.iter().chain(&spec.outputs).collect();
        if names.len() > MAX_CHECK_VARS {
            return None;
        }
        let idx = spec.variable_index();
        Some(Explicit {
            n: names.len(),
            ni: spec.inputs.len(),
            idx,
            spec: spec.clone(),
        })
    }

    fn goals(es: &[Expr]) -> Vec<Expr> {
        if es.is_empty() { vec![Expr::True] } else { es.to_vec() }
    }

    /// The system's winning states, by brute force over all states and moves; `None` for
    /// more than [`MAX_VARS`] variables.
    #[allow(clippy::needless_range_loop)]
    pub fn winning(&self) -> Option<Vec<bool>> {
        if self.n > MAX_VARS {
            return None;
        }
        let ns = 1usize << self.n;
        let nx = 1usize << self.ni;
        let no = 1usize << (self.n - self.ni);
        let st: Vec<Vec<bool>> = (0..ns).map(|s| bits(s, self.n)).collect();
        // Successor t = x' | y' << ni.
        let env_ok = |s: usize, t: usize| all(&self.spec.env_trans, &self.idx, &st[s], &st[t]);
        let sys_ok = |s: usize, t: usize| all(&self.spec.sys_trans, &self.idx, &st[s], &st[t]);
        let mut env_t = vec![vec![false; nx]; ns];
        let mut sys_t = vec![vec![false; ns]; ns];
        for s in 0..ns {
            for x in 0..nx {
                env_t[s][x] = env_ok(s, x);
            }
            for t in 0..ns {
                sys_t[s][t] = sys_ok(s, t);
            }
        }
        let gs = Self::goals(&self.spec.sys_liveness);
        let as_ = Self::goals(&self.spec.env_liveness);
        let label = |es: &[Expr]| -> Vec<Vec<Vec<bool>>> {
            es.iter()
                .map(|e| {
                    (0..ns)
                        .map(|s| (0..ns).map(|t| eval(e, &self.idx, &st[s], &st[t])).collect())
                        .collect()
                })
                .collect()
        };
        let g = label(&gs);
        let a = label(&as_);
        let cox = |live: &dyn Fn(usize, usize) -> bool| -> Vec<bool> {
            (0..ns)
                .map(|s| {
                    (0..nx).all(|x| {
                        !env_t[s][x]
                            || (0..no).any(|y| {
                                let t = x | y << self.ni;
                                sys_t[s][t] && live(s, t)
                            })
                    })
                })
                .collect()
        };
        let mut z = vec![true; ns];
        loop {
            let mut nz = vec![true; ns];
            for gj in &g {
                let mut y = vec![false; ns];
                loop {
                    let mut good = y.clone();
                    for ai in &a {
                        let mut x = vec![true; ns];
                        loop {
                            let nx2 = cox(&|s, t| (gj[s][t] && z[t]) || y[t] || (!ai[s][t] && x[t]));
                            if nx2 == x {
                                break;
                            }
                            x = nx2;
                        }
                        for s in 0..ns {
                            good[s] |= x[s];
                        }
                    }
                    if good == y {
                        break;
                    }
                    y = good;
                }
                for s in 0..ns {
                    nz[s] &= y[s];
                }
            }
            if nz == z {
                return Some(z);
            }
            z = nz;
        }
    }

    /// Realizability under `sem`, by brute force; `None` for more than [`MAX_VARS`] variables.
    pub fn realizable(&self, sem: Semantics) -> Option<bool> {
        let w = self.winning()?;
        let nx = 1usize << self.ni;
        let no = 1usize << (self.n - self.ni);
        let none: Vec<bool> = vec![false; self.n];
        Some((0..nx).all(|x| {
            let xs = bits(x, self.n);
            if !all(&self.spec.env_init, &self.idx, &xs, &none) {
                return true;
            }
            let ok = |y: usize| {
                let s = x | y << self.ni;
                let sv = bits(s, self.n);
                (all(&self.spec.sys_init, &self.idx, &sv, &none), w[s])
            };
            match sem {
                Semantics::Standard => (0..no).any(|y| {
                    let (i, win) = ok(y);
                    i && win
                }),
                Semantics::Robotics => (0..no).all(|y| {
                    let (i, win) = ok(y);
                    !i || win
                }),
            }
        }))
    }

    /// Checks an extracted strategy against the spec: initial states covered (per `sem`),
    /// every successor allowed by both transition relations, every allowed environment move
    /// answered, and every reachable cycle either visits every system goal or misses some
    /// environment goal. Returns a description of the first violation.
    pub fn check(&self, strat: &Strategy, sem: Semantics) -> Result<(), String> {
        let none: Vec<bool> = vec![false; self.n];
        let st = |k: usize| -> &Vec<bool> { &strat.nodes[k].state };
        let inits: Vec<usize> = (0..strat.initial).collect();
        for &k in &inits {
            if !all(&self.spec.env_init, &self.idx, st(k), &none) || !all(&self.spec.sys_init, &self.idx, st(k), &none)
            {
                return Err(format!("initial node {k} violates the initial conditions"));
            }
        }
        let nx = 1usize << self.ni;
        let no = 1usize << (self.n - self.ni);
        for x in 0..nx {
            let xs = bits(x, self.n);
            if !all(&self.spec.env_init, &self.idx, &xs, &none) {
                continue;
            }
            let covered = |y: usize| {
                let s = bits(x | y << self.ni, self.n);
                inits.iter().any(|&k| *st(k) == s)
            };
            let init_y = |y: usize| all(&self.spec.sys_init, &self.idx, &bits(x | y << self.ni, self.n), &none);
            let ok = match sem {
                Semantics::Standard => (0..no).any(|y| init_y(y) && covered(y)),
                Semantics::Robotics => (0..no).all(|y| !init_y(y) || covered(y)),
            };
            if !ok {
                return Err(format!("initial input {xs:?} is not covered"));
            }
        }
        // Reachable part.
        let mut reach = vec![false; strat.nodes.len()];
        let mut stack = inits.clone();
        while let Some(k) = stack.pop() {
            if std::mem::replace(&mut reach[k], true) {
                continue;
            }
            stack.extend(strat.nodes[k].succ.iter().copied());
        }
        for (k, node) in strat.nodes.iter().enumerate().filter(|(k, _)| reach[*k]) {
            for &t in &node.succ {
                if !all(&self.spec.env_trans, &self.idx, &node.state, st(t)) {
                    return Err(format!("edge {k}->{t} violates the environment transitions"));
                }
                if !all(&self.spec.sys_trans, &self.idx, &node.state, st(t)) {
                    return Err(format!("edge {k}->{t} violates the system transitions"));
                }
            }
            for x in 0..nx {
                let xv = bits(x, self.n);
                let mut post = xv.clone();
                post.truncate(self.ni);
                post.resize(self.n, false);
                if !all(&self.spec.env_trans, &self.idx, &node.state, &post) {
                    continue;
                }
                if !node.succ.iter().any(|&t| st(t)[..self.ni] == post[..self.ni]) {
                    return Err(format!(
                        "node {k} does not answer environment move {:?}",
                        &post[..self.ni]
                    ));
                }
            }
        }
        // Cycles: for each system goal g, drop the edges satisfying g; a reachable SCC of
        // what remains that contains an edge for every environment goal is a losing cycle.
        let gs = Self::goals(&self.spec.sys_liveness);
        let as_ = Self::goals(&self.spec.env_liveness);
        for (gi, g) in gs.iter().enumerate() {
            let edges: Vec<Vec<usize>> = strat
                .nodes
                .iter()
                .enumerate()
                .map(|(k, n)| {
                    if !reach[k] {
                        return vec![];
                    }
                    n.succ
                        .iter()
                        .copied()
                        .filter(|&t| !eval(g, &self.idx, &n.state, st(t)))
                        .collect()
                })
                .collect();
            let comp = scc(&edges);
            for c in 0..=comp.iter().copied().max().unwrap_or(0) {
                let inside: Vec<(usize, usize)> = edges
                    .iter()
                    .enumerate()
                    .flat_map(|(k, ts)| ts.iter().map(move |&t| (k, t)))
                    .filter(|&(k, t)| comp[k] == c && comp[t] == c)
                    .collect();
                if inside.is_empty() {
                    continue;
                }
                let all_env = as_
                    .iter()
                    .all(|a| inside.iter().any(|&(k, t)| eval(a, &self.idx, st(k), st(t))));
                if all_env {
                    return Err(format!(
                        "a reachable cycle through node {} satisfies every environment goal but never system goal {gi}",
                        inside[0].0
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Tarjan's strongly connected components; returns a component id per node.
fn scc(edges: &[Vec<usize>]) -> Vec<usize> {
    let n = edges.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on = vec![false; n];
    let mut comp = vec![usize::MAX; n];
    let mut stack = Vec::new();
    let mut counter = 0;
    let mut ncomp = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        while let Some(&mut (v, ref mut ei)) = call.last_mut() {
            if *ei == 0 && index[v] == usize::MAX {
                index[v] = counter;
                low[v] = counter;
                counter += 1;
                stack.push(v);
                on[v] = true;
            }
            if *ei < edges[v].len() {
                let w = edges[v][*ei];
                *ei += 1;
                if index[w] == usize::MAX {
                    call.push((w, 0));
                } else if on[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(w) = stack.pop() {
                        on[w] = false;
                        comp[w] = ncomp;
                        if w == v {
                            break;
                        }
                    }
                    ncomp += 1;
                }
            }
        }
    }
    comp
}
