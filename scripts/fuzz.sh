#!/bin/sh
# Coverage-guided fuzzing of the parsers with AFL++ (cargo-afl): slugsin, structured slugs,
# world files, journal lines, the daemon's and the PyBullet bridge's replies, and protocol
# sessions (English, dialogue).
#
#   cargo install cargo-afl --locked && cargo afl config --build   # once (AFL++ too)
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#
# Runs each target (default: all seven) for SECONDS (default 600) from the committed
# seeds in fuzz/seeds/TARGET, findings in fuzz/out/TARGET (ignored by git). A crash or hang
# found: copy the input to fuzz/regressions/TARGET/ (tests/fuzz_seeds.rs replays it), fix it,
# and add a regression test. Not part of the test suite.
set -eu
cd "$(dirname "$0")/../fuzz"
secs=${1:-600}
[ $# -gt 0 ] && shift
targets=${*:-slugsin structured world journal reply session bridge}
cargo afl build --release
for t in $targets; do
    mkdir -p "out/$t"
    # Resume where an earlier run stopped, if there is one.
    input="seeds/$t"
    [ -d "out/$t/default/queue" ] && input=-
    AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_UI=1 AFL_NO_AFFINITY=1 \
        cargo afl fuzz -V "$secs" -i "$input" -o "out/$t" "target/release/$t" >"out/$t.log" 2>&1 || true
    stats="out/$t/default/fuzzer_stats"
    if [ -f "$stats" ]; then
        printf '%s: %s executions, %s crashes, %s hangs, %s paths\n' "$t" \
            "$(sed -n 's/^execs_done *: //p' "$stats")" \
            "$(sed -n 's/^saved_crashes *: //p' "$stats")" \
            "$(sed -n 's/^saved_hangs *: //p' "$stats")" \
            "$(sed -n 's/^corpus_count *: //p' "$stats")"
    else
        echo "$t: no statistics (see fuzz/out/$t.log)"
    fi
done
