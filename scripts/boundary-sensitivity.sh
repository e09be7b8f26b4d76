#!/usr/bin/env bash
# How sure is a sweep's derailment boundary? Runs the same sweep as shipped, with
# the obstacle 0.1 mm further away (a change that is physically nothing: it only
# moves the impact a few microseconds against the step grid), and with the impact
# integration tolerance halved twice, and with the obstacle 5 mm off the track's
# centre line (a physical uncertainty of where it stands), then prints them side
# by side with `derail compare`. Cells that change under the first three are
# sensitive to any small change, not decided by the physics of the case
# (docs/validation.md, "How sure the boundary is" and "Where the obstacle
# stands"). About 9 minutes on 2 cores for the shipped scenario.
#
#   scripts/boundary-sensitivity.sh [SCENARIO] [OUT] [-- extra sweep options]
set -euo pipefail
cd "$(dirname "$0")/.."
SCENARIO=${1:-scenarios/en15227-obstacle.toml}
OUT=${2:-out/boundary-sensitivity}
shift $(( $# > 2 ? 2 : $# ))
[ "${1:-}" = "--" ] && shift
cargo build --release --quiet
D=target/release/derail
mkdir -p "$OUT"
sweep() { # name [--set ...]
    local name=$1
    shift
    echo "sweep $name" >&2
    "$D" sweep --scenario "$SCENARIO" --out-dir "$OUT/$name" --force "$@" >/dev/null
}
# The perturbed approach gap is the scenario's own plus 0.1 mm.
GAP=$(sed -n 's/^approach_gap_m *= *\([0-9.eE+-]*\).*/\1/p' "$SCENARIO" | head -1)
GAP=${GAP:-0.05}
sweep shipped "$@"
sweep gap+0.1mm --set "obstacle.approach_gap_m=$(awk "BEGIN{print $GAP + 1e-4}")" "$@"
sweep impact-0.25 --set run.impact_omega_h=0.25 "$@"
sweep impact-0.125 --set run.impact_omega_h=0.125 "$@"
# The obstacle's own lateral offset plus 5 mm.
OFF=$(sed -n 's/^lateral_offset_m *= *\([0-9.eE+-]*\).*/\1/p' "$SCENARIO" | head -1)
OFF=${OFF:-0}
sweep offset+5mm --set "obstacle.lateral_offset_m=$(awk "BEGIN{print $OFF + 5e-3}")" "$@"
"$D" compare "$OUT/shipped" "$OUT/gap+0.1mm" "$OUT/impact-0.25" "$OUT/impact-0.125" \
    "$OUT/offset+5mm" | tee "$OUT/compare.txt"
