//! Benchmark: reply latency through the real processes of issue 13.
//!
//! Run with `cargo bench --bench protocol`. Two parts:
//! - **journal**: `specrepair serve --json` on the 16-module station, one fact per turn (every
//!   pair of modules once, 120 turns), with and without `--journal`: time from writing the
//!   line to reading the turn's last reply (the fact is synced before its ack);
//! - **daemon**: `specrepair daemon` on the seven-module world and `PROTOCOL_SESSIONS`
//!   concurrent sessions (default 50) of `PROTOCOL_TURNS` turns each (default 100), cycling
//!   through a fact, a query, a command and an answer: p50/p99 per kind of input, and the
//!   slowest turn;
//! - **isolation**: `specrepair daemon --journal` on a 16 × 16 grid of modules (every link
//!   known except those across the middle column): one session states `ISOLATION_FACTS`
//!   facts (default 400), one per turn, first alone, then while a second session
//!   synthesizes one command after another ("go to module 255", "… 254", …: each a new
//!   hypothesis, seconds of synthesis): round trip and the daemon's own `elapsed_ms` of the
//!   ack, p50/p99/max;
//! - **cancel**: `specrepair daemon` on a `CANCEL_GRID` × `CANCEL_GRID` grid (default 24: 576
//!   modules, the middle column's links unknown); a client sends "go to module 575" and leaves
//!   after each of `CANCEL_AFTER_MS` (default `300,1000,3000`): the time from its leaving to
//!   the daemon's log line that says the turn was cancelled.
//!
//! Parts: `PROTOCOL_PART` (default `journal,daemon`; also `isolation`, `cancel`). The binary:
//! `PROTOCOL_BIN` (default this build's), to compare two builds on the same box.
//!
//! Latencies include the socket or pipe and the client's own reading (one thread per session).

use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> String {
    std::env::var("PROTOCOL_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_specrepair").to_string())
}

