//! The command line as slugs' clients call it (TuLiP 1.4.0, LTLMoP), the slugs shim, and the
//! `serve` protocol end to end through the binary.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_specrepair");

fn corpus(f: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slugs")).join(f)
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("specrepair-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn serve(args: &[&str], input: &[u8]) -> String {
    let mut child = Command::new(BIN)
        .arg("serve")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "serve failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Data-driven: (args, expected exit success, expected stderr RESULT line).
#[test]
fn synth_verdict_lines_and_exit_codes() {
    let real = corpus("examples/firefighting.slugsin");
    let unreal = corpus("examples/baby_network.slugsin");
    let structured = corpus("examples/water_reservoir.structuredslugs");
    let cases: Vec<(Vec<String>, bool, &str)> = vec![
        (
            vec!["synth".into(), real.display().to_string()],
            true,
            "RESULT: Specification is realizable.",
        ),
        (
            vec!["synth".into(), unreal.display().to_string()],
            true,
            "RESULT: Specification is unrealizable.",
        ),
        (
            vec!["synth".into(), structured.display().to_string()],
            true,
            "RESULT: Specification is realizable.",
        ),
        (
            vec!["synth".into(), "/nonexistent.slugsin".into()],
            false,
            "error: cannot read",
        ),
        (vec!["synth".into()], false, ""),
    ];
    for (args, ok, line) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run(&args);
        assert_eq!(out.status.success(), ok, "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(line), "{args:?}: stderr {err:?}");
        if ok {
            assert!(out.stdout.is_empty(), "no strategy without --explicitStrategy");
        }
    }
}

#[test]
fn parse_errors_name_the_line() {
    let d = tmp("bad");
    let f = d.join("bad.slugsin");
    std::fs::write(&f, "[INPUT]\nx\n[SYS_TRANS]\n& x\n").unwrap();
    let out = run(&["synth", f.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 4, column 4: premature end of line"));
}

/// The three section-rule cases fuzzing found: `synth X.structuredslugs` accepted them while
/// `compile` + `synth` rejected them. Now both reject them, with the same message.
#[test]
fn section_rules_are_the_same_for_synth_and_compile() {
    let d = tmp("sections");
    let cases = [
        ("[SYS_INIT]\nx' | y\n", "the variable x' is not allowed in [SYS_INIT]"),
        ("[ENV_TRANS]\ny' | x\n", "the variable y' is not allowed in [ENV_TRANS]"),
        ("[ENV_INIT]\ny\n", "the variable y is not allowed in [ENV_INIT]"),
    ];
    for (k, (body, want)) in cases.iter().enumerate() {
        let f = d.join(format!("case{k}.structuredslugs"));
        std::fs::write(&f, format!("[INPUT]\nx\n[OUTPUT]\ny\n{body}")).unwrap();
        let f = f.to_str().unwrap();
        let (synth, compile) = (run(&["synth", f]), run(&["compile", f]));
        let message = |o: &Output| String::from_utf8_lossy(&o.stderr).trim_end().to_string();
        assert!(!synth.status.success() && !compile.status.success(), "{body}");
        assert!(
            message(&synth).ends_with(&format!("line 6, column 1: {want}")),
            "{}",
            message(&synth)
        );
        assert_eq!(message(&synth), message(&compile));
        assert!(compile.stdout.is_empty());
    }
}

/// Hostile input: an error quotes at most a short excerpt of what it read, with control
/// characters escaped, in `synth`, `compile`, `--start` and `--world` errors alike.
#[test]
fn errors_are_short_and_printable() {
    let d = tmp("hostile");
    let huge = "7".repeat(1_000_000);
    let esc = "\u{1b}]0;title\u{7}\u{1b}[2J";
    let files = [
        ("a.slugsin", format!("[INPUT]\nx\n[SYS_TRANS]\n& x {huge}{esc}\n")),
        ("b.slugsin", format!("[INPUT]\nx\n[SYS_TRANS]\n$ {esc}{huge} x\n")),
        ("c.slugsin", format!("[INPUT]\nx\n[{esc}{huge}]\n")),
        (
            "d.structuredslugs",
            format!("[INPUT]\nx\n[SYS_TRANS]\nx & {huge}{esc}a\n"),
        ),
        ("e.structuredslugs", format!("[INPUT]\nx\n[SYS_TRANS]\nx & {esc}\n")),
        ("f.structuredslugs", format!("[INPUT]\nx\n[SYS_TRANS]\nx = {huge}\n")),
    ];
    let mut runs: Vec<(String, Output)> = Vec::new();
    for (name, text) in &files {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        runs.push((format!("synth {name}"), run(&["synth", f.to_str().unwrap()])));
        if name.ends_with("structuredslugs") {
            runs.push((format!("compile {name}"), run(&["compile", f.to_str().unwrap()])));
        }
    }
    let world = d.join("w.toml");
    std::fs::write(&world, format!("region = \"{}\\u001b[31m\"\n", "r".repeat(100_000))).unwrap();
    runs.push((
        "serve --world".into(),
        run(&["serve", "--world", world.to_str().unwrap()]),
    ));
    let bad_start = format!("kib{esc}o");
    runs.push(("serve --start".into(), run(&["serve", "--start", &bad_start])));
    for (what, out) in &runs {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{what}");
        assert!(err.starts_with("error: "), "{what}: {}", &err[..err.len().min(300)]);
        assert!(err.len() < 1_000, "{what}: {} bytes: {}", err.len(), &err[..300]);
        assert!(!err.trim_end().chars().any(char::is_control), "{what}: {err:?}");
    }
}

/// TuLiP 1.4.0: `slugs FILE --explicitStrategy --jsonOutput` (file first), reads `variables`
/// and `nodes` (`state`, `trans`) from stdout JSON.
#[test]
fn tulip_call_pattern() {
    let f = corpus("examples/simple_safety_example.slugsin");
    let out = run(&["synth", f.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("Specification is realizable"));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    let vars = j["variables"].as_array().expect("variables");
    let nodes = j["nodes"].as_object().expect("nodes");
    assert!(!nodes.is_empty());
    for (_, n) in nodes {
        assert_eq!(n["state"].as_array().unwrap().len(), vars.len());
        for t in n["trans"].as_array().unwrap() {
            assert!(nodes.contains_key(&t.as_u64().unwrap().to_string()));
        }
    }
}

/// LTLMoP: `slugs --sysInitRoboticsSemantics IN.slugsin OUT.aut` writes the text strategy.
#[test]
fn ltlmop_call_pattern() {
    let d = tmp("ltlmop");
    let aut = d.join("out.aut");
    let f = corpus("examples/firefighting.slugsin");
    let out = run(&[
        "synth",
        "--sysInitRoboticsSemantics",
        f.to_str().unwrap(),
        aut.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&aut).unwrap();
    assert!(text.starts_with("State 0 with rank 0 -> <"), "{text}");
    assert!(text.contains("\tWith successors : "));
}

/// Counterstrategies, also for specs whose extraction outgrows the node table the verdict fit
/// in (cinderella n5c3_12_by_9 failed with "budget exceeded (Nodes)" before the solver learnt
/// to solve again in a larger table for the extraction).
#[test]
fn counterstrategy_for_unrealizable() {
    for (file, robotics) in [
        ("examples/baby_network.slugsin", false),
        ("benchmarks/cinderella_stepmother_n5c3_12_by_9.slugsin", false),
        ("benchmarks/cinderella_stepmother_n5c3_12_by_9.slugsin", true),
    ] {
        let f = corpus(file);
        let mut args = vec!["synth", "--counterStrategy", f.to_str().unwrap()];
        if robotics {
            args.insert(1, "--sysInitRoboticsSemantics");
        }
        let out = run(&args);
        assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.starts_with("State 0 with rank (0,"), "{file}: {text}");
    }
}

/// Exact outputs worked out by hand from slugs' extraction code: variables are listed, and
/// concrete states picked (false first, variable by variable), in declaration order; a
/// deadlock state is printed right after the first state that leads to it, and is keyed also
/// by the inputs of the state it comes from.
#[test]
fn strategy_outputs_follow_slugs_exactly() {
    let d = tmp("exact");
    let cases: [(&str, &[&str], &str); 4] = [
        (
            "[OUTPUT]\ny\n[INPUT]\nx\n[SYS_TRANS]\n! x'\n",
            &["--counterStrategy"],
            "State 0 with rank (0,0) -> <y:0, x:0>\n\tWith successors : 4\n\
             State 4 with rank (0,0) -> <x:1>\n\tWith no successors.\n\
             State 1 with rank (0,0) -> <y:0, x:1>\n\tWith successors : 5\n\
             State 5 with rank (0,0) -> <x:1>\n\tWith no successors.\n\
             State 2 with rank (0,0) -> <y:1, x:0>\n\tWith successors : 4\n\
             State 3 with rank (0,0) -> <y:1, x:1>\n\tWith successors : 5\n",
        ),
        (
            "[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! x'\n",
            &["--counterStrategy"],
            "State 0 with rank (0,0) -> <x:0, y:0>\n\tWith successors : 4\n\
             State 4 with rank (0,0) -> <x:1>\n\tWith no successors.\n\
             State 1 with rank (0,0) -> <x:0, y:1>\n\tWith successors : 4\n\
             State 2 with rank (0,0) -> <x:1, y:0>\n\tWith successors : 5\n\
             State 5 with rank (0,0) -> <x:1>\n\tWith no successors.\n\
             State 3 with rank (0,0) -> <x:1, y:1>\n\tWith successors : 5\n",
        ),
        (
            "[OUTPUT]\ny\n[INPUT]\nx\n[SYS_TRANS]\n! ^ x' y'\n",
            &["--explicitStrategy"],
            "State 0 with rank 0 -> <y:0, x:0>\n\tWith successors : 0, 3\n\
             State 1 with rank 0 -> <y:0, x:1>\n\tWith successors : 0, 3\n\
             State 2 with rank 0 -> <y:1, x:0>\n\tWith successors : 0, 3\n\
             State 3 with rank 0 -> <y:1, x:1>\n\tWith successors : 0, 3\n",
        ),
        (
            "[OUTPUT]\ny\n[INPUT]\nx\n[SYS_TRANS]\n! ^ x' y'\n",
            &["--explicitStrategy", "--jsonOutput"],
            "{\"version\": 0,\n \"slugs\": \"0.0.1\",\n\n \"variables\": [\"y\", \"x\"],\n\n \"nodes\": {\n\
             \"0\": {\n\t\"rank\": 0,\n\t\"state\": [0, 0],\n\t\"trans\": [0, 3]\n},\n\n\
             \"1\": {\n\t\"rank\": 0,\n\t\"state\": [0, 1],\n\t\"trans\": [0, 3]\n},\n\n\
             \"2\": {\n\t\"rank\": 0,\n\t\"state\": [1, 0],\n\t\"trans\": [0, 3]\n},\n\n\
             \"3\": {\n\t\"rank\": 0,\n\t\"state\": [1, 1],\n\t\"trans\": [0, 3]\n}\n\n}}\n",
        ),
    ];
    for (k, (spec, opts, expected)) in cases.iter().enumerate() {
        let f = d.join(format!("case{k}.slugsin"));
        std::fs::write(&f, spec).unwrap();
        let mut args = vec!["synth"];
        args.extend_from_slice(opts);
        args.push(f.to_str().unwrap());
        let out = run(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(String::from_utf8_lossy(&out.stdout), *expected, "case {k}: {spec}");
    }
}

/// A random 3-CNF over 40 variables (primed and unprimed), as one `[SYS_TRANS]` line whose
/// conjunction is a balanced tree: its last few `&` are single BDD operations of many seconds.
fn hard_line_spec() -> String {
    let mut seed: u64 = 0x5eed;
    let mut next = |m: u64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) % m
    };
    let clauses: Vec<String> = (0..150)
        .map(|_| {
            let lits: Vec<String> = (0..3)
                .map(|_| {
                    let v = format!("v{}{}", next(40), if next(2) == 0 { "'" } else { "" });
                    if next(2) == 0 { format!("! {v}") } else { v }
                })
                .collect();
            format!("| | {} {} {}", lits[0], lits[1], lits[2])
        })
        .collect();
    fn balanced(cs: &[String]) -> String {
        if cs.len() == 1 {
            return cs[0].clone();
        }
        let (a, b) = cs.split_at(cs.len() / 2);
        format!("& {} {}", balanced(a), balanced(b))
    }
    let vars: Vec<String> = (0..40).map(|k| format!("v{k}")).collect();
    format!(
        "[INPUT]\n[OUTPUT]\n{}\n[SYS_TRANS]\n{}\n",
        vars.join("\n"),
        balanced(&clauses)
    )
}

/// `--timeLimit` is a hard limit: the solver checks its deadline between BDD operations, and
/// on this spec single operations run for seconds. With a 1.5 s limit, on the 2-core box: over
/// 100 s when the deadline was checked only between formula lines, 10.4 s with the check
/// between the operations of a line alone; with the command line's watchdog 1.6 s, with the
/// budget message and a non-zero exit.
#[test]
fn time_limit_is_hard() {
    let d = tmp("hard");
    let f = d.join("hard.slugsin");
    std::fs::write(&f, hard_line_spec()).unwrap();
    let t0 = std::time::Instant::now();
    let out = run(&["synth", "--timeLimit", "1.5", f.to_str().unwrap()]);
    let secs = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("budget exceeded (Time)"), "{err}");
    assert!(!err.contains("RESULT"), "{err}");
    assert!(secs < 5.0, "a 1.5 s limit ended after {secs:.1} s");
}

/// Under a memory ulimit the solver's thread pool cannot have oxidd's 1 GiB worker stacks: the
/// solver falls back to smaller stacks instead of panicking ("could not build thread pool").
#[test]
fn solves_under_a_memory_ulimit() {
    let f = corpus("examples/firefighting.slugsin");
    for (args, want) in [
        (
            format!("synth '{}'", f.display()),
            "RESULT: Specification is realizable.",
        ),
        (
            format!("synth --threads 2 '{}'", f.display()),
            "RESULT: Specification is realizable.",
        ),
    ] {
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v 600000 && exec '{BIN}' {args}"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args}: {err}");
        assert!(out.status.success() && err.contains(want), "{args}: {err}");
    }
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v 1500000 && exec '{BIN}' serve"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"go to kibo\n").unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !err.contains("panicked"), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("done"), "{err}");
}

/// A line nested as deep as the parser reads (`slugsin::MAX_DEPTH`), as a left-deep and as a
/// right-deep chain of `&`, solves: no stack overflow, and no walk of the whole chain at every
/// `&` (the "at most one" check once did that, and overflowed at 15,000).
#[test]
fn lines_as_deep_as_the_parser_reads_solve() {
    let d = tmp("deep-lines");
    let n = specrepair::spec::slugsin::MAX_DEPTH - 1;
    let vars: Vec<String> = (0..40).map(|i| format!("v{i}")).collect();
    let head = format!(
        "[INPUT]\n{}\n[OUTPUT]\n{}\n[SYS_TRANS]\n",
        vars[..20].join("\n"),
        vars[20..].join("\n")
    );
    let leaf = |i: usize| vars[i % 40].as_str();
    let left: Vec<&str> = std::iter::repeat_n("&", n - 1).chain((0..n).map(leaf)).collect();
    let right: Vec<&str> = (0..n - 1).flat_map(|i| ["&", leaf(i)]).chain([leaf(n - 1)]).collect();
    for (name, line) in [("left", left), ("right", right)] {
        let f = d.join(format!("{name}.slugsin"));
        std::fs::write(&f, format!("{head}{}\n", line.join(" "))).unwrap();
        let out = run(&["synth", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("RESULT: Specification is unrealizable."), "{name}: {err}");
    }
}

/// `--timeLimit` counts from the start: reading a 16 MB file (a buffer of 8 M elements, about
/// 4 s to read and solve) is inside it, so a 0.3 s limit ends the run within the watchdog's grace.
#[test]
fn time_limit_covers_parsing() {
    let d = tmp("parse-limit");
    let f = d.join("huge.slugsin");
    let n = 8_000_000;
    let mut text = format!("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n$ {n}");
    text.reserve(2 * n + 8);
    for _ in 0..n - 1 {
        text.push_str(" x");
    }
    text.push_str(" y\n");
    std::fs::write(&f, text).unwrap();
    let t0 = std::time::Instant::now();
    let out = run(&["synth", "--timeLimit", "0.3", f.to_str().unwrap()]);
    let secs = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("budget exceeded (Time)"), "{err}");
    assert!(secs < 2.0, "a 0.3 s limit ended after {secs:.1} s");
    // A limit that is no number of seconds is an error, not a panic.
    for bad in ["-1", "NaN", "1e300"] {
        let out = run(&["synth", &format!("--timeLimit={bad}"), f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--timeLimit must be"),
            "{bad}: {err}"
        );
    }
}

/// The shim puts specrepair where TuLiP and LTLMoP look for slugs and its compiler.
#[test]
fn slugs_shim_launchers_work() {
    let d = tmp("shim");
    assert!(run(&["slugs-shim", d.to_str().unwrap()]).status.success());
    let slugs = d.join("bin/slugs");
    let f = corpus("examples/firefighting.slugsin");
    let out = Command::new(&slugs).arg(&f).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("RESULT: Specification is realizable."));
    // TuLiP runs `python <slugs dir>/../tools/StructuredSlugsParser/compiler.py FILE`.
    let compiler: PathBuf = slugs
        .parent()
        .unwrap()
        .join("../tools/StructuredSlugsParser/compiler.py");
    let s = corpus("examples/water_reservoir.structuredslugs");
    let out = Command::new("python3").arg(&compiler).arg(&s).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("[INPUT]") && text.contains("@0."), "{text}");
    // The compiled text is valid slugsin that our synth reads.
    let compiled = d.join("water.slugsin");
    std::fs::write(&compiled, &text).unwrap();
    assert!(Path::new(&compiled).exists());
    let out = Command::new(&slugs).arg(&compiled).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("RESULT: Specification is realizable."));
}

