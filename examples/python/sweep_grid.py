#!/usr/bin/env python3
"""Load a derail sweep's grid.csv and boundary.csv: print the critical speed
per angle with its censoring and mode, and (with matplotlib) plot the grid.

    derail sweep --scenario scenarios/en15227-obstacle.toml --out-dir sweep-out
    python3 examples/python/sweep_grid.py sweep-out --png grid.png

Uses only the standard library for the table; the plot needs matplotlib.
Columns are those of docs/file-formats.md ("Sweep outputs"): an empty cell is
an undefined value.
"""

import argparse
import csv
import os


def load(path):
    """Rows of a CSV as dicts, numbers as float, empty cells as None."""
    def value(x):
        if x == "":
            return None
        try:
            return float(x)
        except ValueError:
            return x

    with open(path, newline="") as f:
        return [{k: value(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="a sweep's output directory (holds grid.csv)")
    ap.add_argument("--png", help="write a plot of the grid to this PNG file")
    args = ap.parse_args()
    grid = load(os.path.join(args.dir, "grid.csv"))
    boundary = load(os.path.join(args.dir, "boundary.csv"))
    derailed = sum(1 for r in grid if r["derailed"] == "true")
    print(f"{len(grid)} grid cells, {derailed} derailed")
    print(f"{'angle':>6}  {'critical km/h':>13}  {'censored':<12} mode")
    for b in boundary:
        print(
            f"{b['angle_deg']:>6g}  {b['critical_speed_kmh']:>13g}  "
            f"{b['censored']:<12} {b['mode']}"
        )
    if not args.png:
        return
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot (pip install matplotlib)")
        return
    colour = {"none": "#cfe8cf", "jumping": "#f4b183", "climbing": "#e06666"}
    fig, ax = plt.subplots(figsize=(8, 5))
    for r in grid:
        mode = r["mode"] if r["derailed"] == "true" else "none"
        ax.scatter(r["angle_deg"], r["speed_kmh"], c=colour.get(mode, "grey"), marker="s", s=60)
    exact = [b for b in boundary if b["censored"] == "exact"]
    ax.plot([b["angle_deg"] for b in exact], [b["critical_speed_kmh"] for b in exact], "b-o",
            label="critical speed")
    ax.set_xlabel("collision angle θ0, deg")
    ax.set_ylabel("speed, km/h")
    ax.legend()
    fig.savefig(args.png, dpi=120)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
