//! Sections and declarations: the file split into positioned lines, Boolean and bounded
//! integer variables (slugs' bit encoding `x@0.MIN.MAX`, `x@1`, …), and the range constraints
//! a bounded integer adds.

use super::MAX_BITS;
use super::error::{ErrorKind, StructuredError};
use crate::spec::excerpt;
use crate::spec::slugsin::VarKind;
use crate::spec::{Expr, Section, Spec};
use std::collections::HashMap;

/// A bounded integer variable and its Boolean encoding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IntVar {
    /// The declared name.
    pub name: String,
    /// Smallest value.
    pub min: i64,
    /// Largest value.
    pub max: i64,
    /// The bit variables, least significant first (`x@0.MIN.MAX`, `x@1`, …).
    pub bits: Vec<String>,
    /// `true` for an `[INPUT]` variable, `false` for `[OUTPUT]`.
    pub is_input: bool,
}

impl IntVar {
    /// The bit values that encode `value` (`value - min`, least significant first), or `None`
    /// when `value` lies outside `min..=max`.
    pub fn encode(&self, value: i64) -> Option<Vec<bool>> {
        if value < self.min || value > self.max {
            return None;
        }
        let off = (value as i128 - self.min as i128) as u128;
        Some((0..self.bits.len()).map(|i| (off >> i) & 1 == 1).collect())
    }

    /// The value encoded by `bits` (least significant first): `min + Σ bits[i]·2^i`. Bits beyond
    /// the variable's width are ignored; the result may exceed `max` for unconstrained codes.
    pub fn decode(&self, bits: &[bool]) -> i64 {
        let off: i128 = bits
            .iter()
            .take(self.bits.len())
            .enumerate()
            .map(|(i, &b)| if b { 1i128 << i } else { 0 })
            .sum();
        (self.min as i128 + off) as i64
    }
}

// ---------------------------------------------------------------------------------------------
// Sections and declarations
// ---------------------------------------------------------------------------------------------

/// One non-empty, non-comment line with its position.
pub(super) struct Line<'a> {
    pub(super) section: Section,
    /// 1-based line number.
    pub(super) line: usize,
    /// Number of characters before `text` on the line.
    pub(super) offset: usize,
    pub(super) text: &'a str,
}

impl Line<'_> {
    pub(super) fn err(&self, col0: usize, kind: ErrorKind) -> StructuredError {
        StructuredError {
            line: self.line,
            column: self.offset + col0 + 1,
            kind,
        }
    }
}

pub(super) fn split_sections(src: &str) -> Result<Vec<Line<'_>>, StructuredError> {
    let mut out = Vec::new();
    let mut section: Option<Section> = None;
    for (i, raw) in src.lines().enumerate() {
        let no_comment = match raw.find('#') {
            Some(p) => &raw[..p],
            None => raw,
        };
        let text = no_comment.trim();
        if text.is_empty() {
            continue;
        }
        let lead = no_comment.len() - no_comment.trim_start().len();
        let offset = no_comment[..lead].chars().count();
        if text.starts_with('[') {
            section = Some(Section::from_header(text).ok_or_else(|| StructuredError {
                line: i + 1,
                column: offset + 1,
                kind: ErrorKind::Syntax(format!("unknown section header `{}`", excerpt(text))),
            })?);
            continue;
        }
        let Some(section) = section else {
            return Err(StructuredError {
                line: i + 1,
                column: offset + 1,
                kind: ErrorKind::Syntax("text before the first section header".into()),
            });
        };
        out.push(Line {
            section,
            line: i + 1,
            offset,
            text,
        });
    }
    Ok(out)
}

#[derive(Default)]
pub(super) struct Decls {
    /// Names usable as Boolean atoms: Boolean variables and integer bit variables.
    pub(super) bools: HashMap<String, VarKind>,
    /// Integer variables by name.
    pub(super) int_index: HashMap<String, usize>,
    pub(super) ints: Vec<IntVar>,
}

