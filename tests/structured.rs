//! Tests of the `.structuredslugs` compiler against slugs' own compiler output (the conformance
//! corpus), semantic checks on random formulas, snapshots, exporter round trips and fuzzing.

use proptest::prelude::*;
use specrepair::spec::structured::{self, ErrorKind};
use specrepair::spec::{Expr, Section, Spec, slugsin};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slugs");

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Minimal slugsin printer (Polish notation), for comparing with the shipped compiler output.
fn polish(e: &Expr, out: &mut Vec<String>) {
    match e {
        Expr::True => out.push("1".into()),
        Expr::False => out.push("0".into()),
        Expr::Var { name, next } => out.push(if *next { format!("{name}'") } else { name.clone() }),
        Expr::Not(a) => {
            out.push("!".into());
            polish(a, out);
        }
        Expr::And(a, b) | Expr::Or(a, b) | Expr::Xor(a, b) => {
            out.push(
                match e {
                    Expr::And(..) => "&",
                    Expr::Or(..) => "|",
                    _ => "^",
                }
                .into(),
            );
            polish(a, out);
            polish(b, out);
        }
        Expr::Memory(v) => {
            out.push("$".into());
            out.push(v.len().to_string());
            for x in v {
                polish(x, out);
            }
        }
        Expr::Recall(i) => {
            out.push("?".into());
            out.push(i.to_string());
        }
    }
}

fn polish_line(e: &Expr) -> String {
    let mut v = Vec::new();
    polish(e, &mut v);
    v.join(" ")
}

fn slugsin_text(spec: &Spec) -> String {
    let mut s = String::new();
    for (h, names) in [("[INPUT]", &spec.inputs), ("[OUTPUT]", &spec.outputs)] {
        s += h;
        s += "\n";
        for n in names {
            s += n;
            s += "\n";
        }
        s += "\n";
    }
    for sec in &Section::ALL[2..] {
        if spec.section(*sec).is_empty() {
            continue;
        }
        s += sec.header();
        s += "\n";
        for e in spec.section(*sec) {
            s += &polish_line(e);
            s += "\n";
        }
        s += "\n";
    }
    s
}

/// The raw lines of each section of a slugsin text (blank lines and `#` comments dropped).
fn raw_sections(text: &str) -> HashMap<Section, Vec<String>> {
    let mut out: HashMap<Section, Vec<String>> = HashMap::new();
    let mut cur = None;
    for l in text.lines() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        if let Some(s) = Section::from_header(l) {
            cur = Some(s);
            out.entry(s).or_default();
            continue;
        }
        out.entry(cur.expect("line before a header"))
            .or_default()
            .push(l.to_string());
    }
    out
}

fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("corpus dir")
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, exts, out);
        } else if exts.iter().any(|e| p.extension().is_some_and(|x| x == *e)) {
            out.push(p);
        }
    }
}

/// Evaluates a slugsin expression; `val` gives each (name, next) its value.
fn eval(e: &Expr, val: &dyn Fn(&str, bool) -> bool, mem: &[bool]) -> bool {
    match e {
        Expr::True => true,
        Expr::False => false,
        Expr::Var { name, next } => val(name, *next),
        Expr::Not(a) => !eval(a, val, mem),
        Expr::And(a, b) => eval(a, val, mem) && eval(b, val, mem),
        Expr::Or(a, b) => eval(a, val, mem) || eval(b, val, mem),
        Expr::Xor(a, b) => eval(a, val, mem) ^ eval(b, val, mem),
        Expr::Memory(v) => {
            let mut m = Vec::new();
            for x in v {
                let b = eval(x, val, &m);
                m.push(b);
            }
            *m.last().expect("nonempty buffer")
        }
        Expr::Recall(i) => mem[*i],
    }
}

// ---------------------------------------------------------------------------------------------
// Conformance with slugs' compiler
// ---------------------------------------------------------------------------------------------

#[test]
fn benchmarks_match_slugs_compiler_output() {
    let mut list = Vec::new();
    files(&Path::new(CORPUS).join("benchmarks"), &["structuredslugs"], &mut list);
    assert!(list.len() >= 40, "corpus missing? found {}", list.len());
    for path in &list {
        let src = std::fs::read_to_string(path).unwrap();
        let shipped = std::fs::read_to_string(path.with_extension("slugsin")).unwrap();
        let spec = structured::parse(&src).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let raw = raw_sections(&shipped);
        let name = path.file_name().unwrap().to_string_lossy();
        assert_eq!(
            raw.get(&Section::Input).cloned().unwrap_or_default(),
            spec.inputs,
            "{name} [INPUT]"
        );
        assert_eq!(
            raw.get(&Section::Output).cloned().unwrap_or_default(),
            spec.outputs,
            "{name} [OUTPUT]"
        );
        for sec in &Section::ALL[2..] {
            let want = raw.get(sec).cloned().unwrap_or_default();
            let got = spec.section(*sec);
            assert_eq!(want.len(), got.len(), "{name} {sec}: line count");
            for (i, (w, g)) in want.iter().zip(got).enumerate() {
                let w: Vec<&str> = w.split_whitespace().collect();
                let g = polish_line(g);
                let g: Vec<&str> = g.split_whitespace().collect();
                assert_eq!(w, g, "{name} {sec} line {}", i + 1);
            }
        }
    }
}

