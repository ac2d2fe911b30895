//! The infix parser: slugs' operator precedence over formulas and integer expressions, `next`
//! pushed down to the variables, slugs' section rules checked at each variable.

use super::declarations::{Decls, Line};
use super::error::{ErrorKind, StructuredError};
use super::lexer::{Tok, Token};
use super::{MAX_CHAIN, MAX_NESTING};
use crate::spec::excerpt;
use crate::spec::slugsin::{VarKind, allowed};

/// A Boolean formula with primes resolved (`next` pushed down to the variables).
#[derive(Clone, Debug)]
pub(super) enum F {
    True,
    False,
    Bool(String, bool),
    Not(Box<F>),
    And(Vec<F>),
    Or(Vec<F>),
    Xor(Vec<F>),
    Imp(Box<F>, Box<F>),
    Iff(Box<F>, Box<F>),
    Cmp(Cmp, N, N),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Cmp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// An integer expression.
#[derive(Clone, Debug)]
pub(super) enum N {
    Const(u64),
    /// Integer variable (index into `Decls::ints`), primed?
    Var(usize, bool),
    Add(Box<N>, Box<N>),
    Lsb(Box<N>, Box<N>),
}

/// A parsed operand: a formula, or an integer expression (with its column) awaiting a comparison.
pub(super) enum V {
    B(F),
    N(N, usize),
}

/// A recursive-descent parser over one line's tokens.
pub(super) struct Parser<'a, 'b> {
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    in_next: bool,
    line: &'a Line<'b>,
    decls: &'a Decls,
    end: usize,
}

type PResult<T> = Result<T, StructuredError>;

impl<'a, 'b> Parser<'a, 'b> {
    /// A parser for the tokens `toks` of line `line`.
    pub(super) fn new(toks: Vec<Token>, line: &'a Line<'b>, decls: &'a Decls) -> Self {
        Parser {
            toks,
            pos: 0,
            depth: 0,
            in_next: false,
            line,
            decls,
            end: line.text.chars().count(),
        }
    }

    fn col(&self) -> usize {
        self.toks.get(self.pos).map_or(self.end, |t| t.col)
    }

    fn err_at(&self, col: usize, kind: ErrorKind) -> StructuredError {
        self.line.err(col, kind)
    }

    fn err(&self, kind: ErrorKind) -> StructuredError {
        self.err_at(self.col(), kind)
    }

    fn peek_punct(&self, k: usize) -> Option<char> {
        match self.toks.get(self.pos + k) {
            Some(Token { tok: Tok::Punct(c), .. }) => Some(*c),
            _ => None,
        }
    }

    /// Whether the next tokens are exactly the punctuation `s`.
    fn at(&self, s: &str) -> bool {
        s.chars().enumerate().all(|(k, c)| self.peek_punct(k) == Some(c))
    }

    /// Consumes the first of `alts` that matches; returns whether one did.
    fn eat_any(&mut self, alts: &[&str]) -> bool {
        for a in alts {
            if self.at(a) {
                self.pos += a.chars().count();
                return true;
            }
        }
        false
    }

    fn deeper(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(self.err(ErrorKind::TooDeep(MAX_NESTING)));
        }
        Ok(())
    }

    fn want_bool(&self, v: V) -> PResult<F> {
        match v {
            V::B(f) => Ok(f),
            V::N(N::Const(1), _) => Ok(F::True),
            V::N(N::Const(0), _) => Ok(F::False),
            V::N(_, col) => Err(self.err_at(
                col,
                ErrorKind::Syntax("integer expression where a formula was expected".into()),
            )),
        }
    }

    fn want_num(&self, v: V, col: usize) -> PResult<N> {
        match v {
            V::N(n, _) => Ok(n),
            V::B(_) => Err(self.err_at(
                col,
                ErrorKind::Syntax("formula where an integer expression was expected".into()),
            )),
        }
    }

    /// The whole line as one formula.
    pub(super) fn formula(&mut self) -> PResult<F> {
        let v = self.iff()?;
        if self.pos < self.toks.len() {
            let what = match &self.toks[self.pos].tok {
                Tok::Punct(')') | Tok::Punct(']') => "unbalanced closing bracket".to_string(),
                _ => "unexpected token after the formula".to_string(),
            };
            return Err(self.err(ErrorKind::Syntax(what)));
        }
        self.want_bool(v)
    }

    fn iff(&mut self) -> PResult<V> {
        self.left_binary(&["<-->", "<->"], Self::imp, F::Iff)
    }

    fn imp(&mut self) -> PResult<V> {
        self.left_binary(&["-->", "->"], Self::xor, F::Imp)
    }

