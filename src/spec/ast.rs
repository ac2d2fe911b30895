//! The specification syntax tree shared by the slugsin and structured-slugs front ends.

use std::fmt;

/// A Boolean formula over the specification's variables, as slugsin expresses it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Expr {
    /// The constant `1`.
    True,
    /// The constant `0`.
    False,
    /// A variable; `next` is true for the primed (next-state) copy `x'`.
    Var {
        /// Variable name as declared in `[INPUT]` or `[OUTPUT]`.
        name: String,
        /// Whether this is the primed copy.
        next: bool,
    },
    /// `! a`
    Not(Box<Expr>),
    /// `& a b`
    And(Box<Expr>, Box<Expr>),
    /// `| a b`
    Or(Box<Expr>, Box<Expr>),
    /// `^ a b`
    Xor(Box<Expr>, Box<Expr>),
    /// A memory buffer `$ N e0 … e(N-1)`: the elements are evaluated in order, each may recall
    /// earlier ones with [`Expr::Recall`], and the buffer's value is its last element.
    Memory(Vec<Expr>),
    /// `? i`: the value of element `i` of the innermost enclosing memory buffer.
    Recall(usize),
}

impl Expr {
    /// How deeply the operators nest: 0 for a constant or variable, one more for each
    /// enclosing `!`, `&`, `|`, `^` or memory buffer (as slugsin's parser counts, see
    /// [`MAX_DEPTH`](crate::spec::slugsin::MAX_DEPTH)). Computed without recursion.
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut todo = vec![(self, 0usize)];
        while let Some((e, d)) = todo.pop() {
            deepest = deepest.max(d);
            match e {
                Expr::Not(a) => todo.push((a, d + 1)),
                Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
                    todo.push((a, d + 1));
                    todo.push((b, d + 1));
                }
                Expr::Memory(items) => todo.extend(items.iter().map(|x| (x, d + 1))),
                Expr::True | Expr::False | Expr::Var { .. } | Expr::Recall(_) => {}
            }
        }
        deepest
    }

    /// The current-state variable `name`.
    pub fn var(name: impl Into<String>) -> Expr {
        Expr::Var {
            name: name.into(),
            next: false,
        }
    }
    /// The next-state (primed) variable `name'`.
    pub fn next(name: impl Into<String>) -> Expr {
        Expr::Var {
            name: name.into(),
            next: true,
        }
    }
    /// `!self`
    #[allow(clippy::should_implement_trait)]
    pub fn not(self) -> Expr {
        Expr::Not(Box::new(self))
    }
    /// `self & other`
    pub fn and(self, other: Expr) -> Expr {
        Expr::And(Box::new(self), Box::new(other))
    }
    /// `self | other`
    pub fn or(self, other: Expr) -> Expr {
        Expr::Or(Box::new(self), Box::new(other))
    }
    /// `self ^ other`
    pub fn xor(self, other: Expr) -> Expr {
        Expr::Xor(Box::new(self), Box::new(other))
    }
    /// `self -> other`, written `| ! self other`.
    pub fn implies(self, other: Expr) -> Expr {
        self.not().or(other)
    }
    /// `self <-> other`, written `! ^ self other`.
    pub fn iff(self, other: Expr) -> Expr {
        self.xor(other).not()
    }
    /// Conjunction of all items (`1` when empty), as a balanced tree so that long lists stay
    /// shallow.
    pub fn all(items: impl IntoIterator<Item = Expr>) -> Expr {
        balanced(items.into_iter().collect(), Expr::True, Expr::and)
    }
    /// Disjunction of all items (`0` when empty), as a balanced tree.
    pub fn any(items: impl IntoIterator<Item = Expr>) -> Expr {
        balanced(items.into_iter().collect(), Expr::False, Expr::or)
    }
}

fn balanced(mut items: Vec<Expr>, empty: Expr, join: fn(Expr, Expr) -> Expr) -> Expr {
    match items.len() {
        0 => empty,
        1 => items.pop().unwrap_or(empty),
        n => {
            let right = items.split_off(n / 2);
            join(balanced(items, empty.clone(), join), balanced(right, empty, join))
        }
    }
}

/// The eight sections of a slugs specification.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Section {
    /// `[INPUT]`: environment-controlled variables.
    Input,
    /// `[OUTPUT]`: system-controlled variables.
    Output,
    /// `[ENV_INIT]`
    EnvInit,
    /// `[SYS_INIT]`
    SysInit,
    /// `[ENV_TRANS]`
    EnvTrans,
    /// `[SYS_TRANS]`
    SysTrans,
    /// `[ENV_LIVENESS]`
    EnvLiveness,
    /// `[SYS_LIVENESS]`
    SysLiveness,
}

