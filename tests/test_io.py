"""Atomic writes: complete or untouched, usual permissions, never pickled arrays."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from cara.io import atomic_write_bytes, atomic_write_json, atomic_write_npz


def test_replaces_whole_file_with_usual_permissions(tmp_path):
    p = tmp_path / "sub" / "a.json"
    atomic_write_json(p, {"a": 1})
    atomic_write_json(p, {"b": [1, 2]})
    assert p.read_text() == '{\n  "b": [\n    1,\n    2\n  ]\n}\n'
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~umask
    assert [q.name for q in p.parent.iterdir()] == ["a.json"]  # no temporary left behind


def test_failure_leaves_the_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "a.json"
    atomic_write_bytes(p, b"old")
    with pytest.raises(ValueError):
        atomic_write_json(p, {"x": float("nan")})  # not valid JSON: refused before writing
    with pytest.raises(TypeError):
        atomic_write_bytes(p, "not bytes")
    assert p.read_bytes() == b"old"
    assert [q.name for q in tmp_path.iterdir()] == ["a.json"]


def test_npz_refuses_object_arrays(tmp_path):
    p = tmp_path / "z.npz"
    atomic_write_npz(p, {"a": np.zeros((2, 3), dtype=bool), "o": np.asarray(0.5)})
    with np.load(p, allow_pickle=False) as z:
        assert z["a"].shape == (2, 3) and float(z["o"]) == 0.5
    with pytest.raises(TypeError, match="object"):
        atomic_write_npz(p, {"bad": np.array([{"x": 1}], dtype=object)})
