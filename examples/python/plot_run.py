#!/usr/bin/env python3
"""Read a derail collision run's MCAP log and plot wheel lift and the
nose-obstacle interface force over time.

    derail run --scenario scenarios/en15227-obstacle.toml --angle-deg 30 \
        --speed-kmh 80 --out run.mcap
    python3 examples/python/plot_run.py run.mcap --png run.png

Needs the `mcap` package (pip install mcap); the plot needs matplotlib
(without it, or with --no-plot, the script prints a summary only). Topics and
fields are those of docs/mcap.md: `/wheels/<wheel>` {lift_m, ...} every step,
`/interface/total` {force_x_n, force_y_n, force_z_n, ...}.
"""

import argparse
import json
import sys


def read_series(path):
    """Wheel lift (mm) per wheel and the total interface force (MN) over time."""
    from mcap.reader import make_reader

    lift = {}  # wheel id -> ([t], [lift mm])
    force = ([], [], [], [])  # t, Fx, Fy, Fz in MN
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages():
            t = message.log_time * 1e-9
            topic = channel.topic
            if topic.startswith("/wheels/"):
                v = json.loads(message.data)
                ts, ls = lift.setdefault(topic[len("/wheels/"):], ([], []))
                ts.append(t)
                ls.append(v["lift_m"] * 1e3)
            elif topic == "/interface/total":
                v = json.loads(message.data)
                force[0].append(t)
                for k, key in enumerate(("force_x_n", "force_y_n", "force_z_n")):
                    force[k + 1].append(v[key] * 1e-6)
    return lift, force


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mcap", help="a run's MCAP log (derail run --out FILE.mcap)")
    ap.add_argument("--png", help="write the plot to this PNG file")
    ap.add_argument("--no-plot", action="store_true", help="print the summary only")
    args = ap.parse_args()
    lift, force = read_series(args.mcap)
    if not lift:
        sys.exit(f"{args.mcap}: no /wheels/<wheel> topics (not a collision run log?)")
    top = max(lift, key=lambda w: max(lift[w][1]))
    print(f"{len(lift)} wheels; largest lift {max(lift[top][1]):.1f} mm ({top})")
    if force[0]:
        peak = max(range(len(force[0])), key=lambda i: abs(force[1][i]))
        print(
            f"peak interface force {abs(force[1][peak]):.2f} MN (x) at t = {force[0][peak]:.3f} s; "
            f"largest |Fz| {max(abs(z) for z in force[3]):.3f} MN"
        )
    if args.no_plot:
        return
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot (pip install matplotlib)")
        return
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for w, (ts, ls) in sorted(lift.items()):
        a1.plot(ts, ls, lw=1, label=w if w.startswith("car1.ws1") else None)
    a1.axhline(28.0, color="k", ls="--", lw=0.8, label="verdict: lift 28 mm")
    a1.set_ylabel("wheel lift, mm")
    a1.legend(fontsize=7)
    for k, name in enumerate(("Fx", "Fy", "Fz")):
        a2.plot(force[0], force[k + 1], label=name)
    a2.set_xlabel("time, s")
    a2.set_ylabel("interface force on the train, MN")
    a2.legend()
    fig.suptitle(args.mcap)
    fig.tight_layout()
    out = args.png or args.mcap.rsplit(".", 1)[0] + ".png"
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
