//! Conformance: every decided row of the slugs corpus (`tests/data/slugs`, vendored from shared/conformance with its licence and NOTICE) must get
//! slugs' verdict from our solver. Rows slugs could not decide are solved and reported (with
//! `SPECREPAIR_FULL_CONFORMANCE=1`; in the default run only those slugs decided quickly).

use specrepair::gr1::{self, Semantics};
use specrepair::spec;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn corpus() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slugs"))
}

struct Row {
    file: String,
    semantics: Semantics,
    expected: Option<bool>,
    slugs_seconds: Option<f64>,
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(corpus().join("expected.tsv")).expect("expected.tsv is readable");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            Row {
                file: c[0].to_string(),
                semantics: if c[1] == "robotics" {
                    Semantics::Robotics
                } else {
                    Semantics::Standard
                },
                expected: match c[2] {
                    "realizable" => Some(true),
                    "unrealizable" => Some(false),
                    _ => None,
                },
                slugs_seconds: c.get(3).and_then(|s| s.parse().ok()),
            }
        })
        .collect()
}

fn load(file: &str) -> spec::Spec {
    let path = corpus().join(file);
    let text = std::fs::read_to_string(&path).expect("spec readable");
    spec::parse_named(file, &text).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// Rows whose slugs time is at most this run in the test: every row slugs decided within a
/// minute (about 30 s of CPU here in all).
const TEST_BUDGET_S: f64 = 60.0;

/// Decided rows beyond that budget (slugs needed minutes, or the verdict comes from the slugs
/// repository's notes) also run, except these, which this solver does not decide within the
/// test's budget or would make CI minutes longer (measured on the 2-core box, `cargo bench
/// --bench corpus`, BENCHMARKS.md): factory_assembly 7x5_2_10errors (about 220 s) and
/// moving_obstacle 96x96 (55–66 s each since session 5's bit interleaving; 154 s and > 200 s
/// before); the cinderella n7c1_33 rows (about 30 s each) are left to the bench as well. The
/// rest take 2–12 s each. `SPECREPAIR_FULL_CONFORMANCE=1` runs these too.
const BEYOND_TEST_BUDGET: [&str; 4] = [
    "factory_assembly_7x5_2_10errors",
    "moving_obstacle_96x96_43glitches",
    "moving_obstacle_96x96_44glitches",
    "cinderella_stepmother_n7c1_33_by_10",
];

#[test]
fn every_decided_row_agrees_with_slugs() {
    let mut failures = Vec::new();
    let mut report = Vec::new();
    let full = std::env::var_os("SPECREPAIR_FULL_CONFORMANCE").is_some();
    // Specs already solved, with their semantics and verdict: a benchmark's slugsin and
    // structured slugs files are one spec, and the solver is deterministic, so a spec is
    // solved once (it saved about half of this test's two to four minutes).
    let mut solved: Vec<(spec::Spec, Semantics, Option<bool>, String)> = Vec::new();
    for row in rows() {
        let quick = row.slugs_seconds.is_some_and(|s| s <= TEST_BUDGET_S);
        let listed = BEYOND_TEST_BUDGET.iter().any(|f| row.file.contains(f));
        let run = full || quick || row.expected.is_some() && !listed;
        if !run {
            report.push(format!(
                "{:?}\tskipped (slugs took {:?} s, expected {:?}; run the bench)\t{}",
                row.semantics, row.slugs_seconds, row.expected, row.file
            ));
            continue;
        }
        let s = load(&row.file);
        let same = solved.iter().find(|(t, sem, _, _)| *sem == row.semantics && *t == s);
        let (got, how) = match same {
            Some((_, _, got, first)) => (*got, format!("the spec of {first}")),
            None => {
                // As `specrepair synth` solves it.
                let opts = gr1::Options {
                    semantics: row.semantics,
                    time_limit: Some(Duration::from_secs(120)),
                    grow_after: gr1::GROW_AFTER_CLI,
                    ..Default::default()
                };
                let t = Instant::now();
                let got = gr1::realizable(&s, &opts).ok();
                let secs = t.elapsed().as_secs_f64();
                solved.push((s, row.semantics, got, row.file.clone()));
                (got, format!("{secs:.3}s"))
            }
        };
        report.push(format!("{:?}\t{:?}\t{how}\t{}", row.semantics, got, row.file));
        match (row.expected, got) {
            (Some(e), Some(g)) if e != g => {
                failures.push(format!("{} {:?}: slugs says {e}, we say {g}", row.file, row.semantics))
            }
            (Some(_), None) => failures.push(format!("{} {:?}: budget exceeded", row.file, row.semantics)),
            _ => {}
        }
    }
    println!("{}", report.join("\n"));
    assert!(failures.is_empty(), "disagreements:\n{}", failures.join("\n"));
}

/// Parallel apply (`Options::threads`) gives the same verdicts, and the same strategies and
/// counterstrategies byte for byte (BDDs are canonical, extraction is deterministic). The node
/// limit is the second table's size, so the worker threads are used from there on. Rows whose
/// explicit strategy takes long to enumerate (cinderella n5c2_7_by_4 has millions of states)
/// are skipped by a time limit.
#[test]
fn worker_threads_change_nothing_but_time() {
    let rows: Vec<Row> = rows()
        .into_iter()
        .filter(|r| r.file.ends_with(".slugsin") && r.expected.is_some() && r.slugs_seconds.is_some_and(|s| s <= 0.5))
        .collect();
    let mut compared = 0;
    for row in rows {
        let s = load(&row.file);
        let outputs: Vec<Option<(bool, String)>> = [1, 2]
            .into_iter()
            .map(|threads| {
                let opts = gr1::Options {
                    semantics: row.semantics,
                    node_limit: 1 << 20,
                    threads,
                    time_limit: Some(Duration::from_secs(1)),
                    ..Default::default()
                };
                match gr1::synthesize(&s, &opts) {
                    gr1::Outcome::Realizable(w) => w.strategy().ok().map(|st| (true, st.to_slugs_text())),
                    gr1::Outcome::Unrealizable(w) => w.counterstrategy().ok().map(|c| (false, c.to_slugs_text())),
                    gr1::Outcome::BudgetExceeded { .. } => None,
                }
            })
            .collect();
        if let (Some(one), Some(two)) = (&outputs[0], &outputs[1]) {
            assert_eq!(Some(one.0), row.expected, "{} {:?}", row.file, row.semantics);
            assert!(
                one == two,
                "{} {:?}: threads change the result",
                row.file,
                row.semantics
            );
            compared += 1;
        }
    }
    println!("{compared} rows compared");
    assert!(compared >= 20, "only {compared} rows compared");
}

/// The enumerated solver (`Options::enumerate`, for games with few reachable states) and the
/// symbolic one give the same verdicts and, where realizable, the same strategies byte for
/// byte, on every corpus row where the enumeration applies (both semantics, as `synth`).
#[test]
fn enumerated_and_symbolic_solvers_agree() {
    let rows: Vec<Row> = rows()
        .into_iter()
        .filter(|r| r.expected.is_some() && r.slugs_seconds.is_some_and(|s| s <= 2.0))
        .collect();
    let (mut compared, mut strategies) = (0, 0);
    let mut report = Vec::new();
    for row in rows {
        let s = load(&row.file);
        let opts = gr1::Options {
            semantics: row.semantics,
            time_limit: Some(Duration::from_secs(20)),
            grow_after: gr1::GROW_AFTER_CLI,
            // Every row with few enough states, whatever its number of variables.
            enumerate_min_variables: 0,
            ..Default::default()
        };
        let t = Instant::now();
        let fast = gr1::synthesize(&s, &opts);
        let t_fast = t.elapsed().as_secs_f64();
        let Some((states, transitions)) = (match &fast {
            gr1::Outcome::Realizable(w) | gr1::Outcome::Unrealizable(w) => w.enumerated(),
            gr1::Outcome::BudgetExceeded { .. } => None,
        }) else {
            continue;
        };
        let t = Instant::now();
        let slow = gr1::synthesize(
            &s,
            &gr1::Options {
                enumerate: false,
                ..opts.clone()
            },
        );
        let t_slow = t.elapsed().as_secs_f64();
        report.push(format!(
            "{:?}\t{states} states\t{transitions} transitions\t{t_fast:.3}s\t{t_slow:.3}s symbolic\t{}",
            row.semantics, row.file
        ));
        assert_eq!(fast.verdict(), row.expected, "{} {:?}", row.file, row.semantics);
        assert_eq!(slow.verdict(), fast.verdict(), "{} {:?}", row.file, row.semantics);
        compared += 1;
        if let (gr1::Outcome::Realizable(a), gr1::Outcome::Realizable(b)) = (&fast, &slow)
            && let (Ok(a), Ok(b)) = (a.strategy(), b.strategy())
        {
            assert!(
                a.to_slugs_text() == b.to_slugs_text(),
                "{} {:?}: the strategies differ",
                row.file,
                row.semantics
            );
            strategies += 1;
        }
    }
    println!("{}", report.join("\n"));
    println!("{compared} rows compared, {strategies} strategies");
    assert!(compared >= 10, "only {compared} rows were enumerated");
}
