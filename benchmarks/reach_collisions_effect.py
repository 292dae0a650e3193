"""What the collision-aware reach changes on every bundled layout: zones, body regions, speed
limits, with ``assessment.reach_collisions`` 'none' (free-space reach) against the layout's
own setting (default 'solids') and, with ``--joint-cells``, 'joint_cells'.

    python benchmarks/reach_collisions_effect.py [--resolution 0.02] [--joint-cells]
        [--layouts ur5_workbench.yaml ...]

Prints one Markdown table per layout (the rows of docs/qa.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from cara.layout import load_layout
from cara.pipeline import assess

ROOT = Path(__file__).resolve().parents[1]


def _with_mode(loaded, mode: str):
    a = loaded.layout.assessment.model_copy(update={"reach_collisions": mode})
    return dataclasses.replace(loaded, layout=loaded.layout.model_copy(update={"assessment": a}))


def _summary(doc) -> dict:
    speeds = {
        m["hazard_zone"]: m["parameters"].get("speed_limit_m_s")
        for m in doc["measures"]
        if m["kind"] == "reduced_speed"
    }
    return {
        z["id"]: (z["volume_m3"], tuple(z["body_regions"]), speeds.get(z["id"]))
        for z in doc["hazard_zones"]
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, default=0.02)
    ap.add_argument("--joint-cells", action="store_true")
    ap.add_argument("--layouts", nargs="*", help="file names under layouts/ (default: all)")
    a = ap.parse_args()
    modes = ["none", "solids"] + (["joint_cells"] if a.joint_cells else [])
    paths = sorted((ROOT / "layouts").glob("*.yaml"))
    if a.layouts:
        paths = [p for p in paths if p.name in a.layouts]
    for path in paths:
        loaded = load_layout(path)
        runs = {}
        for mode in modes:
            t = time.perf_counter()
            doc = assess(_with_mode(loaded, mode), resolution=a.resolution).document
            reach = {r["id"]: r.get("reach", {}).get("volume_m3") for r in doc["robots"]}
            runs[mode] = (_summary(doc), reach, time.perf_counter() - t)
        print(f"\n{path.name} at {a.resolution} m")
        print("| zone | " + " | ".join(f"{m}: m³, regions, v_max m/s" for m in modes) + " |")
        print("|---" * (len(modes) + 1) + "|")
        ids = sorted({z for s, _, _ in runs.values() for z in s})
        for z in ids:
            cells = []
            for m in modes:
                v = runs[m][0].get(z)
                if v is None:
                    cells.append("—")
                    continue
                sp = "—" if v[2] is None else f"{v[2]:.3f}"
                cells.append(f"{v[0]:.3f}, {len(v[1])}: {' '.join(r[:6] for r in v[1])}, {sp}")
            print(f"| {z} | " + " | ".join(cells) + " |")
        for m in modes:
            print(f"  {m}: reach m³ {runs[m][1]}, assess {runs[m][2]:.1f} s")


if __name__ == "__main__":
    main()