    /// `sub (op sub)*` folded to the left with `mk`, each fold one level deeper.
    fn left_binary(
        &mut self,
        ops: &[&str],
        sub: fn(&mut Self) -> PResult<V>,
        mk: fn(Box<F>, Box<F>) -> F,
    ) -> PResult<V> {
        let d = self.depth;
        let mut l = sub(self)?;
        while self.eat_any(ops) {
            self.deeper()?;
            let a = self.want_bool(l)?;
            let b = sub(self)?;
            let b = self.want_bool(b)?;
            l = V::B(mk(Box::new(a), Box::new(b)));
        }
        self.depth = d;
        Ok(l)
    }

    fn xor(&mut self) -> PResult<V> {
        self.chain(&["^"], Self::or, F::Xor)
    }

    fn or(&mut self) -> PResult<V> {
        self.chain(&["||", "|", "\\/"], Self::and, F::Or)
    }

    fn and(&mut self) -> PResult<V> {
        self.chain(&["&&", "&", "/\\"], Self::temporal, F::And)
    }

    /// A flattened left-associative chain of one n-ary operator.
    fn chain(&mut self, ops: &[&str], sub: fn(&mut Self) -> PResult<V>, mk: fn(Vec<F>) -> F) -> PResult<V> {
        let first = sub(self)?;
        if !ops.iter().any(|o| self.at(o)) {
            return Ok(first);
        }
        let mut items = Vec::new();
        let flatten = |items: &mut Vec<F>, f: F| match (mk(Vec::new()), f) {
            (F::And(_), F::And(v)) | (F::Or(_), F::Or(v)) | (F::Xor(_), F::Xor(v)) => items.extend(v),
            (_, f) => items.push(f),
        };
        let f = self.want_bool(first)?;
        flatten(&mut items, f);
        while self.eat_any(ops) {
            if items.len() >= MAX_CHAIN {
                return Err(self.err(ErrorKind::TooDeep(MAX_CHAIN - 1)));
            }
            let v = sub(self)?;
            let f = self.want_bool(v)?;
            flatten(&mut items, f);
        }
        Ok(V::B(mk(items)))
    }

    fn temporal(&mut self) -> PResult<V> {
        let l = self.unary()?;
        if let Some(Token {
            tok: Tok::Kw(k @ ("U" | "W")),
            ..
        }) = self.toks.get(self.pos)
        {
            return Err(self.err(ErrorKind::Unsupported(format!("temporal operator `{k}`"))));
        }
        Ok(l)
    }

    fn unary(&mut self) -> PResult<V> {
        let col = self.col();
        let tok = self.toks.get(self.pos).map(|t| t.tok.clone());
        let op = match tok {
            Some(Tok::Punct('!')) | Some(Tok::Punct('~')) => Some(1),
            Some(Tok::Kw("X")) | Some(Tok::Kw("next")) => Some(2),
            Some(Tok::Punct('(')) if self.peek_punct(1) == Some(')') => Some(3),
            Some(Tok::Kw(k @ ("F" | "G"))) => {
                return Err(self.err(ErrorKind::Unsupported(format!("temporal operator `{k}`"))));
            }
            Some(Tok::Punct('<')) if self.peek_punct(1) == Some('>') => {
                return Err(self.err(ErrorKind::Unsupported("temporal operator `<>`".into())));
            }
            Some(Tok::Punct('[')) if self.peek_punct(1) == Some(']') => {
                return Err(self.err(ErrorKind::Unsupported("temporal operator `[]`".into())));
            }
            _ => None,
        };
        let Some(op) = op else { return self.cmp() };
        self.pos += if op == 3 { 2 } else { 1 };
        let d = self.depth;
        self.deeper()?;
        let r = if op == 1 {
            let v = self.unary()?;
            V::B(F::Not(Box::new(self.want_bool(v)?)))
        } else {
            if self.in_next {
                return Err(self.err_at(col, ErrorKind::Syntax("nested next operators".into())));
            }
            self.in_next = true;
            let v = self.unary();
            self.in_next = false;
            V::B(self.want_bool(v?)?)
        };
        self.depth = d;
        Ok(r)
    }

    fn cmp_op(&self) -> Option<(Cmp, usize)> {
        match self.peek_punct(0)? {
            '=' => Some((Cmp::Eq, 1)),
            '!' if self.peek_punct(1) == Some('=') => Some((Cmp::Ne, 2)),
            '<' if self.peek_punct(1) == Some('=') => Some((Cmp::Le, 2)),
            '<' if matches!(self.peek_punct(1), Some('-' | '>')) => None,
            '<' => Some((Cmp::Lt, 1)),
            '>' if self.peek_punct(1) == Some('=') => Some((Cmp::Ge, 2)),
            '>' => Some((Cmp::Gt, 1)),
            _ => None,
        }
    }