#[test]
fn all_examples_compile() {
    let mut list = Vec::new();
    files(
        &Path::new(CORPUS).join("examples"),
        &["structuredslugs", "structureslugs"],
        &mut list,
    );
    assert!(list.len() >= 10, "found {}", list.len());
    for path in &list {
        let src = std::fs::read_to_string(path).unwrap();
        let c = structured::compile(&src).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            !c.spec.inputs.is_empty() || !c.spec.outputs.is_empty(),
            "{}",
            path.display()
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Snapshots
// ---------------------------------------------------------------------------------------------

fn snap(name: &str, src: &str) {
    let spec = structured::parse(src).unwrap();
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!(name, slugsin_text(&spec));
    });
}

#[test]
fn snapshot_maximally_permissive() {
    let src = std::fs::read_to_string(format!("{CORPUS}/examples/maximallyPermissiveTest.structuredslugs")).unwrap();
    snap("structured_maximallyPermissiveTest", &src);
}

#[test]
fn snapshot_water_reservoir() {
    let src = std::fs::read_to_string(format!("{CORPUS}/examples/water_reservoir.structuredslugs")).unwrap();
    snap("structured_water_reservoir", &src);
}

#[test]
fn snapshot_negative_bounds_and_xor() {
    let src =
        "[INPUT]\nt:-3...2\nb\n\n[OUTPUT]\nu:-1...-1\nv:-2...5\n\n[SYS_TRANS]\nv' = t + 1 ^ b\nnext(v < u) | v >= t\n";
    snap("structured_negative_bounds", src);
}

// ---------------------------------------------------------------------------------------------
// Semantics on random formulas
// ---------------------------------------------------------------------------------------------

/// Integer variables of the semantic test: name, min, max.
const INTS: [(&str, i64, i64); 5] = [("a", 0, 5), ("b", 3, 10), ("c", -4, 3), ("d", 2, 2), ("e", -7, -2)];
const BOOLS: [&str; 2] = ["p", "q"];

#[derive(Clone, Debug)]
enum TN {
    Const(u64),
    Var(usize, bool),
    Add(Box<TN>, Box<TN>),
}

#[derive(Clone, Debug)]
enum TF {
    Const(bool),
    Bool(usize, bool),
    Not(Box<TF>),
    Bin(usize, Box<TF>, Box<TF>),
    Cmp(usize, TN, TN),
    Next(Box<TF>),
}

/// Binary operators by slugs precedence level: `<->` 1, `->` 2, `^` 3, `|` 4, `&` 5.
const BIN: [(&str, u8); 5] = [("<->", 1), ("->", 2), ("^", 3), ("|", 4), ("&", 5)];
const CMP: [&str; 6] = ["=", "!=", "<", "<=", ">", ">="];

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn gen_n(r: &mut Rng, depth: u32, primes: bool) -> TN {
    match r.below(if depth == 0 { 2 } else { 3 }) {
        0 => TN::Const(r.below(12)),
        1 => TN::Var(r.below(INTS.len() as u64) as usize, primes && r.below(2) == 0),
        _ => TN::Add(
            Box::new(gen_n(r, depth - 1, primes)),
            Box::new(gen_n(r, depth - 1, primes)),
        ),
    }
}

fn gen_f(r: &mut Rng, depth: u32, primes: bool) -> TF {
    let k = if depth == 0 { r.below(3) } else { r.below(8) };
    match k {
        0 => TF::Const(r.below(2) == 0),
        1 => TF::Bool(r.below(BOOLS.len() as u64) as usize, primes && r.below(2) == 0),
        2 => TF::Cmp(r.below(6) as usize, gen_n(r, 2, primes), gen_n(r, 2, primes)),
        3 => TF::Not(Box::new(gen_f(r, depth - 1, primes))),
        4 if primes => TF::Next(Box::new(gen_f(r, depth - 1, false))),
        _ => TF::Bin(
            r.below(5) as usize,
            Box::new(gen_f(r, depth - 1, primes)),
            Box::new(gen_f(r, depth - 1, primes)),
        ),
    }
}

