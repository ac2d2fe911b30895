//! What every input must satisfy, shared by the AFL targets (`fuzz/src/*.rs`) and the seed
//! smoke test (`tests/fuzz_seeds.rs`): no panic (AFL records a panic as a crash), an error
//! position inside the text and a short quote, and the round trips.

use specrepair::spec::{slugsin, structured};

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
