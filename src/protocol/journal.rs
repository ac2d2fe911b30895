//! The journal: what the robot learned, one JSON line per fact or `:reset`, appended and
//! synced to disk before the reply that acknowledges it is written, and replayed on start.
//!
//! Lines (`PROTOCOL.md`, "Journal"):
//!
//! ```text
//! {"entry":"connected","a":"kibo","b":"harmony","holds":true}
//! {"entry":"object_in","object":"laptop","region":"columbus","holds":false}
//! {"entry":"connected","a":"kibo","b":"columbus","holds":false,"source":"observed"}
//! {"entry":"reset"}
//! ```
//!
//! `source` says where a fact came from: `"observed"` (seen in flight), or `"person"` (stated,
//! or an answer), which is what a line without it means; the person's facts are written
//! without it.
//!
//! A last line that was cut short by a crash (no trailing newline, or not a journal entry) is
//! torn: [`Journal::open`] reports it and truncates the file before it, so later appends stay
//! valid. Any other bad line is an error naming its line number.

use crate::dialogue::Learned;
use crate::world::{Atom, Fact, Source};
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(tag = "entry", rename_all = "snake_case", deny_unknown_fields)]
enum Line {
    Connected {
        a: String,
        b: String,
        holds: bool,
        #[serde(default, skip_serializing_if = "Origin::is_person")]
        source: Origin,
    },
    ObjectIn {
        object: String,
        region: String,
        holds: bool,
        #[serde(default, skip_serializing_if = "Origin::is_person")]
        source: Origin,
    },
    Reset,
}

/// A journal line's `source`: the sources a journal records (the world file's facts are in
/// the world file).
#[derive(Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
enum Origin {
    #[default]
    Person,
    Observed,
}

impl Origin {
    fn is_person(&self) -> bool {
        *self == Origin::Person
    }
}

impl Line {
    fn of(learned: &Learned) -> Line {
        let Some((Fact { atom, holds }, source)) = learned.fact() else {
            return Line::Reset;
        };
        let source = match source {
            Source::Observed => Origin::Observed,
            Source::Person | Source::File => Origin::Person,
        };
        match atom {
            Atom::Connected(a, b) => Line::Connected {
                a: a.clone(),
                b: b.clone(),
                holds: *holds,
                source,
            },
            Atom::ObjectIn(o, r) => Line::ObjectIn {
                object: o.clone(),
                region: r.clone(),
                holds: *holds,
                source,
            },
        }
    }

    fn learned(self) -> Learned {
        let (fact, source) = match self {
            Line::Connected { a, b, holds, source } => (
                Fact {
                    atom: Atom::Connected(a, b),
                    holds,
                },
                source,
            ),
            Line::ObjectIn {
                object,
                region,
                holds,
                source,
            } => (
                Fact {
                    atom: Atom::ObjectIn(object, region),
                    holds,
                },
                source,
            ),
            Line::Reset => return Learned::Reset,
        };
        match source {
            Origin::Person => Learned::Fact(fact),
            Origin::Observed => Learned::Observed(fact),
        }
    }
}

/// The JSON line (with its newline) that records `learned`.
pub fn line(learned: &Learned) -> String {
    // Plain strings and Booleans: serializing cannot fail.
    let mut s = serde_json::to_string(&Line::of(learned)).unwrap_or_default();
    s.push('\n');
    s
}

/// Parses one journal line (without its newline). An error quotes at most
/// [`crate::spec::MAX_QUOTED_CHARS`] characters of the parser's message, control characters
/// escaped.
pub fn parse_line(bytes: &[u8]) -> Result<Learned, String> {
    serde_json::from_slice::<Line>(bytes).map(Line::learned).map_err(|e| {
        format!(
            "not a journal entry ({})",
            crate::spec::shortened(&e.to_string(), crate::spec::MAX_QUOTED_CHARS)
        )
    })
}

/// A torn last line that [`Journal::open`] cut off.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Torn {
    /// Byte offset of the torn line: the journal's new length.
    pub offset: u64,
    /// Its length in bytes (newline included, if it had one).
    pub len: usize,
    /// Its line number (from 1).
    pub line: usize,
}

/// An open journal, appending.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
}

/// What [`Journal::open`] found.
#[derive(Debug)]
pub struct Opened {
    /// The journal, ready to append.
    pub journal: Journal,
    /// Its entries in order, with their line numbers (from 1), to replay.
    pub entries: Vec<(usize, Learned)>,
    /// The torn last line that was cut off, if there was one.
    pub torn: Option<Torn>,
}

impl Journal {
    /// Opens (creating it if need be) the journal at `path` and reads its entries. A torn last
    /// line is cut off (the file is truncated before it) and returned in [`Opened::torn`]; any
    /// other line that is not an entry is an error naming the path and the line number.
    pub fn open(path: &Path) -> Result<Opened, String> {
        let at = |e: std::io::Error| format!("journal {}: {e}", path.display());
        let mut file = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(path)
            .map_err(at)?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(at)?;
        let mut entries = Vec::new();
        let mut torn = None;
        let mut offset = 0usize;
        let mut number = 0usize;
        while offset < bytes.len() {
            number += 1;
            let rest = &bytes[offset..];
            let (body, len, complete) = match rest.iter().position(|&b| b == b'\n') {
                Some(i) => (&rest[..i], i + 1, true),
                None => (rest, rest.len(), false),
            };
            let last = offset + len == bytes.len();
            // An incomplete line is always the last one; a bad line is torn only there.
            match parse_line(body) {
                Ok(l) if complete => entries.push((number, l)),
                Err(e) if !last => return Err(format!("journal {} line {number}: {e}", path.display())),
                _ => {
                    torn = Some(Torn {
                        offset: offset as u64,
                        len,
                        line: number,
                    })
                }
            }
            offset += len;
        }
        if let Some(t) = &torn {
            file.set_len(t.offset).map_err(at)?;
            file.sync_all().map_err(at)?;
        }
        Ok(Opened {
            journal: Journal {
                file,
                path: path.to_path_buf(),
            },
            entries,
            torn,
        })
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `learned` as one line and syncs it to disk; when this returns `Ok` the entry
    /// survives a crash.
    pub fn append(&mut self, learned: &Learned) -> Result<(), String> {
        let text = line(learned);
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.sync_data())
            .map_err(|e| format!("journal {}: cannot record: {e}", self.path.display()))
    }

    /// Syncs everything appended so far (appends already do; this is for shutdown).
    pub fn flush(&mut self) -> Result<(), String> {
        self.file
            .sync_all()
            .map_err(|e| format!("journal {}: {e}", self.path.display()))
    }
}