fn print_n(n: &TN, atom: bool, r: &mut Rng, out: &mut String) {
    match n {
        TN::Const(c) => out.push_str(&c.to_string()),
        TN::Var(i, p) => {
            out.push_str(INTS[*i].0);
            if *p {
                out.push('\'');
            }
        }
        TN::Add(a, b) => {
            let paren = atom || r.below(4) == 0;
            if paren {
                out.push('(');
            }
            print_n(a, true, r, out);
            out.push_str(" + ");
            print_n(b, false, r, out);
            if paren {
                out.push(')');
            }
        }
    }
}

/// Prints with the fewest parentheses slugs' precedence allows (plus some random extra ones).
fn print_f(f: &TF, min: u8, r: &mut Rng, out: &mut String) {
    let level = match f {
        TF::Bin(op, ..) => BIN[*op].1,
        TF::Not(_) | TF::Next(_) => 6,
        TF::Cmp(..) => 7,
        _ => 8,
    };
    let paren = level < min || r.below(8) == 0;
    if paren {
        out.push('(');
    }
    match f {
        TF::Const(b) => out.push_str(if *b { "TRUE" } else { "FALSE" }),
        TF::Bool(i, p) => {
            out.push_str(BOOLS[*i]);
            if *p {
                out.push('\'');
            }
        }
        TF::Not(a) => {
            out.push('!');
            print_f(a, 6, r, out);
        }
        TF::Next(a) => {
            out.push_str(if r.below(2) == 0 { "next " } else { "X " });
            print_f(a, 6, r, out);
        }
        TF::Bin(op, a, b) => {
            let (s, l) = BIN[*op];
            // All binary operators are left-associative in slugs' grammar.
            print_f(a, l, r, out);
            out.push(' ');
            out.push_str(s);
            out.push(' ');
            print_f(b, l + 1, r, out);
        }
        TF::Cmp(op, a, b) => {
            print_n(a, false, r, out);
            out.push(' ');
            out.push_str(CMP[*op]);
            out.push(' ');
            print_n(b, false, r, out);
        }
    }
    if paren {
        out.push(')');
    }
}

struct State {
    ints: [[i64; 2]; 5],
    bools: [[bool; 2]; 2],
}

fn eval_n(n: &TN, s: &State, next: bool) -> i64 {
    match n {
        TN::Const(c) => *c as i64,
        TN::Var(i, p) => s.ints[*i][(*p || next) as usize],
        TN::Add(a, b) => eval_n(a, s, next) + eval_n(b, s, next),
    }
}

fn eval_f(f: &TF, s: &State, next: bool) -> bool {
    match f {
        TF::Const(b) => *b,
        TF::Bool(i, p) => s.bools[*i][(*p || next) as usize],
        TF::Not(a) => !eval_f(a, s, next),
        TF::Next(a) => eval_f(a, s, true),
        TF::Bin(op, a, b) => {
            let (x, y) = (eval_f(a, s, next), eval_f(b, s, next));
            match op {
                0 => x == y,
                1 => !x || y,
                2 => x ^ y,
                3 => x || y,
                _ => x && y,
            }
        }
        TF::Cmp(op, a, b) => {
            let (x, y) = (eval_n(a, s, next), eval_n(b, s, next));
            match op {
                0 => x == y,
                1 => x != y,
                2 => x < y,
                3 => x <= y,
                4 => x > y,
                _ => x >= y,
            }
        }
    }
}

fn header() -> String {
    let mut s = String::from("[INPUT]\np\n");
    for (n, lo, hi) in &INTS[..3] {
        s += &format!("{n}:{lo}...{hi}\n");
    }
    s += "[OUTPUT]\nq\n";
    for (n, lo, hi) in &INTS[3..] {
        s += &format!("{n}:{lo}...{hi}\n");
    }
    s
}

