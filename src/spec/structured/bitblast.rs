//! Bit-blasting: infix formulas over bounded integers compiled to slugsin expressions with
//! slugs' memory-buffer circuits for `+` and the comparisons.

use super::MAX_NODES;
use super::declarations::Decls;
use super::error::ErrorKind;
use super::infix::{Cmp, F, N};
use crate::spec::Expr;

pub(super) struct Compiler<'a> {
    pub(super) decls: &'a Decls,
    pub(super) nodes: usize,
}

pub(super) fn size(e: &Expr) -> usize {
    match e {
        Expr::Not(a) => 1 + size(a),
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => 1 + size(a) + size(b),
        Expr::Memory(v) => 1 + v.iter().map(size).sum::<usize>(),
        _ => 1,
    }
}

impl Compiler<'_> {
    fn charge(&mut self, n: usize) -> Result<(), ErrorKind> {
        self.nodes = self.nodes.saturating_add(n);
        if self.nodes > MAX_NODES {
            Err(ErrorKind::TooLarge)
        } else {
            Ok(())
        }
    }

    /// `f` as a slugsin expression.
    pub(super) fn formula(&mut self, f: &F) -> Result<Expr, ErrorKind> {
        self.charge(1)?;
        Ok(match f {
            F::True => Expr::True,
            F::False => Expr::False,
            F::Bool(n, next) => Expr::Var {
                name: n.clone(),
                next: *next,
            },
            F::Not(a) => self.formula(a)?.not(),
            F::And(v) => self.fold(v, Expr::and)?,
            F::Or(v) => self.fold(v, Expr::or)?,
            F::Xor(v) => self.fold(v, Expr::xor)?,
            F::Imp(a, b) => self.formula(a)?.not().or(self.formula(b)?),
            F::Iff(a, b) => {
                let a = self.formula(a)?;
                let b = self.formula(b)?;
                // slugs: `| & ! a ! b & a b` (both operands written twice).
                self.charge(size(&a) + size(&b) + 5)?;
                a.clone().not().and(b.clone().not()).or(a.and(b))
            }
            F::Cmp(op, l, r) => self.comparison(*op, l, r)?,
        })
    }

    fn fold(&mut self, v: &[F], op: fn(Expr, Expr) -> Expr) -> Result<Expr, ErrorKind> {
        let mut acc: Option<Expr> = None;
        for f in v {
            let e = self.formula(f)?;
            acc = Some(match acc {
                None => e,
                Some(a) => op(a, e),
            });
        }
        Ok(acc.unwrap_or(Expr::True))
    }

    /// slugs' `addMinimumValueToAllVariables`, extended to negative minima: returns the rewritten
    /// expression and adds `-MIN` of every negative-minimum variable to `shift`.
    fn offsets(&self, n: &N, shift: &mut u128) -> Result<N, ErrorKind> {
        Ok(match n {
            N::Const(c) => N::Const(*c),
            N::Var(i, nx) => {
                let min = self.decls.ints[*i].min;
                match min.cmp(&0) {
                    std::cmp::Ordering::Greater => N::Add(Box::new(N::Var(*i, *nx)), Box::new(N::Const(min as u64))),
                    std::cmp::Ordering::Less => {
                        *shift += (-(min as i128)) as u128;
                        N::Var(*i, *nx)
                    }
                    std::cmp::Ordering::Equal => N::Var(*i, *nx),
                }
            }
            N::Add(a, b) => N::Add(Box::new(self.offsets(a, shift)?), Box::new(self.offsets(b, shift)?)),
            N::Lsb(a, b) => {
                let before = *shift;
                let r = N::Lsb(Box::new(self.offsets(a, shift)?), Box::new(self.offsets(b, shift)?));
                if *shift != before {
                    return Err(ErrorKind::Unsupported(
                        "LEASTSIGNIFICANTBITOVERWRITES on a variable with a negative minimum".into(),
                    ));
                }
                r
            }
        })
    }

    fn comparison(&mut self, op: Cmp, l: &N, r: &N) -> Result<Expr, ErrorKind> {
        let (mut sl, mut sr) = (0u128, 0u128);
        let mut l = self.offsets(l, &mut sl)?;
        let mut r = self.offsets(r, &mut sr)?;
        let too_big = || ErrorKind::ValueOutOfRange("offset too large".into());
        if sr > sl {
            l = N::Add(
                Box::new(l),
                Box::new(N::Const(u64::try_from(sr - sl).map_err(|_| too_big())?)),
            );
        } else if sl > sr {
            r = N::Add(
                Box::new(r),
                Box::new(N::Const(u64::try_from(sl - sr).map_err(|_| too_big())?)),
            );
        }
        let mut parts = Vec::new();
        let p1 = self.number(&l, &mut parts)?;
        let p2 = self.number(&r, &mut parts)?;
        let (n1, n2) = (p1.len(), p2.len());
        let m = n1.min(n2);
        let not = |e: &Expr| e.clone().not();
        let acc = match op {
            Cmp::Gt | Cmp::Ge => {
                let mut acc = if op == Cmp::Gt { Expr::False } else { Expr::True };
                for i in 0..m {
                    acc = p1[i]
                        .clone()
                        .and(not(&p2[i]))
                        .or(not(&p2[i]).or(p1[i].clone()).and(acc));
                }
                for b in p2.iter().skip(n1) {
                    acc = not(b).and(acc);
                }
                for b in p1.iter().skip(n2) {
                    acc = b.clone().or(acc);
                }
                acc
            }
            Cmp::Lt | Cmp::Le => {
                let mut acc = if op == Cmp::Lt { Expr::False } else { Expr::True };
                for i in 0..m {
                    acc = not(&p1[i])
                        .and(p2[i].clone())
                        .or(p2[i].clone().or(not(&p1[i])).and(acc));
                }
                for b in p1.iter().skip(n2) {
                    acc = not(b).and(acc);
                }
                for b in p2.iter().skip(n1) {
                    acc = b.clone().or(acc);
                }
                acc
            }
            Cmp::Eq | Cmp::Ne => {
                let mut acc = Expr::True;
                for i in 0..m {
                    acc = p1[i].clone().xor(p2[i].clone()).not().and(acc);
                }
                for b in p1.iter().skip(n2) {
                    acc = not(b).and(acc);
                }
                for b in p2.iter().skip(n1) {
                    acc = not(b).and(acc);
                }
                if op == Cmp::Ne { acc.not() } else { acc }
            }
        };
        parts.push(acc);
        let e = Expr::Memory(parts);
        self.charge(size(&e))?;
        Ok(e)
    }

    /// slugs' `recurseCalculationSubformula`: the bits of `n`, least significant first, each a
    /// constant, a bit variable or a `?` reference into `parts`.
    fn number(&mut self, n: &N, parts: &mut Vec<Expr>) -> Result<Vec<Expr>, ErrorKind> {
        Ok(match n {
            N::Const(c) => {
                let mut v = *c;
                let mut bits = Vec::new();
                while v != 0 {
                    bits.push(if v & 1 == 1 { Expr::True } else { Expr::False });
                    v >>= 1;
                }
                bits
            }
            N::Var(i, next) => self.decls.ints[*i]
                .bits
                .iter()
                .map(|b| Expr::Var {
                    name: b.clone(),
                    next: *next,
                })
                .collect(),
            N::Lsb(a, b) => {
                let p1 = self.number(a, parts)?;
                let p2 = self.number(b, parts)?;
                if p1.len() >= p2.len() {
                    return Err(ErrorKind::Syntax(
                        "LEASTSIGNIFICANTBITOVERWRITES needs a narrower left operand".into(),
                    ));
                }
                let mut r = p1.clone();
                r.extend(p2[p1.len()..].iter().cloned());
                r
            }
            N::Add(a, b) => {
                let mut p1 = self.number(a, parts)?;
                let mut p2 = self.number(b, parts)?;
                if p1.is_empty() {
                    return Ok(p2);
                }
                if p2.is_empty() {
                    return Ok(p1);
                }
                if p2.len() < p1.len() {
                    std::mem::swap(&mut p1, &mut p2);
                }
                self.charge(8 * p2.len())?;
                let start = parts.len();
                parts.push(p1[0].clone().xor(p2[0].clone()));
                parts.push(p1[0].clone().and(p2[0].clone()));
                for i in 1..p1.len() {
                    let c = Expr::Recall(parts.len() - 1);
                    parts.push(p1[i].clone().xor(p2[i].clone()).xor(c.clone()));
                    parts.push(
                        p1[i]
                            .clone()
                            .and(p2[i].clone())
                            .or(c.clone().and(p1[i].clone()))
                            .or(c.and(p2[i].clone())),
                    );
                }
                for b in p2.iter().skip(p1.len()) {
                    let c = Expr::Recall(parts.len() - 1);
                    parts.push(b.clone().xor(c.clone()));
                    parts.push(b.clone().and(c));
                }
                let mut out: Vec<Expr> = (0..p2.len()).map(|i| Expr::Recall(start + 2 * i)).collect();
                out.push(Expr::Recall(parts.len() - 1));
                out
            }
        })
    }
}
