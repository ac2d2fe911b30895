//! Property tests for the parsers that `tests/fuzz_seeds.rs` and `tests/language_props.rs`
//! do not cover: world files (`World::from_toml`) and journal lines
//! (`protocol::journal::parse_line`). Mutated copies of the shipped worlds and of real journal
//! lines never panic; what they yield is either a world or journal entry that writes back and
//! reads again the same, or an error that is short, printable and (for TOML syntax) says where
//! — the checks of the fuzz targets (`tests/fuzz_checks`), on mutations of real inputs.

#[allow(dead_code)] // the world and journal checks only
mod fuzz_checks;

use proptest::prelude::*;
use specrepair::world::World;

const WORLDS: [&str; 4] = [
    include_str!("../specs/worlds/kibo-harmony-columbus.toml"),
    include_str!("../specs/worlds/iss.toml"),
    include_str!("../specs/worlds/iss-full.toml"),
    include_str!("../specs/worlds/iss-bays.toml"),
];

const JOURNAL_LINES: [&str; 4] = [
    r#"{"entry":"connected","a":"kibo","b":"harmony","holds":true}"#,
    r#"{"entry":"connected","a":"harmony","b":"columbus","holds":false}"#,
    r#"{"entry":"object_in","object":"laptop","region":"columbus","holds":true}"#,
    r#"{"entry":"reset"}"#,
];

/// One edit of a text: delete, insert or replace a few bytes at a position (as a fraction of
/// the length, so the same strategy serves every text), or cut the text there.
#[derive(Clone, Debug)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, String),
    Replace(f64, String),
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    let junk = prop_oneof![
        Just("=".to_string()),
        Just("\"".to_string()),
        Just("[[".to_string()),
        Just("]".to_string()),
        Just("\n".to_string()),
        Just("\u{1b}[31m".to_string()),
        Just("{".to_string()),
        Just("\\u0000".to_string()),
        Just("9".repeat(400)),
        "[ -~]{0,8}",
        any::<char>().prop_map(|c| c.to_string()),
    ];
    prop_oneof![
        (0.0..1.0f64, 1usize..12).prop_map(|(at, n)| Edit::Delete(at, n)),
        (0.0..1.0f64, junk.clone()).prop_map(|(at, s)| Edit::Insert(at, s)),
        (0.0..1.0f64, junk).prop_map(|(at, s)| Edit::Replace(at, s)),
        (0.0..1.0f64).prop_map(Edit::Truncate),
    ]
}

/// `text` with `edits` applied (positions moved to character boundaries).
fn apply(text: &str, edits: &[Edit]) -> String {
    let mut t = text.to_string();
    let at = |t: &str, f: f64| -> usize {
        let mut i = ((t.len() as f64) * f) as usize;
        while i < t.len() && !t.is_char_boundary(i) {
            i += 1;
        }
        i.min(t.len())
    };
    let end = |t: &str, mut i: usize| -> usize {
        i = i.min(t.len());
        while i < t.len() && !t.is_char_boundary(i) {
            i += 1;
        }
        i
    };
    for e in edits {
        match e {
            Edit::Delete(f, n) => {
                let i = at(&t, *f);
                let j = end(&t, i + n);
                t.replace_range(i..j, "");
            }
            Edit::Insert(f, s) => {
                let i = at(&t, *f);
                t.insert_str(i, s);
            }
            Edit::Replace(f, s) => {
                let i = at(&t, *f);
                let j = end(&t, i + s.len());
                t.replace_range(i..j, s);
            }
            Edit::Truncate(f) => {
                let i = at(&t, *f);
                t.truncate(i);
            }
        }
    }
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mutated_world_files_load_or_say_why(w in 0..WORLDS.len(), edits in prop::collection::vec(edit(), 1..4)) {
        fuzz_checks::world(apply(WORLDS[w], &edits).as_bytes());
    }

    #[test]
    fn mutated_journal_lines_parse_or_say_why(k in 0..JOURNAL_LINES.len(), edits in prop::collection::vec(edit(), 1..3)) {
        fuzz_checks::journal(apply(JOURNAL_LINES[k], &edits).as_bytes());
    }

    /// Bytes that are not UTF-8 are an error, never a panic.
    #[test]
    fn journal_lines_of_any_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        fuzz_checks::journal(&bytes);
    }
}

/// A TOML syntax error in a world file says where (line and column).
#[test]
fn world_syntax_errors_say_where() {
    let text = WORLDS[0].replacen("name = ", "name == ", 1);
    let e = World::from_toml(&text).expect_err("broken TOML").to_string();
    assert!(e.contains("line") && e.contains("column"), "{e}");
}
