"""`cara assess` wall time in a fresh process, against the cold import of its dependencies
and `cara check` (load and validate only), interleaved in the same run.

Run: ``python benchmarks/bench_assess.py [--layout layouts/ur5_workbench.yaml]
[--resolution 0.02] [--repeat 3]``. Prints the load average, the median wall time of each
command, the ratios, the per-step times of the last assess run, and whether torch was imported
(it must not be), and the same ratio in CPU time (user + system of the child processes: wall
times on a shared machine grow with the other jobs, CPU times much less). Targets: issue #15, cold assess of the bundled UR5 workbench at 2 cm (with
the layout's collision-aware reach) <= 1.8 x the cold
``python -c "import numpy, scipy.ndimage, pinocchio, trimesh, shapely, pydantic, yaml"``;
the older absolute target < 5 s.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 5.0
TARGET_RATIO = 1.8
IMPORTS = "import numpy, scipy.ndimage, pinocchio, trimesh, shapely, pydantic, yaml"


def _cpu() -> float:
    """CPU seconds (user + system) of the finished child processes so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(args: list[str]) -> tuple[float, str, float]:
    """(wall s, stderr, CPU s) of ``python -m cara ARGS`` in a fresh process."""
    t0, c0 = time.perf_counter(), _cpu()
    p = subprocess.run(
        [sys.executable, "-m", "cara", *args], cwd=ROOT, capture_output=True, text=True
    )
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 1):
        sys.exit(f"cara {' '.join(args)} failed ({p.returncode}):\n{p.stderr}")
    return dt, p.stderr, _cpu() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layout", default="layouts/ur5_workbench.yaml")
    ap.add_argument("--resolution", default="0.02")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    out = Path(tempfile.mkdtemp(prefix="cara-bench-"))
    checks, assesses, imports, log = [], [], [], ""
    cpu_imports, cpu_assess = [], []
    for _ in range(a.repeat):
        t0, c0 = time.perf_counter(), _cpu()
        subprocess.run([sys.executable, "-c", IMPORTS], cwd=ROOT, check=True)
        imports.append(time.perf_counter() - t0)
        cpu_imports.append(_cpu() - c0)
        checks.append(_run(["check", a.layout])[0])
        dt, log, cpu = _run(["assess", a.layout, "-o", str(out), "--resolution", a.resolution])
        assesses.append(dt)
        cpu_assess.append(cpu)
    probe = (
        "import sys; from cara.cli import main; "
        f"main(['assess', {a.layout!r}, '-o', {str(out)!r}, '--resolution', '0.1', '-q']); "
        "print('torch' in sys.modules)"
    )
    torch = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    c, s = statistics.median(checks), statistics.median(assesses)
    m = statistics.median(imports)
    print(f"load average {os.getloadavg()}")
    print(f"layout {a.layout} at {a.resolution} m, median of {a.repeat} fresh processes")
    print(f"  cold imports (baseline) {m:6.2f} s")
    print(
        f"  assess / imports {s / m:5.2f}x   target <= {TARGET_RATIO}x: "
        f"{'met' if s / m <= TARGET_RATIO else 'NOT met'}"
    )
    ci, ca = statistics.median(cpu_imports), statistics.median(cpu_assess)
    print(
        f"  CPU time (user + system): imports {ci:.2f} s, assess {ca:.2f} s, "
        f"ratio {ca / ci:5.2f}x (less sensitive to other jobs on the machine than wall time)"
    )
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
