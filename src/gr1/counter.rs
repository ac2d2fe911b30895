//! Counterstrategies for unrealizable specifications (slugs' `--counterStrategy`): the dual
//! fixpoint
//!
//! ```text
//! W_env = μZ. ⋁_j νY. ⋀_i μX. cox_env( (Z' ∨ ¬G_j) ∧ Y' ∧ (X' ∨ A_i) )
//! ```
//!
//! with `cox_env(T) = ∃x'. ρe ∧ ∀y'. (ρs → T)`, and an explicit environment strategy that
//! picks one input per state and answers every system reply.

use super::bdd::ops::Ops;
use super::bdd::{F, R};
use super::solve::{Game, Semantics};
use std::collections::{HashMap, VecDeque};
use std::fmt::Write as _;

/// The environment's winning region and the transitions it prefers, per (assumption,
/// guarantee) pair.
pub struct EnvWinning {
    /// Positions from which the environment wins.
    pub positions: F,
    data: Vec<(usize, usize, F)>,
}

/// Computes the environment's winning region.
pub fn env_winning(g: &Game) -> R<EnvWinning> {
    let b = &g.b;
    let mut z = b.f();
    let mut data: Vec<(usize, usize, F)> = Vec::new();
    loop {
        b.tick()?;
        let old = data.clone();
        let mut next = b.f();
        let z_post = b.swap(&z)?;
        for (j, gj) in g.guarantees.iter().enumerate() {
            let mut live = gj.not()?.or(&z_post)?;
            let mut y = b.t();
            loop {
                b.tick()?;
                data = old.clone();
                live = live.and(&b.swap(&y)?)?;
                let mut good = y.clone();
                for (i, ai) in g.assumptions.iter().enumerate() {
                    let mut x = b.f();
                    loop {
                        b.tick()?;
                        let found = live.and(&b.swap(&x)?.or(ai)?)?;
                        let found = b.forall(&g.safety_env.and(&g.safety_sys.imp(&found)?)?, &b.cube_post_out)?;
                        let nx = b.exists(&found, &b.cube_post_in)?;
                        data.push((i, j, found));
                        if nx == x {
                            break;
                        }
                        x = nx;
                    }
                    good = good.and(&x)?;
                }
                if good == y {
                    break;
                }
                y = good;
            }
            next = next.or(&y)?;
        }
        if next == z {
            return Ok(EnvWinning { positions: z, data });
        }
        z = next;
    }
}

/// Whether the environment wins from the initial condition under `sem`.
pub fn env_wins_initially(g: &Game, w: &F, sem: Semantics) -> R<bool> {
    let b = &g.b;
    let r = match sem {
        Semantics::Robotics => b.exists(&g.init_env.and(&g.init_sys)?.and(w)?, &b.cube_pre)?,
        Semantics::Standard => {
            let all_y = b.imp_forall(&g.init_sys, w, &b.cube_pre_out)?;
            b.exists(&g.init_env.and(&all_y)?, &b.cube_pre_in)?
        }
    };
    Ok(b.valid(&r))
}

/// One state of a counterstrategy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CounterNode {
    /// (assumption the environment works towards, guarantee it prevents) when the state was
    /// reached; printed as slugs prints it. The guarantee may move on when the state is
    /// expanded (the successors carry the guarantee actually prevented).
    pub rank: (usize, usize),
    /// Values of all variables; for a deadlock node only the inputs are meaningful.
    pub state: Vec<bool>,
    /// Successors.
    pub succ: Vec<usize>,
    /// The system has no legal reply to the inputs of this node.
    pub deadlock: bool,
}

/// An explicit environment strategy that defeats every system.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CounterStrategy {
    /// Variable names (inputs first).
    pub variables: Vec<String>,
    /// Number of inputs.
    pub n_inputs: usize,
    /// The nodes.
    pub nodes: Vec<CounterNode>,
    /// The order in which the printer lists the variables, as indices into `variables` (the
    /// specification's declaration order, as slugs prints them).
    pub order: Vec<usize>,
}

/// What tells counterstrategy states apart: values, rank, and for a deadlock state also the
/// inputs of the state that led to it, as slugs keys it (by a BDD that still holds them).
type Key = (Vec<bool>, usize, usize, Option<Vec<bool>>);

