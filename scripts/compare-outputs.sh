#!/usr/bin/env bash
# Behaviour check for refactors: runs one pmp tree's outputs and compares them byte for byte
# with a reference folder made the same way (by an earlier tree).
#
#   scripts/compare-outputs.sh record OUT [TREE]     writes TREE's outputs to OUT
#   scripts/compare-outputs.sh REF [TREE]            records TREE's outputs and diffs them with REF
#
# TREE (default: this checkout) is built with `cargo build --release -p pmp-cli` (or PMP names
# a ready binary). What is
# compared: every scenario's record.csv and report.json (without its wall-clock fields), `pmp
# figures`' summary.json, and `pmp reach --random 1000 --seed 1 --json` on robots/panda.urdf
# (its postures and errors; the timing fields are dropped). gesture.png is not compared: it is
# a drawing of record.csv.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"

record() {
    local out="$1" tree="$2"
    local pmp="${PMP:-}"
    if [ -z "$pmp" ]; then
        (cd "$tree" && cargo build --release -q -p pmp-cli)
        pmp="${CARGO_TARGET_DIR:-$tree/target}/release/pmp"
    fi
    rm -rf "$out" && mkdir -p "$out/scenarios"
    for s in "$tree"/scenarios/*.toml; do
        local n; n="$(basename "$s" .toml)"
        # Relative to the tree: report.json names the scenario file as given.
        (cd "$tree" && "$pmp" run "scenarios/$n.toml" --out "$out/scenarios/$n" --quiet)
        rm -f "$out/scenarios/$n/gesture.png" "$out/scenarios/$n/gesture.rrd"
        # Wall-clock fields differ between any two runs.
        python3 - "$out/scenarios/$n/report.json" <<'PY'
import json, sys
p = sys.argv[1]
d = json.load(open(p))
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not any(w in k for w in ("elapsed", "wall", "micros"))}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
json.dump(strip(d), open(p, "w"), indent=1, sort_keys=True)
PY
    done
    "$pmp" figures --out "$out/figures" > /dev/null
    find "$out/figures" -name '*.png' -delete
    (cd "$tree" && "$pmp" reach robots/panda.urdf --tip panda_link8 --random 1000 --seed 1 --json) \
        | python3 -c '
import json, sys
d = json.load(sys.stdin)
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if "micros" not in k}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
json.dump(strip(d), sys.stdout, indent=1, sort_keys=True)' > "$out/reach.json"
}

if [ "${1:-}" = record ]; then
    record "$2" "${3:-$here}"
    exit 0
fi
ref="$1"
tree="${2:-$here}"
new="$(mktemp -d)/out"
record "$new" "$tree"
if diff -r "$ref" "$new" > "$new.diff"; then
    echo "IDENTICAL: $(find "$ref" -type f | wc -l) files (scenarios: $(ls "$ref/scenarios" | wc -l), figures summary, reach 1000)"
else
    echo "DIFFERENT: $(grep -c '^diff\|^Only' "$new.diff" || true) files differ; see $new.diff"
    head -40 "$new.diff"
    exit 1
fi
