//! Reader and writer for slugs' `.slugsin` format.
//!
//! The format: section headers (`[INPUT]`, `[OUTPUT]`, `[ENV_INIT]`, `[SYS_INIT]`,
//! `[ENV_TRANS]`, `[SYS_TRANS]`, `[ENV_LIVENESS]`, `[SYS_LIVENESS]`) in any order and possibly
//! repeated; `#` comment lines; one variable name per line in the declaration sections; one
//! formula per line elsewhere, in Polish notation over `! & | ^ 1 0`, variables and primed
//! variables, and memory buffers `$ N e0 … e(N-1)` whose elements may recall earlier ones with
//! `? i`. Lines of init and transition sections are conjoined; each liveness line is a goal.

use super::ast::{Expr, Section, Spec};
use std::fmt::Write as _;

/// A parse error, with the 1-based line and column where it was found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {reason}")]
pub struct ParseError {
    /// 1-based line number.
    pub line: usize,
    /// 1-based column (in characters) of the offending token.
    pub column: usize,
    /// What went wrong.
    pub reason: ParseErrorKind,
}

/// Why a `.slugsin` file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseErrorKind {
    /// A `[...]` header that is not one of the eight sections.
    #[error("unknown section {0}")]
    UnknownSection(String),
    /// A line before any section header.
    #[error("line outside of any section")]
    NoSection,
    /// A name that is not a declared variable.
    #[error("the variable {0} has not been declared")]
    UnknownVariable(String),
    /// A variable that the section may not mention (e.g. a primed output in an assumption).
    #[error("the variable {0} is not allowed in {1}")]
    NotAllowedHere(String, Section),
    /// The formula ended before every operator got its operands.
    #[error("premature end of line")]
    PrematureEnd,
    /// Tokens after a complete formula.
    #[error("stray characters: '{0}'")]
    Stray(String),
    /// A bad `$ N` size or `? i` index.
    #[error("bad memory buffer: {0}")]
    BadBuffer(String),
    /// A variable declared twice (counting the automatic primed copies).
    #[error("the variable name {0} is used twice")]
    Duplicate(String),
    /// An invalid variable name in a declaration.
    #[error("invalid variable name {0:?}")]
    BadName(String),
    /// Formulas nested deeper than the parser allows.
    #[error("formula nested too deeply (more than {0} levels)")]
    TooDeep(usize),
}

/// Deepest operator nesting accepted, so hostile input cannot overflow the stack.
pub const MAX_DEPTH: usize = 1_000;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Input,
    Output,
}

struct Token<'a> {
    text: &'a str,
    column: usize,
}

fn tokens(line: &str) -> Vec<Token<'_>> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for (i, c) in line.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push(Token {
                    text: &line[s..i],
                    column: line[..s].chars().count() + 1,
                });
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(Token {
            text: &line[s..],
            column: line[..s].chars().count() + 1,
        });
    }
    out
}

struct FormulaParser<'a, 'b> {
    toks: &'b [Token<'a>],
    pos: usize,
    vars: &'b std::collections::HashMap<String, Kind>,
    section: Section,
    line: usize,
    end_column: usize,
    /// Sizes of the enclosing memory buffers and how many elements each has so far.
    buffers: Vec<(usize, usize)>,
}

impl FormulaParser<'_, '_> {
    fn err(&self, column: usize, reason: ParseErrorKind) -> ParseError {
        ParseError {
            line: self.line,
            column,
            reason,
        }
    }

    fn allowed(&self, kind: Kind, next: bool) -> bool {
        use Section::*;
        match (self.section, kind, next) {
            (EnvInit, Kind::Input, false) => true,
            (EnvInit, _, _) => false,
            (SysInit, _, false) => true,
            (SysInit, _, true) => false,
            (EnvTrans, Kind::Output, true) => false,
            (EnvTrans, _, _) => true,
            // slugs at a188d83 accepts primed outputs in environment goals (LTLMoP's
            // fast/slow specs use them).
            (EnvLiveness | SysTrans | SysLiveness, _, _) => true,
            (Input | Output, _, _) => false,
        }
    }

