//! The `.structuredslugs` front end: a compiler from slugs' infix format with bounded integer
//! variables to a Boolean [`Spec`], and an exporter back to readable infix.
//!
//! The compiler reproduces slugs' own `tools/StructuredSlugsParser/compiler.py` line for line:
//! the same operator precedence, the same bit encoding and variable order, the same range
//! constraints, and the same memory-buffer (`$`/`?`) circuits for `+` and the comparisons, so a
//! compiled file gives slugs the same verdict as the Python compiler's output.
//!
//! # Format
//!
//! * Sections `[INPUT]`, `[OUTPUT]`, `[ENV_INIT]`, `[SYS_INIT]`, `[ENV_TRANS]`, `[SYS_TRANS]`,
//!   `[ENV_LIVENESS]`, `[SYS_LIVENESS]`, in any order and possibly repeated. A line starting with
//!   `[` is always a section header. `#` starts a comment (slugs only allows whole-line
//!   comments; a trailing comment is accepted here as an extension).
//! * Declarations: one per line, `name` for a Boolean, `name:MIN...MAX` for a bounded integer.
//! * Formula lines that are already valid slugsin (Polish notation, or any line containing a
//!   `$` token) are taken as slugsin, as slugs' compiler does; every other line is infix.
//! * Infix precedence, loosest first (all binary operators left-associative, as in slugs'
//!   LR grammar): `<->` (also `<-->`), `->` (also `-->`), `^`, `|` (also `||`, `\/`),
//!   `&` (also `&&`, `/\`), the unary operators `!`/`~` and `next`/`X`/`()`, then the
//!   comparisons `=` `!=` `<` `<=` `>` `>=` between integer expressions, then `+`
//!   (right-associative, as in slugs) and `LEASTSIGNIFICANTBITOVERWRITES`. Parentheses `( )` and
//!   `[ ]` group formulas; `( )` also groups integer expressions. `x'` is the next-state copy of
//!   `x`; `next f` primes every variable in `f`. `TRUE`/`FALSE` are the constants; a bare `1`/`0`
//!   in formula position is accepted as an extension. Nested `&`, `|`, `^` are flattened into one
//!   left-folded chain, as slugs does.
//! * Unsupported, as in slugs: subtraction, multiplication, the temporal operators `F` `G` `U` `W`
//!   `<>` `[]`. Xor is supported here although slugs' compiler rejects it.
//!
//! # Integer encoding
//!
//! An integer `x:MIN...MAX` becomes `n` Boolean variables, the least significant first:
//! `x@0.MIN.MAX`, `x@1`, …, `x@(n-1)`, where `n` is the least number with `2^n > MAX - MIN`
//! (zero bits when `MIN = MAX`). The bits hold `x - MIN` (offset encoding). When `2^n` is not
//! `MAX - MIN + 1`, the constraint `x - MIN < MAX - MIN + 1` is appended to `[ENV_INIT]` (unprimed)
//! and `[ENV_TRANS]` (primed) for inputs, or to `[SYS_INIT]`/`[SYS_TRANS]` for outputs, after the
//! section's own lines. In a comparison every occurrence of a variable with `MIN > 0` is replaced by
//! `bits + MIN`, as slugs does. slugs' compiler loops forever on `MIN < 0`; here a variable with a
//! negative `MIN` is used as its bare bits and `-MIN` is added to the *other* side of the
//! comparison instead (the net offset of both sides, so `a + c` never needs a subtraction). For
//! specifications without negative bounds the output is exactly slugs'.

use super::ast::{Expr, Section, Spec};
use std::collections::{HashMap, HashSet};
use thiserror::Error;

/// How deeply formulas may nest (parentheses, unary operators, `->`/`<->` chains, `+` chains)
/// before the parser gives up with [`ErrorKind::TooDeep`].
pub const MAX_DEPTH: usize = 200;

/// The longest `&`, `|` or `^` chain on one line; slugs folds it into a tree this deep.
const MAX_CHAIN: usize = 20_000;

/// How deeply a slugsin (Polish notation) line may nest.
const MAX_POLISH_DEPTH: usize = 2_000;

/// The largest compiled formula (in syntax-tree nodes) one line may produce.
const MAX_NODES: usize = 1_000_000;

