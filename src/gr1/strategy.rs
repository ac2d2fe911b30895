//! Explicit-state strategies (a Mealy machine over full variable valuations) and their
//! printers: slugs' `--explicitStrategy` text, slugs' `--jsonOutput` JSON, and Graphviz DOT.

use super::bdd::R;
use super::bdd::ops::Ops;
use super::solve::{Game, Winning};
use std::collections::{HashMap, VecDeque};
use std::fmt::Write as _;

/// One state of an explicit strategy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Node {
    /// The goal the system is currently working towards (slugs' "rank").
    pub rank: usize,
    /// Value of every variable (inputs, then outputs), in [`Strategy::variables`] order.
    pub state: Vec<bool>,
    /// Successor node indices: one per environment move the node handles.
    pub succ: Vec<usize>,
}

/// An explicit-state controller.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Strategy {
    /// Variable names (inputs first, then outputs).
    pub variables: Vec<String>,
    /// Number of inputs among `variables`.
    pub n_inputs: usize,
    /// The nodes; the initial ones come first, `initial` of them.
    pub nodes: Vec<Node>,
    /// How many of the first nodes are initial.
    pub initial: usize,
    /// The order in which the printers list the variables, as indices into `variables`:
    /// the order the specification declares them, as slugs prints them.
    pub order: Vec<usize>,
}

/// Extracts an explicit strategy the way slugs' `XExtractExplicitStrategy` does.
pub(crate) fn extract(g: &Game, w: &Winning) -> R<Strategy> {
    let b = &g.b;
    let mut positional = Vec::with_capacity(g.guarantees.len());
    for i in 0..g.guarantees.len() {
        let mut covered = b.f();
        let mut strat = b.f();
        for (j, bf) in &w.data {
            if *j == i {
                let new_cases = b.exists(bf, &b.cube_post_out)?.and(&covered.not()?)?;
                strat = strat.or(&new_cases.and(bf)?)?;
                covered = covered.or(&new_cases)?;
            }
        }
        positional.push(strat);
    }
    let mut lookup: HashMap<(Vec<bool>, usize), usize> = HashMap::new();
    let mut nodes: Vec<Node> = Vec::new();
    let mut todo = VecDeque::new();
    let mut init = w.positions.and(&g.init_sys)?.and(&g.init_env)?;
    while b.sat(&init) {
        b.tick()?;
        let c = b.determinize(&init, &b.pre_declared)?;
        let vals = b.pre_values(&c)?;
        let id = nodes.len();
        lookup.insert((vals.clone(), 0), id);
        nodes.push(Node {
            rank: 0,
            state: vals,
            succ: Vec::new(),
        });
        todo.push_back(id);
        init = init.and(&c.not()?)?;
    }
    let initial = nodes.len();
    let n_goals = g.guarantees.len();
    while let Some(id) = todo.pop_front() {
        b.tick()?;
        let rank = nodes[id].rank;
        let cur = b.pre_minterm(&nodes[id].state)?;
        // The moves from this state, over the next variables only (the current ones are
        // fixed): every `determinize` step below then works on a BDD without the current
        // variables' levels.
        let mut remaining = b.exists(&cur.and(&positional[rank])?.and(&g.safety_env)?, &b.cube_pre)?;
        let mut succ = Vec::new();
        while b.sat(&remaining) {
            let comb = b.determinize(&remaining, &b.post_declared)?;
            let step = cur.and(&comb)?;
            let mut next = rank;
            let mut first = true;
            while (next != rank || first) && b.sat(&g.guarantees[next].and(&step)?) {
                next = (next + 1) % n_goals;
                first = false;
            }
            let captured = b.exists(&comb, &b.cube_post_out)?;
            remaining = remaining.and(&captured.not()?)?;
            let vals = b.post_values(&comb)?;
            let key = (vals, next);
            let tn = match lookup.get(&key) {
                Some(&t) => t,
                None => {
                    let t = nodes.len();
                    nodes.push(Node {
                        rank: next,
                        state: key.0.clone(),
                        succ: Vec::new(),
                    });
                    lookup.insert(key, t);
                    todo.push_back(t);
                    t
                }
            };
            succ.push(tn);
        }
        nodes[id].succ = succ;
    }
    Ok(Strategy {
        variables: b.names.clone(),
        n_inputs: b.n_inputs,
        nodes,
        initial,
        order: b.declared.clone(),
    })
}

fn bit(v: bool) -> char {
    if v { '1' } else { '0' }
}

impl Strategy {
    /// slugs' `--explicitStrategy` text format.
    pub fn to_slugs_text(&self) -> String {
        let mut out = String::new();
        for (i, n) in self.nodes.iter().enumerate() {
            let _ = write!(out, "State {i} with rank {} -> <", n.rank);
            for (k, &v) in self.order.iter().enumerate() {
                if k > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{}:{}", self.variables[v], bit(n.state[v]));
            }
            out.push_str(">\n\tWith successors : ");
            let succ: Vec<String> = n.succ.iter().map(usize::to_string).collect();
            out.push_str(&succ.join(", "));
            out.push('\n');
        }
        out
    }

    /// slugs' `--explicitStrategy --jsonOutput` format (byte for byte).
    pub fn to_slugs_json(&self) -> String {
        let mut out = String::from("{\"version\": 0,\n \"slugs\": \"0.0.1\",\n\n \"variables\": [");
        let names: Vec<String> = self
            .order
            .iter()
            .map(|&v| format!("\"{}\"", json_escape(&self.variables[v])))
            .collect();
        out.push_str(&names.join(", "));
        out.push_str("],\n\n \"nodes\": {\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let _ = write!(out, "\"{i}\": {{\n\t\"rank\": {},\n\t\"state\": [", n.rank);
            let st: Vec<String> = self.order.iter().map(|&v| bit(n.state[v]).to_string()).collect();
            out.push_str(&st.join(", "));
            out.push_str("],\n\t\"trans\": [");
            let succ: Vec<String> = n.succ.iter().map(usize::to_string).collect();
            out.push_str(&succ.join(", "));
            out.push_str("]\n}");
            if i + 1 < self.nodes.len() {
                out.push(',');
            }
            out.push_str("\n\n");
        }
        out.push_str("}}\n");
        out
    }

    /// Graphviz DOT: one node per state labelled with its true variables, initial states
    /// drawn with a double border.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph strategy {\n  rankdir=LR;\n  node [shape=box, fontname=\"monospace\"];\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let label = self.true_names(i).join("\\n");
            let periph = if i < self.initial { ", peripheries=2" } else { "" };
            let _ = writeln!(
                out,
                "  s{i} [label=\"{i} (rank {})\\n{}\"{periph}];",
                n.rank,
                dot_escape(&label)
            );
        }
        for (i, n) in self.nodes.iter().enumerate() {
            for s in &n.succ {
                let _ = writeln!(out, "  s{i} -> s{s};");
            }
        }
        out.push_str("}\n");
        out
    }

    /// Names of the variables true in node `i`.
    pub fn true_names(&self, i: usize) -> Vec<&str> {
        self.order
            .iter()
            .filter(|&&v| self.nodes[i].state[v])
            .map(|&v| self.variables[v].as_str())
            .collect()
    }
}

fn json_escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn dot_escape(s: &str) -> String {
    s.replace('"', "\\\"")
}
