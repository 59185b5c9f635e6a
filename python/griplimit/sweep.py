"""Physics-fidelity sweeps on Ray: one lap study per value of a car parameter, run as Ray tasks
across the cluster's nodes, and the lap time plotted against the parameter.

    python -m griplimit.sweep --key tire.pacejka.pdy1 --values 1.3 1.45 1.6 1.75 --out sweep.png
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Sequence


def sweep(
    key: str,
    values: Sequence[float],
    track: str = "brondehach",
    car: str = "155-dtm",
    drivers: Sequence[str] = ("racing",),
) -> list[dict[str, Any]]:
    """`griplimit.study.lap` with `{key: value}` for every value, as Ray tasks (one CPU each; call
    `ray.init` first). Returns one row per value: the value, the node that ran it and the study's
    summary."""
    import ray

    @ray.remote(num_cpus=1)
    def one(value: float) -> dict[str, Any]:
        from griplimit import study

        summary = study.lap(track, car, overrides={key: value}, drivers=list(drivers))
        return {"value": value, "node": ray.get_runtime_context().get_node_id(), "summary": summary}

    return ray.get([one.remote(v) for v in values])


def plot(rows: list[dict[str, Any]], key: str, path: str) -> None:
    """Lap time (QSS on both paths, and each driver's flying lap) against the parameter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = [r["value"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(xs, [r["summary"]["qss_centreline_s"] for r in rows], "o-", label="QSS, centreline")
    ax.plot(xs, [r["summary"]["qss_line_s"] for r in rows], "o-", label="QSS, min-curvature line")
    for d in rows[0]["summary"]["drivers"]:
        laps = [r["summary"]["drivers"][d] for r in rows]
        line, = ax.plot(xs, [lap["lap_time_s"] for lap in laps], "s-", label=f"{d} driver, flying lap")
        dirty = [(x, lap["lap_time_s"]) for x, lap in zip(xs, laps) if not lap["clean"]]
        if dirty:
            ax.plot(*zip(*dirty), "s", ms=11, mfc="white", mec=line.get_color(),
                    label=f"{d} driver: not clean (|track_pos| > 1 or damage)")
    s = rows[0]["summary"]
    ax.set(xlabel=key, ylabel="lap time (s)", title=f"{s['car']} on {s['track']}: lap time against {key}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m griplimit.sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--key", default="tire.pacejka.pdy1", help="dotted key of the car file")
    p.add_argument("--values", type=float, nargs="+", default=[1.3, 1.45, 1.6, 1.75, 1.9])
    p.add_argument("--track", default="brondehach")
    p.add_argument("--drivers", nargs="+", default=["racing"])
    p.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray)")
    p.add_argument("--out", default="sweep.png", help="the plot; the rows go beside it as JSON")
    a = p.parse_args(argv)
    import ray

    ray.init(address=a.address)
    rows = sweep(a.key, a.values, a.track, drivers=a.drivers)
    for r in rows:
        laps = ", ".join(f"{d} {v['lap_time_s']:.2f} s" for d, v in r["summary"]["drivers"].items())
        print(f"{a.key} = {r['value']}: QSS line {r['summary']['qss_line_s']:.2f} s, {laps} "
              f"(node {r['node'][:8]})", flush=True)
    with open(a.out.rsplit(".", 1)[0] + ".json", "w") as f:
        json.dump(rows, f, indent=1)
    plot(rows, a.key, a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