/// The widest integer variable, in bits.
const MAX_BITS: u32 = 62;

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
    /// Nesting deeper than [`MAX_DEPTH`].
    #[error("formula nested too deeply (limit {0})")]
    TooDeep(usize),
    /// The compiled formula would be unreasonably large (e.g. long `<->` chains).
    #[error("compiled formula too large")]
    TooLarge,
}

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

/// A compiled specification together with the integer variables it encodes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Compiled {
    /// The Boolean specification, as slugs' compiler would print it.
    pub spec: Spec,
    /// The integer variables, inputs first, each in declaration order.
    pub integers: Vec<IntVar>,
}

/// Compiles a `.structuredslugs` text to a Boolean [`Spec`].
pub fn parse(src: &str) -> Result<Spec, StructuredError> {
    compile(src).map(|c| c.spec)
}

/// Compiles a `.structuredslugs` text, also returning the integer variables' encodings.
pub fn compile(src: &str) -> Result<Compiled, StructuredError> {
    let lines = split_sections(src)?;
    let mut decls = Decls::default();
    let mut spec = Spec::default();
    for is_input in [true, false] {
        let want = if is_input { Section::Input } else { Section::Output };
        for l in lines.iter().filter(|l| l.section == want) {
            decls.declare(l, is_input, &mut spec)?;
        }
    }
    for l in &lines {
        if matches!(l.section, Section::Input | Section::Output) {
            continue;
        }
        let e = compile_line(l, &decls)?;
        spec.section_mut(l.section).expect("formula section").push(e);
    }
    // Range constraints go after each section's own lines, as slugs appends them.
    for v in &decls.ints {
        let Some((init, trans)) = range_constraints(v) else {
            continue;
        };
        let (si, st) = if v.is_input {
            (Section::EnvInit, Section::EnvTrans)
        } else {
            (Section::SysInit, Section::SysTrans)
        };
        spec.section_mut(si).expect("init").push(init);
        spec.section_mut(st).expect("trans").push(trans);
    }
    Ok(Compiled {
        spec,
        integers: decls.ints,
    })
}

// ---------------------------------------------------------------------------------------------
// Sections and declarations
// ---------------------------------------------------------------------------------------------

/// One non-empty, non-comment line with its position.
struct Line<'a> {
    section: Section,
    /// 1-based line number.
    line: usize,
    /// Number of characters before `text` on the line.
    offset: usize,
    text: &'a str,
}

impl Line<'_> {
    fn err(&self, col0: usize, kind: ErrorKind) -> StructuredError {
        StructuredError {
            line: self.line,
            column: self.offset + col0 + 1,
            kind,
        }
    }
}

fn split_sections(src: &str) -> Result<Vec<Line<'_>>, StructuredError> {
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
                kind: ErrorKind::Syntax(format!("unknown section header `{text}`")),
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
struct Decls {
    /// Names usable as Boolean atoms: Boolean variables and integer bit variables.
    bools: HashSet<String>,
    /// Integer variables by name.
    int_index: HashMap<String, usize>,
    ints: Vec<IntVar>,
}

