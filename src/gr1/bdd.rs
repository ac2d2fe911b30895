//! The one place that names the BDD library (oxidd, complement-edge BDDs). Everything else in
//! `gr1` works through [`Bdds`] and [`F`], so the backend can be swapped in one file.
//!
//! Variable order: for every declared variable `v` (inputs, then outputs, in declaration
//! order) the current copy `v` is level `2k` and the next copy `v'` is level `2k+1`
//! (interleaved, as slugs does).
//!
//! Every operation returns `Result<F, Exceeded>`: running out of the node budget or the time
//! budget is an outcome, never a panic.

use crate::spec::{Expr, Spec};
use oxidd::bcdd::{BCDDFunction, BCDDManagerRef};
use oxidd::{BooleanFunction, BooleanFunctionQuant, BooleanOperator, FunctionSubst, Manager, ManagerRef, Subst};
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
}

impl Bdds {
    /// Creates the manager for `spec`'s variables with room for `node_limit` inner nodes.
    pub fn new(spec: &Spec, node_limit: usize, time_limit: Option<Duration>) -> R<Bdds> {
        let names: Vec<String> = spec.inputs.iter().chain(&spec.outputs).cloned().collect();
        let n = names.len();
        let cache = node_limit.clamp(1 << 12, 1 << 22);
        let mgr = oxidd::bcdd::new_manager(node_limit, cache, 1);
        let (pre, post, t) = mgr.with_manager_exclusive(|m| -> R<(Vec<F>, Vec<F>, F)> {
            m.add_vars((2 * n) as u32);
            let mut pre = Vec::with_capacity(n);
            let mut post = Vec::with_capacity(n);
            for k in 0..n {
                pre.push(F::var(m, (2 * k) as u32)?);
                post.push(F::var(m, (2 * k + 1) as u32)?);
            }
            Ok((pre, post, F::t(m)))
        })?;
        let cube = |vs: &[F]| -> R<F> {
            let mut c = t.clone();
            for v in vs.iter().rev() {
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
            vars.push((2 * k) as u32);
            repl.push(post[k].clone());
            vars.push((2 * k + 1) as u32);
            repl.push(pre[k].clone());
        }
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
            deadline: time_limit.map(|d| Instant::now() + d),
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
        // The spec was validated by its parser; an unknown name here is a programming error
        // upstream, reported as the constant false rather than a panic would be worse: we
        // look it up and fall back to a fresh position past the end, which `var` rejects.
        self.names.iter().position(|n| n == name).unwrap_or(usize::MAX)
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
