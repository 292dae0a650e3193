"""cara.pipeline._effective_mass (one Jacobian and mass matrix per configuration) against the
robot's own per-direction effective_mass, on the same seeded samples (real pinocchio models)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cara.pipeline import _DIRECTIONS, _effective_mass
from cara.robots import load_builtin


def _reference(robot, seed: int, n: int) -> float:
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    cap = float(robot.moving_mass)  # tool and payload are in the moving mass once
    worst = 0.0
    for _ in range(n):
        q = lo + (hi - lo) * rng.random(len(lo))
        for d in _DIRECTIONS:
            m = robot.effective_mass(q, d / np.linalg.norm(d))
            if math.isfinite(m):
                worst = max(worst, min(m, cap))
    return worst if worst > 0 else cap


@pytest.mark.parametrize(("name", "payload", "seed"), [("ur5", 0.0, 0), ("panda", 2.0, 3)])
def test_vectorised_effective_mass_equals_the_per_direction_worst_case(name, payload, seed):
    robot = load_builtin(name, payload=payload)
    ref = _reference(robot, seed, 16)
    got, record = _effective_mass(robot, seed=seed, n=16)
    assert got == pytest.approx(ref, rel=1e-9)
    assert 0 < got <= float(robot.moving_mass) + 1e-9
    assert record["value"] == round(got, 3) and record["unit"] == "kg"
    # fewer samples can only lower the worst case (the first configurations are the same)
    assert _effective_mass(robot, seed=seed, n=4)[0] <= got + 1e-12


def test_tool_and_payload_are_counted_once():
    """The moving mass holds the payload once; the effective-mass cap is the moving mass, not
    moving mass + tool + payload again (issue #12 item 5)."""
    bare = load_builtin("ur5", payload=0.0)
    loaded = load_builtin("ur5", payload=2.0)
    assert float(loaded.moving_mass) - float(bare.moving_mass) == pytest.approx(2.0)
    got, record = _effective_mass(loaded, seed=0, n=16)
    assert got <= float(loaded.moving_mass) + 1e-9
    assert "included once" in record["source"]
