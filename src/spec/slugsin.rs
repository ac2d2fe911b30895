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

/// Why a `.slugsin` file could not be read. Names and tokens are quoted as
/// [`excerpt`](super::excerpt)s: at most 40 characters, control characters escaped.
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
    #[error("invalid variable name \"{0}\"")]
    BadName(String),
    /// Formulas nested deeper than the parser allows.
    #[error("formula nested too deeply (more than {0} levels)")]
    TooDeep(usize),
}

/// Deepest operator nesting accepted (the root operator is level 0), in slugsin files and in
/// the slugsin lines of structured slugs alike; structured slugs' compiler refuses to write a
/// deeper line, so whatever it writes this parser reads back. A left-folded chain of `n`
/// conjuncts, as slugs' compiler writes `a & b & …`, is `n - 1` levels deep. The parser keeps
/// its own stack, so the limit protects the solver's recursion over the formula, not the
/// parser.
pub const MAX_DEPTH: usize = 20_000;

/// Whether a variable is an input (environment) or an output (system).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VarKind {
    /// Declared in `[INPUT]`.
    Input,
    /// Declared in `[OUTPUT]`.
    Output,
}

/// slugs' section rules: which variables (inputs or outputs, current or `next`) a formula in
/// `section` may mention. The structured compiler checks its infix formulas with the same
/// rules.
pub(crate) fn allowed(section: Section, kind: VarKind, next: bool) -> bool {
    use Section::*;
    match (section, kind, next) {
        (EnvInit, VarKind::Input, false) => true,
        (EnvInit, _, _) => false,
        (SysInit, _, false) => true,
        (SysInit, _, true) => false,
        (EnvTrans, VarKind::Output, true) => false,
        (EnvTrans, _, _) => true,
        // slugs at a188d83 accepts primed outputs in environment goals (LTLMoP's
        // fast/slow specs use them).
        (EnvLiveness | SysTrans | SysLiveness, _, _) => true,
        (Input | Output, _, _) => false,
    }
}

struct Token<'a> {
    text: &'a str,
    /// 1-based column in characters.
    column: usize,
}

/// The whitespace-separated tokens of a line with their columns, counted as the line is read
/// (one pass over the line, however many tokens it has).
struct Tokens<'a> {
    rest: &'a str,
    /// The column of `rest`'s first character.
    column: usize,
}

impl<'a> Iterator for Tokens<'a> {
    type Item = Token<'a>;

    fn next(&mut self) -> Option<Token<'a>> {
        let mut start = self.rest.len();
        for (i, c) in self.rest.char_indices() {
            if !c.is_whitespace() {
                start = i;
                break;
            }
            self.column += 1;
        }
        let tail = &self.rest[start..];
        if tail.is_empty() {
            self.rest = tail;
            return None;
        }
        let end = tail.find(char::is_whitespace).unwrap_or(tail.len());
        let token = Token {
            text: &tail[..end],
            column: self.column,
        };
        self.column += token.text.chars().count();
        self.rest = &tail[end..];
        Some(token)
    }
}

/// An operator waiting for its operands on the parser's stack.
enum Frame {
    Not,
    /// `&`, `|` or `^`, and its first operand once read.
    Binary(fn(Expr, Expr) -> Expr, Option<Expr>),
    /// `$ N`: the elements read so far.
    Memory(usize, Vec<Expr>),
}