/// Extracts an explicit counterstrategy (slugs' `XExtractExplicitCounterStrategy`).
pub fn extract(g: &Game, w: &EnvWinning) -> R<CounterStrategy> {
    let b = &g.b;
    let n_a = g.assumptions.len();
    let n_g = g.guarantees.len();
    let mut pos: Vec<Vec<F>> = vec![vec![b.f(); n_g + 1]; n_a];
    for (i, j, bf) in &w.data {
        let add = b
            .forall(bf, &b.cube_post_out)?
            .and(&b.exists(&pos[*i][*j], &b.cube_post)?.not()?)?;
        pos[*i][*j] = pos[*i][*j].or(&add)?;
    }
    let mut lookup: HashMap<Key, usize> = HashMap::new();
    let mut nodes: Vec<CounterNode> = Vec::new();
    let mut todo = VecDeque::new();
    let mut init = w.positions.and(&g.init_env)?.and(&g.init_sys)?;
    while b.sat(&init) {
        b.tick()?;
        let c = b.determinize(&init, &b.pre_declared)?;
        let mut jj = 0;
        for (j, p) in pos[0].iter().enumerate().take(n_g) {
            if b.sat(&c.and(p)?) {
                jj = j;
                break;
            }
        }
        let vals = b.pre_values(&c)?;
        let id = nodes.len();
        lookup.insert((vals.clone(), 0, jj, None), id);
        nodes.push(CounterNode {
            rank: (0, jj),
            state: vals,
            succ: vec![],
            deadlock: false,
        });
        todo.push_back(id);
        init = init.and(&c.not()?)?;
    }
    let post_in: Vec<F> = b.post[..b.n_inputs].to_vec();
    let post_out: Vec<F> = b.post[b.n_inputs..].to_vec();
    while let Some(id) = todo.pop_front() {
        b.tick()?;
        let (i, mut j) = nodes[id].rank;
        let cur = b.pre_minterm(&nodes[id].state)?;
        let mut succ = Vec::new();
        let dead = b.forall(&cur.and(&g.safety_env)?.and(&g.safety_sys.not()?)?, &b.cube_post_out)?;
        if b.sat(&dead) {
            let c = b.determinize(&dead, &b.post_declared)?;
            let mut vals = b.post_values(&c)?;
            for v in vals.iter_mut().skip(b.n_inputs) {
                *v = false;
            }
            let key = (vals, i, j, Some(nodes[id].state[..b.n_inputs].to_vec()));
            let tn = *lookup.entry(key.clone()).or_insert_with(|| {
                nodes.push(CounterNode {
                    rank: (i, j),
                    state: key.0.clone(),
                    succ: vec![],
                    deadlock: true,
                });
                nodes.len() - 1
            });
            succ.push(tn);
        } else {
            let mut guard = 0;
            while !b.sat(&cur.and(&pos[i][j])?) && guard <= n_g {
                j = (j + 1) % n_g;
                guard += 1;
            }
            let mut rem = cur.and(&pos[i][j])?;
            let avoid = rem.and(&g.guarantees[j].not()?)?;
            if b.sat(&avoid) {
                rem = avoid;
            }
            // From here on over the next variables only (the current ones are fixed to
            // `cur`), so that each `determinize` step skips their levels.
            rem = b.determinize(&b.exists(&rem, &b.cube_pre)?, &post_in)?;
            let sys_here = b.exists(&cur.and(&g.safety_sys)?, &b.cube_pre)?;
            loop {
                let safe = rem.and(&sys_here)?;
                if !b.sat(&safe) {
                    break;
                }
                let comb = b.determinize(&safe, &post_out)?;
                let step = cur.and(&comb)?;
                let mut ni = i;
                let mut first = true;
                while (ni != i || first) && b.sat(&g.assumptions[ni].and(&step)?) {
                    ni = (ni + 1) % n_a;
                    first = false;
                }
                rem = rem.and(&comb.not()?)?;
                let vals = b.post_values(&comb)?;
                let key = (vals, ni, j, None);
                let tn = match lookup.get(&key) {
                    Some(&t) => t,
                    None => {
                        let t = nodes.len();
                        nodes.push(CounterNode {
                            rank: (ni, j),
                            state: key.0.clone(),
                            succ: vec![],
                            deadlock: false,
                        });
                        lookup.insert(key, t);
                        todo.push_back(t);
                        t
                    }
                };
                succ.push(tn);
            }
        }
        nodes[id].succ = succ;
    }
    Ok(CounterStrategy {
        variables: b.names.clone(),
        n_inputs: b.n_inputs,
        nodes,
        order: b.declared.clone(),
    })
}

impl CounterStrategy {
    /// slugs' counterstrategy text format. A deadlock state (inputs to which the system has
    /// no legal reply) lists only the inputs, says "With no successors.", and is printed right
    /// after the first state that leads to it, as slugs prints it.
    pub fn to_slugs_text(&self) -> String {
        let mut out = String::new();
        let mut printed = vec![false; self.nodes.len()];
        for (k, n) in self.nodes.iter().enumerate() {
            if n.deadlock {
                continue;
            }
            self.write_state(&mut out, k);
            let s: Vec<String> = n.succ.iter().map(usize::to_string).collect();
            let _ = writeln!(out, "\tWith successors : {}", s.join(", "));
            for &d in &n.succ {
                if self.nodes[d].deadlock && !std::mem::replace(&mut printed[d], true) {
                    self.write_state(&mut out, d);
                    out.push_str("\tWith no successors.\n");
                }
            }
        }
        out
    }

    /// `State k with rank (i,j) -> <…>` and a line break; the inputs only for a deadlock.
    fn write_state(&self, out: &mut String, k: usize) {
        let n = &self.nodes[k];
        let _ = write!(out, "State {k} with rank ({},{}) -> <", n.rank.0, n.rank.1);
        let parts: Vec<String> = self
            .order
            .iter()
            .filter(|&&v| !n.deadlock || v < self.n_inputs)
            .map(|&v| format!("{}:{}", self.variables[v], u8::from(n.state[v])))
            .collect();
        out.push_str(&parts.join(", "));
        out.push_str(">\n");
    }
}
