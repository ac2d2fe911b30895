//! Lines that are already slugsin (Polish notation), passed through as slugs' compiler does
//! and read by the one slugsin expression parser.

use super::declarations::{Decls, Line};
use super::error::{ErrorKind, StructuredError};
use crate::spec::Expr;
use crate::spec::slugsin::{self, ParseErrorKind};

/// slugs' test for lines that are already slugsin: any `$` token, or a well-formed Polish
/// formula over `| & ^ ! 0 1` and declared Boolean atoms, read right to left on a stack.
pub(super) fn is_polish(text: &str, decls: &Decls) -> bool {
    let toks: Vec<&str> = text.split(' ').filter(|t| !t.is_empty()).collect();
    if toks.contains(&"$") {
        return true;
    }
    let mut stack = 0usize;
    for t in toks.iter().rev() {
        match *t {
            "|" | "&" | "^" => {
                if stack < 2 {
                    return false;
                }
                stack -= 1;
            }
            "!" => {}
            "0" | "1" => stack += 1,
            _ => {
                let base = t.strip_suffix('\'').unwrap_or(t);
                if decls.bools.contains_key(base) {
                    stack += 1;
                } else {
                    return false;
                }
            }
        }
    }
    stack == 1
}

/// Reads a slugsin line with [`slugsin`]'s parser (its section rules and depth limit).
pub(super) fn parse_polish(l: &Line<'_>, decls: &Decls) -> Result<Expr, StructuredError> {
    slugsin::parse_formula(l.text, l.line, l.offset + 1, l.section, &|name| {
        decls.bools.get(name).copied()
    })
    .map_err(|e| StructuredError {
        line: e.line,
        column: e.column,
        kind: match e.reason {
            ParseErrorKind::UnknownVariable(n) => ErrorKind::UnknownVariable(n),
            ParseErrorKind::NotAllowedHere(n, s) => ErrorKind::NotAllowedHere(n, s),
            ParseErrorKind::TooDeep(n) => ErrorKind::TooDeep(n),
            other => ErrorKind::Polish(other),
        },
    })
}
