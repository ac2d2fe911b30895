//! The exporter: a [`Spec`] printed back as readable structured slugs.

use super::declarations::{IntVar, is_declarable, range_constraints};
use super::lexer::is_identifier;
use super::{MAX_BITS, MAX_NESTING};
use crate::spec::{Expr, Section, Spec};

/// Prints a [`Spec`] as readable `.structuredslugs`.
///
/// Variables are declared as Booleans, except that a run of bit variables `x@0.MIN.MAX`, `x@1`,
/// …, as [`compile`](super::compile) produces them, is declared again as the integer `x:MIN...MAX` (and the range
/// constraints `compile` would add for it are left out, since compiling adds them back). Each
/// formula is printed in infix with primes for next-state variables and parentheses only where
/// slugs' precedence needs them, memory buffers expanded inline; a formula that mentions a name
/// the infix lexer cannot read back (e.g. `x@0.-2.5`, or a keyword such as `X`), or that nests
/// deeper than [`MAX_NESTING`](super::MAX_NESTING), is printed in slugsin (Polish) notation instead, which the compiler passes through. Compiling the result
/// with [`parse`](super::parse) gives an equivalent specification (the same formulas up to associativity of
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
        for (sec, e) in range_constraints(v).into_iter().flatten() {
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
            let inline = (all_names(e, &|n| is_identifier(n)) && expanded_size(e, &[]) <= MAX_INLINE)
                .then(|| expand(e, &[]))
                // Printed infix nests no deeper than the formula; deeper than the infix parser
                // reads, the line stays in slugsin notation.
                .filter(|x| x.depth() <= MAX_NESTING);
            match inline {
                Some(x) => infix(&x, 0, &mut out),
                None => polish(e, &mut out),
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out
}

/// Recognises `x@0.MIN.MAX`, `x@1`, … at the start of `names` as an integer variable.
pub(super) fn int_group(names: &[String], is_input: bool) -> Option<IntVar> {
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
pub(super) const MAX_INLINE: usize = 2_000;

/// The size `expand(e, ..)` would have, saturating.
pub(super) fn expanded_size(e: &Expr, env: &[usize]) -> usize {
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
pub(super) fn all_names(e: &Expr, ok: &dyn Fn(&str) -> bool) -> bool {
    match e {
        Expr::Var { name, .. } => ok(name),
        Expr::Not(a) => all_names(a, ok),
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => all_names(a, ok) && all_names(b, ok),
        Expr::Memory(v) => v.iter().all(|x| all_names(x, ok)),
        _ => true,
    }
}

/// One formula in slugsin's Polish notation, after a separating space if needed.
pub(super) fn polish(e: &Expr, out: &mut String) {
    if !out.is_empty() && !out.ends_with('\n') {
        out.push(' ');
    }
    super::slugsin::write_expr(e, out);
}

/// Replaces every memory buffer by its value, with `? i` substituted.
pub(super) fn expand(e: &Expr, env: &[Expr]) -> Expr {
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
pub(super) fn prec(e: &Expr) -> u8 {
    match e {
        Expr::Xor(..) => 3,
        Expr::Or(..) => 4,
        Expr::And(..) => 5,
        Expr::Not(_) => 6,
        _ => 7,
    }
}

pub(super) fn infix(e: &Expr, min: u8, out: &mut String) {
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
