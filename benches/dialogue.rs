//! Benchmark: the dialogue at scale. Server time per turn for the paper's E1–E3; time to the
//! first question and from the last "yes" to the plan (wall and the dialogue thread's CPU
//! time) in generated worlds (a chain with its middle link unknown, a grid with the links
//! across its middle unknown) at 16–128 regions; and truthful-operator dialogues: every
//! start–goal pair of the seven-module world and of the 16-module station, and of generated
//! stations (`world::topology::grown`), with the geometric and the distance prior side by
//! side (the questions asked, against the hatches on the true route); a session on the
//! 16-module station and on the 40-bay US segment. The enumeration baseline
//! (`--repair search`) and the paper's one-fact-at-a-time procedure run beside them where
//! they finish.
//!
//! Run with `cargo bench --bench dialogue`. `DIALOGUE_PART=paper,chain,grid,iss,full,family,bays`
//! (comma-separated) runs only those parts; `DIALOGUE_SEARCH=0` skips the baseline;
//! `DIALOGUE_SEEDS=n` sets how many generated stations `family` runs (default 10).

use specrepair::dialogue::{Conversation, converse};
use specrepair::dialogue::{Dialogue, Kind};
use specrepair::language::Grammar;
use specrepair::repair::{Config, Engine, Prior};
use specrepair::world::{Atom, World, topology};
use std::collections::BTreeSet;
use std::time::Instant;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load(name: &str) -> World {
    World::load(format!("{ROOT}/specs/worlds/{name}.toml")).expect("world")
}

fn hatches(name: &str) -> BTreeSet<(String, String)> {
    specrepair::world::topology::hatches(format!("{ROOT}/specs/stations/topology.toml"), name).expect("topology")
}

fn guided() -> Config {
    Config::default()
}

fn search() -> Config {
    Config {
        engine: Engine::Search,
        ..Config::default()
    }
}

/// The paper's procedure: one fact at a time, in world order.
fn paper_procedure() -> Config {
    Config {
        engine: Engine::Search,
        max_facts: 1,
        physical_prior: false,
        ..Config::default()
    }
}

