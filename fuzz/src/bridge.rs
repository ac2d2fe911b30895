//! AFL target: see `tests/fuzz_checks` (`bridge`) for what each input must satisfy.

#[path = "../../tests/fuzz_checks/mod.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

fn main() {
    afl::fuzz!(|data: &[u8]| checks::bridge(data));
}