impl Decls {
    fn declare(&mut self, l: &Line<'_>, is_input: bool, spec: &mut Spec) -> Result<(), StructuredError> {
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
            return Err(l.err(0, ErrorKind::Syntax(format!("invalid variable name `{name}`"))));
        }
        if self.bools.contains(name) || self.int_index.contains_key(name) {
            return Err(l.err(0, ErrorKind::Syntax(format!("variable `{name}` declared twice"))));
        }
        let names = if is_input { &mut spec.inputs } else { &mut spec.outputs };
        let Some(range) = range else {
            self.bools.insert(name.to_string());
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
            self.bools.insert(b.clone());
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

/// `value - MIN < MAX - MIN + 1` on the current and on the next state, when not trivially true.
fn range_constraints(v: &IntVar) -> Option<(Expr, Expr)> {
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
    Some((build(false), build(true)))
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || matches!(c, '_' | '.' | '\'' | '@')
}

fn is_ident_char(c: char) -> bool {
    is_ident_start(c) || c.is_ascii_digit()
}

const KEYWORDS: [&str; 9] = [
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

/// Names slugs accepts in a declaration: anything without blanks, `'`, `@` that cannot be
/// mistaken for a slugsin operator or constant. (Keywords such as `X` are allowed, as in slugs,
/// but can then only be used in slugsin lines.)
fn is_declarable(s: &str) -> bool {
    !s.is_empty()
        && !s.contains(|c: char| c.is_whitespace() || matches!(c, '\'' | '@' | ':' | '#'))
        && !s.chars().all(|c| c.is_ascii_digit())
        && !matches!(s, "!" | "&" | "|" | "^" | "$" | "?")
        && !s.starts_with('[')
}

/// Names the infix lexer reads back as one identifier (letters, digits, `_ . ' @`, not starting
/// with a digit, not a keyword).
fn is_identifier(s: &str) -> bool {
    let mut cs = s.chars();
    cs.next().is_some_and(is_ident_start) && cs.all(is_ident_char) && !KEYWORDS.contains(&s)
}

// ---------------------------------------------------------------------------------------------
// Formula lines
// ---------------------------------------------------------------------------------------------

fn compile_line(l: &Line<'_>, decls: &Decls) -> Result<Expr, StructuredError> {
    if is_polish(l.text, decls) {
        return parse_polish(l, decls);
    }
    let toks = lex(l)?;
    let mut p = Parser {
        toks,
        pos: 0,
        depth: 0,
        in_next: false,
        line: l,
        decls,
        end: l.text.chars().count(),
    };
    let f = p.formula()?;
    let mut c = Compiler { decls, nodes: 0 };
    c.formula(&f).map_err(|kind| l.err(0, kind))
}

/// slugs' test for lines that are already slugsin: any `$` token, or a well-formed Polish
/// formula over `| & ^ ! 0 1` and declared Boolean atoms, read right to left on a stack.
fn is_polish(text: &str, decls: &Decls) -> bool {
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
                if decls.bools.contains(base) {
                    stack += 1;
                } else {
                    return false;
                }
            }
        }
    }
    stack == 1
}

/// Reads a slugsin (Polish notation) line, as slugs itself would.
fn parse_polish(l: &Line<'_>, decls: &Decls) -> Result<Expr, StructuredError> {
    let mut toks = Vec::new();
    let mut col = 0;
    let mut cur = String::new();
    let mut start = 0;
    for c in l.text.chars() {
        if c.is_whitespace() {
            if !cur.is_empty() {
                toks.push((std::mem::take(&mut cur), start));
            }
        } else {
            if cur.is_empty() {
                start = col;
            }
            cur.push(c);
        }
        col += 1;
    }
    if !cur.is_empty() {
        toks.push((cur, start));
    }
    let end = col;
    struct Pp<'a, 'b> {
        toks: Vec<(String, usize)>,
        pos: usize,
        l: &'a Line<'b>,
        decls: &'a Decls,
        end: usize,
        /// Number of elements already read in each enclosing memory buffer.
        mem: Vec<usize>,
    }
    impl Pp<'_, '_> {
        fn err(&self, kind: ErrorKind) -> StructuredError {
            let c = self.toks.get(self.pos).map_or(self.end, |t| t.1);
            self.l.err(c, kind)
        }
        fn number(&mut self) -> Result<usize, StructuredError> {
            let n = self.toks.get(self.pos).and_then(|t| t.0.parse::<usize>().ok());
            match n {
                Some(n) => {
                    self.pos += 1;
                    Ok(n)
                }
                None => Err(self.err(ErrorKind::Syntax("expected a number".into()))),
            }
        }
        fn expr(&mut self, depth: usize) -> Result<Expr, StructuredError> {
            if depth > MAX_POLISH_DEPTH {
                return Err(self.err(ErrorKind::TooDeep(MAX_POLISH_DEPTH)));
            }
            let Some((t, _)) = self.toks.get(self.pos) else {
                return Err(self.err(ErrorKind::Syntax("unexpected end of formula".into())));
            };
            let t = t.clone();
            self.pos += 1;
            Ok(match t.as_str() {
                "1" => Expr::True,
                "0" => Expr::False,
                "!" => self.expr(depth + 1)?.not(),
                "&" | "|" | "^" => {
                    let a = self.expr(depth + 1)?;
                    let b = self.expr(depth + 1)?;
                    match t.as_str() {
                        "&" => a.and(b),
                        "|" => a.or(b),
                        _ => a.xor(b),
                    }
                }
                "$" => {
                    let n = self.number()?;
                    if n == 0 {
                        self.pos -= 1;
                        return Err(self.err(ErrorKind::Syntax("empty memory buffer".into())));
                    }
                    self.mem.push(0);
                    let mut elems = Vec::new();
                    for _ in 0..n {
                        elems.push(self.expr(depth + 1)?);
                        *self.mem.last_mut().expect("buffer") += 1;
                    }
                    self.mem.pop();
                    Expr::Memory(elems)
                }
                "?" => {
                    let i = self.number()?;
                    if self.mem.last().is_none_or(|&n| i >= n) {
                        self.pos -= 1;
                        return Err(self.err(ErrorKind::Syntax(format!(
                            "`? {i}` refers to no earlier buffer element"
                        ))));
                    }
                    Expr::Recall(i)
                }
                name => {
                    let (base, next) = match name.strip_suffix('\'') {
                        Some(b) => (b, true),
                        None => (name, false),
                    };
                    if !decls_has(self.decls, base) {
                        self.pos -= 1;
                        return Err(self.err(ErrorKind::UnknownVariable(name.to_string())));
                    }
                    Expr::Var {
                        name: base.to_string(),
                        next,
                    }
                }
            })
        }
    }
    fn decls_has(d: &Decls, n: &str) -> bool {
        d.bools.contains(n)
    }
    let mut p = Pp {
        toks,
        pos: 0,
        l,
        decls,
        end,
        mem: Vec::new(),
    };
    let e = p.expr(0)?;
    if p.pos < p.toks.len() {
        return Err(p.err(ErrorKind::Syntax("extra tokens after the formula".into())));
    }
    Ok(e)
}