    fn number(&self, tok: Option<&Token<'_>>, what: &str) -> Result<usize, ParseError> {
        match tok {
            None => Err(self.err(self.end_column, ParseErrorKind::PrematureEnd)),
            Some(t) => t.text.parse::<usize>().map_err(|_| {
                self.err(
                    t.column,
                    ParseErrorKind::BadBuffer(format!("{what} must be a number, found '{}'", t.text)),
                )
            }),
        }
    }

    fn parse(&mut self, depth: usize) -> Result<Expr, ParseError> {
        let Some(tok) = self.toks.get(self.pos) else {
            return Err(self.err(self.end_column, ParseErrorKind::PrematureEnd));
        };
        if depth > MAX_DEPTH {
            return Err(self.err(tok.column, ParseErrorKind::TooDeep(MAX_DEPTH)));
        }
        self.pos += 1;
        let column = tok.column;
        Ok(match tok.text {
            "!" => Expr::Not(Box::new(self.parse(depth + 1)?)),
            "&" => {
                let a = self.parse(depth + 1)?;
                Expr::And(Box::new(a), Box::new(self.parse(depth + 1)?))
            }
            "|" => {
                let a = self.parse(depth + 1)?;
                Expr::Or(Box::new(a), Box::new(self.parse(depth + 1)?))
            }
            "^" => {
                let a = self.parse(depth + 1)?;
                Expr::Xor(Box::new(a), Box::new(self.parse(depth + 1)?))
            }
            "1" => Expr::True,
            "0" => Expr::False,
            "$" => {
                let n = self.number(self.toks.get(self.pos), "buffer size")?;
                self.pos += 1;
                if n == 0 {
                    return Err(self.err(
                        column,
                        ParseErrorKind::BadBuffer("a buffer needs at least one element ($ 0)".into()),
                    ));
                }
                self.buffers.push((n, 0));
                let mut items = Vec::with_capacity(n.min(1024));
                for k in 0..n {
                    items.push(self.parse(depth + 1)?);
                    if let Some(last) = self.buffers.last_mut() {
                        last.1 = k + 1;
                    }
                }
                self.buffers.pop();
                Expr::Memory(items)
            }
            "?" => {
                let idx_tok = self.toks.get(self.pos);
                let i = self.number(idx_tok, "recall index")?;
                self.pos += 1;
                match self.buffers.last() {
                    None => {
                        return Err(self.err(
                            column,
                            ParseErrorKind::BadBuffer("'?' outside of a memory buffer".into()),
                        ));
                    }
                    Some(&(_, done)) if i >= done => {
                        return Err(self.err(
                            column,
                            ParseErrorKind::BadBuffer(format!(
                                "'? {i}' recalls an element that is not computed yet (only {done} so far)"
                            )),
                        ));
                    }
                    Some(_) => Expr::Recall(i),
                }
            }
            name => {
                let (base, next) = match name.strip_suffix('\'') {
                    Some(b) => (b, true),
                    None => (name, false),
                };
                match self.vars.get(base) {
                    None => return Err(self.err(column, ParseErrorKind::UnknownVariable(name.to_string()))),
                    Some(&kind) => {
                        if !self.allowed(kind, next) {
                            return Err(
                                self.err(column, ParseErrorKind::NotAllowedHere(name.to_string(), self.section))
                            );
                        }
                        Expr::Var {
                            name: base.to_string(),
                            next,
                        }
                    }
                }
            }
        })
    }
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && !name.ends_with('\'')
        && !name.chars().any(char::is_whitespace)
        && !matches!(name, "!" | "&" | "|" | "^" | "1" | "0" | "$" | "?")
        && !name.starts_with('[')
        && !name.starts_with('#')
}

