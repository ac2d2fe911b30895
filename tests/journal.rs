//! `serve --journal`: facts survive the process, a torn last line is cut, bad lines are
//! errors, and `kill -9` at any moment loses no acknowledged fact. Real processes throughout.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_specrepair");

fn world() -> String {
    format!("{}/specs/worlds/iss-full.toml", env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("specrepair-journal-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every pair of iss-full's 16 regions once (120 facts, holding or not), as sentences (by
/// region id, which the world's names and aliases cover) and as journal lines.
fn facts() -> Vec<(String, serde_json::Value)> {
    let w = specrepair::world::World::load(world()).expect("world");
    let regions: Vec<&str> = w.regions().iter().map(|r| r.id.as_str()).collect();
    let mut out = vec![];
    for (i, a) in regions.iter().enumerate() {
        for (j, b) in regions.iter().enumerate().skip(i + 1) {
            let holds = (i + j) % 3 != 0;
            let sentence = if holds {
                format!("{a} is connected to {b}")
            } else {
                format!("{a} is not connected to {b}")
            };
            out.push((
                sentence,
                serde_json::json!({"entry": "connected", "a": a, "b": b, "holds": holds}),
            ));
        }
    }
    out
}

fn serve(journal: &Path, input: &str) -> Output {
    let mut child = Command::new(BIN)
        .args(["serve", "--json", "--world", &world(), "--journal"])
        .arg(journal)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A process that refuses its journal exits without reading its input.
    let _ = child.stdin.take().unwrap().write_all(input.as_bytes());
    child.wait_with_output().unwrap()
}

fn replies(out: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The fact lines `:world` lists (after the header and the regions line).
fn world_facts(journal: &Path) -> Vec<String> {
    let out = serve(journal, ":world\n");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = replies(&out);
    assert_eq!(r.len(), 1, "{r:?}");
    r[0]["text"]
        .as_str()
        .unwrap()
        .lines()
        .skip(2)
        .map(str::to_string)
        .collect()
}

fn journal_lines(journal: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(journal)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn facts_survive_the_process_and_reset_is_journaled() {
    let d = tmp("survive");
    let j = d.join("j.jsonl");
    let facts = facts();
    let n = 30;
    let input: String = facts[..n].iter().map(|(s, _)| format!("{s}\n")).collect();
    let out = serve(&j, &input);
    assert!(out.status.success());
    let acks: Vec<String> = replies(&out)
        .iter()
        .map(|r| {
            assert_eq!(r["kind"], "ack", "{r}");
            r["text"].as_str().unwrap().trim_start_matches("ok: ").to_string()
        })
        .collect();
    assert_eq!(acks.len(), n);
    // The journal holds them, in order, one line each.
    let lines = journal_lines(&j);
    assert_eq!(lines, facts[..n].iter().map(|(_, l)| l.clone()).collect::<Vec<_>>());
    // A fresh process knows all of them (the world file knows none; the dock's place is
    // in the world file).
    let listed = world_facts(&j);
    for a in &acks {
        assert!(listed.contains(a), "{a:?} missing from {listed:?}");
    }
    assert_eq!(listed.len(), n + 1, "{listed:?}");
    // :reset is journaled, and replayed: the world is the world file's again.
    let out = serve(&j, ":reset\nkibo is connected to harmony\n");
    assert!(out.status.success());
    assert_eq!(journal_lines(&j).last().unwrap()["entry"], "connected");
    assert_eq!(journal_lines(&j)[n]["entry"], "reset");
    let listed = world_facts(&j);
    assert_eq!(
        listed,
        [
            "the kibo capsule is connected to the harmony capsule",
            "the dock is in the kibo capsule"
        ]
    );
}

#[test]
fn a_torn_last_line_is_cut_and_reported() {
    let d = tmp("torn");
    let j = d.join("j.jsonl");
    let good = "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"harmony\",\"holds\":true}\n";
    for torn in ["{\"entry\":\"connec", "{\"entry\":\"reset\"}", "garbage\n"] {
        std::fs::write(&j, format!("{good}{torn}")).unwrap();
        let out = serve(&j, "harmony is connected to columbus\n");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("torn last line 2") && err.contains(&format!("byte offset {}", good.len())),
            "{err}"
        );
        // Cut, and the next append is a line of its own.
        let lines = journal_lines(&j);
        assert_eq!(lines.len(), 2, "{torn:?}: {lines:?}");
        assert_eq!(lines[1]["b"], "columbus");
        // Nothing torn any more.
        let out = serve(&j, ":world\n");
        assert!(String::from_utf8_lossy(&out.stderr).is_empty());
        assert_eq!(world_facts(&j).len(), 3);
    }
}

#[test]
fn bad_journal_lines_are_errors_naming_the_line() {
    let d = tmp("bad");
    let j = d.join("j.jsonl");
    let good = "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"harmony\",\"holds\":true}\n";
    let cases = [
        // Not an entry, in the middle.
        (format!("{good}not json\n{good}"), "line 2: not a journal entry"),
        (
            format!("{good}{{\"entry\":\"teleport\"}}\n{good}"),
            "line 2: not a journal entry",
        ),
        // An entry the world file cannot hold: a region it does not have.
        (
            format!("{good}{good}{{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"mir\",\"holds\":true}}\n"),
            "line 3: connected(kibo, mir) does not fit the world iss-full",
        ),
        (
            "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"kibo\",\"holds\":true}\n".to_string(),
            "line 1: connected(kibo, kibo) does not fit",
        ),
    ];
    for (text, want) in cases {
        std::fs::write(&j, &text).unwrap();
        let out = serve(&j, ":world\n");
        assert!(!out.status.success(), "{text:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want) && err.contains("j.jsonl"), "{text:?}: {err}");
        assert!(out.stdout.is_empty());
        // The journal is left as it was.
        assert_eq!(std::fs::read_to_string(&j).unwrap(), text);
    }
}

/// `kill -9` while facts stream in: every fact acknowledged on stdout before the kill is in
/// the world of the next process.
#[test]
fn kill_9_loses_no_acknowledged_fact() {
    let d = tmp("kill");
    let facts = facts();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut total_acked = 0;
    for iteration in 0..20 {
        let j = d.join(format!("j{iteration}.jsonl"));
        let mut child = Command::new(BIN)
            .args(["serve", "--json", "--world", &world(), "--journal"])
            .arg(&j)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut stdin = child.stdin.take().unwrap();
        let input: Vec<String> = facts.iter().map(|(s, _)| format!("{s}\n")).collect();
        let writer = std::thread::spawn(move || {
            for l in input {
                if stdin.write_all(l.as_bytes()).is_err() {
                    return;
                }
            }
        });
        // Read acknowledgements until a pseudo-random number of them has arrived (fewer than
        // all), then kill: the kill lands while later facts are being journaled.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let stop_after = (seed % facts.len() as u64) as usize;
        let mut reader = BufReader::new(child.stdout.take().unwrap());
        let mut acked = 0usize;
        let mut line = String::new();
        while acked < stop_after {
            line.clear();
            if reader.read_line(&mut line).unwrap() == 0 {
                break;
            }
            let r: serde_json::Value = serde_json::from_str(&line).unwrap();
            assert_eq!(r["kind"], "ack", "{r}");
            acked += 1;
        }
        child.kill().unwrap();
        child.wait().unwrap();
        // Replies already on the pipe were written before the kill: acknowledged too.
        loop {
            line.clear();
            if reader.read_line(&mut line).unwrap_or(0) == 0 {
                break;
            }
            if line.contains("\"kind\":\"ack\"") {
                acked += 1;
            }
        }
        let _ = writer.join();
        let listed = world_facts(&j);
        // Every listed fact but the dock's came from the journal, in order.
        assert!(
            listed.len() > acked,
            "iteration {iteration}: {acked} acknowledged, {} known after restart",
            listed.len() - 1
        );
        let lines = journal_lines(&j);
        assert!(lines.len() >= acked);
        for (k, l) in lines.iter().enumerate() {
            assert_eq!(*l, facts[k].1, "iteration {iteration}, line {}", k + 1);
        }
        total_acked += acked;
    }
    assert!(total_acked > 0);
}

/// `source` round-trips: the person's facts are written without it (as every journal before
/// the field), observations with `"source":"observed"`; a line without it, or with
/// `"person"`, is the person's; replaying restores the sources.
#[test]
fn the_source_of_a_fact_round_trips() {
    use specrepair::dialogue::Learned;
    use specrepair::protocol::journal::{line, parse_line};
    use specrepair::world::{Atom, Source};
    let kc = Atom::connected("kibo", "columbus").fails();
    let person = Learned::Fact(kc.clone());
    let seen = Learned::Observed(kc.clone());
    assert_eq!(
        line(&person),
        "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false}\n"
    );
    assert_eq!(
        line(&seen),
        "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false,\"source\":\"observed\"}\n"
    );
    let laptop = Atom::object_in("laptop", "kibo").holds();
    for l in [
        person.clone(),
        seen.clone(),
        Learned::Fact(laptop.clone()),
        Learned::Observed(laptop),
        Learned::Reset,
    ] {
        assert_eq!(parse_line(line(&l).trim_end().as_bytes()), Ok(l.clone()), "{l}");
    }
    let with = |source: &str| {
        format!("{{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false,\"source\":{source}}}")
    };
    assert_eq!(parse_line(with("\"person\"").as_bytes()), Ok(person));
    assert_eq!(parse_line(with("\"observed\"").as_bytes()), Ok(seen));
    for bad in ["\"file\"", "\"dream\"", "true"] {
        assert!(parse_line(with(bad).as_bytes()).is_err(), "{bad}");
    }
    // Replayed, an observation keeps its source, and outranks a later line of the person's
    // that contradicts it (which the robot never writes, but a hand-edited journal may hold).
    let d = tmp("source");
    let j = d.join("j.jsonl");
    let old = "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"harmony\",\"holds\":true}\n";
    let observed =
        "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false,\"source\":\"observed\"}\n";
    let contrary = "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":true}\n";
    std::fs::write(&j, format!("{old}{observed}{contrary}")).unwrap();
    let opened = specrepair::protocol::Journal::open(&j).unwrap();
    let w = specrepair::world::World::load(world()).unwrap();
    let robot = specrepair::protocol::Robot::new(w, Some(opened)).unwrap();
    let w = robot.world();
    assert_eq!(w.source(&Atom::connected("kibo", "harmony")), Some(Source::Person));
    assert_eq!(w.source(&Atom::connected("kibo", "columbus")), Some(Source::Observed));
    assert!(w.known_facts().contains(&Atom::connected("kibo", "columbus").fails()));
}

/// A process that replays an observation lists it apart in `:world`, keeps it against the
/// person's word (saying so, recording nothing), and records the rest of the line.
#[test]
fn a_replayed_observation_outranks_the_person() {
    let d = tmp("observed");
    let j = d.join("j.jsonl");
    let observed =
        "{\"entry\":\"connected\",\"a\":\"kibo\",\"b\":\"columbus\",\"holds\":false,\"source\":\"observed\"}\n";
    std::fs::write(&j, observed).unwrap();
    let out = serve(&j, "kibo is connected to columbus and kibo is connected to harmony\n");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = replies(&out);
    let texts: Vec<(&str, &str)> = r
        .iter()
        .map(|x| (x["kind"].as_str().unwrap(), x["text"].as_str().unwrap()))
        .collect();
    assert_eq!(texts.len(), 2, "{texts:?}");
    assert_eq!(texts[0].0, "info", "{texts:?}");
    assert_eq!(
        texts[0].1,
        "i keep what i saw in flight: the kibo capsule is not connected to the columbus capsule"
    );
    assert_eq!(texts[1].0, "ack", "{texts:?}");
    let lines = journal_lines(&j);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!(lines[1]["b"], "harmony");
    let listed = world_facts(&j);
    let seen: Vec<&String> = listed.iter().filter(|l| l.starts_with("seen in flight: ")).collect();
    assert_eq!(seen.len(), 1, "{listed:?}");
    assert_eq!(
        seen[0],
        "seen in flight: the kibo capsule is not connected to the columbus capsule"
    );
    assert_eq!(listed.last(), Some(seen[0]), "seen in flight comes last: {listed:?}");
}
