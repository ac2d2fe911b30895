//! The `.slugsin` reader and writer: error positions and reasons (data-driven), round trips,
//! and robustness on arbitrary input.

use proptest::prelude::*;
use specrepair::spec::slugsin::{self, ParseErrorKind};

const DECL: &str = "[INPUT]\nx\n[OUTPUT]\ny\n";

/// (text after the declarations, line, column, reason text fragment)
fn check_err(body: &str, line: usize, column: usize, reason: &str) {
    let text = format!("{DECL}{body}");
    let e = slugsin::parse(&text).expect_err(body);
    assert_eq!((e.line, e.column), (line, column), "position for {body:?}: {e}");
    assert!(
        e.to_string().contains(reason),
        "{body:?}: {e} should mention {reason:?}"
    );
}

#[test]
fn errors_name_line_column_and_reason() {
    check_err("[SYS_TRANS]\n& x z\n", 6, 5, "the variable z has not been declared");
    check_err("[SYS_TRANS]\n& x\n", 6, 4, "premature end of line");
    check_err("[SYS_TRANS]\nx y\n", 6, 3, "stray characters: 'y'");
    check_err(
        "[ENV_TRANS]\ny'\n",
        6,
        1,
        "the variable y' is not allowed in [ENV_TRANS]",
    );
    check_err("[ENV_INIT]\ny\n", 6, 1, "the variable y is not allowed in [ENV_INIT]");
    check_err("[SYS_INIT]\nx'\n", 6, 1, "not allowed in [SYS_INIT]");
    check_err("[SYS_TRANS]\n$ 0\n", 6, 1, "$ 0");
    check_err("[SYS_TRANS]\n$ 2 ? 1 x\n", 6, 5, "not computed yet");
    check_err("[SYS_TRANS]\n? 0\n", 6, 1, "outside of a memory buffer");
    check_err("[SYS_TRANS]\n$ a x\n", 6, 3, "buffer size must be a number");
    check_err("[BOGUS]\n", 5, 1, "unknown section [BOGUS]");
    check_err("[INPUT]\nx\n", 6, 1, "used twice");
    check_err("[OUTPUT]\nx\n", 6, 1, "used twice");
    let e = slugsin::parse("x\n").unwrap_err();
    assert_eq!(e.reason, ParseErrorKind::NoSection);
}

#[test]
fn accepts_slugs_features() {
    let ok = [
        "[SYS_TRANS]\n$ 2 x ! ? 0\n",
        "[SYS_TRANS]\n$ 1 $ 2 x ? 0\n",
        "[SYS_TRANS]\n^ x' y'\n[SYS_TRANS]\n| x 0\n",
        "# comment\n[ENV_LIVENESS]\nx'\n[SYS_LIVENESS]\n& x' y'\n",
        "   [ENV_TRANS]  \n   ! x'   \n",
    ];
    for body in ok {
        let text = format!("{DECL}{body}");
        let s = slugsin::parse(&text).unwrap_or_else(|e| panic!("{body:?}: {e}"));
        assert_eq!(
            slugsin::parse(&slugsin::write(&s)).unwrap(),
            s,
            "round trip of {body:?}"
        );
    }
}

#[test]
fn declaration_order_is_kept() {
    // (declarations, order slugs lists the variables in, whether `declared` is needed)
    let cases = [
        ("[INPUT]\na\nb\n[OUTPUT]\nc\n", "a b c", false),
        ("[OUTPUT]\nc\n[INPUT]\na\nb\n", "c a b", true),
        ("[INPUT]\na\n[OUTPUT]\nc\n[INPUT]\nb\n", "a c b", true),
        ("[OUTPUT]\nc\nd\n", "c d", false),
    ];
    for (text, order, needed) in cases {
        let s = slugsin::parse(text).unwrap();
        let names: Vec<&str> = s.inputs.iter().chain(&s.outputs).map(String::as_str).collect();
        let listed: Vec<&str> = s.declaration_order().into_iter().map(|k| names[k]).collect();
        assert_eq!(listed.join(" "), order, "{text:?}");
        assert_eq!(!s.declared.is_empty(), needed, "{text:?}");
        let back = slugsin::write(&s);
        assert_eq!(slugsin::parse(&back).unwrap(), s, "round trip of {text:?}:\n{back}");
    }
}