/// Parses a `.slugsin` specification.
pub fn parse(text: &str) -> Result<Spec, ParseError> {
    let mut spec = Spec::default();
    let mut vars = std::collections::HashMap::new();
    let mut section: Option<Section> = None;
    let mut declared = Vec::new();
    // As in slugs, a variable must be declared before a formula line uses it.
    for (idx, raw) in text.lines().enumerate() {
        let line_no = idx + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let lead = raw.chars().take_while(|c| c.is_whitespace()).count();
        if line.starts_with('[') {
            section = Some(Section::from_header(line).ok_or_else(|| ParseError {
                line: line_no,
                column: lead + 1,
                reason: ParseErrorKind::UnknownSection(line.to_string()),
            })?);
            continue;
        }
        let Some(sec) = section else {
            return Err(ParseError {
                line: line_no,
                column: lead + 1,
                reason: ParseErrorKind::NoSection,
            });
        };
        match sec {
            Section::Input | Section::Output => {
                let name = line.to_string();
                if !valid_name(&name) {
                    return Err(ParseError {
                        line: line_no,
                        column: lead + 1,
                        reason: ParseErrorKind::BadName(name),
                    });
                }
                if vars.contains_key(&name) {
                    return Err(ParseError {
                        line: line_no,
                        column: lead + 1,
                        reason: ParseErrorKind::Duplicate(name),
                    });
                }
                declared.push(name.clone());
                if sec == Section::Input {
                    vars.insert(name.clone(), Kind::Input);
                    spec.inputs.push(name);
                } else {
                    vars.insert(name.clone(), Kind::Output);
                    spec.outputs.push(name);
                }
            }
            _ => {
                let toks = tokens(raw);
                let end_column = raw.chars().count() + 1;
                let mut p = FormulaParser {
                    toks: &toks,
                    pos: 0,
                    vars: &vars,
                    section: sec,
                    line: line_no,
                    end_column,
                    buffers: Vec::new(),
                };
                let e = p.parse(0)?;
                if let Some(t) = toks.get(p.pos) {
                    return Err(ParseError {
                        line: line_no,
                        column: t.column,
                        reason: ParseErrorKind::Stray(t.text.to_string()),
                    });
                }
                if let Some(v) = spec.section_mut(sec) {
                    v.push(e);
                }
            }
        }
    }
    if !declared.iter().eq(spec.inputs.iter().chain(&spec.outputs)) {
        spec.declared = declared;
    }
    Ok(spec)
}

/// Prints `e` in slugsin's Polish notation.
pub fn write_expr(e: &Expr, out: &mut String) {
    match e {
        Expr::True => out.push('1'),
        Expr::False => out.push('0'),
        Expr::Var { name, next } => {
            out.push_str(name);
            if *next {
                out.push('\'');
            }
        }
        Expr::Not(a) => {
            out.push_str("! ");
            write_expr(a, out);
        }
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
            out.push_str(match e {
                Expr::And(..) => "& ",
                Expr::Or(..) => "| ",
                _ => "^ ",
            });
            write_expr(a, out);
            out.push(' ');
            write_expr(b, out);
        }
        Expr::Memory(items) => {
            let _ = write!(out, "$ {}", items.len());
            for it in items {
                out.push(' ');
                write_expr(it, out);
            }
        }
        Expr::Recall(i) => {
            let _ = write!(out, "? {i}");
        }
    }
}

/// Prints a whole specification as `.slugsin`, sections in the canonical order (variables in
/// declaration order, see [`Spec::declared`]), one formula per line. `parse(&write(s)) ==
/// Ok(s)` for every valid `s`.
pub fn write(spec: &Spec) -> String {
    let mut out = String::new();
    let line = |out: &mut String, text: &str| {
        out.push_str(text);
        out.push('\n');
    };
    if spec.declared.is_empty() {
        for (sec, names) in [(Section::Input, &spec.inputs), (Section::Output, &spec.outputs)] {
            line(&mut out, sec.header());
            names.iter().for_each(|v| line(&mut out, v));
            out.push('\n');
        }
    } else {
        // Declaration order kept: one section per run of inputs or outputs.
        let n_in = spec.inputs.len();
        let mut last = None;
        for k in spec.declaration_order() {
            let (sec, name) = if k < n_in {
                (Section::Input, &spec.inputs[k])
            } else {
                (Section::Output, &spec.outputs[k - n_in])
            };
            if last != Some(sec) {
                if last.is_some() {
                    out.push('\n');
                }
                line(&mut out, sec.header());
                last = Some(sec);
            }
            line(&mut out, name);
        }
        out.push('\n');
    }
    for sec in &Section::ALL[2..] {
        line(&mut out, sec.header());
        for e in spec.section(*sec) {
            write_expr(e, &mut out);
            out.push('\n');
        }
        out.push('\n');
    }
    out
}
