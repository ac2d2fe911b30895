//! Smoke test of the fuzz targets: every committed seed and every regression input found by
//! fuzzing (`fuzz/seeds/`, `fuzz/regressions/`) passes the targets' checks. The fuzzing itself
//! runs from `scripts/fuzz.sh`, not in the test suite.

mod fuzz_checks;

use std::path::Path;

fn inputs(dir: &str) -> Vec<(String, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(dir);
    let Ok(entries) = std::fs::read_dir(&root) else {
        return Vec::new();
    };
    let mut out: Vec<(String, Vec<u8>)> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    out.sort();
    out
}

/// A fuzz target's check: panics on a finding.
type Check = fn(&[u8]);

#[test]
fn seeds_and_regressions_pass_the_fuzz_checks() {
    let targets: [(&str, Check); 7] = [
        ("slugsin", fuzz_checks::slugsin),
        ("structured", fuzz_checks::structured),
        ("world", fuzz_checks::world),
        ("journal", fuzz_checks::journal),
        ("reply", fuzz_checks::reply),
        ("session", fuzz_checks::session),
        ("bridge", fuzz_checks::bridge),
    ];
    for (target, check) in targets {
        let seeds = inputs(&format!("seeds/{target}"));
        assert!(seeds.len() >= 5, "{target}: only {} seeds", seeds.len());
        for (name, data) in seeds.iter().chain(&inputs(&format!("regressions/{target}"))) {
            let r = std::panic::catch_unwind(|| check(data));
            assert!(r.is_ok(), "{target} check failed on {name}");
        }
    }
}
