//! The module arrows of `ARCHITECTURE.md`, checked on the source: every `crate::<module>`
//! path in `src/<module>/` (a `use` line or a path in code) must be an arrow the design allows,
//! or one of the known exceptions listed here and there. A new dependency between modules
//! fails this test until the design (and this table) says it is meant.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// May-use arrows between the top-level modules (`main.rs` may use all of them).
const ARROWS: &[(&str, &[&str])] = &[
    (
        "protocol",
        &[
            "dialogue", "repair", "language", "executor", "adapters", "sim", "spec", "gr1", "world",
        ],
    ),
    ("dialogue", &["repair", "language", "executor", "spec", "gr1", "world"]),
    // The command types (`language::Command`, `Target`) are what repair is asked to do.
    ("repair", &["language", "spec", "gr1", "world"]),
    ("language", &["world"]),
    ("executor", &["sim", "spec", "gr1", "world"]),
    // `spec::shortened` quotes a bridge's reply in an error.
    ("adapters", &["executor", "sim", "spec", "world"]),
    ("sim", &[]),
    // `spec::robot` builds the robot's specification from a world model.
    ("spec", &["world"]),
    ("gr1", &["spec"]),
    ("world", &[]),
];

/// Arrows the code has that the design does not want (ARCHITECTURE.md, "Module arrows").
/// None today: plant ownership moved to `executor` (`PlantFactory`), the `Simulator` trait, the
/// built-in simulator and `NOZZLES` to `sim`.
const KNOWN_EXCEPTIONS: &[(&str, &str)] = &[];

/// Modules that do no IO: no files, sockets, processes or async runtime.
const NO_IO: &[&str] = &["dialogue", "repair", "gr1", "spec"];

fn sources(dir: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
        }
    }
}

/// The code of a source file without comments (line comments and doc comments), so that a
/// module named in documentation is not a dependency.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules that `text` names as `crate::<module>`.
fn used_modules(text: &str) -> BTreeSet<String> {
    let code = code(text);
    let mut out = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        let tail = &rest[i + "crate::".len()..];
        let name: String = tail
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.insert(name);
        }
        rest = tail;
    }
    out
}

#[test]
fn module_arrows_hold() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let allowed: BTreeMap<&str, &[&str]> = ARROWS.iter().copied().collect();
    let mut broken = Vec::new();
    let mut exceptions_seen = BTreeSet::new();
    for (module, arrows) in &allowed {
        let mut files = Vec::new();
        let dir = src.join(module);
        if dir.is_dir() {
            sources(&dir, &mut files);
        }
        let single = src.join(format!("{module}.rs"));
        if single.is_file() {
            files.push((single.display().to_string(), std::fs::read_to_string(&single).unwrap()));
        }
        assert!(!files.is_empty(), "no sources for module {module}");
        for (file, text) in &files {
            for used in used_modules(text) {
                if used == *module || arrows.contains(&used.as_str()) {
                    continue;
                }
                if KNOWN_EXCEPTIONS.contains(&(module, used.as_str())) {
                    exceptions_seen.insert((module.to_string(), used));
                    continue;
                }
                broken.push(format!("{file}: {module} uses crate::{used}"));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "arrows the design does not allow:\n{}",
        broken.join("\n")
    );
    // An exception that the code no longer needs is removed from the list (and the design).
    for (from, to) in KNOWN_EXCEPTIONS {
        assert!(
            exceptions_seen.contains(&(from.to_string(), to.to_string())),
            "{from} no longer uses {to}: remove the exception here and in ARCHITECTURE.md"
        );
    }
}

#[test]
fn pure_modules_do_no_io() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let forbidden = [
        "std::fs",
        "std::net",
        "std::process",
        "std::os::unix::net",
        "tokio",
        "File::",
    ];
    let mut found = Vec::new();
    for module in NO_IO {
        let mut files = Vec::new();
        sources(&src.join(module), &mut files);
        for (file, text) in &files {
            // Unit tests may write scratch files.
            let body = code(text);
            let body = body.split("#[cfg(test)]").next().unwrap_or("");
            for f in forbidden {
                if body.contains(f) {
                    found.push(format!("{file}: {f}"));
                }
            }
        }
    }
    assert!(found.is_empty(), "IO in a module that does none:\n{}", found.join("\n"));
}

#[test]
fn the_checker_sees_paths_and_ignores_comments() {
    let text = "use crate::spec::Expr;\n// crate::protocol in a comment\nfn f() { crate::world::World::iss(); }\n";
    let used: Vec<String> = used_modules(text).into_iter().collect();
    assert_eq!(used, ["spec", "world"]);
}

/// Nothing the project builds, tests or runs reads the workplace's reference folder beside the
/// repository (a user has only the repository: what the tests need is vendored under
/// `tests/data/`). Every file of the code, the tests, the benches, the fuzz targets, the
/// scripts, the bridge and CI is checked for a path into it, comments included (a comment that
/// names such a path is a recipe for reading it).
#[test]
fn nothing_reads_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Built from parts, so that this file does not match itself.
    let outside = ["..", "/", "shared"].concat();
    let mut files = Vec::new();
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if path.is_dir() {
                if !matches!(name, "target" | "out" | ".venv" | "__pycache__") {
                    walk(&path, out);
                }
            } else if path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| matches!(e, "rs" | "sh" | "py" | "toml"))
                || name == "run"
            {
                out.push(path);
            }
        }
    }
    for dir in [
        "src", "tests", "benches", "fuzz", "scripts", "adapters", ".ci", "grammar", "specs",
    ] {
        walk(&root.join(dir), &mut files);
    }
    files.push(root.join("Cargo.toml"));
    assert!(files.len() > 50, "found only {} files to check", files.len());
    let reading: Vec<String> = files
        .iter()
        .filter(|f| std::fs::read_to_string(f).is_ok_and(|t| t.contains(&outside)))
        .map(|f| f.display().to_string())
        .collect();
    assert!(reading.is_empty(), "these files name {outside}: {reading:?}");
}
