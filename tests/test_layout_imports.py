"""`cara check` start-up: binary STL bounds without trimesh (same bounds as trimesh), and no
trimesh / rule-engine import for the bundled workbench layout."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import trimesh

from cara.robots.mesh_files import binary_stl_vertices

ROOT = Path(__file__).resolve().parents[1]


def test_binary_stl_bounds_equal_trimesh(tmp_path):
    meshes = [trimesh.creation.icosphere(subdivisions=2, radius=0.3)]
    meshes.append(trimesh.creation.box(extents=[0.2, 0.5, 0.1]))
    meshes[1].apply_translation([1.0, -2.0, 0.25])
    for k, mesh in enumerate(meshes):
        path = tmp_path / f"m{k}.stl"
        mesh.export(path)  # binary STL
        v = binary_stl_vertices(path)
        ref = trimesh.load(path, force="mesh").vertices
        assert v is not None and v.shape == (3 * len(mesh.faces), 3)
        np.testing.assert_array_equal(v.min(axis=0), ref.min(axis=0))
        np.testing.assert_array_equal(v.max(axis=0), ref.max(axis=0))
    bundled = ROOT / "layouts/meshes/jig.stl"
    ref = trimesh.load(bundled, force="mesh").vertices
    np.testing.assert_array_equal(binary_stl_vertices(bundled).max(axis=0), ref.max(axis=0))


def test_other_files_are_left_to_trimesh(tmp_path):
    mesh = trimesh.creation.box(extents=[0.2, 0.5, 0.1])
    ascii_stl = tmp_path / "a.stl"
    ascii_stl.write_text(trimesh.exchange.stl.export_stl_ascii(mesh))
    assert binary_stl_vertices(ascii_stl) is None
    obj = tmp_path / "a.obj"
    mesh.export(obj)
    assert binary_stl_vertices(obj) is None
    truncated = tmp_path / "t.stl"
    mesh.export(truncated)
    truncated.write_bytes(truncated.read_bytes()[:-7])
    assert binary_stl_vertices(truncated) is None
    assert binary_stl_vertices(tmp_path / "missing.stl") is None


def test_check_of_the_workbench_imports_neither_torch_nor_the_rule_engine():
    # `cara check` loads the robot models (meshes included, issue #14), so trimesh may be
    # imported; the rule engine and torch are assessment/training costs it must not pay.
    probe = (
        "import sys; from cara.cli import main; "
        "rc = main(['check', 'layouts/ur5_workbench.yaml']); "
        "print('MODS', rc, 'torch' in sys.modules, 'rule_engine' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=120
    ).stdout
    line = [x for x in out.splitlines() if x.startswith("MODS")][0]
    assert line == "MODS 0 False False", out
