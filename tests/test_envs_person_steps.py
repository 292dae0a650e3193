"""The person in a step: its capsule pose is computed once per step (the env asks for the same
time's pose up to three times), and what the env observes and simulates is that time's pose."""

from __future__ import annotations

import numpy as np
import pytest

from cara.envs.safe_reach import SafeReachEnv


@pytest.fixture(scope="module")
def person_env():
    from test_envs_layout_scenarios import ur5_context

    from cara.scenarios import generate

    loaded, ctx = ur5_context()
    val = generate(ctx, "human_only", "validation", None, seed=3)
    env = SafeReachEnv.from_layout(loaded, scenarios=val, n_obstacles=0, human=True)
    return env, val


def test_one_pose_per_step_and_the_observation_is_that_steps_pose(person_env, monkeypatch):
    import cara.scenarios.human as human

    env, val = person_env
    calls = []
    real = human.motion_capsules_at

    def counting(motion, t):
        calls.append(t)
        return real(motion, t)

    monkeypatch.setattr(human, "motion_capsules_at", counting)
    scen = next(s for s in val if s.human.kind != "normal")
    obs, _ = env.reset(options={"scenario": scen})
    dt = env.config.control_dt
    rng = np.random.default_rng(0)
    prev_mid = None
    for _ in range(20):
        tcp_before = obs["achieved_goal"]
        obs, *_ = env.step(rng.uniform(-1, 1, 3))
        seg, radii, _ = real(scen.human, env.state.time)  # the pose of this step's time, fresh
        mid = 0.5 * seg.sum(axis=1)
        feat = obs["observation"][6:].reshape(len(radii), 11)
        tcp = obs["achieved_goal"]
        np.testing.assert_array_equal(feat[:, 0:3], mid - tcp)
        np.testing.assert_array_equal(feat[:, 6], radii)
        if prev_mid is not None:
            v_tcp = (tcp - tcp_before) / dt
            np.testing.assert_array_equal(feat[:, 7:10], (mid - prev_mid) / dt - v_tcp)
        # MuJoCo holds the same capsules (centre of each person geom).
        pos = env.sim.data.geom_xpos[env.sim.scene.human_geom]
        np.testing.assert_allclose(pos, mid, atol=1e-12)
        prev_mid = mid
    assert len(calls) == 21  # reset, then one per step (it was three per step)
    seg, radii = env.state.capsules()
    assert not seg.flags.writeable and not radii.flags.writeable  # the cached pose is shared