impl Decls {
    pub(super) fn declare(&mut self, l: &Line<'_>, is_input: bool, spec: &mut Spec) -> Result<(), StructuredError> {
        let t = l.text;
        if let Some(p) = t.find(['\'', '@']) {
            let c = t[..p].chars().count();
            return Err(l.err(
                c,
                ErrorKind::Syntax("variable names must not contain `'` or `@`".into()),
            ));
        }
        let (name, range) = match t.split_once(':') {
            Some((n, r)) => (n.trim(), Some(r)),
            None => (t, None),
        };
        if !is_declarable(name) {
            return Err(l.err(
                0,
                ErrorKind::Syntax(format!("invalid variable name `{}`", excerpt(name))),
            ));
        }
        if self.bools.contains_key(name) || self.int_index.contains_key(name) {
            return Err(l.err(
                0,
                ErrorKind::Syntax(format!("variable `{}` declared twice", excerpt(name))),
            ));
        }
        let names = if is_input { &mut spec.inputs } else { &mut spec.outputs };
        let kind = if is_input { VarKind::Input } else { VarKind::Output };
        let Some(range) = range else {
            self.bools.insert(name.to_string(), kind);
            names.push(name.to_string());
            return Ok(());
        };
        let col = t.find(':').map_or(0, |p| t[..p].chars().count() + 1);
        let bad = |msg: &str| l.err(col, ErrorKind::BadRange(msg.into()));
        if range.contains(':') {
            return Err(bad("too many `:`"));
        }
        let Some((lo, hi)) = range.split_once("...") else {
            return Err(bad("expected name:MIN...MAX"));
        };
        if hi.contains("...") {
            return Err(bad("expected name:MIN...MAX"));
        }
        let (Ok(min), Ok(max)) = (lo.trim().parse::<i64>(), hi.trim().parse::<i64>()) else {
            return Err(bad("the bounds must be integers"));
        };
        if min > max {
            return Err(bad("MIN must not exceed MAX"));
        }
        let span = max as i128 - min as i128;
        let mut n = 0u32;
        while (1i128 << n) <= span {
            n += 1;
            if n > MAX_BITS {
                return Err(l.err(col, ErrorKind::ValueOutOfRange(format!("range {min}...{max} too wide"))));
            }
        }
        let bits: Vec<String> = (0..n)
            .map(|i| {
                if i == 0 {
                    format!("{name}@0.{min}.{max}")
                } else {
                    format!("{name}@{i}")
                }
            })
            .collect();
        for b in &bits {
            self.bools.insert(b.clone(), kind);
            names.push(b.clone());
        }
        self.int_index.insert(name.to_string(), self.ints.len());
        self.ints.push(IntVar {
            name: name.to_string(),
            min,
            max,
            bits,
            is_input,
        });
        Ok(())
    }
}

/// `value - MIN < MAX - MIN + 1` on the current and on the next state, when not trivially true,
/// each with the section it belongs to (the init and the transition section of the variable's
/// player).
pub(super) fn range_constraints(v: &IntVar) -> Option<[(Section, Expr); 2]> {
    let size = (v.max as i128 - v.min as i128 + 1) as u128;
    if size == 1u128 << v.bits.len() {
        return None;
    }
    let build = |next: bool| {
        let mut acc = Expr::False;
        for (i, b) in v.bits.iter().enumerate() {
            let bit = Expr::Var { name: b.clone(), next }.not();
            acc = if size & (1 << i) != 0 {
                bit.or(acc)
            } else {
                bit.and(acc)
            };
        }
        acc
    };
    let (init, trans) = if v.is_input {
        (Section::EnvInit, Section::EnvTrans)
    } else {
        (Section::SysInit, Section::SysTrans)
    };
    Some([(init, build(false)), (trans, build(true))])
}

/// Names slugs accepts in a declaration: anything without blanks, `'`, `@` that cannot be
/// mistaken for a slugsin operator or constant. (Keywords such as `X` are allowed, as in slugs,
/// but can then only be used in slugsin lines.)
pub(super) fn is_declarable(s: &str) -> bool {
    !s.is_empty()
        && !s.contains(|c: char| c.is_whitespace() || matches!(c, '\'' | '@' | ':' | '#'))
        && !s.chars().all(|c| c.is_ascii_digit())
        && !matches!(s, "!" | "&" | "|" | "^" | "$" | "?")
        && !s.starts_with('[')
}