    fn cmp(&mut self) -> PResult<V> {
        let lcol = self.col();
        let l = self.add()?;
        let Some((op, len)) = self.cmp_op() else {
            return Ok(l);
        };
        let l = self.want_num(l, lcol)?;
        self.pos += len;
        let rcol = self.col();
        let r = self.add()?;
        let r = self.want_num(r, rcol)?;
        Ok(V::B(F::Cmp(op, l, r)))
    }

    fn add(&mut self) -> PResult<V> {
        let lcol = self.col();
        let l = self.mul()?;
        if self.at("+") {
            let l = self.want_num(l, lcol)?;
            self.pos += 1;
            let d = self.depth;
            self.deeper()?;
            let rcol = self.col();
            let r = self.add()?;
            let r = self.want_num(r, rcol)?;
            self.depth = d;
            return Ok(V::N(N::Add(Box::new(l), Box::new(r)), lcol));
        }
        if self.at("-") && !self.at("->") && !self.at("-->") {
            return Err(self.err(ErrorKind::Unsupported("subtraction".into())));
        }
        Ok(l)
    }

    fn mul(&mut self) -> PResult<V> {
        let l = self.lsb()?;
        if self.at("*") {
            return Err(self.err(ErrorKind::Unsupported("multiplication".into())));
        }
        Ok(l)
    }

    fn lsb(&mut self) -> PResult<V> {
        let lcol = self.col();
        let l = self.atom()?;
        if let Some(Token {
            tok: Tok::Kw("LEASTSIGNIFICANTBITOVERWRITES"),
            ..
        }) = self.toks.get(self.pos)
        {
            let l = self.want_num(l, lcol)?;
            self.pos += 1;
            let rcol = self.col();
            let r = self.atom()?;
            let r = self.want_num(r, rcol)?;
            return Ok(V::N(N::Lsb(Box::new(l), Box::new(r)), lcol));
        }
        Ok(l)
    }

    fn atom(&mut self) -> PResult<V> {
        let col = self.col();
        let Some(tok) = self.toks.get(self.pos).map(|t| t.tok.clone()) else {
            return Err(self.err(ErrorKind::Syntax("unexpected end of formula".into())));
        };
        match tok {
            Tok::Punct(open @ ('(' | '[')) => {
                let close = if open == '(' { ')' } else { ']' };
                self.pos += 1;
                let d = self.depth;
                self.deeper()?;
                let inner = self.iff()?;
                if self.peek_punct(0) != Some(close) {
                    return Err(self.err(ErrorKind::Syntax(format!("expected `{close}`"))));
                }
                self.pos += 1;
                self.depth = d;
                if open == '[' {
                    return Ok(V::B(self.want_bool(inner)?));
                }
                Ok(inner)
            }
            Tok::Kw("TRUE") => {
                self.pos += 1;
                Ok(V::B(F::True))
            }
            Tok::Kw("FALSE") => {
                self.pos += 1;
                Ok(V::B(F::False))
            }
            Tok::Num(s) => {
                let v = s
                    .parse::<u64>()
                    .map_err(|_| self.err(ErrorKind::ValueOutOfRange(format!("numeral {} too large", excerpt(&s)))))?;
                self.pos += 1;
                Ok(V::N(N::Const(v), col))
            }
            Tok::Ident(name) => {
                let (base, primed) = match name.strip_suffix('\'') {
                    Some(b) => (b, true),
                    None => (name.as_str(), false),
                };
                if primed && self.in_next {
                    return Err(self.err(ErrorKind::Syntax(format!(
                        "`{}` is primed inside a next operator",
                        excerpt(&name)
                    ))));
                }
                let next = primed || self.in_next;
                let (r, kind) = if let Some(&kind) = self.decls.bools.get(base) {
                    (V::B(F::Bool(base.to_string(), next)), kind)
                } else if let Some(&i) = self.decls.int_index.get(base) {
                    let kind = if self.decls.ints[i].is_input {
                        VarKind::Input
                    } else {
                        VarKind::Output
                    };
                    (V::N(N::Var(i, next), col), kind)
                } else {
                    return Err(self.err(ErrorKind::UnknownVariable(excerpt(&name))));
                };
                // slugs' section rules, as for slugsin lines (`next` marks the variable too).
                if !allowed(self.line.section, kind, next) {
                    let shown = if next && !primed {
                        format!("{base}'")
                    } else {
                        name.clone()
                    };
                    return Err(self.err(ErrorKind::NotAllowedHere(excerpt(&shown), self.line.section)));
                }
                self.pos += 1;
                Ok(r)
            }
            Tok::Kw(k) => Err(self.err(ErrorKind::Syntax(format!("unexpected keyword `{k}`")))),
            Tok::Punct(c) => Err(self.err(ErrorKind::Syntax(format!("unexpected `{}`", excerpt(&c.to_string()))))),
        }
    }
}
