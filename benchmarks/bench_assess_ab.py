"""`cara assess` of one layout in two source trees (before / after a change), interleaved.

Run: ``python benchmarks/bench_assess_ab.py BEFORE_TREE AFTER_TREE [--layout
layouts/ur5_workbench.yaml] [--repeat 5]`` (a tree is a folder holding ``cara/`` and the layout,
e.g. from ``git archive COMMIT | tar -x -C DIR``). Fresh processes, before and after alternating
so that both see the same machine load; prints the median wall time of the whole process and of
each progress step, and the ratio after / before.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_STEP = re.compile(r"^\s*(.+?) \.\.\. ([0-9.]+) s$", re.M)


def _run(tree: Path, layout: str, out: Path) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(tree))
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-m", "cara", "assess", layout, "-o", str(out)],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
    )
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 1):
        sys.exit(f"cara assess in {tree} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    steps = {m.group(1): float(m.group(2)) for m in _STEP.finditer(p.stderr)}
    return {"whole process": dt, **steps}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--layout", default="layouts/ur5_workbench.yaml")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    out = Path(tempfile.mkdtemp(prefix="cara-ab-"))
    runs: dict[str, list[dict[str, float]]] = {"before": [], "after": []}
    for _ in range(a.repeat):
        for name, tree in (("before", a.before), ("after", a.after)):
            runs[name].append(_run(tree.resolve(), a.layout, out / name))
    print(f"{a.layout}, median of {a.repeat} interleaved fresh processes, load {os.getloadavg()}")
    for key in runs["before"][0]:
        if not all(key in r for r in runs["before"] + runs["after"]):
            continue
        b = statistics.median(r[key] for r in runs["before"])
        f = statistics.median(r[key] for r in runs["after"])
        ratio = f"{f / b:5.2f}" if b > 0 else "  -  "
        print(f"  {key:45s} before {b:7.2f} s   after {f:7.2f} s   ratio {ratio}")


if __name__ == "__main__":
    main()