fn paper(start: &str, lines: &[&str], reps: usize) {
    let world = load("kibo-harmony-columbus");
    let grammar = Grammar::builtin();
    let mut per_turn: Vec<Vec<f64>> = vec![Vec::new(); lines.len()];
    for _ in 0..reps {
        let mut d = Dialogue::new(grammar.clone(), world.clone(), Some(start)).unwrap();
        for (k, l) in lines.iter().enumerate() {
            let t = Instant::now();
            d.handle(l, &mut |_| {});
            per_turn[k].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (l, ts) in lines.iter().zip(per_turn) {
        println!("  {:>9.3} ms  {l}", median(ts));
    }
}

/// `cols` × `rows` modules 6 m apart, all neighbouring links known except `missing`.
fn grid(cols: usize, rows: usize, missing: &[(usize, usize)]) -> World {
    World::from_toml(&topology::grid_toml(cols, rows, |i, j| !missing.contains(&(i, j)))).unwrap()
}

/// Time to the first question and from the "yes" to the plan (wall ms, medians), the same two
/// in CPU time of the dialogue's thread (ms, medians), and the first question.
fn one_link(w: &World, cfg: &Config, goal: &str, reps: usize) -> (f64, f64, f64, f64, String) {
    let grammar = Grammar::builtin();
    let (mut first, mut last) = (Vec::new(), Vec::new());
    let (mut first_cpu, mut last_cpu) = (Vec::new(), Vec::new());
    let mut q = String::new();
    for _ in 0..reps {
        let mut d = Dialogue::new(grammar.clone(), w.clone(), Some("m0"))
            .unwrap()
            .with_repair(cfg.clone());
        let c = converse(&mut d, &format!("go to {goal}"), &|_| true, 20);
        first.push(c.turns[0].seconds * 1e3);
        first_cpu.push(c.turns[0].cpu_seconds * 1e3);
        last.push(c.turns.last().map_or(0.0, |t| t.seconds * 1e3));
        last_cpu.push(c.turns.last().map_or(0.0, |t| t.cpu_seconds * 1e3));
        if let Some(r) = c.turns[0].replies.iter().find(|r| r.kind == Kind::Question) {
            q = r.text.clone();
        }
        assert!(c.done, "{goal}: {:?}", c.last());
    }
    (median(first), median(last), median(first_cpu), median(last_cpu), q)
}

fn generated(part: &str, sizes: &[(usize, usize)], with_search: bool) {
    println!(
        "{part} worlds, middle links unknown (ms to the first question / from the yes to the plan, wall and CPU of the dialogue's thread)"
    );
    for &(cols, rows) in sizes {
        let n = cols * rows;
        // A chain missing its middle link; a grid missing every link across its middle
        // column (no single grid link is a cut), all of them true.
        let c = cols / 2;
        let missing: Vec<(usize, usize)> = (0..rows).map(|r| (r * cols + c - 1, r * cols + c)).collect();
        let w = grid(cols, rows, &missing);
        let goal = format!("module {}", n - 1);
        let reps = if n <= 64 { 5 } else { 3 };
        let (f, l, fc, lc, q) = one_link(&w, &guided(), &goal, reps);
        print!("  {n:>3} regions  guided {f:>8.1} / {l:>6.1} (CPU {fc:>7.1} / {lc:>5.1})");
        if with_search && n <= 64 {
            let (fs, ls, _, _, qs) = one_link(&w, &search(), &goal, 1);
            print!("   search {fs:>9.1} / {ls:>7.1}  ({:.0}x)", fs / f);
            assert_eq!(q, qs, "same first question");
        }
        println!("   {q}");
    }
}

/// A truthful operator in `world` from `start` commanding each goal in turn (one session).
fn session(
    world: &World,
    truth: &BTreeSet<(String, String)>,
    start: &str,
    goals: &[&str],
    cfg: &Config,
) -> Vec<Conversation> {
    let mut d = Dialogue::new(Grammar::builtin(), world.clone(), Some(start))
        .unwrap()
        .with_repair(cfg.clone());
    let is_true = |a: &Atom| specrepair::world::topology::holds(truth, a);
    goals
        .iter()
        .map(|g| converse(&mut d, &format!("go to the {g}"), &is_true, 200))
        .collect()
}

/// Hatches on the shortest true route from `s` to `t` (breadth-first over the true hatches).
fn route_len(truth: &BTreeSet<(String, String)>, s: &str, t: &str) -> usize {
    let mut frontier = vec![s.to_string()];
    let mut seen: BTreeSet<String> = frontier.iter().cloned().collect();
    for d in 0.. {
        if frontier.iter().any(|r| r == t) {
            return d;
        }
        let mut next = Vec::new();
        for r in &frontier {
            for (a, b) in truth {
                let o = if a == r {
                    b
                } else if b == r {
                    a
                } else {
                    continue;
                };
                if seen.insert(o.clone()) {
                    next.push(o.clone());
                }
            }
        }
        if next.is_empty() {
            return usize::MAX;
        }
        frontier = next;
    }
    unreachable!()
}

fn summary(label: &str, cs: &[(usize, Conversation)]) {
    let done = cs.iter().filter(|(_, c)| c.done).count();
    let qs: usize = cs.iter().map(|(_, c)| c.questions).sum();
    let extra: Vec<i64> = cs.iter().map(|(len, c)| c.questions as i64 - *len as i64).collect();
    let slowest = cs.iter().map(|(_, c)| c.slowest()).fold(0.0, f64::max) * 1e3;
    let turns: Vec<f64> = cs
        .iter()
        .flat_map(|(_, c)| c.turns.iter().map(|t| t.seconds * 1e3))
        .collect();
    let mut hist = std::collections::BTreeMap::new();
    for e in &extra {
        *hist.entry(*e).or_insert(0) += 1;
    }
    let within = extra.iter().filter(|&&e| e <= 5).count();
    println!(
        "  {label:<28} done {done}/{}  questions {qs}  within route + 5: {within}  (questions - route hatches: {hist:?})  median turn {:.1} ms, slowest {slowest:.1} ms",
        cs.len(),
        median(turns)
    );
}

/// Every start–goal pair, a fresh dialogue each (no facts known).
fn all_pairs(w: &World, truth: &BTreeSet<(String, String)>, cfgs: &[(&str, Config)], pairs: &[(String, String)]) {
    for (label, cfg) in cfgs {
        summary(label, &conversations(w, truth, cfg, pairs));
    }
}

fn conversations(
    w: &World,
    truth: &BTreeSet<(String, String)>,
    cfg: &Config,
    pairs: &[(String, String)],
) -> Vec<(usize, Conversation)> {
    pairs
        .iter()
        .map(|(s, t)| {
            let goal = w.region_name(t).unwrap().to_string();
            let c = session(w, truth, s, &[goal.as_str()], cfg).remove(0);
            (route_len(truth, s, t), c)
        })
        .collect()
}

fn every_pair(w: &World) -> Vec<(String, String)> {
    let ids: Vec<String> = w.regions().iter().map(|r| r.id.clone()).collect();
    ids.iter()
        .flat_map(|s| ids.iter().filter(move |t| *t != s).map(move |t| (s.clone(), t.clone())))
        .collect()
}

/// The geometric prior (default) and the squared distance of sessions 6–8.
fn priors() -> Vec<(&'static str, Config)> {
    vec![
        ("guided, geometric prior", guided()),
        (
            "guided, distance prior",
            Config {
                prior: Prior::Distance,
                ..guided()
            },
        ),
    ]
}

fn station(name: &str, start: &str, goals: &[&str], with_search: bool) {
    let w = load(name);
    let truth = hatches(name);
    let names: Vec<String> = goals.iter().map(|g| w.region_name(g).unwrap().to_string()).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut cfgs = vec![("guided", guided())];
    if with_search {
        cfgs.push(("search", search()));
    }
    for (label, cfg) in cfgs {
        let t = Instant::now();
        let cs = session(&w, &truth, start, &refs, &cfg);
        println!(
            "  {label}: one session from {start}, {:.2} s in all",
            t.elapsed().as_secs_f64()
        );
        let mut at = start.to_string();
        for (g, c) in goals.iter().zip(&cs) {
            println!(
                "    {g:<22} questions {:>3} (route {:>2} hatches)  first reply {:>8.1} ms  slowest {:>8.1} ms  {}",
                c.questions,
                route_len(&truth, &at, g),
                c.turns[0].seconds * 1e3,
                c.slowest() * 1e3,
                c.last().map_or("", |r| r.text.as_str())
            );
            if c.done {
                at = g.to_string();
            }
        }
    }
}

fn peak_rss_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(0.0, |k| k / 1024.0)
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let parts = std::env::var("DIALOGUE_PART").unwrap_or_else(|_| "paper,chain,grid,iss,full,family,bays".into());
    let with_search = std::env::var("DIALOGUE_SEARCH").map_or(true, |v| v != "0");
    let on = |p: &str| parts.split(',').any(|x| x.trim() == p);
    if on("paper") {
        for (name, start, lines) in [
            (
                "E1",
                "columbus",
                &[
                    "the kibo capsule is connected to the harmony capsule",
                    "the harmony capsule is connected to the columbus capsule",
                    "go to the kibo capsule",
                ][..],
            ),
            (
                "E2",
                "kibo",
                &[
                    "the kibo capsule is connected to the harmony capsule",
                    "go to the columbus capsule",
                    "no",
                    "yes",
                ][..],
            ),
            (
                "E3",
                "kibo",
                &[
                    "the harmony capsule is connected to the columbus capsule",
                    "go to the columbus capsule",
                    "yes",
                ][..],
            ),
        ] {
            println!("{name} (median of 20, per turn)");
            paper(start, lines, 20);
        }
    }
    if on("chain") {
        generated("chain", &[(16, 1), (32, 1), (64, 1), (128, 1)], with_search);
    }
    if on("grid") {
        generated("grid", &[(4, 4), (8, 4), (8, 8), (16, 8)], with_search);
    }
    if on("iss") {
        println!("seven-module world, every start-goal pair (42), nothing known, truthful operator");
        let w = load("iss");
        let mut cfgs = priors();
        if with_search {
            cfgs.push(("search (1-3 facts, prior)", search()));
            cfgs.push(("paper (1 fact, world order)", paper_procedure()));
        }
        all_pairs(&w, &hatches("iss"), &cfgs, &every_pair(&w));
    }
    if on("full") {
        println!("16-module station, every start-goal pair (240), nothing known, truthful operator");
        let w = load("iss-full");
        let truth = hatches("iss-full");
        let pairs = every_pair(&w);
        all_pairs(&w, &truth, &priors(), &pairs);
        // Session 6's sample: from kibo, zvezda and cupola to every module.
        let sample: Vec<(String, String)> = pairs
            .iter()
            .filter(|(s, _)| ["kibo", "zvezda", "cupola"].contains(&s.as_str()))
            .cloned()
            .collect();
        all_pairs(&w, &truth, &priors(), &sample);
        station(
            "iss-full",
            "kibo",
            &["cupola", "beam", "quest", "zvezda", "prichal"],
            false,
        );
    }
    if on("family") {
        // Generated stations (`world::topology::grown`): the prior checked away from the ISS.
        let seeds: u64 = std::env::var("DIALOGUE_SEEDS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(10);
        println!(
            "generated 16-module stations, seeds 0-{}, every start-goal pair, truthful operator",
            seeds - 1
        );
        for (label, cfg) in priors() {
            let mut all = Vec::new();
            for seed in 0..seeds {
                let (w, truth) = specrepair::world::topology::grown(seed, 16);
                all.extend(conversations(&w, &truth, &cfg, &every_pair(&w)));
            }
            summary(label, &all);
        }
    }
    if on("bays") {
        println!("US segment in 40 bays, nothing known, truthful operator");
        station(
            "iss-bays",
            "kibo_bay7",
            &["cupola", "columbus_bay1", "destiny_bay5", "kibo_bay1"],
            false,
        );
    }
    println!("peak memory {:.0} MB", peak_rss_mb());
}