impl Section {
    /// All sections in the order the writer prints them.
    pub const ALL: [Section; 8] = [
        Section::Input,
        Section::Output,
        Section::EnvInit,
        Section::SysInit,
        Section::EnvTrans,
        Section::SysTrans,
        Section::EnvLiveness,
        Section::SysLiveness,
    ];

    /// The header as written in the file, e.g. `[ENV_TRANS]`.
    pub fn header(self) -> &'static str {
        match self {
            Section::Input => "[INPUT]",
            Section::Output => "[OUTPUT]",
            Section::EnvInit => "[ENV_INIT]",
            Section::SysInit => "[SYS_INIT]",
            Section::EnvTrans => "[ENV_TRANS]",
            Section::SysTrans => "[SYS_TRANS]",
            Section::EnvLiveness => "[ENV_LIVENESS]",
            Section::SysLiveness => "[SYS_LIVENESS]",
        }
    }

    /// Parses a header such as `[SYS_TRANS]`.
    pub fn from_header(s: &str) -> Option<Section> {
        Section::ALL.into_iter().find(|sec| sec.header() == s)
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.header())
    }
}

/// A GR(1) specification in slugs' form: `env_init ∧ □env_trans ∧ ⋀□◇env_liveness →
/// sys_init ∧ □sys_trans ∧ ⋀□◇sys_liveness`, with slugs' Mealy turn order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Spec {
    /// Environment variables, in declaration order.
    pub inputs: Vec<String>,
    /// System variables, in declaration order.
    pub outputs: Vec<String>,
    /// Lines of `[ENV_INIT]` (conjoined).
    pub env_init: Vec<Expr>,
    /// Lines of `[SYS_INIT]` (conjoined).
    pub sys_init: Vec<Expr>,
    /// Lines of `[ENV_TRANS]` (conjoined).
    pub env_trans: Vec<Expr>,
    /// Lines of `[SYS_TRANS]` (conjoined).
    pub sys_trans: Vec<Expr>,
    /// Lines of `[ENV_LIVENESS]`, each a separate goal; empty means the single goal `1`.
    pub env_liveness: Vec<Expr>,
    /// Lines of `[SYS_LIVENESS]`, each a separate goal; empty means the single goal `1`.
    pub sys_liveness: Vec<Expr>,
    /// Every variable in the order the file declares it, when that is not `inputs` then
    /// `outputs` (a file may declare `[OUTPUT]` first, or repeat the sections); empty
    /// otherwise. slugs lists variables in declaration order in its strategies and picks
    /// concrete states in that order, so the solver follows it (see
    /// [`Spec::declaration_order`]).
    pub declared: Vec<String>,
}

impl Spec {
    /// Each variable's index in `inputs` followed by `outputs`: the layout of a state's values
    /// in the solver, its strategies and the explicit checker.
    pub fn variable_index(&self) -> std::collections::HashMap<String, usize> {
        self.inputs
            .iter()
            .chain(&self.outputs)
            .enumerate()
            .map(|(k, v)| (v.clone(), k))
            .collect()
    }

    /// Indices into `inputs` followed by `outputs`, in declaration order (see
    /// [`Spec::declared`]). Names in `declared` that are not variables are skipped, and
    /// variables it misses are appended, so the result is always a permutation.
    pub fn declaration_order(&self) -> Vec<usize> {
        let n = self.inputs.len() + self.outputs.len();
        if self.declared.is_empty() {
            return (0..n).collect();
        }
        let index = self.variable_index();
        let mut seen = vec![false; n];
        let mut order = Vec::with_capacity(n);
        for v in &self.declared {
            if let Some(&k) = index.get(v)
                && !std::mem::replace(&mut seen[k], true)
            {
                order.push(k);
            }
        }
        order.extend((0..n).filter(|&k| !seen[k]));
        order
    }

    /// The formulas of one section (not for `Input`/`Output`, which hold names).
    pub fn section(&self, s: Section) -> &[Expr] {
        match s {
            Section::EnvInit => &self.env_init,
            Section::SysInit => &self.sys_init,
            Section::EnvTrans => &self.env_trans,
            Section::SysTrans => &self.sys_trans,
            Section::EnvLiveness => &self.env_liveness,
            Section::SysLiveness => &self.sys_liveness,
            Section::Input | Section::Output => &[],
        }
    }

    /// Mutable access to the formulas of one section.
    pub fn section_mut(&mut self, s: Section) -> Option<&mut Vec<Expr>> {
        Some(match s {
            Section::EnvInit => &mut self.env_init,
            Section::SysInit => &mut self.sys_init,
            Section::EnvTrans => &mut self.env_trans,
            Section::SysTrans => &mut self.sys_trans,
            Section::EnvLiveness => &mut self.env_liveness,
            Section::SysLiveness => &mut self.sys_liveness,
            Section::Input | Section::Output => return None,
        })
    }
}
