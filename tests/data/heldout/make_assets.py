"""Regenerate the STL meshes of the held-out layouts (deterministic; run from this folder).

python make_assets.py  ->  models/qa_arm/meshes/*.stl, meshes/press.stl
"""

from __future__ import annotations

from pathlib import Path

import trimesh

HERE = Path(__file__).resolve().parent


def main() -> None:
    arm = HERE / "models" / "qa_arm" / "meshes"
    arm.mkdir(parents=True, exist_ok=True)
    # base column 0.2 m tall, links as capsule-like cylinders along +z (metres)
    trimesh.creation.cylinder(radius=0.08, height=0.2, sections=24).apply_translation(
        [0, 0, 0.1]
    ).export(arm / "base.stl")
    trimesh.creation.cylinder(radius=0.06, height=0.15, sections=24).apply_translation(
        [0, 0, 0.075]
    ).export(arm / "turret.stl")
    trimesh.creation.cylinder(radius=0.05, height=0.45, sections=24).apply_translation(
        [0, 0, 0.225]
    ).export(arm / "upper.stl")
    trimesh.creation.cylinder(radius=0.04, height=0.40, sections=24).apply_translation(
        [0, 0, 0.2]
    ).export(arm / "fore.stl")
    trimesh.creation.box(extents=[0.08, 0.08, 0.08]).apply_translation([0, 0, 0.04]).export(
        arm / "wrist.stl"
    )
    out = HERE / "meshes"
    out.mkdir(exist_ok=True)
    press = trimesh.creation.box(extents=[0.4, 0.3, 0.5])
    press.apply_translation([0, 0, 0.25])
    press.export(out / "press.stl")


if __name__ == "__main__":
    main()
