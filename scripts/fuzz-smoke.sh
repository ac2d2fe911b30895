#!/usr/bin/env bash
# CI's short run of the coverage-guided fuzzers (fuzz/README.md, "Smoke run in CI"): builds
# every target in fuzz/ with cargo-afl's instrumentation, cheaply (profile `fuzzsmoke`, opt-level
# 1), fuzzes each one from its committed seeds for a few seconds, and fails if any of them saves
# a crash or a hang. Installs cargo-afl (the version fuzz/Cargo.lock pins for `afl`) into the
# normal cargo bin directory and builds its AFL++ when they are missing.
#
#   scripts/fuzz-smoke.sh [TARGET...]      # default: all seven
#
#   SPECREPAIR_SKIP_FUZZ_SMOKE=1   skip the whole step (exit 0, with a message)
#   FUZZ_SMOKE_SECONDS=N           seconds per target (default 15)
#   FUZZ_SMOKE_OPT_LEVEL=N         AFL_OPT_LEVEL of the build (default 1)
#
# Findings stay in fuzz/out/smoke/TARGET (ignored by git); a crash or hang found: copy the input
# to fuzz/regressions/TARGET/, fix it, add a regression test (as for scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

if [ -n "${SPECREPAIR_SKIP_FUZZ_SMOKE:-}" ] && [ "${SPECREPAIR_SKIP_FUZZ_SMOKE}" != 0 ]; then
    echo "fuzz smoke run: skipped (SPECREPAIR_SKIP_FUZZ_SMOKE=$SPECREPAIR_SKIP_FUZZ_SMOKE)"
    exit 0
fi

secs=${FUZZ_SMOKE_SECONDS:-15}
opt=${FUZZ_SMOKE_OPT_LEVEL:-1}
targets=${*:-slugsin structured world journal reply session bridge}
start=$(date +%s)
elapsed() { echo "$(($(date +%s) - start)) s"; }

# cargo-afl must match the `afl` crate the targets link (fuzz/Cargo.lock).
version=$(sed -n '/^name = "afl"$/{n;s/^version = "\(.*\)"$/\1/p;}' Cargo.lock)
[ -n "$version" ] || { echo "fuzz smoke run: no afl version in fuzz/Cargo.lock" >&2; exit 1; }
installed=$(cargo afl --version 2>/dev/null | awk '{print $2}' || true)
if [ "$installed" != "$version" ]; then
    echo "fuzz smoke run: installing cargo-afl $version (found: ${installed:-none})"
    # (cargo install builds in a temporary directory, not in CARGO_TARGET_DIR.)
    env -u CARGO_TARGET_DIR cargo install cargo-afl --version "=$version" --locked --force
    echo "fuzz smoke run: cargo-afl installed ($(elapsed))"
fi
# Every cargo-afl command but `config` refuses to run until AFL++ and its runtime are built for
# this rustc; `cargo afl build --help` is a cheap probe (it only prints cargo's help).
if ! cargo afl build --help >/dev/null 2>&1; then
    echo "fuzz smoke run: building AFL++ (cargo afl config --build)"
    cargo afl config --build
    echo "fuzz smoke run: AFL++ built ($(elapsed))"
fi

echo "fuzz smoke run: building the targets (profile fuzzsmoke, AFL_OPT_LEVEL=$opt)"
bins=()
for t in $targets; do bins+=(--bin "$t"); done
AFL_OPT_LEVEL=$opt cargo afl build --profile fuzzsmoke "${bins[@]}"
echo "fuzz smoke run: built ($(elapsed))"

# The binaries: fuzz/target unless CARGO_TARGET_DIR says otherwise.
bindir="${CARGO_TARGET_DIR:-target}/fuzzsmoke"
failed=0
for t in $targets; do
    out="out/smoke/$t"
    rm -rf "$out"
    mkdir -p "$out"
    # -V: stop after $secs seconds. The afl-fuzz's own exit status is not the verdict (it is
    # non-zero when, say, a seed times out); the saved crashes and hangs are.
    AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_UI=1 AFL_NO_AFFINITY=1 \
        cargo afl fuzz -V "$secs" -i "seeds/$t" -o "$out" "$bindir/$t" \
        >"$out.log" 2>&1 || true
    stats="$out/default/fuzzer_stats"
    if [ ! -f "$stats" ]; then
        echo "$t: FAILED, afl-fuzz left no statistics; the end of fuzz/$out.log:"
        tail -n 20 "$out.log"
        failed=1
        continue
    fi
    field() { sed -n "s/^$1 *: //p" "$stats"; }
    execs=$(field execs_done)
    crashes=$(field saved_crashes)
    hangs=$(field saved_hangs)
    printf '%s: %s s, %s executions (%s/s), %s crashes, %s hangs, %s paths\n' "$t" \
        "$(field run_time)" "$execs" "$(field execs_per_sec)" "$crashes" "$hangs" "$(field corpus_count)"
    if [ "${crashes:-0}" != 0 ] || [ "${hangs:-0}" != 0 ] || [ "${execs:-0}" = 0 ]; then
        echo "$t: FAILED; inputs in fuzz/$out/default/crashes and fuzz/$out/default/hangs:"
        ls "$out/default/crashes" "$out/default/hangs" 2>/dev/null | grep -v README || true
        failed=1
    fi
done
echo "fuzz smoke run: done ($(elapsed))"
exit "$failed"
