//! Benchmark: understanding operator lines (issue 16).
//!
//! Run with `cargo bench --bench language`. Over every line of the operator corpus
//! (`tests/data/utterances/operator.tsv`, the seven-module world), best of `LANG_RUNS` runs
//! (default 5) per line:
//! - `understand_all` (parse and ground, as the dialogue reads a line): mean, p99 and slowest;
//! - `guess` on the lines `understand_all` refuses (the reading without a few words that the
//!   robot proposes): mean and slowest;
//! - `answer_first` on the same lines (a reply that starts with its answer, read while the
//!   robot waits for a yes or no).
//!
//! `LANG_TOP=N` also prints the `N` slowest lines of each; `LANG_ONLY=understand` measures
//! `understand_all` alone (for a profiler); `LANG_GREP=TEXT` only the lines that contain TEXT.

use specrepair::language::{Grammar, answer_first, guess, understand_all};
use specrepair::world::World;
use std::time::{Duration, Instant};

fn best_of(runs: usize, mut f: impl FnMut()) -> Duration {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn summary(name: &str, mut times: Vec<(Duration, &str)>, top: usize) {
    if times.is_empty() {
        println!("{name}: no lines");
        return;
    }
    times.sort();
    for (t, line) in times.iter().rev().take(top) {
        println!("  {name} {t:?} {line:?}");
    }
    let mean = times.iter().map(|t| t.0).sum::<Duration>() / times.len() as u32;
    let p99 = times[(times.len() * 99 / 100).min(times.len() - 1)].0;
    let (max, slowest) = times[times.len() - 1];
    println!(
        "{name}: {} lines, mean {mean:?}, p99 {p99:?}, slowest {max:?} ({slowest:?})",
        times.len()
    );
}

fn main() {
    let runs: usize = std::env::var("LANG_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let top: usize = std::env::var("LANG_TOP").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    let corpus = include_str!("../tests/data/utterances/operator.tsv");
    let grammar = Grammar::builtin();
    let world = World::iss();
    let only_understand = std::env::var("LANG_ONLY").is_ok_and(|v| v == "understand");
    let grep = std::env::var("LANG_GREP").unwrap_or_default();
    let lines: Vec<&str> = corpus
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_once('\t').map_or(l, |(u, _)| u))
        .filter(|l| l.contains(grep.as_str()))
        .collect();
    let mut understood = Vec::new();
    let mut guessed = Vec::new();
    let mut answered = Vec::new();
    for line in &lines {
        understood.push((
            best_of(runs, || {
                let _ = understand_all(&grammar, &world, line);
            }),
            *line,
        ));
        if !only_understand && understand_all(&grammar, &world, line).is_err() {
            guessed.push((
                best_of(runs, || {
                    let _ = guess(&grammar, &world, line);
                }),
                *line,
            ));
            answered.push((
                best_of(runs, || {
                    let _ = answer_first(&grammar, &world, line);
                }),
                *line,
            ));
        }
    }
    summary("understand_all", understood, top);
    summary("guess (refused lines)", guessed, top);
    summary("answer_first (refused lines)", answered, top);
}