fn world(name: &str) -> String {
    format!("{}/specs/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Reads replies up to the one that ends the turn.
fn read_turn(from: &mut impl BufRead) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    loop {
        let mut line = String::new();
        if from.read_line(&mut line).unwrap_or(0) == 0 {
            return out;
        }
        let v: serde_json::Value = serde_json::from_str(&line).expect("a JSON reply");
        let end = v["end_of_turn"].as_bool().unwrap_or(false);
        out.push(v);
        if end {
            return out;
        }
    }
}

fn journal_part() {
    let modules: Vec<String> = {
        let w = specrepair::world::World::load(world("iss-full")).expect("world");
        w.regions().iter().map(|r| r.name.clone()).collect()
    };
    let mut facts = Vec::new();
    for (i, a) in modules.iter().enumerate() {
        for b in &modules[i + 1..] {
            facts.push(format!("the {a} is not connected to the {b}\n"));
        }
    }
    println!(
        "journal: serve --json, 16-module station, one fact per turn ({} turns)",
        facts.len()
    );
    for journal in [false, true] {
        let path = std::env::temp_dir().join(format!("sr-bench-journal-{}", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let mut cmd = Command::new(bin());
        cmd.args(["serve", "--json", "--world", &world("iss-full"), "--start", "kibo"]);
        if journal {
            cmd.arg("--journal").arg(&path);
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("serve");
        let mut to = child.stdin.take().expect("stdin");
        let mut from = BufReader::new(child.stdout.take().expect("stdout"));
        let mut ms = Vec::new();
        for f in &facts {
            let t = Instant::now();
            to.write_all(f.as_bytes()).expect("write");
            to.flush().expect("flush");
            let turn = read_turn(&mut from);
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            assert_eq!(turn.first().and_then(|r| r["kind"].as_str()), Some("ack"), "{turn:?}");
        }
        drop(to);
        let _ = child.wait();
        let lines = std::fs::read_to_string(&path).map(|t| t.lines().count()).unwrap_or(0);
        let _ = std::fs::remove_file(&path);
        println!(
            "  {:<12} ack p50 {:>6.3} ms  p99 {:>6.3} ms  max {:>6.3} ms  (journal lines: {lines})",
            if journal { "--journal" } else { "no journal" },
            percentile(&mut ms.clone(), 0.5),
            percentile(&mut ms.clone(), 0.99),
            percentile(&mut ms, 1.0),
        );
    }
}

struct Daemon(Child, PathBuf);

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
        let _ = std::fs::remove_file(&self.1);
    }
}

fn start_daemon(socket: &Path) -> Daemon {
    let _ = std::fs::remove_file(socket);
    let child = Command::new(bin())
        .args(["daemon", "--socket"])
        .arg(socket)
        .args(["--world", &world("iss"), "--start", "kibo"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("daemon");
    let d = Daemon(child, socket.to_path_buf());
    let t = Instant::now();
    while UnixStream::connect(socket).is_err() {
        assert!(t.elapsed() < Duration::from_secs(10), "no socket");
        std::thread::sleep(Duration::from_millis(5));
    }
    d
}

fn daemon_part() {
    let sessions: usize = std::env::var("PROTOCOL_SESSIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(50);
    let turns: usize = std::env::var("PROTOCOL_TURNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let socket = std::env::temp_dir().join(format!("sr-bench-{}.sock", std::process::id()));
    let _daemon = start_daemon(&socket);
    let world = specrepair::world::World::load(world("iss")).expect("world");
    let modules: Vec<String> = world.regions().iter().map(|r| r.id.clone()).collect();
    let n = modules.len();
    let t0 = Instant::now();
    let handles: Vec<_> = (0..sessions)
        .map(|s| {
            let socket = socket.clone();
            let modules = modules.clone();
            std::thread::spawn(move || {
                let stream = UnixStream::connect(&socket).expect("connect");
                let mut to = stream.try_clone().expect("clone");
                let mut from = BufReader::new(stream);
                let mut out: Vec<(&'static str, f64)> = Vec::new();
                for k in 0..turns {
                    let (kind, line) = match k % 4 {
                        0 => {
                            let a = &modules[(s + k) % n];
                            let b = &modules[(s + k / 4 + 1) % n];
                            if a == b {
                                ("query", "where are you?".to_string())
                            } else {
                                ("fact", format!("the {a} module is connected to the {b} module"))
                            }
                        }
                        1 => ("query", "what is connected to the harmony module?".to_string()),
                        2 => ("command", format!("go to the {} module", modules[(s + k) % n])),
                        _ => ("answer", "no".to_string()),
                    };
                    let t = Instant::now();
                    writeln!(to, "{line}").expect("write");
                    let turn = read_turn(&mut from);
                    assert!(!turn.is_empty(), "the daemon closed the session");
                    out.push((kind, t.elapsed().as_secs_f64() * 1e3));
                }
                out
            })
        })
        .collect();
    let mut all: Vec<(&str, f64)> = Vec::new();
    for h in handles {
        all.extend(h.join().expect("session"));
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "daemon: {sessions} concurrent sessions x {turns} turns, seven-module world, {:.1} s wall ({:.0} turns/s)",
        wall,
        all.len() as f64 / wall
    );
    for kind in ["fact", "query", "command", "answer"] {
        let mut v: Vec<f64> = all.iter().filter(|(k, _)| *k == kind).map(|(_, t)| *t).collect();
        let n = v.len();
        println!(
            "  {kind:<8} n {n:>5}  p50 {:>7.3} ms  p99 {:>7.3} ms  max {:>7.3} ms",
            percentile(&mut v.clone(), 0.5),
            percentile(&mut v.clone(), 0.99),
            percentile(&mut v, 1.0)
        );
    }
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// A grid world of `n` × `n` modules whose links across the middle column are unknown, in a
/// file under `dir`.
fn grid_world(dir: &Path, n: usize) -> PathBuf {
    let across_the_middle = |i: usize, j: usize| j == i + 1 && i % n == n / 2 - 1;
    let path = dir.join(format!("grid-{n}.toml"));
    std::fs::write(
        &path,
        specrepair::world::topology::grid_toml(n, n, |i, j| !across_the_middle(i, j)),
    )
    .expect("world");
    path
}

/// A daemon on `world` with `extra` arguments and its stderr lines on a channel.
fn grid_daemon(socket: &Path, world: &Path, extra: &[&str]) -> (Daemon, std::sync::mpsc::Receiver<String>) {
    let _ = std::fs::remove_file(socket);
    let mut child = Command::new(bin())
        .args(["daemon", "--socket"])
        .arg(socket)
        .arg("--world")
        .arg(world)
        .args(extra)
        .env("SPECREPAIR_LOG", "info")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("daemon");
    let err = child.stderr.take().expect("stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for l in BufReader::new(err).lines() {
            let Ok(l) = l else { return };
            if tx.send(l).is_err() {
                return;
            }
        }
    });
    let d = Daemon(child, socket.to_path_buf());
    let t = Instant::now();
    while UnixStream::connect(socket).is_err() {
        assert!(t.elapsed() < Duration::from_secs(30), "no socket");
        std::thread::sleep(Duration::from_millis(5));
    }
    (d, rx)
}

/// Facts about pairs of modules that no route needs (a module of the first row and one of
/// the last: not connected), each new to the robot.
fn isolation_facts(n: usize, count: usize) -> Vec<String> {
    (0..count)
        .map(|k| {
            format!(
                "module {} is not connected to module {}",
                k % n,
                n * (n - 1) + (k / n) % n
            )
        })
        .collect()
}

fn states(socket: &Path, facts: &[String]) -> (Vec<f64>, Vec<f64>) {
    let stream = UnixStream::connect(socket).expect("connect");
    let mut to = stream.try_clone().expect("clone");
    let mut from = BufReader::new(stream);
    let (mut rtt, mut server) = (Vec::new(), Vec::new());
    for f in facts {
        let t = Instant::now();
        writeln!(to, "{f}").expect("write");
        let turn = read_turn(&mut from);
        rtt.push(t.elapsed().as_secs_f64() * 1e3);
        let ack = turn.last().expect("a reply");
        assert_eq!(ack["kind"].as_str(), Some("ack"), "{turn:?}");
        server.push(ack["elapsed_ms"].as_f64().unwrap_or(f64::NAN));
    }
    (rtt, server)
}

fn print_latencies(what: &str, rtt: &mut [f64], server: &mut [f64]) {
    println!(
        "  {what:<28}\n    round trip p50 {:>6.2} p99 {:>6.2} max {:>6.2} ms; daemon p50 {:>6.2} p99 {:>6.2} max {:>6.2} ms",
        percentile(rtt, 0.5),
        percentile(rtt, 0.99),
        percentile(rtt, 1.0),
        percentile(server, 0.5),
        percentile(server, 0.99),
        percentile(server, 1.0),
    );
}

fn isolation_part() {
    let n = 16;
    let count = env_usize("ISOLATION_FACTS", 400);
    let dir = std::env::temp_dir().join(format!("sr-bench-iso-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let world = grid_world(&dir, n);
    let journal = dir.join("journal");
    let socket = dir.join("s");
    println!("isolation: daemon --journal, {n} x {n} grid, {count} facts from one session, one per turn");
    let (_daemon, _log) = grid_daemon(&socket, &world, &["--journal", journal.to_str().expect("path")]);
    let facts = isolation_facts(n, 2 * count);
    let (mut rtt, mut server) = states(&socket, &facts[..count]);
    print_latencies("alone", &mut rtt, &mut server);
    // The other session: one command after another, each a new hypothesis (a synthesis of
    // seconds), until the daemon goes (the thread is not joined).
    let commands = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    {
        let socket = socket.clone();
        let commands = std::sync::Arc::clone(&commands);
        std::thread::spawn(move || {
            let stream = UnixStream::connect(&socket).expect("connect");
            let mut to = stream.try_clone().expect("clone");
            let mut from = BufReader::new(stream);
            for target in (n * n / 2..n * n).rev().filter(|t| t % n >= n / 2) {
                if writeln!(to, "go to module {target}").is_err() || read_turn(&mut from).is_empty() {
                    return;
                }
                commands.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        });
    }
    // Let the first synthesis start.
    std::thread::sleep(Duration::from_millis(500));
    let (mut rtt, mut server) = states(&socket, &facts[count..]);
    let ended = commands.load(std::sync::atomic::Ordering::Relaxed);
    print_latencies(
        &format!("while a session synthesizes ({ended} commands ended meanwhile)"),
        &mut rtt,
        &mut server,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn cancel_part() {
    let n = env_usize("CANCEL_GRID", 24);
    let afters: Vec<u64> = std::env::var("CANCEL_AFTER_MS")
        .unwrap_or_else(|_| "300,1000,3000".into())
        .split(',')
        .filter_map(|v| v.parse().ok())
        .collect();
    let dir = std::env::temp_dir().join(format!("sr-bench-cancel-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let world = grid_world(&dir, n);
    let socket = dir.join("s");
    println!(
        "cancel: daemon, {n} x {n} grid, \"go to module {}\", the client leaves mid-turn",
        n * n - 1
    );
    let (_daemon, log) = grid_daemon(&socket, &world, &[]);
    for after in afters {
        let stream = UnixStream::connect(&socket).expect("connect");
        let mut to = stream.try_clone().expect("clone");
        writeln!(to, "go to module {}", n * n - 1).expect("write");
        std::thread::sleep(Duration::from_millis(after));
        let left = Instant::now();
        let _ = stream.shutdown(std::net::Shutdown::Both);
        drop((stream, to));
        let line = loop {
            let l = log.recv_timeout(Duration::from_secs(600)).expect("a log line");
            if l.contains("the client left during turn") {
                break l;
            }
        };
        println!(
            "  left after {after:>5} ms: turn ended {:>7.1} ms later ({})",
            left.elapsed().as_secs_f64() * 1e3,
            line.rsplit("ended with ").next().unwrap_or("").trim()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    let parts = std::env::var("PROTOCOL_PART").unwrap_or_else(|_| "journal,daemon".into());
    let part = |name: &str| parts.split(',').any(|p| p == name);
    if part("journal") {
        journal_part();
    }
    if part("daemon") {
        daemon_part();
    }
    if part("isolation") {
        isolation_part();
    }
    if part("cancel") {
        cancel_part();
    }
}
