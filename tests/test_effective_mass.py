"""cara.robots.effective_mass.worst_effective_mass (one Jacobian and mass matrix per
configuration) against the robot's own per-direction effective_mass, on the same seeded samples
(real pinocchio models)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cara.robots import load_builtin, load_urdf
from cara.robots.effective_mass import DIRECTIONS as _DIRECTIONS


def _effective_mass(robot, seed: int = 0, n: int = 64) -> tuple[float, dict]:
    bound = robot.worst_effective_mass(seed=seed, n=n)
    return bound.value_kg, bound.record()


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


@pytest.mark.parametrize(("name", "payload", "seed"), [("panda", 0.0, 1), ("panda", 2.0, 3)])
def test_vectorised_effective_mass_equals_the_per_direction_worst_case(name, payload, seed):
    robot = load_builtin(name, payload=payload)
    ref = _reference(robot, seed, 16)
    got, record = _effective_mass(robot, seed=seed, n=16)
    # these samples stay below the cap, so the two computations are compared, not the cap twice
    assert got < 0.9 * float(robot.moving_mass)
    assert got == pytest.approx(ref, rel=1e-9)
    assert record["value"] == round(got, 3) and record["unit"] == "kg"


#: A revolute joint about z carrying a 4 kg link (centre of mass 0.05 m out, I_zz 0.001 kg m²)
#: and, 0.5 m out, a wrist joint about z through the TCP with a 4 g hub on its axis (I_zz 1e-4):
#: the TCP moves along t = (-sin θ1, cos θ1, 0) only, the wrist moves it not at all, and
#: (M⁻¹)₁₁ = 1 / (I1 + m2 r²), so m_u = I / (r² (u · t)²) with I = 0.001 + 4 · 0.05² + 0.004 ·
#: 0.5² = 0.012 kg m². (Two joints: a one-joint model does not load, see the report of #16.)
ONE_JOINT = """<?xml version="1.0"?>
<robot name="one">
  <link name="base_link"/>
  <link name="arm">
    <inertial><origin xyz="0.05 0 0"/><mass value="4.0"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="hub">
    <inertial><origin xyz="0 0 0"/><mass value="0.004"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="{lo}" upper="{hi}" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="hub"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="10" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="hub"/><child link="tool0"/></joint>
</robot>
"""
INERTIA, LEVER, MASS = 0.012, 0.5, 4.004


def _one_joint(tmp_path, lo_deg: float, hi_deg: float):
    path = tmp_path / "one.urdf"
    path.write_text(ONE_JOINT.format(lo=math.radians(lo_deg), hi=math.radians(hi_deg)))
    return load_urdf(path)


def _hand_effective_mass(theta: float) -> float:
    """Largest finite m_u (kg) over the pipeline's directions at joint angle theta (rad)."""
    t = np.array([-math.sin(theta), math.cos(theta), 0.0])
    cos2 = [(d @ t / np.linalg.norm(d)) ** 2 for d in _DIRECTIONS]
    return max(INERTIA / (LEVER**2 * c) for c in cos2 if c > 1e-12)


def test_one_joint_effective_mass_is_the_hand_computed_value(tmp_path):
    """Between 10° and 35° no direction is within 5° of the blocked one: every m_u stays below
    the 4 kg cap, the worst is at 10° along (1, 0, 1) (3.18 kg) and the samples approach it."""
    robot = _one_joint(tmp_path, 10.0, 35.0)
    assert float(robot.moving_mass) == pytest.approx(MASS)
    sup = _hand_effective_mass(math.radians(10.0))
    assert sup == pytest.approx(INERTIA / (LEVER**2 * math.sin(math.radians(10.0)) ** 2 / 2))
    assert sup < MASS
    got, _ = _effective_mass(robot, seed=0, n=256)
    assert 0.8 * sup < got <= sup * (1 + 1e-9)
    # every sampled configuration's value is below the worst one at 10°, and equal to the hand
    # formula: the worst of a sample set of single configurations is that configuration's value
    for theta in np.radians([10.0, 20.0, 35.0]):
        pinned = _one_joint(tmp_path, math.degrees(theta), math.degrees(theta))
        assert _effective_mass(pinned, seed=0, n=4)[0] == pytest.approx(
            _hand_effective_mass(theta), rel=1e-9
        )


def test_one_joint_effective_mass_is_capped_at_the_moving_mass(tmp_path):
    """Over the whole turn some direction is nearly the blocked one (m_u grows without bound):
    the worst case is the cap, the moving mass (4.004 kg), and not more."""
    got, record = _effective_mass(_one_joint(tmp_path, -180.0, 180.0), seed=0, n=64)
    assert got == pytest.approx(MASS, rel=1e-12)
    assert "= 4.00 kg" in record["source"]  # 4.004 to two places


def test_tool_and_payload_are_counted_once():
    """The moving mass holds the payload once; the effective-mass cap is the moving mass, not
    moving mass + tool + payload again (issue #12 item 5)."""
    bare = load_builtin("ur5", payload=0.0)
    loaded = load_builtin("ur5", payload=2.0)
    assert float(loaded.moving_mass) - float(bare.moving_mass) == pytest.approx(2.0)
    got, record = _effective_mass(loaded, seed=0, n=16)
    assert got <= float(loaded.moving_mass) + 1e-9
    assert "included once" in record["source"]
