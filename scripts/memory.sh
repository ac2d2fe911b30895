#!/usr/bin/env bash
# Peak memory of `specrepair synth` against slugs on the same files (issue 17: "peak memory
# never above 4x slugs' on the same spec"). Not part of the tests: it needs a slugs binary
# (reference slugs a188d83; nothing in the repository needs it).
#
#   scripts/memory.sh SLUGS [MAX_SLUGS_S] > memory.tsv
#
# Runs every `.slugsin` row of tests/data/slugs/expected.tsv whose slugs time is at most
# MAX_SLUGS_S (default 60) in its semantics, ours and slugs one after the other, each under
# `/usr/bin/time -f %M` with a limit of 3x that time plus 10 s. Prints one TSV row per run
# (file, semantics, our verdict and peak kB, slugs' verdict and peak kB, ours/slugs) and a
# summary on stderr: rows, verdict mismatches, the largest and the geometric mean of the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
slugs="${1:?usage: scripts/memory.sh SLUGS [MAX_SLUGS_S]}"
max="${2:-60}"
cargo build --release --quiet
ours=target/release/specrepair
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# verdict FILE: "realizable", "unrealizable" or "none" from a RESULT line on stderr.
verdict() {
    if grep -q "RESULT: Specification is realizable" "$1"; then echo realizable
    elif grep -q "RESULT: Specification is unrealizable" "$1"; then echo unrealizable
    else echo none; fi
}

# measure OUTFILE LIMIT CMD...: peak kB of CMD (killed after LIMIT s), its stderr in OUTFILE.
measure() {
    local out="$1" limit="$2"
    shift 2
    timeout -s KILL "$limit" /usr/bin/time -f %M -o "$tmp/mem" "$@" > /dev/null 2> "$out" || true
    tail -n 1 "$tmp/mem" 2> /dev/null | tr -dc 0-9 || true
}

printf 'file\tsemantics\tours\tours_kb\tslugs\tslugs_kb\tratio\n'
rows=0 mismatches=0 worst=0 worst_row="" logsum=0
while IFS=$'\t' read -r file semantics expected seconds _; do
    [[ "$file" == *.slugsin && -n "$seconds" ]] || continue
    awk -v s="$seconds" -v m="$max" 'BEGIN { exit !(s <= m) }' || continue
    flag=()
    [[ "$semantics" == robotics ]] && flag=(--sysInitRoboticsSemantics)
    limit="$(awk -v s="$seconds" 'BEGIN { printf "%d", 3 * s + 10 }')"
    path="tests/data/slugs/$file"
    ours_kb="$(measure "$tmp/ours" "$limit" "$ours" synth "${flag[@]}" "$path")"
    slugs_kb="$(measure "$tmp/slugs" "$limit" "$slugs" "${flag[@]}" "$path")"
    v_ours="$(verdict "$tmp/ours")" v_slugs="$(verdict "$tmp/slugs")"
    ratio="$(awk -v a="${ours_kb:-0}" -v b="${slugs_kb:-0}" 'BEGIN { if (b > 0) printf "%.3f", a / b; else print "-" }')"
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$file" "$semantics" "$v_ours" "$ours_kb" "$v_slugs" "$slugs_kb" "$ratio"
    rows=$((rows + 1))
    if [[ "$v_ours" != "$v_slugs" && "$v_slugs" != none ]]; then mismatches=$((mismatches + 1)); fi
    if [[ "$ratio" != - ]]; then
        logsum="$(awk -v l="$logsum" -v r="$ratio" 'BEGIN { printf "%.6f", l + log(r) }')"
        if awk -v r="$ratio" -v w="$worst" 'BEGIN { exit !(r > w) }'; then worst="$ratio" worst_row="$file $semantics"; fi
    fi
done < tests/data/slugs/expected.tsv
geomean="$(awk -v l="$logsum" -v n="$rows" 'BEGIN { if (n > 0) printf "%.3f", exp(l / n); else print "-" }')"
echo "rows $rows, verdict mismatches $mismatches, ours/slugs peak memory: geomean $geomean, largest $worst ($worst_row)" >&2