/// Structured slugs text exactly as TuLiP 1.4.0 writes it (`_to_slugs`): `name: MIN...MAX`
/// declarations with a blank after the colon, parenthesised infix formulas, and an empty
/// `[ENV_TRANS]` followed directly by the next header.
const TULIP_TEXT: &str = "[INPUT]
x: 0...3
park

[OUTPUT]
loc: 0...3
home

[ENV_INIT]
(x = 0) & (! park)
[SYS_INIT]
(loc = 0) & (home)
[ENV_TRANS]
[ENV_LIVENESS]
(park)
[SYS_TRANS]
((loc = 0) -> ((loc' = 0) | (loc' = 1))) & ((loc = 1) -> ((loc' = 0) | (loc' = 2))) & ((loc = 2) -> ((loc' = 1) | (loc' = 3))) & ((loc = 3) -> (loc' = 2))
(home <-> (loc = 0)) & ((x = 3) -> X (loc != 3))
[SYS_LIVENESS]
(loc = 3) | (x = 3)
(home)
";

/// TuLiP writes its structured slugs to an extension-less temp file, runs
/// `python <slugs>/../tools/StructuredSlugsParser/compiler.py FILE` and then
/// `slugs --explicitStrategy --jsonOutput` on what the compiler printed: through the shim.
#[test]
fn slugs_shim_serves_tulip() {
    let d = tmp("shim-tulip");
    assert!(run(&["slugs-shim", d.to_str().unwrap()]).status.success());
    let slugs = d.join("bin/slugs");
    let compiler = d.join("bin/../tools/StructuredSlugsParser/compiler.py");
    let spec = d.join("tmpab12cd34");
    std::fs::write(&spec, TULIP_TEXT).unwrap();
    let out = Command::new("python3").arg(&compiler).arg(&spec).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let slugsin = String::from_utf8(out.stdout).unwrap();
    for bit in ["x@0.0.3", "x@1", "loc@0.0.3", "loc@1"] {
        assert!(slugsin.lines().any(|l| l == bit), "{bit} not declared in\n{slugsin}");
    }
    let compiled = d.join("tmpef56gh78");
    std::fs::write(&compiled, &slugsin).unwrap();
    let out = Command::new(&slugs)
        .arg("--explicitStrategy")
        .arg("--jsonOutput")
        .arg(&compiled)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("RESULT: Specification is realizable."), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    let vars: Vec<&str> = j["variables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(vars, ["x@0.0.3", "x@1", "park", "loc@0.0.3", "loc@1", "home"]);
    let nodes = j["nodes"].as_object().unwrap();
    assert!(!nodes.is_empty());
    for n in nodes.values() {
        let state: Vec<u64> = n["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_u64().unwrap())
            .collect();
        // Every state keeps the system's promise `home <-> loc = 0`.
        let loc = state[3] + 2 * state[4];
        assert_eq!(state[5] == 1, loc == 0, "{state:?}");
        for t in n["trans"].as_array().unwrap() {
            assert!(nodes.contains_key(&t.as_u64().unwrap().to_string()));
        }
    }
    // Imported as a module (as a tool that calls `performConversion` would), the launcher
    // does not replace the importing process.
    let out = Command::new("python3")
        .arg("-c")
        .arg("import sys; sys.path.insert(0, sys.argv[1]); import compiler; print('still here')")
        .arg(compiler.parent().unwrap())
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "still here");
}

/// `synth` picks the format from the extension unless `--structured` or `--slugsin` says.
#[test]
fn synth_format_flags_override_the_extension() {
    let d = tmp("formats");
    let structured = std::fs::read_to_string(corpus("examples/water_reservoir.structuredslugs")).unwrap();
    let bare_structured = d.join("reservoir");
    let named_slugsin = d.join("reservoir.slugsin");
    // Compiled slugsin declares `x@0.MIN.MAX` bits, names structured slugs refuses.
    let slugsin_named_structured = d.join("compiled.structuredslugs");
    std::fs::write(&bare_structured, &structured).unwrap();
    std::fs::write(&named_slugsin, &structured).unwrap();
    let slugsin = run(&["compile", bare_structured.to_str().unwrap()]).stdout;
    assert!(String::from_utf8_lossy(&slugsin).contains("@0."));
    std::fs::write(&slugsin_named_structured, &slugsin).unwrap();
    let p = |f: &Path| f.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![p(&bare_structured)], "invalid variable name"),
        (
            vec!["--structured".into(), p(&bare_structured)],
            "RESULT: Specification is realizable.",
        ),
        (
            vec!["--structured".into(), p(&named_slugsin)],
            "RESULT: Specification is realizable.",
        ),
        (vec![p(&named_slugsin)], "invalid variable name"),
        (
            vec!["--slugsin".into(), p(&slugsin_named_structured)],
            "RESULT: Specification is realizable.",
        ),
        (vec![p(&slugsin_named_structured)], "must not contain"),
        (
            vec!["--slugsin".into(), "--structured".into(), p(&named_slugsin)],
            "cannot be used with",
        ),
    ];
    for (args, want) in cases {
        let out = Command::new(BIN).arg("synth").args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(out.status.success(), want.starts_with("RESULT"), "{args:?}: {err}");
    }
    // `compile` reads structured slugs whatever the name.
    let out = run(&["compile", &p(&named_slugsin)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(run(&["compile", &p(&bare_structured)]).stdout).unwrap()
    );
}

#[test]
fn serve_json_protocol() {
    let out = serve(
        &[
            "--world",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specs/worlds/kibo-harmony-columbus.toml"),
            "--start",
            "kibo",
            "--json",
        ],
        b"the kibo capsule is connected to the harmony capsule\ngo to the columbus capsule\nno\nyes\n\xff\xfe\n:quit\n",
    );
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    let kinds: Vec<&str> = lines.iter().map(|l| l["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds[..3], ["ack", "question", "question"]);
    assert!(kinds.contains(&"plan") && kinds.contains(&"done") && kinds.contains(&"error"));
    let ev = lines.iter().find(|l| l["kind"] == "event").unwrap();
    assert_eq!(ev["inputs"], serde_json::json!(["in_kibo"]));
    assert_eq!(ev["outputs"], serde_json::json!(["go_kibo"]));
    assert!(lines.iter().all(|l| l["elapsed_ms"].as_f64().is_some()));
    assert_eq!(lines.last().unwrap()["text"], "bye");
}

#[test]
fn serve_default_world_and_bad_input() {
    let long = "go ".repeat(5000);
    let input = format!("\n{long}\nwhere are you?\n:world\n");
    let out = serve(&[], input.as_bytes());
    let turns = text_turns(&out);
    assert!(turns[0][0].starts_with("error: empty line"), "{out}");
    assert!(turns[1][0].starts_with("error: line too long"), "{out}");
    assert_eq!(turns[2], ["robot: i am in the kibo capsule"]);
    assert!(
        out.contains("regions: kibo, harmony, columbus, destiny, unity, tranquility, cupola"),
        "{out}"
    );
}

fn world_file(name: &str) -> String {
    format!("{}/specs/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// The text output split at the end-of-turn lines (`.`); the output must end with one.
fn text_turns(out: &str) -> Vec<Vec<&str>> {
    assert!(out.ends_with(".\n"), "no end of turn at the end: {out:?}");
    let mut turns = vec![Vec::new()];
    for l in out.lines() {
        if l == "." {
            turns.push(Vec::new());
        } else {
            turns.last_mut().unwrap().push(l);
        }
    }
    turns.pop();
    turns
}

/// The JSON output grouped into turns: every line has `turn`, the turns are 1, 2, … in order,
/// and in each exactly the last line has `"end_of_turn": true`.
fn json_turns(out: &str) -> Vec<Vec<serde_json::Value>> {
    let mut turns: Vec<Vec<serde_json::Value>> = Vec::new();
    let mut open = false;
    for l in out.lines() {
        let v: serde_json::Value = serde_json::from_str(l).expect("JSON line");
        if !open {
            turns.push(Vec::new());
        }
        assert_eq!(v["turn"].as_u64(), Some(turns.len() as u64), "{out}");
        open = !v["end_of_turn"].as_bool().expect("end_of_turn is a Boolean");
        turns.last_mut().unwrap().push(v);
    }
    assert!(!open, "the last turn did not end: {out}");
    turns
}

fn kinds(turn: &[serde_json::Value]) -> Vec<&str> {
    turn.iter().map(|v| v["kind"].as_str().unwrap()).collect()
}

/// Data-driven: (args, input, the kinds of each turn's replies). Every input line is a turn,
/// comment and blank lines too; the end of turn is on the last reply (in the seven-module
/// world "go to the columbus module" is an info line and then the question).
#[test]
fn serve_turns_end_in_json_and_text() {
    let paper = world_file("kibo-harmony-columbus");
    type Case<'a> = (Vec<&'a str>, &'a [u8], Vec<Vec<&'a str>>);
    let cases: Vec<Case> = vec![
        (
            vec![],
            b"# a comment\n\ngo to the columbus module\nwhere are you?\n".as_slice(),
            vec![vec!["end"], vec!["error"], vec!["info", "question"], vec!["answer"]],
        ),
        (
            vec!["--world", &paper, "--start", "kibo"],
            b"the kibo capsule is connected to the harmony capsule\ngo to the columbus capsule\nno\nyes\n\xff\n:quit\n".as_slice(),
            vec![
                vec!["ack"],
                vec!["question"],
                vec!["question"],
                vec!["plan", "event", "event", "event", "event", "event", "done"],
                vec!["error"],
                vec!["info"],
            ],
        ),
        // A declarative while a question is pending: the ack, then the command goes on.
        (
            vec![],
            b"go to the destiny module\nthe harmony module is connected to the kibo module\n".as_slice(),
            vec![vec!["info", "question"], vec!["ack", "question"]],
        ),
        // Refusal and failure: no hatch joins kibo and columbus, whatever the person claims;
        // the robot learns that, says so, and asks about another way in the same turn.
        (
            vec!["--world", &paper, "--start", "kibo", "--sim", "builtin"],
            b"the kibo capsule is connected to the columbus capsule\navoid the harmony capsule\ngo to the harmony capsule\ngo to the columbus capsule\n".as_slice(),
            vec![
                vec!["ack"],
                vec!["ack"],
                vec!["refusal"],
                vec!["plan", "event", "event", "failure", "info", "question"],
            ],
        ),
    ];
    for (args, input, expected) in cases {
        let mut json_args = args.clone();
        json_args.push("--json");
        let json = serve(&json_args, input);
        let turns = json_turns(&json);
        assert_eq!(turns.iter().map(|t| kinds(t)).collect::<Vec<_>>(), expected, "{json}");
        let text = serve(&args, input);
        let text_turns = text_turns(&text);
        assert_eq!(text_turns.len(), expected.len(), "{text}");
        for (t, kinds) in text_turns.iter().zip(&expected) {
            // An `end` reply is the marker alone; every other reply is one line here.
            let n = kinds.iter().filter(|k| **k != "end").count();
            assert_eq!(t.len(), n, "{text}");
            for (line, kind) in t.iter().zip(kinds) {
                let prefix = match *kind {
                    "error" => "error: ",
                    "event" => "event: ",
                    "failure" => "failure: ",
                    _ => "robot: ",
                };
                assert!(line.starts_with(prefix), "{kind}: {line}");
            }
        }
    }
}

/// "stop" is read while a command runs: in the built-in simulator the robot comes to rest
/// where it is (here still in kibo: the stop arrives with the command), the command's turn
/// ends with where it is, the stop's own turn confirms it, and the next command flies from
/// there. Between commands, "stop" says the robot is not moving.
#[test]
fn stop_brings_the_flying_robot_to_rest() {
    let paper = world_file("kibo-harmony-columbus");
    let facts = "the kibo capsule is connected to the harmony capsule\nthe harmony capsule is connected to the columbus capsule\n";
    let input = format!("{facts}go to the columbus capsule\nstop\nwhere are you?\nstop\ngo to the harmony capsule\n");
    let out = serve(
        &["--world", &paper, "--start", "kibo", "--sim", "builtin", "--json"],
        input.as_bytes(),
    );
    let turns = json_turns(&out);
    let texts = |t: &[serde_json::Value]| -> Vec<String> {
        t.iter()
            .map(|v| format!("{}: {}", v["kind"].as_str().unwrap(), v["text"].as_str().unwrap()))
            .collect()
    };
    assert_eq!(
        texts(&turns[2]),
        [
            "plan: i can do that: the kibo capsule, then the harmony capsule, then the columbus capsule",
            "event: in_kibo go_kibo",
            "event: in_kibo go_harmony",
            "info: stopped: i am in the kibo capsule",
        ],
        "{out}"
    );
    assert_eq!(texts(&turns[3]), ["info: stopped: i am in the kibo capsule"], "{out}");
    assert_eq!(texts(&turns[4]), ["answer: i am in the kibo capsule"], "{out}");
    // A stop after a line that moved nothing.
    assert_eq!(
        texts(&turns[5]),
        ["info: i am not moving: i am in the kibo capsule"],
        "{out}"
    );
    assert_eq!(
        turns[6].last().unwrap()["text"],
        "done: i am in the harmony capsule",
        "{out}"
    );
    // A patrol on the world model goes on between turns until "stop", whether the stop is read
    // while the patrol's turn runs or after it.
    let out = serve(
        &["--world", &paper, "--start", "kibo", "--json"],
        b"the kibo capsule is connected to the harmony capsule
          patrol the kibo capsule and the harmony capsule
stop
stop
",
    );
    let turns = json_turns(&out);
    assert_eq!(
        texts(&turns[1]).last().unwrap(),
        "info: i keep patrolling until you say stop or give me a new command: i am in the harmony capsule",
        "{out}"
    );
    assert_eq!(
        texts(&turns[2]),
        ["info: stopped: i am in the harmony capsule"],
        "{out}"
    );
    assert_eq!(
        texts(&turns[3]),
        ["info: i am not moving: i am in the harmony capsule"],
        "{out}"
    );
    // Nothing flying: "stop" on its own line, after the turn before it has ended.
    let out = serve(&["--json"], b"halt!\n");
    assert_eq!(
        texts(&json_turns(&out)[0]),
        ["info: i am not moving: i am in the kibo capsule"]
    );
}

/// Data-driven: `--start` takes any name the grammar knows for a region, the world file's id
/// too; a name of no region of the world is an error that lists the known names.
#[test]
fn serve_start_takes_region_names() {
    let paper = world_file("kibo-harmony-columbus");
    let bays = world_file("iss-bays");
    let ok: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--start", "jem"], "i am in the kibo capsule"),
        (vec!["--start", "node 2"], "i am in the harmony capsule"),
        (vec!["--start", "the lab"], "i am in the destiny capsule"),
        (vec!["--start", "the Kibo capsule"], "i am in the kibo capsule"),
        (vec!["--start", "cupola"], "i am in the cupola"),
        (
            vec!["--world", &paper, "--start", "node two"],
            "i am in the harmony capsule",
        ),
    ];
    for (mut args, answer) in ok {
        args.push("--json");
        let out = serve(&args, b"where are you?\n");
        let turns = json_turns(&out);
        assert_eq!(turns[0][0]["text"], answer, "{args:?}");
    }
    // The world file's ids: every region of the bays world by its id.
    let text = std::fs::read_to_string(&bays).unwrap();
    let world = specrepair::world::World::from_toml(&text).unwrap();
    for r in world.regions().iter().step_by(7) {
        let out = serve(&["--world", &bays, "--start", &r.id, "--json"], b":world\n");
        let turns = json_turns(&out);
        let info = turns[0][0]["text"].as_str().unwrap();
        assert!(info.contains(&format!("robot in the {}", r.name)), "{}: {info}", r.id);
    }
    let bad: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--start", "the bridge"], "no region \"the bridge\" in this world"),
        (vec!["--start", "the laptop"], "a region, not an object"),
        (vec!["--start", "kibo and harmony"], "one region"),
        (
            vec!["--world", &paper, "--start", "the lab"],
            "not a region or object this world knows",
        ),
    ];
    for (mut args, reason) in bad {
        args.insert(0, "serve");
        let out = run(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: start region: no region"), "{err}");
        assert!(err.contains(reason), "{args:?}: {err}");
        assert!(err.contains("known names: kibo (kibo, jem, "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// PROTOCOL.md's E2 transcripts are what the binary prints (JSON up to `elapsed_ms`).
#[test]
fn protocol_md_transcripts_are_current() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/PROTOCOL.md")).unwrap();
    let block = |fence: &str, k: usize| -> String {
        let start = doc.match_indices(fence).nth(k).expect("a fenced block").0 + fence.len();
        doc[start..start + doc[start..].find("```").unwrap()].to_string()
    };
    let input = block("```text\n", 0);
    let paper = world_file("kibo-harmony-columbus");
    let args = ["--world", paper.as_str(), "--start", "kibo"];
    assert_eq!(serve(&args, input.as_bytes()), block("```text\n", 1));
    let strip = |out: &str| -> Vec<serde_json::Value> {
        out.lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                v.as_object_mut().unwrap().remove("elapsed_ms").expect("elapsed_ms");
                v
            })
            .collect()
    };
    let json = serve(&[&args[..], &["--json"]].concat(), input.as_bytes());
    assert_eq!(strip(&json), strip(&block("```json\n", 0)));
}

/// `serve --sim builtin --trajectory FILE --plot FILE.svg`: the CSV is streamed (one row per
/// tick, ending at rest at the goal) and the SVG drawn; a trajectory file that cannot be
/// written is an error at start.
#[test]
fn serve_sim_writes_trajectory_and_plot_and_refuses_unwritable_files() {
    let d = tmp("trajectory");
    let (csv, svg) = (d.join("e2.csv"), d.join("e2.svg"));
    let paper = world_file("kibo-harmony-columbus");
    let e2 =
        b"the kibo capsule is connected to the harmony capsule\ngo to the columbus capsule\nno\nyes\nwhere are you?\n";
    let out = serve(
        &[
            "--world",
            &paper,
            "--sim",
            "builtin",
            "--trajectory",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        e2,
    );
    assert!(out.contains("robot: done: i am in the columbus capsule"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    assert_eq!(last.last(), Some(&"columbus"));
    let speed: f64 = last[8..11]
        .iter()
        .map(|v| v.parse::<f64>().unwrap().powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(speed < 0.02, "still moving at {speed} m/s");
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(
        picture.starts_with("<svg") && picture.contains(">in_columbus "),
        "{picture}"
    );
    // Unwritable trajectories (a full device, a missing directory) are refused at start,
    // naming the file (a write error during a flight is a `failure`: tests/sim_routes.rs).
    for bad in ["/dev/full", "/nonexistent-dir/e2.csv"] {
        let o = run(&["serve", "--world", &paper, "--sim", "builtin", "--trajectory", bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(&format!("--trajectory {bad}: ")),
            "{bad}: {err}"
        );
    }
    // --plot without a simulator is refused.
    let o = run(&["serve", "--plot", svg.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--plot"));
}

/// A patrol in the simulator flies lap after lap, each lap reported, until another line comes:
/// here "where are you?" after the second lap. The patrol's turn then ends with the robot at
/// rest (the trajectory's last row), and the question is answered from where it came to rest.
#[test]
fn patrol_flies_laps_until_another_line_comes() {
    use std::io::{BufRead, BufReader};
    let d = tmp("patrol");
    let csv = d.join("patrol.csv");
    let paper = world_file("kibo-harmony-columbus");
    let mut child = Command::new(BIN)
        .args([
            "serve", "--world", &paper, "--start", "kibo", "--sim", "builtin", "--json",
        ])
        .args(["--trajectory", csv.to_str().unwrap()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    stdin
        .write_all(
            b"the kibo capsule is connected to the harmony capsule\n\
              the harmony capsule is connected to the columbus capsule\n\
              patrol the kibo capsule and the columbus capsule\n",
        )
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut seen = Vec::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        // Lap 2, or the patrol's turn ended without it (a failure: the asserts below say).
        let stop =
            line.contains("lap 2 done") || (line.contains("\"turn\":3") && line.contains("\"end_of_turn\":true"));
        seen.push(line);
        if stop {
            break;
        }
    }
    stdin.write_all(b"where are you?\n").unwrap();
    drop(stdin);
    seen.extend(lines.map(Result::unwrap));
    assert!(child.wait().unwrap().success());
    let out = seen.join("\n") + "\n";
    let turns = json_turns(&out);
    let patrol: Vec<&str> = turns[2]
        .iter()
        .filter(|v| v["kind"] != "event")
        .map(|v| v["text"].as_str().unwrap())
        .collect();
    assert_eq!(
        patrol[0],
        "i can do that: the kibo capsule, then the harmony capsule, then the columbus capsule"
    );
    assert_eq!(patrol[1], "lap 1 done: i am in the columbus capsule", "{out}");
    assert_eq!(patrol[2], "lap 2 done: i am in the columbus capsule", "{out}");
    let last = patrol.last().unwrap();
    assert!(
        last.starts_with("stopped patrolling (laps done: ") && turns[2].last().unwrap()["kind"] == "info",
        "{out}"
    );
    // Lap 2 came back to Columbus through Harmony and Kibo: its events name all three.
    let here = last.rsplit_once("i am in ").unwrap().1;
    assert_eq!(turns[3].len(), 1, "{out}");
    assert_eq!(turns[3][0]["text"], format!("i am in {here}"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let row: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    let speed: f64 = row[8..11]
        .iter()
        .map(|v| v.parse::<f64>().unwrap().powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(speed < 0.02, "still moving at {speed} m/s");
}
