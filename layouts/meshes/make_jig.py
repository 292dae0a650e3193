"""Regenerate ``jig.stl``: a screw-driving fixture block, 0.20 x 0.15 x 0.10 m, origin at the
centre of its bottom face (so a layout places it by the point where it rests).

Run from the repository root: ``python layouts/meshes/make_jig.py``.
"""

from pathlib import Path

import trimesh


def make_jig() -> trimesh.Trimesh:
    base = trimesh.creation.box(extents=(0.20, 0.15, 0.06))
    base.apply_translation((0.0, 0.0, 0.03))
    jaw_a = trimesh.creation.box(extents=(0.04, 0.15, 0.04))
    jaw_a.apply_translation((-0.08, 0.0, 0.08))
    jaw_b = trimesh.creation.box(extents=(0.04, 0.15, 0.04))
    jaw_b.apply_translation((0.08, 0.0, 0.08))
    return trimesh.util.concatenate([base, jaw_a, jaw_b])


if __name__ == "__main__":
    out = Path(__file__).with_name("jig.stl")
    make_jig().export(out)
    print(f"wrote {out}")