#[test]
fn whole_corpus_round_trips() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slugs");
    let tsv = std::fs::read_to_string(format!("{root}/expected.tsv")).unwrap();
    let mut n = 0;
    for line in tsv.lines().skip(1) {
        let file = line.split('\t').next().unwrap();
        if !(file.ends_with(".slugsin") || file.ends_with(".txt")) || !line.contains("\tstandard\t") {
            continue;
        }
        let s = slugsin::parse(&std::fs::read_to_string(format!("{root}/{file}")).unwrap()).unwrap();
        assert_eq!(slugsin::parse(&slugsin::write(&s)).unwrap(), s, "{file}");
        n += 1;
    }
    assert!(n >= 40, "only {n} slugsin files found");
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("{DECL}[SYS_TRANS]\n{}x\n", "! ".repeat(200_000));
    let e = slugsin::parse(&deep).unwrap_err();
    assert!(matches!(e.reason, ParseErrorKind::TooDeep(_)));
    // Exactly at the limit is fine, one past it is not: for every kind of operator.
    let max = slugsin::MAX_DEPTH;
    for (prefix, suffix) in [("! ", ""), ("& ", " y"), ("$ 1 ", ""), ("^ ", " x'")] {
        let line = |n: usize| format!("{DECL}[SYS_TRANS]\n{}x{}\n", prefix.repeat(n), suffix.repeat(n));
        // The parser keeps its own stack: this runs on a test thread's small stack.
        let s = slugsin::parse(&line(max)).unwrap_or_else(|e| panic!("{prefix:?} × {max}: {e}"));
        assert_eq!(s.sys_trans[0].depth(), max);
        let e = slugsin::parse(&line(max + 1)).unwrap_err();
        assert_eq!(e.reason, ParseErrorKind::TooDeep(max), "{prefix:?}");
        assert_eq!(
            (e.line, e.column),
            (6, 1 + prefix.chars().count() * (max + 1)),
            "{prefix:?}"
        );
    }
}

/// Tokenizing is linear in the line's length: a line of a million tokens (a memory buffer of
/// 999,998 elements) parses in well under a second in release builds. Before, every token's
/// column was counted from the line's start: 0.17 s at 50k tokens, 2.6 s at 200k, about a
/// minute at 1M.
#[test]
fn a_million_tokens_parse_in_linear_time() {
    let n = 999_998;
    let mut line = format!("$ {n}");
    for _ in 0..n - 1 {
        line.push_str(" x");
    }
    line.push_str(" y'");
    let text = format!("{DECL}[SYS_TRANS]\n{line}\n");
    let t = std::time::Instant::now();
    let s = slugsin::parse(&text).unwrap();
    let secs = t.elapsed().as_secs_f64();
    assert!(matches!(&s.sys_trans[0], specrepair::spec::Expr::Memory(v) if v.len() == n));
    assert!(secs < 5.0, "1M tokens took {secs:.2} s");
    // Positions are still exact at the end of such a line.
    let e = slugsin::parse(&format!("{DECL}[SYS_TRANS]\n{line} z\n")).unwrap_err();
    assert_eq!((e.line, e.column), (6, line.chars().count() + 2));
    assert_eq!(e.reason, ParseErrorKind::Stray("z".into()));
}

