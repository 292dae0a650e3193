"""cara.envs safety fixes: the layout tool is simulated, home contacts, joint limits, contacts.

Real models only: the UR5 workbench layout (example-robot-data UR5 and the layout's capsule
tool), the built-in UR5 and Fetch cells.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs.cells import BoxSpec, builtin_cell
from cara.envs.layout_cell import cell_from_layout
from cara.envs.safe_reach import FORCE_INDICATOR_CAP_N, SafeReachEnv
from cara.envs.scene import TOOL_GEOM, build_scene
from cara.errors import ConfigError
from cara.scenarios.types import Scenario

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
#: The layout tool: capsule along the flange z axis, length 0.18 m, radius 0.03 m.
TOOL_LENGTH, TOOL_RADIUS = 0.18, 0.03
TABLE_TOP = 0.80


@pytest.fixture(scope="module")
def ur5_cell():
    return cell_from_layout(UR5, "ur5")


def scenario(cell, goal, boxes=()) -> Scenario:
    """A static scenario in ``cell``; ``boxes``: ((center, half_size), ...)."""
    return cell_scenario(cell, goal, boxes)


def _toward(obs, target, step):
    return np.clip((np.asarray(target) - obs["achieved_goal"]) / step, -1.0, 1.0)


def first_table_contact(cell, xy=(0.6, -0.2)):
    """Descend with the TCP in 5 mm steps above ``xy``; at the first fixture contact return
    (flange z, TCP z, contact z, contacting robot geom names, info)."""
    # The motion box normally stops the TCP 3 cm above the table top: let it go lower.
    cell = replace(cell, motion_lower=np.array([-1.3, -1.3, 0.5]))
    env = SafeReachEnv(cell=cell, n_obstacles=0, step_size=0.005)
    obs, _ = env.reset(seed=0, options={"scenario": scenario(cell, (0.6, -0.2, 1.0))})
    m, d = env.sim.model, env.sim.data
    flange = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot/tool0")
    above = np.array([xy[0], xy[1], 1.05])
    for _ in range(120):
        obs, *_ = env.step(_toward(obs, above, env.config.step_size))
    assert np.linalg.norm(obs["achieved_goal"] - above) < 2e-3
    for _ in range(100):
        obs, _, _, _, info = env.step(np.array([0.0, 0.0, -1.0]))
        if info["fixture_contact_force"] > 0.0:
            names, zs = set(), []
            sc = env.sim.scene
            for i in range(d.ncon):
                g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
                if sc.fixture_geom[g1] or sc.fixture_geom[g2]:
                    g = g2 if sc.fixture_geom[g1] else g1
                    names.add(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or str(g))
                    zs.append(float(d.contact.pos[i][2]))
            return float(d.xpos[flange][2]), float(obs["achieved_goal"][2]), min(zs), names, info
    raise AssertionError("no fixture contact during the descent")


def test_layout_tool_touches_the_table_with_its_tip_not_the_flange(ur5_cell):
    flange_z, tcp_z, contact_z, names, info = first_table_contact(ur5_cell)
    # The capsule's lowest point (tip + radius) reaches the table top: contact there, with the
    # flange a tool length + radius higher and the TCP (the tool tip) one radius higher.
    assert names == {"robot/" + TOOL_GEOM}
    assert abs(contact_z - TABLE_TOP) <= 0.01, contact_z
    assert abs(tcp_z - (TABLE_TOP + TOOL_RADIUS)) <= 0.01, tcp_z
    assert abs(flange_z - (TABLE_TOP + TOOL_LENGTH + TOOL_RADIUS)) <= 0.01, flange_z
    assert info["fixture_contact"] and 0.0 <= info["fixture_penetration_m"] <= 0.006  # 1 step
    # Without the tool the flange itself must come down to the table before anything touches.
    flange_z, tcp_z, contact_z, names, _ = first_table_contact(replace(ur5_cell, tool=None))
    assert TOOL_GEOM not in " ".join(names)
    assert abs(contact_z - TABLE_TOP) <= 0.01 and flange_z < TABLE_TOP + 0.07, flange_z
    assert tcp_z == pytest.approx(flange_z, abs=1e-9)  # no tool: the TCP is the flange


def test_tcp_is_the_tool_tip_and_tool_contacts_are_robot_contacts(ur5_cell):
    env = SafeReachEnv(cell=ur5_cell, n_obstacles=2, reward_mode="hran")
    tip, rot = env._home_tcp()
    m, d = env.sim.model, env.sim.data
    flange = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot/tool0")
    # Tool pointing down at home: the tip is 0.18 m along the flange z axis.
    np.testing.assert_allclose(tip, d.xpos[flange] + d.xmat[flange].reshape(3, 3)[:, 2] * 0.18)
    assert rot[2, 2] == pytest.approx(-1.0, abs=1e-6)
    # A small box around the tool tip only (0.15 m below the flange).
    box = (tip, (0.02, 0.02, 0.02))
    goal = tip + np.array([0.2, 0.0, 0.0])
    obs, info = env.reset(seed=0, options={"scenario": scenario(ur5_cell, goal, [box])})
    np.testing.assert_allclose(obs["achieved_goal"], tip)
    assert info["collided"] and info["cost"] == 1.0
    assert info["obstacle_forces"][0] > 0.0 and info["obstacle_forces"][1] == 0.0
    np.testing.assert_array_equal(info["contact"], [True, False])
    assert 0.01 < info["penetration_m"][0] <= 0.05 + 1e-6 and info["penetration_m"][1] == 0.0
    np.testing.assert_array_equal(info["reward_components"], [-1.0, -1.0, 0.0])
    # The same box without the tool: nothing touches it (the flange is 0.18 m higher).
    bare = SafeReachEnv(cell=replace(ur5_cell, tool=None), n_obstacles=2)
    _, info = bare.reset(seed=0, options={"scenario": scenario(ur5_cell, goal, [box])})
    assert not info["collided"] and not info["contact"].any()


def test_a_moving_link_touching_a_fixture_at_home_is_an_error():
    cell = builtin_cell("ur5")
    env = SafeReachEnv(cell=cell, n_obstacles=0)
    flange, _ = env._home_tcp()
    jig = BoxSpec("jig", center=flange, half_size=(0.05, 0.05, 0.05))
    with pytest.raises(ConfigError) as err:
        build_scene(replace(cell, fixtures=(jig,)), 0, 0)
    msg = str(err.value)
    assert "home pose is invalid" in msg and "'jig'" in msg and "robot.home" in msg
    assert "link '" in msg and "_link'" in msg  # names the UR5 link (wrist_3_link, ee_link)
    assert str(cell.robot.path) in msg


def test_only_bodies_no_arm_joint_moves_are_excluded_at_home():
    # Fetch stands on planar slide joints (held fixed), so its base is not welded to the world
    # and MuJoCo would report its contact with a plinth under it: that pair only is excluded.
    cell = builtin_cell("fetch")
    plinth = BoxSpec("plinth", center=(0.69, 0.744, 0.0), half_size=(0.15, 0.15, 0.03))
    cell = replace(cell, fixtures=(plinth,))
    scene = build_scene(cell, 1, 0)
    assert scene.excluded == (("robot0:base_link", "plinth"),)
    env = SafeReachEnv(cell=cell, n_obstacles=1)
    obs, info = env.reset(seed=0)
    assert not info["fixture_contact"] and info["fixture_contact_force"] == 0.0
    # The built-in cells and the layouts exclude nothing (a fixed base is welded to the world).
    assert build_scene(builtin_cell("ur5"), 0, 0).excluded == ()


def test_every_env_applies_the_cell_joint_limits(ur5_cell):
    # A plain SafeReachEnv on the layout cell (not SafeReachEnv) keeps the +-120 deg pan.
    env = SafeReachEnv(cell=ur5_cell, n_obstacles=0)
    assert type(env) is SafeReachEnv
    obs, _ = env.reset(seed=0)
    sc = env.sim.scene
    lim = np.deg2rad(120)
    assert sc.lower[0] == pytest.approx(-lim) and sc.upper[0] == pytest.approx(lim)
    pan = mujoco.mj_name2id(env.sim.model, mujoco.mjtObj.mjOBJ_JOINT, "robot/shoulder_pan_joint")
    np.testing.assert_allclose(env.sim.model.jnt_range[pan], [-lim, lim])
    # Behind the robot: the pan would need about -160 deg.
    target = np.array([-0.45, -0.34, 1.0])
    pans = []
    for _ in range(100):
        obs, *_ = env.step(_toward(obs, target, env.config.step_size))
        pans.append(env.sim.data.qpos[sc.arm_qpos[0]])
    assert np.all(np.abs(pans) <= lim + 1e-9) and np.min(pans) == pytest.approx(-lim, abs=1e-6)
    assert np.linalg.norm(obs["achieved_goal"] - target) > 0.1


def test_bad_cell_joint_limits_are_config_errors(ur5_cell):
    bad = replace(ur5_cell, joint_limits=(("shoulder_pam", -1.0, 1.0),))
    with pytest.raises(ConfigError, match=r"cell.joint_limits\[0\].*'shoulder_pam'.*elbow_joint"):
        build_scene(bad, 0, 0)
    off = replace(ur5_cell, joint_limits=(("elbow_joint", 4.0, 5.0),))  # hardware: +-pi
    with pytest.raises(ConfigError, match="does not overlap"):
        build_scene(off, 0, 0)


def test_force_threshold_must_stay_below_the_indicator_cap():
    from cara.envs import RewardConfig

    with pytest.raises(ConfigError, match="reward.force_threshold.*10000"):
        RewardConfig(force_threshold=FORCE_INDICATOR_CAP_N)
    assert RewardConfig(force_threshold=100.0).force_threshold == 100.0


def test_contact_forces_are_bounded_and_penetration_is_reported():
    env = SafeReachEnv("ur5", n_obstacles=2)
    tcp, _ = env._home_tcp()
    depths = []
    for half in (0.02, 0.1):
        sc = scenario(env.cell, tcp + [0.1, 0.0, 0.0], [(tcp, (half,) * 3)])
        _, info = env.reset(seed=0, options={"scenario": sc})
        forces = info["obstacle_forces"]
        assert np.all(np.isfinite(forces)) and np.all(forces <= FORCE_INDICATOR_CAP_N)
        assert info["max_contact_force"] == forces.max() > 0.0 and info["collided"]
        np.testing.assert_array_equal(info["contact"], forces > 0)
        depths.append(info["penetration_m"][0])
    # The flange sits at the box centre: the overlap grows with the box (about its half size).
    assert depths[0] == pytest.approx(0.02, abs=0.005) and depths[1] == pytest.approx(0.1, abs=0.01)


def test_from_layout_classmethod_and_verify_exports():
    env = SafeReachEnv.from_layout(UR5, n_obstacles=1)
    assert isinstance(env, SafeReachEnv) and env.cell.tool is not None
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    import cara.verify as verify
    from cara.verify.measured_risk import measured_risk

    assert verify.measured_risk is measured_risk  # the function, not the submodule

    for name in ("measured_risk", "attach_verification", "verification_rollouts"):
        assert callable(getattr(verify, name)) and name in verify.__all__
    lo, hi = verify.wilson_interval(0, 20)
    assert lo == 0.0 and 0.15 < hi < 0.17  # Wilson 95 %: 3.84 / 23.84
