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
//!   `$` token) are taken as slugsin, as slugs' compiler does, and read by [`slugsin`]'s own
//!   expression parser; every other line is infix.
//! * Both kinds of line follow slugs' section rules (those of `.slugsin`): `[ENV_INIT]` mentions
//!   only current inputs, `[SYS_INIT]` no next-state variable, `[ENV_TRANS]` no next output.
//! * No compiled line is deeper than [`slugsin::MAX_DEPTH`], so the slugsin that
//!   `specrepair compile` prints is always read back by `specrepair synth`.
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

mod bitblast;
mod declarations;
mod error;
mod export;
mod infix;
mod lexer;
mod polish;

pub use declarations::IntVar;
pub use error::{ErrorKind, StructuredError};
pub use export::write;

use crate::spec::slugsin;
use crate::spec::{Expr, Section, Spec};
use declarations::{Decls, Line, range_constraints, split_sections};

/// How deeply infix formulas may nest (parentheses, unary operators, `->`/`<->` chains, `+`
/// chains) before the parser gives up with [`ErrorKind::TooDeep`].
pub const MAX_NESTING: usize = 200;

/// The most operands of one `&`, `|` or `^` chain on a line; slugs folds `n` operands into a
/// tree `n - 1` deep, so the longest chain is as deep as a slugsin line may be.
const MAX_CHAIN: usize = slugsin::MAX_DEPTH + 1;

/// The largest compiled formula (in syntax-tree nodes) one line may produce.
const MAX_NODES: usize = 1_000_000;

/// The widest integer variable, in bits.
const MAX_BITS: u32 = 62;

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
        for (sec, e) in range_constraints(v).into_iter().flatten() {
            spec.section_mut(sec).expect("formula section").push(e);
        }
    }
    Ok(Compiled {
        spec,
        integers: decls.ints,
    })
}

/// One formula line: a slugsin line as it is, an infix line parsed and bit-blasted. The result
/// is at most [`slugsin::MAX_DEPTH`] deep, so that the slugsin this compiles to reads back.
fn compile_line(l: &Line<'_>, decls: &Decls) -> Result<Expr, StructuredError> {
    if polish::is_polish(l.text, decls) {
        return polish::parse_polish(l, decls);
    }
    let toks = lexer::lex(l)?;
    let f = infix::Parser::new(toks, l, decls).formula()?;
    let mut c = bitblast::Compiler { decls, nodes: 0 };
    let e = c.formula(&f).map_err(|kind| l.err(0, kind))?;
    if e.depth() > slugsin::MAX_DEPTH {
        return Err(l.err(0, ErrorKind::TooDeep(slugsin::MAX_DEPTH)));
    }
    Ok(e)
}
