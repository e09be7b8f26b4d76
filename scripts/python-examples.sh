#!/usr/bin/env bash
# CI: run the Python examples (examples/python/) where Python is available.
# sweep_grid.py needs only the standard library; plot_run.py needs the `mcap`
# package (and matplotlib for its plot): each step says when it skips.
set -euo pipefail
cd "$(dirname "$0")/.."
derail=target/release/derail
if ! command -v python3 > /dev/null; then
  echo "python-examples: no python3, skipped"
  exit 0
fi
[[ -x "$derail" ]] || cargo build --release --quiet
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# A sweep's files (the synthetic runner: the file format, not the physics).
"$derail" sweep --synthetic non-monotone --out-dir "$work/sweep" > /dev/null
python3 examples/python/sweep_grid.py "$work/sweep" --png "$work/grid.png" > "$work/grid.txt"
grep -q "censored" "$work/grid.txt"
echo "python-examples: sweep_grid.py OK"
if python3 -c "import mcap" 2> /dev/null; then
  "$derail" run --scenario scenarios/en15227-obstacle.toml --angle-deg 30 --speed-kmh 80 \
    --duration-s 0.3 --out "$work/run.mcap" > /dev/null 2>&1
  python3 examples/python/plot_run.py "$work/run.mcap" --png "$work/run.png" > "$work/run.txt"
  grep -q "largest lift" "$work/run.txt"
  echo "python-examples: plot_run.py OK"
else
  echo "python-examples: no mcap package (pip install mcap), plot_run.py skipped"
fi