fn bit_value(name: &str, s: &State, next: bool) -> bool {
    let t = next as usize;
    if let Some(i) = BOOLS.iter().position(|b| *b == name) {
        return s.bools[i][t];
    }
    let (var, rest) = name.split_once('@').expect("bit name");
    let idx: u32 = rest.split('.').next().unwrap().parse().unwrap();
    let i = INTS.iter().position(|v| v.0 == var).unwrap();
    let off = s.ints[i][t] - INTS[i].1;
    (off >> idx) & 1 == 1
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn compiled_formula_agrees_with_integer_semantics(seed in 1u64.., vals in proptest::collection::vec(any::<u64>(), 16)) {
        let mut r = Rng(seed);
        let f = gen_f(&mut r, 4, true);
        let mut text = String::new();
        print_f(&f, 0, &mut r, &mut text);
        let src = format!("{}[SYS_TRANS]\n{text}\n", header());
        let spec = structured::parse(&src).map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?;
        // Range constraints for u:2...2 (none), a (none: 0..5 needs a constraint) come after.
        let compiled = &spec.sys_trans[0];
        for k in 0..8 {
            let v = |j: usize| vals[(k + j) % 16].rotate_left(j as u32 * 7);
            let mut s = State { ints: [[0; 2]; 5], bools: [[false; 2]; 2] };
            for (i, (_, lo, hi)) in INTS.iter().enumerate() {
                for t in 0..2 {
                    s.ints[i][t] = lo + (v(i * 2 + t) % ((hi - lo + 1) as u64)) as i64;
                }
            }
            for i in 0..2 {
                for t in 0..2 {
                    s.bools[i][t] = v(10 + i * 2 + t) & 1 == 1;
                }
            }
            let want = eval_f(&f, &s, false);
            let got = eval(compiled, &|n, nx| bit_value(n, &s, nx), &[]);
            prop_assert_eq!(want, got, "{} with ints {:?} bools {:?}", text, s.ints, s.bools);
        }
    }
}

#[test]
fn range_constraints_are_exact() {
    for (lo, hi) in [
        (0, 0),
        (0, 2),
        (0, 3),
        (3, 107),
        (-3, 2),
        (-5, -5),
        (-9, -1),
        (1, 6),
        (0, 15),
        (0, 16),
    ] {
        let src = format!("[INPUT]\nx:{lo}...{hi}\n[OUTPUT]\ny:{lo}...{hi}\n");
        let c = structured::compile(&src).unwrap();
        let x = &c.integers[0];
        let n = x.bits.len();
        assert_eq!(n, (0..).find(|k| (1i64 << k) > hi - lo).unwrap(), "{lo}...{hi}");
        let exact = 1i64 << n == hi - lo + 1;
        assert_eq!(c.spec.env_init.len(), usize::from(!exact));
        assert_eq!(c.spec.env_trans.len(), usize::from(!exact));
        assert_eq!(c.spec.sys_init.len(), usize::from(!exact));
        assert_eq!(c.spec.sys_trans.len(), usize::from(!exact));
        if exact {
            continue;
        }
        for code in 0..(1i64 << n) {
            let bit = |name: &str| {
                let i = x.bits.iter().position(|b| b == name).expect("x bit");
                (code >> i) & 1 == 1
            };
            let cur = eval(&c.spec.env_init[0], &|nm, nx| !nx && bit(nm), &[]);
            let nxt = eval(&c.spec.env_trans[0], &|nm, nx| nx && bit(nm), &[]);
            let in_range = lo + code <= hi;
            assert_eq!(cur, in_range, "{lo}...{hi} code {code}");
            assert_eq!(nxt, in_range, "{lo}...{hi} code {code}");
            let bits: Vec<bool> = (0..n).map(|i| (code >> i) & 1 == 1).collect();
            assert_eq!(x.decode(&bits), lo + code);
            if in_range {
                assert_eq!(x.encode(lo + code).unwrap(), bits);
            }
        }
        assert_eq!(x.bits[0], format!("x@0.{lo}.{hi}"));
        assert!(x.encode(hi + 1).is_none());
    }
}

#[test]
fn precedence_matches_slugs() {
    let hdr = "[INPUT]\na\nb\nc\n[OUTPUT]\nx:0...3\n[SYS_TRANS]\n";
    let one = |f: &str| structured::parse(&format!("{hdr}{f}\n")).unwrap().sys_trans[0].clone();
    let (a, b, c) = (Expr::var("a"), Expr::var("b"), Expr::var("c"));
    // `->` is left-associative in slugs' grammar.
    assert_eq!(one("a -> b -> c"), a.clone().not().or(b.clone()).not().or(c.clone()));
    // `^` binds looser than `|`.
    assert_eq!(one("a | b ^ c"), a.clone().or(b.clone()).xor(c.clone()));
    // Nested conjunctions are flattened into one left fold.
    assert_eq!(one("a & (b & c)"), a.clone().and(b.clone()).and(c.clone()));
    // `next` applies to one unary formula.
    assert_eq!(one("next a & b"), Expr::next("a").and(b.clone()));
    assert_eq!(one("X(a & b)"), one("a' & b'"));
    assert_eq!(one("() a"), Expr::next("a"));
    // `!` covers a whole comparison.
    assert_eq!(one("!x = 1"), one("!(x = 1)"));
    // Polish lines pass through.
    assert_eq!(one("| ! a b"), a.clone().not().or(b.clone()));
    assert_eq!(one("1"), Expr::True);
    assert_eq!(one("a & 1"), a.clone().and(Expr::True));
    assert_eq!(
        one("a <-> b"),
        a.clone().not().and(b.clone().not()).or(a.clone().and(b.clone()))
    );
}

