"""cara.envs.layout_cell: environments built from layout files (real UR5/Panda/Fetch models)."""

from __future__ import annotations

import shutil
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from cara.envs import EnvConfig, SafeReachEnv
from cara.envs.layout_cell import NO_TOOL_NOTE, TOOL_NOTE, cell_from_layout
from cara.errors import CaraError, LayoutError, ModelLoadError
from cara.layout import load_layout

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"


def _toward(obs, target, step):
    return np.clip((np.asarray(target) - obs["achieved_goal"]) / step, -1.0, 1.0)


@pytest.fixture(scope="module")
def ur5_cell():
    return cell_from_layout(load_layout(UR5), "ur5")


def test_cell_matches_the_layout(ur5_cell):
    c = ur5_cell
    assert c.robot.name == "ur5" and c.base[:3, 3].tolist() == [0.0, 0.0, 0.8]
    assert c.table.name == "workbench"
    np.testing.assert_allclose(c.table.center, [0.6, 0.0, 0.4])
    np.testing.assert_allclose(c.table.half_size, [0.6, 0.4, 0.4])
    fx = {b.name: b for b in c.fixtures}
    assert set(fx) == {"jig", "back_fence"}
    # The jig mesh (0.2 x 0.15 x 0.1 m, origin at its bottom centre) placed at (0.6, 0.2, 0.8).
    np.testing.assert_allclose(fx["jig"].center, [0.6, 0.2, 0.85], atol=1e-9)
    np.testing.assert_allclose(fx["jig"].half_size, [0.1, 0.075, 0.05], atol=1e-9)
    np.testing.assert_allclose(fx["back_fence"].half_size, [0.025, 1.5, 0.7])
    np.testing.assert_allclose(c.goal_lower, [0.3, -0.25, 0.8])
    np.testing.assert_allclose(c.goal_upper, [0.9, 0.25, 1.1])
    assert c.joint_limits == (("shoulder_pan_joint", -np.deg2rad(120), np.deg2rad(120)),)
    assert np.all(c.motion_lower <= c.goal_lower) and np.all(c.motion_upper >= c.goal_upper)
    assert c.layout_sha256 == load_layout(UR5).sha256
    assert TOOL_NOTE in c.approximations and NO_TOOL_NOTE not in c.approximations
    # The layout's capsule tool (length 0.18 m, radius 0.03 m) on the UR5 flange tool0, as
    # cara.robots places it: TCP at the capsule's end, geometry from -r to length + r along z.
    t = c.tool
    assert t.body == "tool0" and t.kind == "capsule"
    np.testing.assert_allclose(t.frame, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(t.tip, [0.0, 0.0, 0.18])
    np.testing.assert_allclose(t.vertices[:, 2].min(), -0.03, atol=2e-3)
    np.testing.assert_allclose(t.vertices[:, 2].max(), 0.21, atol=2e-3)
    assert np.linalg.norm(t.vertices[:, :2], axis=1).max() >= 0.03 - 1e-9


def test_gymnasium_and_sb3_checkers_pass():
    env = SafeReachEnv.from_layout(UR5, n_obstacles=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def test_scripted_controller_reaches_goals_in_the_task_region(ur5_cell):
    env = SafeReachEnv(cell=ur5_cell, n_obstacles=0)
    lo, hi = ur5_cell.goal_lower, ur5_cell.goal_upper
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        goal = obs["desired_goal"]
        assert np.all(goal >= lo) and np.all(goal <= hi)
        for _ in range(env.config.max_steps):
            obs, _, _, truncated, info = env.step(_toward(obs, goal, env.config.step_size))
            if info["is_success"]:
                break
        assert info["is_success"] and info["distance"] <= 0.05, (seed, info["distance"])


def _first_fixture_contact(env, xy, z_stop):
    """Move above ``xy``, then descend in 5 mm steps; returns (geom name, contact z, TCP z)."""
    import mujoco

    obs, _ = env.reset(seed=0)
    step = env.config.step_size
    above = np.array([xy[0], xy[1], 1.05])
    for _ in range(80):
        obs, *_ = env.step(_toward(obs, above, step))
    assert np.linalg.norm(obs["achieved_goal"] - above) < 2e-3
    for _ in range(int((1.05 - z_stop) / step) + 5):
        obs, _, _, _, info = env.step(np.array([0.0, 0.0, -1.0]))
        if info["fixture_contact_force"] > 0:
            m, d = env.sim.model, env.sim.data
            for i in range(d.ncon):
                for g in (int(d.contact.geom1[i]), int(d.contact.geom2[i])):
                    name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
                    if name.startswith("fixture/"):
                        return name, float(d.contact.pos[i][2]), float(obs["achieved_goal"][2])
    raise AssertionError("no fixture contact during the descent")


def test_descent_touches_the_table_and_the_jig_where_the_layout_puts_them(ur5_cell):
    cell = replace(ur5_cell, motion_lower=np.array([-1.3, -1.3, 0.5]))
    env = SafeReachEnv(cell=cell, n_obstacles=0, step_size=0.005)
    name, z, tcp_z = _first_fixture_contact(env, (0.6, -0.2), 0.6)
    assert name == "fixture/workbench" and abs(z - 0.80) <= 0.01, (name, z)
    assert 0.78 <= tcp_z <= 0.86  # the flange is the lowest robot point, tool down
    name, z, _ = _first_fixture_contact(env, (0.6, 0.2), 0.7)
    assert name == "fixture/jig" and abs(z - 0.90) <= 0.01, (name, z)


def test_ik_keeps_the_software_joint_limit(ur5_cell):
    # Behind the robot at -143 deg: the shoulder pan would need about -160 deg (limit -120).
    target = np.array([-0.45, -0.34, 1.0])
    reached = {}
    for label, cell in (("limited", ur5_cell), ("free", replace(ur5_cell, joint_limits=()))):
        env = SafeReachEnv(cell=cell, n_obstacles=0)
        obs, _ = env.reset(seed=0)
        pans = []
        for _ in range(100):
            obs, *_ = env.step(_toward(obs, target, env.config.step_size))
            pans.append(env.sim.data.qpos[env.sim.scene.arm_qpos[0]])
        reached[label] = float(np.linalg.norm(obs["achieved_goal"] - target))
        if label == "limited":
            assert np.all(np.abs(pans) <= np.deg2rad(120) + 1e-9)
            assert np.isclose(np.min(pans), -np.deg2rad(120), atol=1e-6)
    assert reached["free"] < 0.01 and reached["limited"] > 0.1, reached


@pytest.mark.parametrize("name", ["panda_cell", "fetch_cell"])
def test_other_layouts_start_clear_of_the_table_and_reach(name):
    env = SafeReachEnv.from_layout(ROOT / "layouts" / f"{name}.yaml", n_obstacles=0)
    top = env.cell.table.center[2] + env.cell.table.half_size[2]
    obs, info = env.reset(seed=1)
    assert obs["achieved_goal"][2] > top + 0.05 and info["fixture_contact_force"] == 0.0
    goal = obs["desired_goal"]
    for _ in range(100):
        obs, _, _, _, info = env.step(_toward(obs, goal, env.config.step_size))
    assert info["is_success"], info["distance"]


def _copy_layout(tmp_path, text_edit):
    shutil.copytree(ROOT / "layouts" / "meshes", tmp_path / "meshes")
    text = UR5.read_text(encoding="utf-8")
    new = text_edit(text)
    assert new != text
    path = tmp_path / "layout.yaml"
    path.write_text(new, encoding="utf-8")
    return path


def test_unknown_joint_in_software_limits_is_the_assessment_error(tmp_path):
    """The env reads the robot entry through cara.robots: the same error as `cara assess`."""
    from cara.preflight import prepare

    path = _copy_layout(tmp_path, lambda t: t.replace("shoulder_pan_joint:", "shoulder_pam:"))
    with pytest.raises(ModelLoadError) as err:
        SafeReachEnv.from_layout(path)
    msg = str(err.value)
    assert "robots[0].joint_limits.shoulder_pam" in msg and "shoulder_pan_joint" in msg
    assert str(path) in msg
    with pytest.raises(ModelLoadError) as assess_err:
        prepare(path)
    assert str(assess_err.value) == msg


def test_unknown_robot_or_task_is_a_clear_error():
    with pytest.raises(LayoutError, match=r"robots.*'kuka'.*\['ur5'\]"):
        cell_from_layout(UR5, "kuka")
    with pytest.raises(LayoutError, match=r"tasks.*'weld'.*screw_driving"):
        cell_from_layout(UR5, "ur5", task="weld")
    with pytest.raises(CaraError):
        SafeReachEnv.from_layout(UR5, config=EnvConfig(step_size=-1.0))


def test_pickled_layout_env_keeps_the_limits(ur5_cell):
    import pickle

    env = SafeReachEnv(cell=ur5_cell, n_obstacles=1)
    env.reset(seed=3)
    env.step(np.array([1.0, 0.0, 0.0]))
    clone = pickle.loads(pickle.dumps(env))  # noqa: S301 (our own object, SubprocVecEnv path)
    a = np.array([-1.0, -1.0, 0.2])
    for _ in range(5):
        o1, *_, i1 = env.step(a)
        o2, *_, i2 = clone.step(a)
        np.testing.assert_array_equal(o1["observation"], o2["observation"])
    assert clone.sim.scene.upper[0] == pytest.approx(np.deg2rad(120))