// ----- lexer -----

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Num(String),
    Kw(&'static str),
    Punct(char),
}

struct Token {
    tok: Tok,
    /// 0-based character column within the line's text.
    col: usize,
}

fn lex(l: &Line<'_>) -> Result<Vec<Token>, StructuredError> {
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

// ----- infix syntax tree -----

/// A Boolean formula with primes resolved (`next` pushed down to the variables).
#[derive(Clone, Debug)]
enum F {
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
enum Cmp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// An integer expression.
#[derive(Clone, Debug)]
enum N {
    Const(u64),
    /// Integer variable (index into `Decls::ints`), primed?
    Var(usize, bool),
    Add(Box<N>, Box<N>),
    Lsb(Box<N>, Box<N>),
}

/// A parsed operand: a formula, or an integer expression (with its column) awaiting a comparison.
enum V {
    B(F),
    N(N, usize),
}

struct Parser<'a, 'b> {
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    in_next: bool,
    line: &'a Line<'b>,
    decls: &'a Decls,
    end: usize,
}

type PResult<T> = Result<T, StructuredError>;

impl Parser<'_, '_> {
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
        if self.depth > MAX_DEPTH {
            return Err(self.err(ErrorKind::TooDeep(MAX_DEPTH)));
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

    fn formula(&mut self) -> PResult<F> {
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
        let d = self.depth;
        let mut l = self.imp()?;
        while self.at("<->") || self.at("<-->") {
            self.eat_any(&["<-->", "<->"]);
            self.deeper()?;
            let a = self.want_bool(l)?;
            let b = self.imp()?;
            let b = self.want_bool(b)?;
            l = V::B(F::Iff(Box::new(a), Box::new(b)));
        }
        self.depth = d;
        Ok(l)
    }

    fn imp(&mut self) -> PResult<V> {
        let d = self.depth;
        let mut l = self.xor()?;
        while self.eat_any(&["-->", "->"]) {
            self.deeper()?;
            let a = self.want_bool(l)?;
            let b = self.xor()?;
            let b = self.want_bool(b)?;
            l = V::B(F::Imp(Box::new(a), Box::new(b)));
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
                return Err(self.err(ErrorKind::TooDeep(MAX_CHAIN)));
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
                    .map_err(|_| self.err(ErrorKind::ValueOutOfRange(format!("numeral {s} too large"))))?;
                self.pos += 1;
                Ok(V::N(N::Const(v), col))
            }
            Tok::Ident(name) => {
                let (base, primed) = match name.strip_suffix('\'') {
                    Some(b) => (b, true),
                    None => (name.as_str(), false),
                };
                if primed && self.in_next {
                    return Err(self.err(ErrorKind::Syntax(format!("`{name}` is primed inside a next operator"))));
                }
                let next = primed || self.in_next;
                let r = if self.decls.bools.contains(base) {
                    V::B(F::Bool(base.to_string(), next))
                } else if let Some(&i) = self.decls.int_index.get(base) {
                    V::N(N::Var(i, next), col)
                } else {
                    return Err(self.err(ErrorKind::UnknownVariable(name.clone())));
                };
                self.pos += 1;
                Ok(r)
            }
            Tok::Kw(k) => Err(self.err(ErrorKind::Syntax(format!("unexpected keyword `{k}`")))),
            Tok::Punct(c) => Err(self.err(ErrorKind::Syntax(format!("unexpected `{c}`")))),
        }
    }
}

// ----- compilation to slugsin expressions -----

struct Compiler<'a> {
    decls: &'a Decls,
    nodes: usize,
}

fn size(e: &Expr) -> usize {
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

    fn formula(&mut self, f: &F) -> Result<Expr, ErrorKind> {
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

// ---------------------------------------------------------------------------------------------
// Exporter
// ---------------------------------------------------------------------------------------------

/// Prints a [`Spec`] as readable `.structuredslugs`.
///
/// Variables are declared as Booleans, except that a run of bit variables `x@0.MIN.MAX`, `x@1`,
/// …, as [`compile`] produces them, is declared again as the integer `x:MIN...MAX` (and the range
/// constraints `compile` would add for it are left out, since compiling adds them back). Each
/// formula is printed in infix with primes for next-state variables and parentheses only where
/// slugs' precedence needs them, memory buffers expanded inline; a formula that mentions a name
/// the infix lexer cannot read back (e.g. `x@0.-2.5`, or a keyword such as `X`) is printed in
/// slugsin (Polish) notation instead, which the compiler passes through. Compiling the result
/// with [`parse`] gives an equivalent specification (the same formulas up to associativity of
/// `&`, `|`, `^` and the expansion of memory buffers).
pub fn write(spec: &Spec) -> String {
    let mut spec = spec.clone();
    let mut out = String::new();
    let mut ints = Vec::new();
    for is_input in [true, false] {
        let (sec, names) = if is_input {
            (Section::Input, &spec.inputs)
        } else {
            (Section::Output, &spec.outputs)
        };
        out.push_str(sec.header());
        out.push('\n');
        let mut i = 0;
        while i < names.len() {
            if let Some(v) = int_group(&names[i..], is_input) {
                out.push_str(&format!("{}:{}...{}\n", v.name, v.min, v.max));
                i += v.bits.len();
                ints.push(v);
            } else {
                out.push_str(&names[i]);
                out.push('\n');
                i += 1;
            }
        }
        out.push('\n');
    }
    for v in &ints {
        let Some((init, trans)) = range_constraints(v) else {
            continue;
        };
        let (si, st) = if v.is_input {
            (Section::EnvInit, Section::EnvTrans)
        } else {
            (Section::SysInit, Section::SysTrans)
        };
        for (sec, e) in [(si, init), (st, trans)] {
            let lines = spec.section_mut(sec).expect("formula section");
            if let Some(k) = lines.iter().rposition(|x| *x == e) {
                lines.remove(k);
            }
        }
    }
    for sec in &Section::ALL[2..] {
        let lines = spec.section(*sec);
        if lines.is_empty() {
            continue;
        }
        out.push_str(sec.header());
        out.push('\n');
        for e in lines {
            if all_names(e, &|n| is_identifier(n)) && expanded_size(e, &[]) <= MAX_INLINE {
                infix(&expand(e, &[]), 0, &mut out);
            } else {
                polish(e, &mut out);
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out
}

/// Recognises `x@0.MIN.MAX`, `x@1`, … at the start of `names` as an integer variable.
fn int_group(names: &[String], is_input: bool) -> Option<IntVar> {
    let (base, rest) = names.first()?.split_once('@')?;
    let rest = rest.strip_prefix("0.")?;
    // MIN may be negative: split at the '.' that follows MIN's digits.
    let k = rest.char_indices().skip(1).find(|&(_, c)| c == '.')?.0;
    let (min, max) = (rest[..k].parse::<i64>().ok()?, rest[k + 1..].parse::<i64>().ok()?);
    if base.is_empty() || min > max || format!("{base}@0.{min}.{max}") != names[0] {
        return None;
    }
    let span = max as i128 - min as i128;
    let n = (0..=MAX_BITS).find(|&n| (1i128 << n) > span)? as usize;
    let bits: Vec<String> = (0..n)
        .map(|i| {
            if i == 0 {
                names[0].clone()
            } else {
                format!("{base}@{i}")
            }
        })
        .collect();
    if n == 0 || names.len() < n || names[..n] != bits[..] || !is_declarable(base) {
        return None;
    }
    Some(IntVar {
        name: base.to_string(),
        min,
        max,
        bits,
        is_input,
    })
}

/// The largest formula (in nodes) [`write`] prints in infix after expanding memory buffers.
const MAX_INLINE: usize = 2_000;

/// The size `expand(e, ..)` would have, saturating.
fn expanded_size(e: &Expr, env: &[usize]) -> usize {
    match e {
        Expr::Not(a) => expanded_size(a, env).saturating_add(1),
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => expanded_size(a, env)
            .saturating_add(expanded_size(b, env))
            .saturating_add(1),
        Expr::Memory(v) => {
            let mut sizes = Vec::with_capacity(v.len());
            for x in v {
                let n = expanded_size(x, &sizes);
                sizes.push(n);
            }
            sizes.pop().unwrap_or(1)
        }
        Expr::Recall(i) => env.get(*i).copied().unwrap_or(1),
        _ => 1,
    }
}

/// Whether every variable in `e` satisfies `ok`.
fn all_names(e: &Expr, ok: &dyn Fn(&str) -> bool) -> bool {
    match e {
        Expr::Var { name, .. } => ok(name),
        Expr::Not(a) => all_names(a, ok),
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => all_names(a, ok) && all_names(b, ok),
        Expr::Memory(v) => v.iter().all(|x| all_names(x, ok)),
        _ => true,
    }
}

/// One formula in slugsin's Polish notation, after a separating space if needed.
fn polish(e: &Expr, out: &mut String) {
    if !out.is_empty() && !out.ends_with('\n') {
        out.push(' ');
    }
    super::slugsin::write_expr(e, out);
}

/// Replaces every memory buffer by its value, with `? i` substituted.
fn expand(e: &Expr, env: &[Expr]) -> Expr {
    match e {
        Expr::True | Expr::False | Expr::Var { .. } => e.clone(),
        Expr::Not(a) => expand(a, env).not(),
        Expr::And(a, b) => expand(a, env).and(expand(b, env)),
        Expr::Or(a, b) => expand(a, env).or(expand(b, env)),
        Expr::Xor(a, b) => expand(a, env).xor(expand(b, env)),
        Expr::Memory(v) => {
            let mut vals: Vec<Expr> = Vec::with_capacity(v.len());
            for el in v {
                let x = expand(el, &vals);
                vals.push(x);
            }
            vals.pop().unwrap_or(Expr::False)
        }
        Expr::Recall(i) => env.get(*i).cloned().unwrap_or(Expr::False),
    }
}

/// Precedence levels in slugs' grammar: `^` 3, `|` 4, `&` 5, unary 6, atoms 7.
fn prec(e: &Expr) -> u8 {
    match e {
        Expr::Xor(..) => 3,
        Expr::Or(..) => 4,
        Expr::And(..) => 5,
        Expr::Not(_) => 6,
        _ => 7,
    }
}

fn infix(e: &Expr, min: u8, out: &mut String) {
    let p = prec(e);
    if p < min {
        out.push('(');
    }
    match e {
        Expr::True => out.push_str("TRUE"),
        Expr::False => out.push_str("FALSE"),
        Expr::Var { name, next } => {
            out.push_str(name);
            if *next {
                out.push('\'');
            }
        }
        Expr::Not(a) => {
            out.push('!');
            infix(a, 6, out);
        }
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
            infix(a, p, out);
            out.push_str(match e {
                Expr::And(..) => " & ",
                Expr::Or(..) => " | ",
                _ => " ^ ",
            });
            infix(b, p, out);
        }
        // Not reached after `expand`.
        Expr::Memory(_) | Expr::Recall(_) => infix(&expand(e, &[]), min, out),
    }
    if p < min {
        out.push(')');
    }
}