#[test]
fn errors_carry_positions() {
    let hdr = "[INPUT]\na\n[OUTPUT]\nx:0...3\n[SYS_TRANS]\n";
    let err = |f: &str| structured::parse(&format!("{hdr}{f}\n")).unwrap_err();
    let e = err("a & zz");
    assert_eq!((e.line, e.column), (6, 5));
    assert_eq!(e.kind, ErrorKind::UnknownVariable("zz".into()));
    let e = err("  (a & a");
    assert_eq!((e.line, e.column), (6, 9));
    assert!(matches!(e.kind, ErrorKind::Syntax(_)));
    assert!(matches!(err("x - 1 = 2").kind, ErrorKind::Unsupported(_)));
    assert!(matches!(err("G a").kind, ErrorKind::Unsupported(_)));
    assert!(matches!(err("next(a')").kind, ErrorKind::Syntax(_)));
    assert!(matches!(
        err("x = 99999999999999999999999").kind,
        ErrorKind::ValueOutOfRange(_)
    ));
    for bad in ["y:3...1", "y:1..3", "y:a...b", "y:1:2...3"] {
        let e = structured::parse(&format!("[INPUT]\n{bad}\n")).unwrap_err();
        assert!(matches!(e.kind, ErrorKind::BadRange(_)), "{bad}: {e}");
        assert_eq!(e.line, 2);
    }
    let e = structured::parse("a\n[INPUT]\n").unwrap_err();
    assert_eq!(e.line, 1);
    let e = structured::parse("[INPUTS]\n").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Syntax(_)));
}

// ---------------------------------------------------------------------------------------------
// Exporter round trip
// ---------------------------------------------------------------------------------------------

const RT_IN: [&str; 3] = ["a", "b", "c"];
const RT_OUT: [&str; 2] = ["d", "e"];

/// slugs' section rules, written out independently of the parsers: may a formula in `sec`
/// mention an input (`input`) or output, current or next?
fn section_allows(sec: Section, input: bool, next: bool) -> bool {
    match sec {
        Section::EnvInit => input && !next,
        Section::SysInit => !next,
        Section::EnvTrans => input || !next,
        _ => true,
    }
}

fn gen_expr(r: &mut Rng, sec: Section, depth: u32, mem: usize) -> Expr {
    let k = if depth == 0 { r.below(4) } else { r.below(9) };
    match k {
        0 if mem > 0 => Expr::Recall(r.below(mem as u64) as usize),
        0 | 1 => {
            let names: Vec<&str> = RT_IN.iter().chain(RT_OUT.iter()).copied().collect();
            let mut i = r.below(5) as usize;
            let mut next = r.below(2) == 1;
            if !section_allows(sec, i < RT_IN.len(), next) {
                // Every section allows the current state of an input.
                (i, next) = (i % RT_IN.len(), false);
            }
            if next {
                Expr::next(names[i])
            } else {
                Expr::var(names[i])
            }
        }
        2 => Expr::True,
        3 => Expr::False,
        4 => gen_expr(r, sec, depth - 1, mem).not(),
        5 => gen_expr(r, sec, depth - 1, mem).and(gen_expr(r, sec, depth - 1, mem)),
        6 => gen_expr(r, sec, depth - 1, mem).or(gen_expr(r, sec, depth - 1, mem)),
        7 => gen_expr(r, sec, depth - 1, mem).xor(gen_expr(r, sec, depth - 1, mem)),
        _ => {
            let n = 1 + r.below(3) as usize;
            Expr::Memory((0..n).map(|i| gen_expr(r, sec, depth - 1, i)).collect())
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn write_then_parse_is_equivalent(seed in 1u64..) {
        let mut r = Rng(seed);
        let mut spec = Spec {
            inputs: RT_IN.iter().map(|s| s.to_string()).collect(),
            outputs: RT_OUT.iter().map(|s| s.to_string()).collect(),
            ..Spec::default()
        };
        for sec in &Section::ALL[2..] {
            for _ in 0..r.below(3) {
                let e = gen_expr(&mut r, *sec, 4, 0);
                spec.section_mut(*sec).unwrap().push(e);
            }
        }
        let text = structured::write(&spec);
        let back = structured::parse(&text).map_err(|e| TestCaseError::fail(format!("{text}\n{e}")))?;
        prop_assert_eq!(&back.inputs, &spec.inputs);
        prop_assert_eq!(&back.outputs, &spec.outputs);
        for sec in &Section::ALL[2..] {
            let (x, y) = (spec.section(*sec), back.section(*sec));
            prop_assert_eq!(x.len(), y.len());
            for (e1, e2) in x.iter().zip(y) {
                for m in 0u32..1024 {
                    let val = |n: &str, nx: bool| {
                        let i = RT_IN.iter().chain(RT_OUT.iter()).position(|v| *v == n).unwrap();
                        (m >> (i * 2 + nx as usize)) & 1 == 1
                    };
                    prop_assert_eq!(eval(e1, &val, &[]), eval(e2, &val, &[]), "{}", text);
                }
            }
        }
    }
}

#[test]
fn write_round_trips_a_boolean_example() {
    let src = "[INPUT]\nr\n[OUTPUT]\ng\ns\n[ENV_TRANS]\n!r | !r'\n[SYS_TRANS]\nr -> next(g) ^ s\n[SYS_LIVENESS]\ng\n";
    let spec = structured::parse(src).unwrap();
    let text = structured::write(&spec);
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("structured_write_boolean", text);
    });
    assert_eq!(structured::parse(&text).unwrap(), spec);
}

