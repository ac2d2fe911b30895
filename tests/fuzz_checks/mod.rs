//! What every input must satisfy, shared by the AFL targets (`fuzz/src/*.rs`) and the seed
//! smoke test (`tests/fuzz_seeds.rs`): no panic (AFL records a panic as a crash), an error
//! position inside the text and a short quote, and the round trips.

use specrepair::adapters;
use specrepair::dialogue::{Dialogue, MAX_LINE_BYTES};
use specrepair::language::Grammar;
use specrepair::protocol::{daemon, journal};
use specrepair::spec::{slugsin, structured};
use specrepair::world::World;

/// Error positions lie inside the text: a line that exists, a column at most one past its end.
fn position_inside(text: &str, line: usize, column: usize) {
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        line >= 1 && line <= lines.len().max(1),
        "line {line} of {}",
        lines.len()
    );
    let len = lines.get(line - 1).map_or(0, |l| l.chars().count());
    assert!(column >= 1 && column <= len + 1, "column {column} of {len}");
}

/// Messages stay short and printable whatever the input.
fn message_ok(message: &str) {
    assert!(
        message.chars().count() < 400,
        "long message: {} chars",
        message.chars().count()
    );
    assert!(
        !message.chars().any(char::is_control),
        "control character in {message:?}"
    );
}

/// `.slugsin`: parse; a spec read back from its own text is the same spec.
pub fn slugsin(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match slugsin::parse(text) {
        Ok(spec) => {
            let again = slugsin::parse(&slugsin::write(&spec)).expect("written slugsin reads back");
            assert_eq!(again, spec, "slugsin round trip");
        }
        Err(e) => {
            position_inside(text, e.line, e.column);
            message_ok(&e.to_string());
        }
    }
}

/// Structured slugs: compile; what compiles reads back as slugsin (the `compile` → `synth`
/// invariant), and the exporter's text compiles again.
pub fn structured(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match structured::parse(text) {
        Ok(spec) => {
            let back = slugsin::parse(&slugsin::write(&spec)).expect("compiled slugsin reads back");
            assert_eq!(back, spec, "compile then slugsin round trip");
            let exported = structured::write(&spec);
            if let Err(e) = structured::parse(&exported) {
                panic!("exported text does not compile: {e}\n{exported}");
            }
        }
        Err(e) => {
            position_inside(text, e.line, e.column);
            message_ok(&e.to_string());
        }
    }
}

/// Whether `text` has no control characters but newlines.
fn printable_lines(text: &str) -> bool {
    !text.chars().any(|c| c.is_control() && c != '\n')
}

/// A message of several lines (a TOML error shows the offending line) fit for a terminal: not
/// empty, no control characters but newlines, and not quoting kilobytes of the input.
fn lines_ok(message: &str) {
    assert!(!message.trim().is_empty(), "empty error");
    assert!(printable_lines(message), "control character in {message:?}");
    assert!(message.len() < 2000, "{} bytes of error", message.len());
}

/// World files: what loads is a world whose regions can be found by id; what does not load
/// says why, shortly.
pub fn world(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match World::from_toml(text) {
        Ok(w) => {
            // A world that loads is one the dialogue can start in.
            assert!(!w.regions().is_empty() || w.robot_region().is_none());
            for r in w.regions() {
                assert_eq!(w.region_index(&r.id).map(|i| &w.regions()[i].id), Some(&r.id));
                // A goal attitude that loads is a unit quaternion.
                if let Some(q) = r.goal_attitude {
                    let norm2: f64 = q.iter().map(|v| v * v).sum();
                    assert!((norm2 - 1.0).abs() < 1e-9, "{q:?}");
                }
            }
        }
        Err(e) => lines_ok(&e.to_string()),
    }
}

/// Journal lines: what parses writes back as a line that parses to the same entry.
pub fn journal(data: &[u8]) {
    match journal::parse_line(data) {
        Ok(learned) => {
            let again = journal::line(&learned);
            assert!(again.ends_with('\n'));
            assert_eq!(journal::parse_line(again.trim_end().as_bytes()).ok(), Some(learned));
        }
        Err(e) => {
            assert!(e.starts_with("not a journal entry"), "{e}");
            message_ok(&e);
        }
    }
}

/// The daemon's replies as `connect` reads them: a reply or a short error.
pub fn reply(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(e) = daemon::parse_line(text) {
        message_ok(&e);
    }
}

/// Protocol lines: a session in the seven-module world, one input line per line of `data`
/// (at most eight, each as `serve` reads it, any bytes). Every line's turn ends exactly once,
/// with its last reply, and no reply carries a control character.
pub fn session(data: &[u8]) {
    let world = World::from_toml(include_str!("../../specs/worlds/iss.toml")).expect("iss world");
    let mut d = Dialogue::new(Grammar::builtin(), world, None).expect("dialogue");
    for line in data.split(|b| *b == b'\n').take(8) {
        if line.len() > MAX_LINE_BYTES {
            continue;
        }
        let mut replies = Vec::new();
        d.handle_bytes(line, &mut |r| replies.push(r));
        let ends: Vec<bool> = replies.iter().map(|r| r.end_of_turn).collect();
        assert_eq!(ends.iter().filter(|e| **e).count(), 1, "turn ends {ends:?}");
        assert_eq!(ends.last(), Some(&true), "the last reply ends the turn");
        for r in &replies {
            assert!(printable_lines(&r.text), "control character in {:?}", r.text);
        }
        if d.wants_quit() {
            break;
        }
    }
}

/// The PyBullet bridge's replies: a JSON line whose robot state
/// (`adapters::read_state`) is finite with a unit attitude, or a short, printable
/// protocol violation.
pub fn bridge(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(value) = serde_json::from_str::<serde_json::Value>(text) else {
        return;
    };
    match adapters::read_state(&value) {
        Ok(s) => {
            let numbers = [s.time_s]
                .into_iter()
                .chain(s.position_iss.iter().copied())
                .chain(s.velocity_iss.iter().copied())
                .chain(s.omega_body.iter().copied());
            assert!(numbers.into_iter().all(f64::is_finite), "non-finite state {s:?}");
            let n = s.attitude_iss_from_body.quaternion().norm();
            assert!((n - 1.0).abs() < 1e-9, "attitude of norm {n}");
        }
        Err(e) => message_ok(&e.to_string()),
    }
}
