//! Benchmark: server time per dialogue turn for the paper's E1–E3, and time to the first
//! question in generated worlds of 16, 32 and 64 regions (a chain of modules with one
//! connection unknown). Run with `cargo bench --bench dialogue`.

use specrepair::dialogue::{Dialogue, Kind};
use specrepair::language::Grammar;
use specrepair::repair::Config;
use specrepair::world::World;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn paper(start: &str, lines: &[&str], reps: usize) {
    let world = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/worlds/kibo-harmony-columbus.toml"
    ))
    .unwrap();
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

/// A chain of `n` modules 6 m apart; every consecutive connection known except the middle one.
fn chain(n: usize) -> World {
    let mut t = String::from("name = \"chain\"\nrobot = \"m0\"\n");
    for i in 0..n {
        t.push_str(&format!(
            "[[region]]\nid = \"m{i}\"\nname = \"module {i}\"\nposition_iss = [{}.0, 0.0, 0.0]\n",
            6 * i
        ));
    }
    let mut w = World::from_toml(&t).unwrap();
    for i in 0..n - 1 {
        if i != n / 2 {
            let f = specrepair::world::Atom::connected(format!("m{i}"), format!("m{}", i + 1)).holds();
            w.add_fact(&f).unwrap();
        }
    }
    w
}

fn first_question(n: usize, prior: bool, reps: usize) -> (f64, String) {
    let w = chain(n);
    let grammar = Grammar::builtin();
    let mut ts = Vec::new();
    let mut q = String::new();
    for _ in 0..reps {
        let mut d = Dialogue::new(grammar.clone(), w.clone(), Some("m0"))
            .unwrap()
            .with_repair(Config {
                physical_prior: prior,
                ..Config::default()
            });
        let t = Instant::now();
        let cmd = format!("go to module {}", n - 1);
        d.handle(&cmd, &mut |r| {
            if r.kind == Kind::Question && q.is_empty() {
                q = r.text.clone();
            }
        });
        ts.push(t.elapsed().as_secs_f64() * 1e3);
    }
    (median(ts), q)
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    // DIALOGUE_SIZES=64 (comma-separated) runs only those chain sizes, with the prior.
    if let Ok(sizes) = std::env::var("DIALOGUE_SIZES") {
        for n in sizes.split(',').filter_map(|s| s.trim().parse::<usize>().ok()) {
            let (ms, q) = first_question(n, true, 1);
            println!("  {n:>3} regions, prior        {ms:>10.1} ms  {q}");
        }
        return;
    }
    println!("E1 (median of 20, per turn)");
    paper(
        "columbus",
        &[
            "the kibo capsule is connected to the harmony capsule",
            "the harmony capsule is connected to the columbus capsule",
            "go to the kibo capsule",
        ],
        20,
    );
    println!("E2");
    paper(
        "kibo",
        &[
            "the kibo capsule is connected to the harmony capsule",
            "go to the columbus capsule",
            "no",
            "yes",
        ],
        20,
    );
    println!("E3");
    paper(
        "kibo",
        &[
            "the harmony capsule is connected to the columbus capsule",
            "go to the columbus capsule",
            "yes",
        ],
        20,
    );
    println!("time to first question, chain worlds");
    for n in [16, 32, 64] {
        for prior in [true, false] {
            let reps = if n == 64 && !prior { 1 } else { 3 };
            let (ms, q) = first_question(n, prior, reps);
            println!(
                "  {n:>3} regions, {:<12} {ms:>10.1} ms  {q}",
                if prior { "prior" } else { "paper order" }
            );
        }
    }
}
