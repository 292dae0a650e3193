"""RobotModel.sim: the simulator's view of a cara.robots model agrees with the model itself.

The end effector MuJoCo simulates (the env's TCP without a tool) is computed by MuJoCo from
the simulated file and compared with pinocchio's pose of the same link in cara.robots, at
seeded configurations within the limits: both engines read one description."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cara.envs.scene import robot_spec
from cara.robots import BUILTIN_MODELS, load_builtin, load_mjcf, load_urdf
from cara.robots.sim import builtin_sim_robot, flange_chain

HELDOUT = Path(__file__).resolve().parent / "data" / "heldout" / "models"


def _mujoco_ee(sim, q: dict[str, float]) -> np.ndarray:
    """World position (3,) of ``sim.ee`` (a body) compiled by MuJoCo from ``sim`` at q."""
    import mujoco

    model = robot_spec(sim).compile()
    data = mujoco.MjData(model)
    for name, value in q.items():
        data.qpos[model.jnt_qposadr[model.joint(sim.sim_name(name)).id]] = value
    mujoco.mj_forward(model, data)
    return np.array(data.xpos[model.body(sim.ee).id])


def _agree(model, n: int = 5, seed: int = 0) -> None:
    sim = model.sim
    assert len(sim.home) == len(sim.arm_joints)
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(model.lower, -np.pi), np.minimum(model.upper, np.pi)
    for _ in range(n):
        q = rng.uniform(lo, hi)
        want = model.link_poses(q)[sim.ee][:3, 3]
        got = _mujoco_ee(sim, dict(zip(model.joint_names, q, strict=True)))
        np.testing.assert_allclose(got, want, atol=1e-9)


@pytest.mark.parametrize("name", ["ur3", "ur5", "ur10", "panda"])
def test_builtin_urdf_sim_end_effector_matches_the_model(name):
    model = load_builtin(name)
    sim = model.sim
    assert sim.kind == "urdf" and sim.path == model.source.path
    assert sim.arm_joints == model.joint_names  # the IK moves every joint of the model
    assert sim.ee == BUILTIN_MODELS[name].sim.ee
    assert builtin_sim_robot(name) == sim  # the built-in cells' registry-only path
    _agree(model)


def test_fetch_sim_is_the_fetchreach_scene_with_prefixed_names():
    model = load_builtin("fetch")
    sim = model.sim
    assert sim.kind == "mjcf" and sim.path.name == "reach.xml"
    assert sim.ee_site and sim.prefix == "robot0:"
    # every arm joint of the simulation is a joint of the model (the torso is held there)
    unprefixed = {j.removeprefix(sim.prefix) for j in sim.arm_joints}
    assert unprefixed <= set(model.joint_names)
    assert set(model.joint_names) - unprefixed == {"torso_lift_joint"}
    assert builtin_sim_robot("fetch") == sim


def test_layout_urdf_sim_moves_the_flange_chain_and_matches_the_model():
    model = load_urdf(HELDOUT / "qa_arm" / "qa_arm.urdf", [HELDOUT], name="qa_arm")
    sim = model.sim
    assert sim.name == "qa_arm" and sim.ee == model.flange_link == "tool0"
    assert sim.arm_joints == flange_chain(model) == model.joint_names
    assert sim.home == (0.0,) * model.nq
    _agree(model)


def test_layout_mjcf_without_a_site_gets_its_flange_as_the_end_effector():
    """The env used to refuse an MJCF without a site; now its TCP is the cara.robots flange."""
    model = load_mjcf(HELDOUT / "mj_arm.xml", name="arm")
    sim = model.sim
    assert sim.kind == "mjcf" and not sim.ee_site and sim.ee == model.flange_link
    assert sim.arm_joints == flange_chain(model)
    _agree(model)
