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


def test_panda_fingers_are_open_by_the_same_amount_in_both_engines():
    """One finger opening for both engines: the registry's ``locked_joints`` (0.04 m, the
    widest geometry) is what the assessment locks and what the simulation holds, so MuJoCo's
    finger bodies sit where pinocchio's do (seeded arm configurations)."""
    import mujoco

    model = load_builtin("panda")
    sim = model.sim
    fingers = {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}
    assert dict(BUILTIN_MODELS["panda"].locked_joints) == fingers
    assert dict(sim.held) == fingers
    compiled = robot_spec(sim).compile()
    data = mujoco.MjData(compiled)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = rng.uniform(model.lower, model.upper)
        for name, value in [*zip(model.joint_names, q, strict=True), *sim.held]:
            data.qpos[compiled.jnt_qposadr[compiled.joint(name).id]] = value
        mujoco.mj_forward(compiled, data)
        poses = model.link_poses(q)
        for link in ("panda_leftfinger", "panda_rightfinger"):
            np.testing.assert_allclose(
                data.xpos[compiled.body(link).id], poses[link][:3, 3], atol=1e-9
            )
        gap = (
            data.xpos[compiled.body("panda_leftfinger").id]
            - data.xpos[compiled.body("panda_rightfinger").id]
        )
        assert np.linalg.norm(gap) == pytest.approx(0.08, abs=1e-9)  # 2 x 0.04 m


def test_fetch_sim_and_assessment_share_the_description_and_differ_in_the_state():
    """The Fetch difference written in docs/envs.md: the FetchReach scene the envs simulate and
    the arm-only MJCF the assessment loads hold the same bodies, collision geoms, joints and
    ranges (both from gymnasium-robotics' robot.xml and shared.xml); the sim adds the three
    base slides and the scene's floor plane. At the same arm and torso values the two engines
    agree on every link but the fingers (closed in the sim, 0.05 m open each in the
    assessment) and the head (tilted by its joint's ref, 0.06 rad, in the sim)."""
    import mujoco

    from cara.robots.builtin import fetch_arm_mjcf

    model = load_builtin("fetch")
    sim = model.sim
    scene = robot_spec(sim).compile()
    arm = mujoco.MjModel.from_xml_path(str(fetch_arm_mjcf()))

    def joints(m, prefix=""):
        return {
            m.joint(j).name.removeprefix(prefix): (int(m.jnt_type[j]), tuple(m.jnt_range[j]))
            for j in range(m.njnt)
        }

    def geoms(m, prefix=""):
        return sorted(
            (
                m.body(m.geom_bodyid[g]).name.removeprefix(prefix),
                int(m.geom_type[g]),
                tuple(np.round(m.geom_size[g], 9)),
                tuple(np.round(m.geom_pos[g], 9)),
            )
            for g in range(m.ngeom)
            if m.geom_bodyid[g] != 0
        )

    js, ja = joints(scene, sim.prefix), joints(arm)
    assert set(js) - set(ja) == {"slide0", "slide1", "slide2"} and set(ja) <= set(js)
    assert all(js[j] == ja[j] for j in ja)
    assert geoms(scene, sim.prefix) == geoms(arm) and len(geoms(arm)) == 17
    assert [scene.geom(g).name for g in range(scene.ngeom) if scene.geom_bodyid[g] == 0] == [
        "floor0"
    ]
    # the state: MuJoCo's sim at home (held slides and torso) against pinocchio's model
    data = mujoco.MjData(scene)
    held = dict(sim.held)
    for name, value in [*held.items(), *zip(sim.arm_joints, sim.home, strict=True)]:
        data.qpos[scene.jnt_qposadr[scene.joint(name).id]] = value
    mujoco.mj_forward(scene, data)
    q = np.array(
        [
            held["robot0:torso_lift_joint"]
            if n == "torso_lift_joint"
            else sim.home[sim.arm_joints.index(sim.sim_name(n))]
            for n in model.joint_names
        ]
    )
    poses = model.link_poses(q)
    base = scene.body(sim.sim_name("base_link")).id
    R0, p0 = data.xmat[base].reshape(3, 3), data.xpos[base]
    inv_base = np.linalg.inv(poses["base_link"])
    apart, turned = {}, {}
    for link, T in poses.items():
        body = mujoco.mj_name2id(scene, mujoco.mjtObj.mjOBJ_BODY, sim.sim_name(link))
        if body < 0:
            continue
        rel = inv_base @ T
        apart[link] = np.abs(rel[:3, 3] - R0.T @ (data.xpos[body] - p0)).max()
        turned[link] = np.abs(rel[:3, :3] - R0.T @ data.xmat[body].reshape(3, 3)).max()
    fingers = {"l_gripper_finger_link", "r_gripper_finger_link"}
    assert {k for k, v in apart.items() if v > 1e-6} <= fingers | {
        k for k in apart if k.startswith("head_camera")
    }
    assert all(apart[f] == pytest.approx(0.05, abs=1e-9) for f in fingers)
    assert {k for k, v in turned.items() if v > 1e-6} == {
        k for k in turned if k.startswith("head_")
    } - {"head_pan_link"}
    assert max(apart[k] for k in apart if k.startswith("head_camera")) < 0.004
    assert apart["gripper_link"] < 1e-6 and turned["gripper_link"] < 1e-6
