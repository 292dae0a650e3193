"""How `cara assess` time and peak memory grow with the resolution and the number of robots.

    python benchmarks/bench_scale.py [--sizes 0.05 0.03 0.02 0.015] [--plot docs/img/scale.png]

Each point is one fresh process (``python -c``) that assesses the layout and reports its wall
time, CPU time (user + system, less sensitive to other jobs on a shared machine) and peak
resident memory (``ru_maxrss``); the baseline in the same run is the cold import
of the dependencies (``python -c "import numpy, scipy.ndimage, pinocchio, trimesh, shapely,
pydantic, yaml"``). Robot count: layouts/three_robot_cell.yaml with its first 1, 2 and 3
robots (tasks of the others dropped). Prints a Markdown table and writes the plot.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IMPORTS = "import numpy, scipy.ndimage, pinocchio, trimesh, shapely, pydantic, yaml"

_CHILD = """
import dataclasses, json, resource, sys, time
t = time.perf_counter()
from cara.layout import load_layout
from cara.pipeline import assess
path, h, n = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
loaded = load_layout(path)
lay = loaded.layout
if n < len(lay.robots):
    keep = {r.id for r in lay.robots[:n]}
    lay = lay.model_copy(update={"robots": lay.robots[:n],
                                 "tasks": tuple(k for k in lay.tasks if k.robot in keep)})
    loaded = dataclasses.replace(loaded, layout=lay)
assess(loaded, resolution=h)
u = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"s": time.perf_counter() - t, "cpu": u.ru_utime + u.ru_stime,
                  "rss_gib": u.ru_maxrss / 2**20}))
"""


def _run(layout: str, h: float, n: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-c", _CHILD, layout, str(h), str(n)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
    )
    if p.returncode != 0:
        sys.exit(f"assess {layout} at {h} m with {n} robots failed:\n{p.stderr[-2000:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["wall"] = time.perf_counter() - t
    return out


def _imports() -> tuple[float, float]:
    """(wall s, CPU s) of the cold import of the dependencies in a fresh process."""
    t = time.perf_counter()
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-c", IMPORTS], check=True)
    d = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter() - t, d.ru_utime + d.ru_stime - c.ru_utime - c.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layout", default="layouts/three_robot_cell.yaml")
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.05, 0.03, 0.02, 0.015])
    ap.add_argument("--robots", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--plot", default="docs/img/scale.png")
    a = ap.parse_args()
    iw, ic = _imports()
    print(f"load average {os.getloadavg()}; cold imports {iw:.2f} s (CPU {ic:.2f} s)", flush=True)
    rows = []
    for n in a.robots:
        for h in a.sizes:
            r = _run(a.layout, h, n)
            rows.append((n, h, r["wall"], r["cpu"], r["rss_gib"]))
            print(
                f"  {n} robots, {h * 100:g} cm: {r['wall']:.1f} s (CPU {r['cpu']:.1f} s), "
                f"{r['rss_gib']:.2f} GiB, load {os.getloadavg()[0]:.1f}",
                flush=True,
            )
    print("\n| robots | voxel | wall s | CPU s | CPU / import CPU | peak RSS GiB |")
    print("|---|---|---|---|---|---|")
    for n, h, s, c, g in rows:
        print(f"| {n} | {h * 100:g} cm | {s:.1f} | {c:.1f} | {c / ic:.1f} | {g:.2f} |")
    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
        for n in a.robots:
            sel = [r for r in rows if r[0] == n]
            ax[0].plot([r[1] * 100 for r in sel], [r[3] for r in sel], "o-", label=f"{n} robots")
            ax[1].plot([r[1] * 100 for r in sel], [r[4] for r in sel], "o-", label=f"{n} robots")
        for x, lab in zip(ax, ("CPU time (s)", "peak RSS (GiB)"), strict=True):
            x.set_xlabel("voxel edge (cm)")
            x.set_ylabel(lab)
            x.invert_xaxis()
            x.grid(alpha=0.3)
            x.legend()
        fig.suptitle(f"cara assess {Path(a.layout).name} (load average {os.getloadavg()[0]:.1f})")
        fig.tight_layout()
        Path(a.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(a.plot, dpi=110)
        print(f"plot: {a.plot}")


if __name__ == "__main__":
    main()
