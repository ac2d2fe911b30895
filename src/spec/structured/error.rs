//! Errors of the structured slugs compiler: a line, a column and a reason.

use crate::spec::{Section, slugsin};
use thiserror::Error;

/// An error in a `.structuredslugs` file, with its 1-based line and column.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("line {line}, column {column}: {kind}")]
pub struct StructuredError {
    /// 1-based line number.
    pub line: usize,
    /// 1-based column (in characters); one past the end of the line for "unexpected end".
    pub column: usize,
    /// What went wrong.
    pub kind: ErrorKind,
}

/// The reason for a [`StructuredError`].
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum ErrorKind {
    /// A name that is not declared (or has the wrong kind, e.g. `x'` on an undeclared `x`).
    #[error("unknown variable `{0}`")]
    UnknownVariable(String),
    /// A malformed integer declaration `name:MIN...MAX`.
    #[error("bad range declaration: {0}")]
    BadRange(String),
    /// A numeral or bound too large to encode.
    #[error("value out of range: {0}")]
    ValueOutOfRange(String),
    /// Anything else the grammar rejects.
    #[error("syntax error: {0}")]
    Syntax(String),
    /// A construct slugs' grammar knows but cannot compile (subtraction, `*`, `F`, `G`, `U`, …).
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// Nesting deeper than [`MAX_NESTING`](super::MAX_NESTING) in infix, or a formula deeper than
    /// [`slugsin::MAX_DEPTH`].
    #[error("formula nested too deeply (limit {0})")]
    TooDeep(usize),
    /// A variable that the section may not mention (slugs' rules, as in
    /// [`slugsin::ParseErrorKind::NotAllowedHere`]).
    #[error("the variable {0} is not allowed in {1}")]
    NotAllowedHere(String, Section),
    /// Any other error in a line in slugsin (Polish) notation.
    #[error(transparent)]
    Polish(slugsin::ParseErrorKind),
    /// The compiled formula would be unreasonably large (e.g. long `<->` chains).
    #[error("compiled formula too large")]
    TooLarge,
}
