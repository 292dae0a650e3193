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
    # base column 0.2 m tall, links as capsule-like cylinders along +z (metres):
    # (file, radius, height); each stands on z = 0.
    for name, radius, height in (
        ("base", 0.08, 0.2),
        ("turret", 0.06, 0.15),
        ("upper", 0.05, 0.45),
        ("fore", 0.04, 0.40),
    ):
        link = trimesh.creation.cylinder(radius=radius, height=height, sections=24)
        link.apply_translation([0, 0, height / 2]).export(arm / f"{name}.stl")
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
