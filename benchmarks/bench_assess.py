"""`cara assess` wall time in a fresh process, against `cara check` (load and validate only) in
the same run.

Run: ``python benchmarks/bench_assess.py [--layout layouts/ur5_workbench.yaml]
[--resolution 0.02] [--repeat 3]``. Prints the median wall time of each command, their ratio,
the per-step times of the last assess run, and whether torch was imported (it must not be).
Target (issue "cara assess"): the bundled UR5 workbench at 2 cm in under 5 s.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 5.0


def _run(args: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-m", "cara", *args], cwd=ROOT, capture_output=True, text=True
    )
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 1):
        sys.exit(f"cara {' '.join(args)} failed ({p.returncode}):\n{p.stderr}")
    return dt, p.stderr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layout", default="layouts/ur5_workbench.yaml")
    ap.add_argument("--resolution", default="0.02")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    out = Path(tempfile.mkdtemp(prefix="cara-bench-"))
    checks, assesses, log = [], [], ""
    for _ in range(a.repeat):
        checks.append(_run(["check", a.layout])[0])
        dt, log = _run(["assess", a.layout, "-o", str(out), "--resolution", a.resolution])
        assesses.append(dt)
    probe = (
        "import sys; from cara.cli import main; "
        f"main(['assess', {a.layout!r}, '-o', {str(out)!r}, '--resolution', '0.1', '-q']); "
        "print('torch' in sys.modules)"
    )
    torch = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    c, s = statistics.median(checks), statistics.median(assesses)
    print(f"layout {a.layout} at {a.resolution} m, median of {a.repeat} fresh processes")
    print(f"  cara check  (baseline) {c:6.2f} s")
    print(
        f"  cara assess            {s:6.2f} s   ratio {s / c:5.1f}x   target < {TARGET_S:.0f} s: "
        f"{'met' if s < TARGET_S else 'NOT met'}"
    )
    print(f"  torch imported by cara assess: {torch}")
    print("  steps of the last run:")
    for line in log.splitlines():
        if line.strip().endswith(" s"):
            print("   " + line.strip())


if __name__ == "__main__":
    main()
