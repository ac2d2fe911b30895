//! The infix lexer: identifiers, numerals, keywords and punctuation with their columns.

use super::declarations::Line;
use super::error::StructuredError;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok {
    Ident(String),
    Num(String),
    Kw(&'static str),
    Punct(char),
}

pub(super) struct Token {
    pub(super) tok: Tok,
    /// 0-based character column within the line's text.
    pub(super) col: usize,
}

pub(super) fn lex(l: &Line<'_>) -> Result<Vec<Token>, StructuredError> {
    let chars: Vec<char> = l.text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if is_ident_start(c) {
            let s = i;
            while i < chars.len() && is_ident_char(chars[i]) {
                i += 1;
            }
            let w: String = chars[s..i].iter().collect();
            let tok = match KEYWORDS.iter().find(|k| **k == w) {
                Some(k) => Tok::Kw(k),
                None => Tok::Ident(w),
            };
            out.push(Token { tok, col: s });
        } else if c.is_ascii_digit() {
            let s = i;
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Num(chars[s..i].iter().collect()),
                col: s,
            });
        } else {
            out.push(Token {
                tok: Tok::Punct(c),
                col: i,
            });
            i += 1;
        }
    }
    Ok(out)
}

pub(super) fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || matches!(c, '_' | '.' | '\'' | '@')
}

pub(super) fn is_ident_char(c: char) -> bool {
    is_ident_start(c) || c.is_ascii_digit()
}

pub(super) const KEYWORDS: [&str; 9] = [
    "X",
    "F",
    "G",
    "U",
    "W",
    "FALSE",
    "TRUE",
    "next",
    "LEASTSIGNIFICANTBITOVERWRITES",
];

/// Names the infix lexer reads back as one identifier (letters, digits, `_ . ' @`, not starting
/// with a digit, not a keyword).
pub(super) fn is_identifier(s: &str) -> bool {
    let mut cs = s.chars();
    cs.next().is_some_and(is_ident_start) && cs.all(is_ident_char) && !KEYWORDS.contains(&s)
}
