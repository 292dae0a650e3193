"""Behaviour pinned by golden files (issue #16): the refactors must not change what users get.

Each test recomputes through the public API and compares with ``tests/data/golden/`` (see
``tests/golden_support.py``; regenerate only for an intended change of behaviour, and say why).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from golden_support import (
    ENV_CASES,
    GOLDEN,
    LAYOUTS,
    SCENARIO_CASES,
    assessment_document,
    diff,
    env_trace,
    scenario_sha256,
)


def test_golden_set_covers_every_bundled_layout():
    stored = sorted(p.stem for p in (GOLDEN / "assessment").glob("*.json"))
    assert stored == [p.stem for p in LAYOUTS] and len(stored) >= 6


def test_diff_sees_a_changed_number_and_a_missing_key():
    a = {"zones": [{"v": 1.0, "id": "z1"}], "x": 2}
    assert diff(a, a) == []
    assert diff(a, {"zones": [{"v": 1.0 + 1e-6, "id": "z1"}], "x": 2}) == [
        "$.zones[0].v: 1.0 != 1.000001"
    ]
    assert diff(a, {"zones": [{"v": 1.0, "id": "z1"}]}) == ["$.x: missing after"]


@pytest.mark.slow
@pytest.mark.parametrize("layout", LAYOUTS, ids=[p.stem for p in LAYOUTS])
def test_assessment_matches_golden(layout):
    golden = json.loads((GOLDEN / "assessment" / f"{layout.stem}.json").read_text())
    differences = diff(golden, assessment_document(layout))
    assert not differences, "\n".join(differences[:40])


@pytest.mark.parametrize("name,case", ENV_CASES, ids=[c[0] for c in ENV_CASES])
def test_env_trace_matches_golden(name, case):
    golden = np.load(GOLDEN / "envs.npz")
    trace = env_trace(case)
    for key, arr in trace.items():
        ref = golden[f"{name}/{key}"]
        assert arr.shape == ref.shape, key
        np.testing.assert_allclose(arr, ref, rtol=1e-9, atol=1e-12, equal_nan=True, err_msg=key)


@pytest.mark.parametrize("name,args", SCENARIO_CASES, ids=[c[0] for c in SCENARIO_CASES])
def test_scenario_file_bytes_match_golden(name, args):
    golden = json.loads((GOLDEN / "scenarios.json").read_text())
    assert scenario_sha256(args) == golden[name]