#[test]
fn snapshot_write_of_compiled_integers() {
    let src = "[INPUT]\nt:-3...2\nb\n[OUTPUT]\nx:0...2\n[SYS_TRANS]\nx' = 2 | b\nx' >= x\nt = 0 + 1\n";
    let spec = structured::parse(src).unwrap();
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!("structured_write_integers", structured::write(&spec));
    });
}

#[test]
fn write_round_trips_the_corpus() {
    let mut list = Vec::new();
    files(Path::new(CORPUS), &["structuredslugs", "structureslugs"], &mut list);
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    for path in &list {
        let src = std::fs::read_to_string(path).unwrap();
        let spec = structured::parse(&src).unwrap();
        let text = structured::write(&spec);
        let back = structured::parse(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()));
        assert_eq!(back.inputs, spec.inputs, "{}", path.display());
        assert_eq!(back.outputs, spec.outputs, "{}", path.display());
        let names: Vec<&String> = spec.inputs.iter().chain(&spec.outputs).collect();
        for sec in &Section::ALL[2..] {
            let (x, y) = (spec.section(*sec), back.section(*sec));
            assert_eq!(x.len(), y.len(), "{} {sec}", path.display());
            for _ in 0..16 {
                let vals: HashMap<(&str, bool), bool> = names
                    .iter()
                    .flat_map(|n| [(n.as_str(), false), (n.as_str(), true)])
                    .map(|k| (k, r.below(2) == 1))
                    .collect();
                let val = |n: &str, nx: bool| vals[&(n, nx)];
                for (i, (e1, e2)) in x.iter().zip(y).enumerate() {
                    assert_eq!(
                        eval(e1, &val, &[]),
                        eval(e2, &val, &[]),
                        "{} {sec} line {i}",
                        path.display()
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Robustness
// ---------------------------------------------------------------------------------------------

fn check_error_position(src: &str) {
    match structured::parse(src) {
        Ok(_) => {}
        Err(e) => {
            let lines: Vec<&str> = src.lines().collect();
            assert!(e.line >= 1 && e.line <= lines.len().max(1), "{e:?} for {src:?}");
            let len = lines.get(e.line - 1).map_or(0, |l| l.chars().count());
            assert!(e.column >= 1 && e.column <= len + 1, "{e:?} for {src:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_formula_lines_never_panic(line in "[abxy'()\\[\\]!~&|^<>=+*\\-/\\\\ 0-9$?#XnextTRUEFALSG@:.]{0,40}") {
        check_error_position(&format!("[INPUT]\na\nx:0...3\n[OUTPUT]\nb\ny:-2...5\n[SYS_TRANS]\n{line}\n"));
    }

    #[test]
    fn arbitrary_files_never_panic(src in "(\\[INPUT\\]|\\[SYS_TRANS\\]|[abx:.0-9\\-'@()!&|^<>= \n#$?]){0,80}") {
        check_error_position(&src);
    }

    #[test]
    fn arbitrary_unicode_never_panics(src in "\\PC{0,60}") {
        check_error_position(&src);
        check_error_position(&format!("[INPUT]\na\n[SYS_INIT]\n{src}"));
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let hdr = "[INPUT]\na\nx:0...3\n[SYS_TRANS]\n";
    let n = 100_000;
    let cases = [
        format!("{}a{}", "(".repeat(n), ")".repeat(n)),
        format!("{}a", "!".repeat(n)),
        format!("{}a", "! ".repeat(n)),
        format!("{}a", "X ".repeat(n)),
        format!("a{}", " -> a".repeat(n)),
        format!("a{}", " <-> a".repeat(n)),
        format!("x{} = 1", " + x".repeat(n)),
        format!("{}a{}", "[".repeat(n), "]".repeat(n)),
        format!("{}a", "! ".repeat(n)),
        format!("{}a a", "& ".repeat(n)),
        format!("a{}", " & a".repeat(n)),
    ];
    for c in &cases {
        let r = structured::parse(&format!("{hdr}{c}\n"));
        assert!(r.is_err(), "{}", &c[..40]);
    }
    // Long flat conjunctions are fine.
    let flat = format!("a{}", " & a".repeat(5_000));
    assert!(structured::parse(&format!("{hdr}{flat}\n")).is_ok());
    // `<->` chains double in size: refused once too large, but short ones are fine.
    assert!(structured::parse(&format!("{hdr}a{}\n", " <-> a".repeat(10))).is_ok());
    assert!(matches!(
        structured::parse(&format!("{hdr}a{}\n", " <-> a".repeat(40)))
            .unwrap_err()
            .kind,
        ErrorKind::TooLarge | ErrorKind::TooDeep(_)
    ));
}

// ---------------------------------------------------------------------------------------------
// What `compile` writes, `synth` reads: structured → slugsin text → slugsin parser
// ---------------------------------------------------------------------------------------------

/// Compiles `src`, prints the result as slugsin and reads it back with the slugsin parser.
fn check_reads_back(src: &str) -> Result<(), String> {
    let spec = structured::parse(src).map_err(|e| format!("compile: {e}"))?;
    let text = slugsin::write(&spec);
    let back = slugsin::parse(&text).map_err(|e| format!("slugsin of the compiled text: {e}"))?;
    if back != spec {
        return Err("the slugsin read back differs from the compiled spec".into());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Random infix formulas over integers and Booleans in the sections that allow every
    /// variable: whatever compiles reads back as the same spec.
    #[test]
    fn compiled_text_reads_back_as_slugsin(seed in 1u64..) {
        let mut r = Rng(seed);
        let mut src = header();
        for sec in ["[SYS_TRANS]", "[ENV_LIVENESS]", "[SYS_LIVENESS]"] {
            src += sec;
            src.push('\n');
            for _ in 0..1 + r.below(3) {
                let f = gen_f(&mut r, 5, true);
                print_f(&f, 0, &mut r, &mut src);
                src.push('\n');
            }
        }
        check_reads_back(&src).map_err(|e| TestCaseError::fail(format!("{e}\n{src}")))?;
    }
}

/// Deep lines: up to the one depth limit everything compiles and reads back; past it `compile`
/// refuses (the case: a 1500-deep slugsin line that compiled but did not read back).
#[test]
fn deep_lines_read_back_or_are_refused() {
    let max = slugsin::MAX_DEPTH;
    let hdr = "[INPUT]\na\nx:0...3\n[OUTPUT]\nb\n";
    let line = |body: String| format!("{hdr}[SYS_TRANS]\n{body}\n");
    let ok = [
        line(format!("{}a", "! ".repeat(1500))),
        line(format!("{}a", "! ".repeat(max))),
        line(format!("{}a{}", "& ".repeat(max), " b".repeat(max))),
        line(format!("{}a", "$ 1 ".repeat(max))),
        line(format!("a{}", " & b".repeat(max))),
        line(format!("a{}", " | b'".repeat(max / 2))),
        line(format!("(a{}) -> b", " ^ b".repeat(max - 2))),
        line(format!("{}a{}", "(".repeat(150), ")".repeat(150))),
        line(format!("x{} = 3", " + x".repeat(150))),
        line(format!("x' > x{}", " + 1".repeat(150))),
        line(format!("{}x = 2", "!".repeat(150))),
    ];
    for src in &ok {
        let shown = &src[hdr.len()..src.len().min(hdr.len() + 60)];
        check_reads_back(src).unwrap_or_else(|e| panic!("{shown}…: {e}"));
    }
    let too_deep = [
        line(format!("{}a", "! ".repeat(max + 1))),
        line(format!("{}a{}", "& ".repeat(max + 1), " b".repeat(max + 1))),
        line(format!("a{}", " & b".repeat(max + 1))),
        line(format!("(a{}) -> b", " ^ b".repeat(max - 1))),
        line(format!("!(a{})", " | b".repeat(max))),
    ];
    for src in &too_deep {
        let shown = &src[hdr.len()..src.len().min(hdr.len() + 60)];
        match structured::parse(src) {
            Err(e) => assert!(matches!(e.kind, ErrorKind::TooDeep(_)), "{shown}…: {e}"),
            Ok(_) => panic!("{shown}… compiled although too deep to read back"),
        }
    }
}

/// Every structured file of the corpus: its compiled slugsin reads back.
#[test]
fn corpus_compiled_text_reads_back() {
    let mut paths = Vec::new();
    files(Path::new(CORPUS), &["structuredslugs", "structureslugs"], &mut paths);
    assert!(paths.len() >= 10, "only {} structured files", paths.len());
    for p in &paths {
        let src = std::fs::read_to_string(p).unwrap();
        check_reads_back(&src).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
}

// ---------------------------------------------------------------------------------------------
// One set of section rules for both formats
// ---------------------------------------------------------------------------------------------

/// Data-driven: (section, variable as written, allowed?). `a` is an input, `b` an output, `x` an
/// integer input, `y` an integer output. Each case is checked in an infix line, in a slugsin
/// line inside structured slugs, and in a slugsin file; all three agree, with one message.
#[test]
fn section_rules_are_the_same_in_both_formats() {
    let cases: &[(&str, &str, bool)] = &[
        ("ENV_INIT", "a", true),
        ("ENV_INIT", "a'", false),
        ("ENV_INIT", "b", false),
        ("ENV_INIT", "b'", false),
        ("SYS_INIT", "a", true),
        ("SYS_INIT", "b", true),
        ("SYS_INIT", "a'", false),
        ("SYS_INIT", "b'", false),
        ("ENV_TRANS", "a'", true),
        ("ENV_TRANS", "b", true),
        ("ENV_TRANS", "b'", false),
        ("SYS_TRANS", "b'", true),
        ("ENV_LIVENESS", "b'", true),
        ("SYS_LIVENESS", "a'", true),
    ];
    let decl = "[INPUT]\na\nx:0...3\n[OUTPUT]\nb\ny:0...3\n";
    let slugsin_decl = "[INPUT]\na\nx@0.0.3\nx@1\n[OUTPUT]\nb\ny@0.0.3\ny@1\n";
    for &(sec, var, ok) in cases {
        let want = format!("the variable {var} is not allowed in [{sec}]");
        let int = match var {
            "a" => "x = 1".to_string(),
            "a'" => "x' = 1".to_string(),
            "b" => "y = 1".to_string(),
            _ => "y' = 1".to_string(),
        };
        let bit = |v: &str| v.replace('a', "x@0.0.3").replace('b', "y@0.0.3");
        let texts = [
            (
                format!("{decl}[{sec}]\n(a | !a) & ({var} | !{var})\n"),
                format!("line 8, column 13: {want}"),
            ),
            (
                format!("{decl}[{sec}]\n| {var} ! {var}\n"),
                format!("line 8, column 3: {want}"),
            ),
            (
                format!("{decl}[{sec}]\nnext({})\n", var.trim_end_matches('\'')),
                String::new(),
            ),
            (format!("{decl}[{sec}]\n{int}\n"), String::new()),
            (
                format!("{slugsin_decl}[{sec}]\n| {} ! {}\n", bit(var), bit(var)),
                String::new(),
            ),
        ];
        for (k, (src, full)) in texts.iter().enumerate() {
            let r = if k == 4 {
                slugsin::parse(src).map(|_| ()).map_err(|e| e.to_string())
            } else {
                structured::parse(src).map(|_| ()).map_err(|e| e.to_string())
            };
            // `next(v)` is `v'`; an integer comparison mentions the integer's bits.
            let expect_ok = match k {
                2 => section_allows_name(sec, var.starts_with('a'), true),
                _ => ok,
            };
            match r {
                Ok(()) => assert!(expect_ok, "{sec} {var} case {k} accepted:\n{src}"),
                Err(e) => {
                    assert!(!expect_ok, "{sec} {var} case {k}: {e}\n{src}");
                    assert!(e.contains("is not allowed in"), "{sec} {var} case {k}: {e}");
                    if !full.is_empty() {
                        assert_eq!(&e, full, "{sec} {var} case {k}");
                    }
                }
            }
        }
    }
}

fn section_allows_name(sec: &str, input: bool, next: bool) -> bool {
    let s = Section::from_header(&format!("[{sec}]")).unwrap();
    section_allows(s, input, next)
}

/// The exporter's text compiles again also for formulas nested deeper than infix allows: those
/// lines are printed in slugsin notation (found by the `structured` fuzz target's check).
#[test]
fn write_of_deep_formulas_compiles_again() {
    let hdr = "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n";
    for body in [
        format!("{}a", "! ".repeat(structured::MAX_NESTING + 1)),
        format!("{}a{}", "& ! ".repeat(300), " b".repeat(300)),
        format!("{}a", "! ".repeat(5_000)),
    ] {
        let spec = structured::parse(&format!("{hdr}{body}\n")).unwrap();
        let text = structured::write(&spec);
        let back = structured::parse(&text).unwrap_or_else(|e| panic!("{}…: {e}", &body[..40]));
        assert_eq!(back, spec);
    }
}