/// Errors quote at most a short excerpt of the offending token, control characters escaped.
#[test]
fn errors_quote_short_printable_excerpts() {
    let huge = "9".repeat(1_000_000);
    let esc = "\u{1b}]0;pwned\u{7}\u{1b}[2J";
    let cases = [
        format!("[SYS_TRANS]\n$ {huge} x\n"),
        format!("[SYS_TRANS]\nx {huge}\n"),
        format!("[SYS_TRANS]\n{huge}\n"),
        format!("[SYS_TRANS]\n& x {esc}\n"),
        format!("[SYS_TRANS]\n? {esc}\n"),
        format!("[OUTPUT]\n{esc}{huge}'\n"),
        "[OUTPUT]\ny\n".to_string(),
        format!("[SOMETHING{huge}]\n"),
        format!("[{esc}]\n"),
    ];
    for body in &cases {
        let Err(e) = slugsin::parse(&format!("{DECL}{body}")) else {
            panic!("accepted: {}", &body[..60.min(body.len())]);
        };
        let e = e.to_string();
        assert!(e.chars().count() < 160, "{} chars: {}", e.len(), &e[..200.min(e.len())]);
        assert!(!e.chars().any(char::is_control), "{e:?}");
    }
    let e = slugsin::parse(&format!("{DECL}[SYS_TRANS]\nx {}\n", "y".repeat(100))).unwrap_err();
    assert_eq!(e.reason, ParseErrorKind::Stray(format!("{}…", "y".repeat(40))));
}

proptest! {
    /// Any interleaving of input and output declarations survives the writer and the reader,
    /// and `declaration_order` lists the variables as declared.
    #[test]
    fn declaration_orders_round_trip(
        (ni, no) in (0usize..4, 0usize..4),
        picks in proptest::collection::vec(any::<bool>(), 8),
    ) {
        let inputs: Vec<String> = (0..ni).map(|k| format!("x{k}")).collect();
        let outputs: Vec<String> = (0..no).map(|k| format!("y{k}")).collect();
        // A random interleaving that keeps each kind in its own order.
        let (mut i, mut o) = (inputs.iter().peekable(), outputs.iter().peekable());
        let mut declared = Vec::new();
        for pick in picks.iter().chain(std::iter::repeat_n(&true, 8)) {
            match (pick, i.peek().is_some(), o.peek().is_some()) {
                (true, true, _) | (false, true, false) => declared.push(i.next().unwrap().clone()),
                (_, _, true) => declared.push(o.next().unwrap().clone()),
                _ => break,
            }
        }
        let mut text = String::new();
        for v in &declared {
            let sec = if v.starts_with('x') { "[INPUT]" } else { "[OUTPUT]" };
            text.push_str(&format!("{sec}\n{v}\n"));
        }
        let s = slugsin::parse(&text).unwrap();
        prop_assert_eq!(&s.inputs, &inputs);
        prop_assert_eq!(&s.outputs, &outputs);
        let names: Vec<&String> = s.inputs.iter().chain(&s.outputs).collect();
        let listed: Vec<&String> = s.declaration_order().into_iter().map(|k| names[k]).collect();
        prop_assert_eq!(listed, declared.iter().collect::<Vec<_>>());
        prop_assert_eq!(slugsin::parse(&slugsin::write(&s)).unwrap(), s);
    }

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
        let _ = slugsin::parse(&s);
    }

    #[test]
    fn token_salad_errors_point_inside_the_input(toks in proptest::collection::vec(
        prop_oneof![Just("!"), Just("&"), Just("|"), Just("^"), Just("$"), Just("?"), Just("1"), Just("0"),
                    Just("2"), Just("x"), Just("y'"), Just("x'"), Just("z"), Just("\n"), Just("[SYS_TRANS]\n")], 0..40)) {
        let text = format!("{DECL}[SYS_TRANS]\n{}", toks.join(" "));
        if let Err(e) = slugsin::parse(&text) {
            let lines: Vec<&str> = text.lines().collect();
            prop_assert!(e.line >= 1 && e.line <= lines.len());
            prop_assert!(e.column >= 1 && e.column <= lines[e.line - 1].chars().count() + 1);
        }
    }
}
