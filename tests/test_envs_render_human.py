"""cara.envs: off-screen rendering (explicit GL backend expectation) and the person's capsules."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import mujoco
import numpy as np
from envs_support import cell_scenario

from cara.envs.safe_reach import SafeReachEnv
from cara.scenarios.human import CAPSULE_NAMES
from cara.scenarios.types import HumanMotion, Scenario

#: The backend this machine must render with; set CARA_EXPECT_GL=none where no GL library
#: exists, and the test then asserts that rendering fails with a clear cara error instead.
EXPECTED_GL = os.environ.get("CARA_EXPECT_GL", "egl").lower()

_RENDER_SCRIPT = textwrap.dedent(
    """
    import sys, warnings
    import numpy as np
    import gymnasium as gym
    import cara.envs
    from cara.envs.sim import gl_backend
    from cara.errors import ConfigError
    expected = sys.argv[1]
    env = gym.make("cara/UR5SafeReach-v0", render_mode="rgb_array", n_obstacles=2)
    env.reset(seed=0)
    if expected == "none":
        try:
            env.render()
        except ConfigError as exc:
            assert "MUJOCO_GL" in str(exc), str(exc)
            print("RAISED")
            sys.exit(0)
        sys.exit("rendering worked although CARA_EXPECT_GL=none")
    assert gl_backend() == expected, gl_backend()
    from gymnasium.utils.env_checker import check_env
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    a = env.render()
    for _ in range(10):
        env.step(np.array([1.0, 1.0, -1.0], dtype=np.float32))
    b = env.render()
    assert a.shape == (480, 480, 3) and a.dtype == np.uint8, (a.shape, a.dtype)
    assert a.std() > 5.0, a.std()
    assert np.abs(a.astype(int) - b.astype(int)).sum() > 0
    print("RENDERED", a.shape, float(a.std()))
    """
)


def test_render_rgb_array_with_the_expected_backend():
    env = dict(os.environ)
    if EXPECTED_GL == "none":
        env.pop("MUJOCO_GL", None)
    else:
        env["MUJOCO_GL"] = EXPECTED_GL
    proc = subprocess.run(
        [sys.executable, "-c", _RENDER_SCRIPT, EXPECTED_GL],
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert ("RAISED" if EXPECTED_GL == "none" else "RENDERED") in proc.stdout


def test_tested_mujoco_version_range():
    # MjSpec (attach, delete) needs mujoco >= 3.2; developed and tested on 4.0.1.
    major, minor = (int(x) for x in mujoco.__version__.split(".")[:2])
    assert (3, 2) <= (major, minor) < (5, 0), mujoco.__version__


def person_reaching(env: SafeReachEnv, hand) -> Scenario:
    cell = env.cell
    times = np.array([0.0, 4.0])
    root = np.array([[1.15, 0.1, 0.0], [1.15, 0.1, 0.0]])
    motion = HumanMotion(
        kind="reach_into_zone",
        stature=1.75,
        times=times,
        root=root,
        yaw=np.array([np.pi, np.pi]),
        lean=np.array([0.2, 0.2]),
        hand_target=np.array([hand, hand]),
    )
    return cell_scenario(cell, hand, human=motion, process_seed=1)


def test_person_capsules_are_observed_and_register_contact():
    env = SafeReachEnv("ur5", n_obstacles=1, human=True, reward_mode="hran")
    c = len(CAPSULE_NAMES)
    assert env.observation_space["observation"].shape == (6 + 10 + 11 * c,)
    hand = np.array([0.55, 0.1, 1.0])
    obs, info = env.reset(seed=0, options={"scenario": person_reaching(env, hand)})
    feats = obs["observation"][16:].reshape(c, 11)
    assert np.all(feats[:, 10] == 1.0)  # every capsule present
    assert np.all(feats[:, 6] > 0.0)  # radii
    # The capsule geoms in MuJoCo match the scenario's capsules.
    seg, radii, _ = env.scenario.human.capsules_at(0.0)
    sc = env.sim.scene
    np.testing.assert_allclose(env.sim.model.geom_size[sc.human_geom, 0], radii)
    np.testing.assert_allclose(env.sim.data.geom_xpos[sc.human_geom], seg.mean(axis=1), atol=1e-9)
    hit = None
    for _ in range(40):
        a = np.clip((obs["desired_goal"] - obs["achieved_goal"]) / 0.05, -1, 1)
        obs, r, _, _, info = env.step(a)
        if info["collided"]:
            hit = info
            break
    assert hit is not None
    # The person is the last collision object (after the one box slot).
    assert hit["obstacle_forces"][1] > 0.0 and hit["obstacle_forces"][0] == 0.0
    assert hit["cost"] == 1.0
    assert hit["reward_components"].shape == (3,) and hit["reward_components"][2] == -1.0
