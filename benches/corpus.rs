//! Benchmark: CPU time per spec on the slugs conformance corpus (both semantics), next to
//! slugs' own times from `expected.tsv`. Run with `cargo bench --bench corpus`; set
//! `CORPUS_FILTER=substring[,substring…]` to run a subset (rows matching any of them),
//! `CORPUS_SLUGS_MIN`/`CORPUS_SLUGS_MAX` to keep rows by slugs' time (rows without one count as
//! infinitely slow), `CORPUS_SEMANTICS=standard|robotics` to keep one semantics,
//! `CORPUS_LIMIT_S` for the per-spec budget (default 300 s), and `CORPUS_GROW_AFTER` (work units) for
//! [`gr1::Options::grow_after`] (default: the command line's, `GROW_AFTER_CLI`).

use specrepair::gr1::{self, Semantics};
use specrepair::spec;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn cpu_seconds() -> f64 {
    // getrusage via /proc/self/stat: utime + stime in clock ticks (100 Hz on Linux).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
    ticks / 100.0
}

fn main() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slugs"));
    let filter = std::env::var("CORPUS_FILTER").unwrap_or_default();
    let limit: f64 = std::env::var("CORPUS_LIMIT_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300.0);
    let bound =
        |name: &str, default: f64| -> f64 { std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default) };
    let (lo, hi) = (bound("CORPUS_SLUGS_MIN", 0.0), bound("CORPUS_SLUGS_MAX", f64::INFINITY));
    let filters: Vec<&str> = filter.split(',').collect();
    let semantics = std::env::var("CORPUS_SEMANTICS").unwrap_or_default();
    let grow_after: Option<u64> = std::env::var("CORPUS_GROW_AFTER").ok().and_then(|s| s.parse().ok());
    let tsv = std::fs::read_to_string(root.join("expected.tsv")).expect("expected.tsv");
    println!("file\tsemantics\texpected\tours\tour_cpu_s\tour_wall_s\tslugs_s\tspeedup");
    for line in tsv.lines().skip(1) {
        let c: Vec<&str> = line.split('\t').collect();
        let slugs_s = c.get(3).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::INFINITY);
        if c.len() < 3
            || !filters.iter().any(|f| c[0].contains(f))
            || !(lo..=hi).contains(&slugs_s)
            || !semantics.is_empty() && c[1] != semantics
            || std::env::args().any(|a| a == "--list")
        {
            continue;
        }
        let text = std::fs::read_to_string(root.join(c[0])).expect("spec");
        let s = match spec::parse_named(c[0], &text) {
            Ok(s) => s,
            Err(e) => {
                println!("{}\t{}\t{}\terror: {e}", c[0], c[1], c[2]);
                continue;
            }
        };
        let sem = if c[1] == "robotics" {
            Semantics::Robotics
        } else {
            Semantics::Standard
        };
        // As `specrepair synth` solves it (the comparison is with slugs' command line).
        let opts = gr1::Options {
            semantics: sem,
            time_limit: Some(Duration::from_secs_f64(limit)),
            grow_after: grow_after.unwrap_or(gr1::GROW_AFTER_CLI),
            ..Default::default()
        };
        let (c0, t0) = (cpu_seconds(), Instant::now());
        let v = gr1::realizable(&s, &opts);
        let (cpu, wall) = (cpu_seconds() - c0, t0.elapsed().as_secs_f64());
        let ours = match v {
            Ok(true) => "realizable",
            Ok(false) => "unrealizable",
            Err(_) => "budget",
        };
        let slugs: Option<f64> = c.get(3).and_then(|x| x.parse().ok());
        let speed = slugs.map(|t| format!("{:.2}", t / cpu.max(0.01))).unwrap_or_default();
        let flag = if c[2] != "unknown" && ours != c[2] {
            "\tMISMATCH"
        } else {
            ""
        };
        println!(
            "{}\t{}\t{}\t{ours}\t{cpu:.3}\t{wall:.3}\t{}\t{speed}{flag}",
            c[0],
            c[1],
            c[2],
            c.get(3).unwrap_or(&"")
        );
    }
}
