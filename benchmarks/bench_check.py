"""`cara check` against loading the robot models (issue #14: check runs every validation of
`cara assess` that needs no geometry "in about the time it takes to load the models").

For each example layout, in one process, interleaved, ``--repeat`` times: (a) the baseline,
reading the layout and loading every robot model exactly as ``cara assess`` does
(``cara.preflight.load_layout_robot``); (b) ``cara.preflight.prepare`` (what ``cara check`` runs:
the same plus the grid spec, the memory estimate and the reach-box task warnings). Prints the
median times and the ratio (b)/(a); target: about 1. A first untimed round warms the caches
(model parses are reused per process, so both sides are timed warm).

    python benchmarks/bench_check.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from cara.layout import load_layout
from cara.preflight import load_layout_robot as _load_robot
from cara.preflight import prepare

LAYOUTS = sorted((Path(__file__).resolve().parents[1] / "layouts").glob("*.yaml"))


def models_only(path: Path) -> None:
    loaded = load_layout(path)
    for i, r in enumerate(loaded.layout.robots):
        _load_robot(loaded, i, r)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"{'layout':<28} {'models (s)':>10} {'check (s)':>10} {'ratio':>6}")
    ratios = []
    for path in LAYOUTS:
        models_only(path)
        prepare(path)
        ta, tb = [], []
        for _ in range(args.repeat):
            t = time.perf_counter()
            models_only(path)
            ta.append(time.perf_counter() - t)
            t = time.perf_counter()
            prepare(path)
            tb.append(time.perf_counter() - t)
        a, b = statistics.median(ta), statistics.median(tb)
        ratios.append(b / a)
        print(f"{path.name:<28} {a:>10.3f} {b:>10.3f} {b / a:>6.2f}")
    print(f"median ratio check / models: {statistics.median(ratios):.2f} (target: about 1)")


if __name__ == "__main__":
    main()