/// Reads one formula in Polish notation: `text` is one line, `line` its number and `column` the
/// column of `text`'s first character; `lookup` says whether a (unprimed) name is a declared
/// input or output. Iterative: nesting costs heap, not stack, up to [`MAX_DEPTH`].
pub(crate) fn parse_formula(
    text: &str,
    line: usize,
    column: usize,
    section: Section,
    lookup: &dyn Fn(&str) -> Option<VarKind>,
) -> Result<Expr, ParseError> {
    let err = |column: usize, reason: ParseErrorKind| ParseError { line, column, reason };
    let end_column = column + text.chars().count();
    let mut toks = Tokens { rest: text, column };
    let mut stack: Vec<Frame> = Vec::new();
    // Positions in `stack` of the memory buffers, innermost last.
    let mut buffers: Vec<usize> = Vec::new();
    let number = |tok: Option<Token<'_>>, what: &str| -> Result<usize, ParseError> {
        match tok {
            None => Err(err(end_column, ParseErrorKind::PrematureEnd)),
            Some(t) => t.text.parse::<usize>().map_err(|_| {
                err(
                    t.column,
                    ParseErrorKind::BadBuffer(format!("{what} must be a number, found '{}'", super::excerpt(t.text))),
                )
            }),
        }
    };
    let value = loop {
        let Some(tok) = toks.next() else {
            return Err(err(end_column, ParseErrorKind::PrematureEnd));
        };
        if stack.len() > MAX_DEPTH {
            return Err(err(tok.column, ParseErrorKind::TooDeep(MAX_DEPTH)));
        }
        let mut value = match tok.text {
            "!" => {
                stack.push(Frame::Not);
                continue;
            }
            "&" | "|" | "^" => {
                let op: fn(Expr, Expr) -> Expr = match tok.text {
                    "&" => Expr::and,
                    "|" => Expr::or,
                    _ => Expr::xor,
                };
                stack.push(Frame::Binary(op, None));
                continue;
            }
            "$" => {
                let n = number(toks.next(), "buffer size")?;
                if n == 0 {
                    return Err(err(
                        tok.column,
                        ParseErrorKind::BadBuffer("a buffer needs at least one element ($ 0)".into()),
                    ));
                }
                buffers.push(stack.len());
                stack.push(Frame::Memory(n, Vec::with_capacity(n.min(1024))));
                continue;
            }
            "?" => {
                let i = number(toks.next(), "recall index")?;
                match buffers.last().and_then(|&k| stack.get(k)) {
                    Some(Frame::Memory(_, done)) if i < done.len() => Expr::Recall(i),
                    Some(Frame::Memory(_, done)) => {
                        return Err(err(
                            tok.column,
                            ParseErrorKind::BadBuffer(format!(
                                "'? {i}' recalls an element that is not computed yet (only {} so far)",
                                done.len()
                            )),
                        ));
                    }
                    _ => {
                        return Err(err(
                            tok.column,
                            ParseErrorKind::BadBuffer("'?' outside of a memory buffer".into()),
                        ));
                    }
                }
            }
            "1" => Expr::True,
            "0" => Expr::False,
            name => {
                let (base, next) = match name.strip_suffix('\'') {
                    Some(b) => (b, true),
                    None => (name, false),
                };
                match lookup(base) {
                    None => {
                        return Err(err(tok.column, ParseErrorKind::UnknownVariable(super::excerpt(name))));
                    }
                    Some(kind) if !allowed(section, kind, next) => {
                        return Err(err(
                            tok.column,
                            ParseErrorKind::NotAllowedHere(super::excerpt(name), section),
                        ));
                    }
                    Some(_) => Expr::Var {
                        name: base.to_string(),
                        next,
                    },
                }
            }
        };
        // A complete operand: hand it to the operators waiting for it.
        let finished = loop {
            match stack.pop() {
                None => break Some(value),
                Some(Frame::Not) => value = value.not(),
                Some(Frame::Binary(op, None)) => {
                    stack.push(Frame::Binary(op, Some(value)));
                    break None;
                }
                Some(Frame::Binary(op, Some(a))) => value = op(a, value),
                Some(Frame::Memory(n, mut items)) => {
                    items.push(value);
                    if items.len() < n {
                        stack.push(Frame::Memory(n, items));
                        break None;
                    }
                    buffers.pop();
                    value = Expr::Memory(items);
                }
            }
        };
        if let Some(value) = finished {
            break value;
        }
    };
    if let Some(t) = toks.next() {
        return Err(err(t.column, ParseErrorKind::Stray(super::excerpt(t.text))));
    }
    Ok(value)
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
        let err = |reason| ParseError {
            line: line_no,
            column: lead + 1,
            reason,
        };
        if line.starts_with('[') {
            section = Some(
                Section::from_header(line).ok_or_else(|| err(ParseErrorKind::UnknownSection(super::excerpt(line))))?,
            );
            continue;
        }
        let Some(sec) = section else {
            return Err(err(ParseErrorKind::NoSection));
        };
        match sec {
            Section::Input | Section::Output => {
                let name = line.to_string();
                if !valid_name(&name) {
                    return Err(err(ParseErrorKind::BadName(super::excerpt(&name))));
                }
                if vars.contains_key(&name) {
                    return Err(err(ParseErrorKind::Duplicate(super::excerpt(&name))));
                }
                declared.push(name.clone());
                if sec == Section::Input {
                    vars.insert(name.clone(), VarKind::Input);
                    spec.inputs.push(name);
                } else {
                    vars.insert(name.clone(), VarKind::Output);
                    spec.outputs.push(name);
                }
            }
            _ => {
                let e = parse_formula(raw, line_no, 1, sec, &|name| vars.get(name).copied())?;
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
