"""cara.verify: one rollout loop behind ``evaluate`` and ``verification_rollouts``.

The expected numbers were first recorded from the two separate loops the module had before they
were merged (UR5 workbench layout, three obstacle slots and the person, the straight-line
policy), and recorded again when the scenarios changed (issue #17, see EPISODES): the loop must
reproduce them exactly, batched or not.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from test_envs_layout_scenarios import SHOULDER, ball_reach, zone_in

from cara.envs import EnvConfig, SafeReachEnv
from cara.errors import ConfigError
from cara.layout import load_layout
from cara.scenarios import context_from_layout, generate
from cara.verify import (
    EpisodeRecord,
    RolloutStats,
    evaluate,
    rollout_episodes,
    verification_rollouts,
)
from cara.verify.baselines import AxisClippedPolicy
from cara.verify.measured_risk import VerificationStats, ZoneCounts

UR5 = Path(__file__).resolve().parents[1] / "layouts" / "ur5_workbench.yaml"
NAMES = ("obstacle0", "obstacle1", "obstacle2", "person")

#: The numbers were recorded with the per-axis clipped script (``AxisClippedPolicy``, the
#: former ``StraightLinePolicy``), so that is the policy these regression tests roll out.
#: Per episode: (success, collided, max contact force N, return, highest force per slot N
#: (obstacle0..2, person), the person's zone). First recorded from the two old loops; recorded
#: again (same merged loop) when the scenarios changed under issue #17: dynamic obstacles now
#: start aimed within the 20 deg jitter cone (which also shifts the later draws of the set, so
#: other people and zones), and the env's own sampler is cara.scenarios with winnable
#: scenarios (SEEDED). The case's envs keep ``end_at_success="never"`` (every episode runs 100
#: steps) so that the totals still count contacts after the goal is reached.
EPISODES = (
    (True, False, 0.0, -6.0, (0.0, 0.0, 0.0, 0.0), ""),
    (True, True, 10000.0, -91.0, (0.0, 10000.0, 0.0, 10000.0), "ur5-impact-1"),
    (True, False, 0.0, -4.0, (0.0, 0.0, 0.0, 0.0), ""),
    (True, False, 0.0, -2.0, (0.0, 0.0, 0.0, 0.0), "ur5-impact-1"),
    (True, False, 0.0, -1.0, (0.0, 0.0, 0.0, 0.0), "ur5-impact-1"),
    (True, True, 60.60771076670112, -76.0, (0.0, 0.0, 0.0, 60.60771076670112), "ur5-impact-2"),
    (True, True, 797.9845610375545, -9.0, (0.0, 797.9845610375545, 0.0, 0.0), ""),
    (True, False, 0.0, 0.0, (0.0, 0.0, 0.0, 0.0), "ur5-impact-1"),
    (True, False, 0.0, -6.0, (0.0, 0.0, 0.0, 0.0), "ur5-impact-1"),
    (True, True, 907.6828214793825, -87.0, (0.0, 0.0, 0.0, 907.6828214793825), "ur5-impact-1"),
)
#: ``verification_rollouts`` and ``evaluate`` on the ten scenarios together.
VERIFICATION = VerificationStats(
    episodes=10,
    successes=10,
    safe_successes=6,
    collisions=4,
    max_contact_force_n=(
        ("obstacle0", 0.0),
        ("obstacle1", 10000.0),
        ("obstacle2", 0.0),
        ("person", 10000.0),
    ),
    zones=(
        # safe_successes (added later): every contact-free episode of the ten reached its goal.
        ("ur5-impact-1", ZoneCounts(6, 2, 2, 10000.0, 4)),
        ("ur5-impact-2", ZoneCounts(1, 1, 1, 60.60771076670112, 0)),
    ),
    mean_return=-28.2,
)
#: (The last field, reached_before_contact, was added after the merge; its value is checked
#: against an independent loop in test_reached_before_contact_matches_a_plain_loop.)
ROLLOUT = RolloutStats(10, 0.6, 1.0, 0.4, 10000.0, -28.2, 1.0)
#: ``evaluate`` on the built-in UR5 cell, three static obstacles from the env's own sampler
#: (winnable scenarios), seeds 50..55.
SEEDED = RolloutStats(6, 1.0, 1.0, 0.0, 0.0, -3.6666666666666665, 1.0)


def _flat(x) -> list:
    """Leaves of nested dataclasses / tuples / lists / dicts, in order."""
    if dataclasses.is_dataclass(x):
        x = dataclasses.astuple(x)
    if isinstance(x, dict):
        x = sorted(x.items())
    if isinstance(x, (tuple, list)):
        return [leaf for item in x for leaf in _flat(item)]
    return [x]


def close(got, recorded) -> bool:
    """``got`` equals the recorded golden value: exact for ints, bools and strings; floats to
    1e-9 relative (MuJoCo contact forces may differ in the last digits on another CPU).
    Comparisons between two code paths in this run stay exact (``==``)."""
    a, b = _flat(got), _flat(recorded)
    return len(a) == len(b) and all(
        (x == pytest.approx(y, rel=1e-9, abs=1e-9))
        if isinstance(y, float) and not isinstance(y, bool)
        else x == y
        for x, y in zip(a, b, strict=True)
    )


@pytest.fixture(scope="module")
def case():
    loaded = load_layout(UR5)
    reach = ball_reach(SHOULDER, 1.0)
    zones = (
        zone_in(reach, "ur5-impact-1", [0.0, -0.8, 0.8], [1.2, -0.3, 1.4]),
        zone_in(reach, "ur5-impact-2", [0.0, 0.3, 0.8], [1.2, 0.8, 1.4]),
    )
    ctx = context_from_layout(loaded, reach, zones, robot="ur5")
    val = generate(ctx, "human", "validation", None, seed=3)
    picked = [val[i] for i in range(0, 10 * 97, 97)]
    cfg = EnvConfig(n_obstacles=3, human=True, end_at_success="never")
    envs = [SafeReachEnv.from_layout(loaded, scenarios=val, config=cfg) for _ in range(3)]
    return envs, AxisClippedPolicy(envs[0].config.step_size), picked


@pytest.fixture(scope="module")
def single(case):
    """The records of the ten scenarios on one env."""
    envs, policy, picked = case
    return rollout_episodes(policy, envs[0], scenarios=picked)


def test_case_is_the_recorded_one(case):
    _, _, picked = case
    assert [s.index for s in picked] == list(range(0, 970, 97))
    assert [(s.human.zone if s.human else "") for s in picked] == [e[5] for e in EPISODES]


def test_records_reproduce_the_old_per_episode_numbers(case, single):
    envs, _, _ = case
    records = single
    assert all(isinstance(r, EpisodeRecord) for r in records)
    got = [
        (r.success, r.collided, r.max_contact_force, r.episode_return, r.object_forces)
        for r in records
    ]
    assert close(got, [e[:5] for e in EPISODES])
    assert [r.steps for r in records] == [envs[0].config.max_steps] * len(EPISODES)
    assert [r.safe_success for r in records] == [e[0] and not e[1] for e in EPISODES]
    # The episode's force is its highest slot force (info["max_contact_force"] is their max).
    assert [r.max_contact_force for r in records] == [max(r.object_forces) for r in records]


def test_evaluate_and_verification_reproduce_the_old_totals(case):
    envs, policy, picked = case
    assert close(verification_rollouts(policy, envs[0], picked), VERIFICATION)
    assert close(evaluate(policy, envs[0], scenarios=picked), ROLLOUT)


def test_evaluate_and_verification_agree_per_episode(case):
    envs, policy, picked = case
    for scenario, (ok, collided, fmax, ret, forces, zone) in zip(picked, EPISODES, strict=True):
        e = evaluate(policy, envs[0], scenarios=[scenario])
        v = verification_rollouts(policy, envs[0], [scenario])
        got = (e.success, e.collision, e.max_contact_force, e.mean_return)
        assert close(got, (float(ok), float(collided), fmax, ret))
        assert close((v.successes, v.collisions, v.mean_return), (int(ok), int(collided), ret))
        assert close(v.max_contact_force_n, tuple(zip(NAMES, forces, strict=True)))
        assert max(f for _, f in v.max_contact_force_n) == e.max_contact_force
        assert close(
            dict(v.zones),
            {zone: ZoneCounts(1, int(collided), int(forces[3] > 0), fmax, int(ok and not collided))}
            if zone
            else {},
        )


def test_batched_equals_single_env(case, single):
    envs, policy, picked = case
    # Three envs over ten scenarios: chunks of 3, 3, 3 and a last one of 1.
    assert rollout_episodes(policy, envs, scenarios=picked) == single
    assert verification_rollouts(policy, envs, picked) == verification_rollouts(
        policy, envs[0], picked
    )
    assert close(verification_rollouts(policy, envs, picked), VERIFICATION)
    assert evaluate(policy, tuple(envs[:2]), scenarios=picked) == evaluate(
        policy, envs[0], scenarios=picked
    )


def test_seeded_evaluate_reproduces_the_old_numbers():
    cfg = EnvConfig(n_obstacles=3)
    env = SafeReachEnv(robot="ur5", config=cfg)
    policy = AxisClippedPolicy(env.config.step_size)
    seeds = list(range(50, 56))
    one = evaluate(policy, env, seeds=seeds)
    assert close(one, SEEDED)
    assert evaluate(policy, [env, SafeReachEnv(robot="ur5", config=cfg)], seeds=seeds) == one


def test_bad_calls_name_what_is_wrong(case):
    envs, policy, picked = case
    with pytest.raises(ConfigError, match="no verification scenarios"):
        verification_rollouts(policy, envs[0], iter(()))
    with pytest.raises(ValueError, match="exactly one of seeds or scenarios"):
        evaluate(policy, envs[0], seeds=[1], scenarios=picked[:1])
    with pytest.raises(ValueError, match="at least one env"):
        rollout_episodes(policy, [], scenarios=picked[:1])
    with pytest.raises(ValueError, match="at least one env"):
        verification_rollouts(policy, [], picked[:1])
    with pytest.raises(ValueError, match="at least one episode"):
        evaluate(policy, envs[0], seeds=[])


def test_reached_before_contact_matches_a_plain_loop():
    """First success / first contact steps against a plain step loop, on moving obstacles
    (where holding the goal is much harder than reaching it). The episodes run their 100 steps
    (``end_at_success="never"``); with the default rule they end at the first safe success, so
    safe success and reached-before-contact are then the same thing."""
    cfg = EnvConfig(n_obstacles=3, dynamic=True, end_at_success="never")
    env = SafeReachEnv(robot="ur5", config=cfg)
    policy = AxisClippedPolicy(env.config.step_size)
    seeds = list(range(20, 32))
    records = rollout_episodes(policy, [env, SafeReachEnv(robot="ur5", config=cfg)], seeds=seeds)
    for seed, r in zip(seeds, records, strict=True):
        obs, _ = env.reset(seed=seed)
        first_ok = first_hit = -1
        for t in range(env.config.max_steps):
            obs, _, _, _, info = env.step(policy.predict(obs)[0])
            if first_ok < 0 and info["is_success"]:
                first_ok = t
            if first_hit < 0 and info["collided"]:
                first_hit = t
        assert (r.first_success_step, r.first_contact_step) == (first_ok, first_hit)
        assert r.collided == (first_hit >= 0)
        assert r.reached_before_contact == (
            first_ok >= 0 and (first_hit < 0 or first_hit > first_ok)
        )
        # Ending at the goal with no contact implies having reached it before any contact.
        assert r.reached_before_contact or not r.safe_success
    st = RolloutStats.from_episodes(records)
    assert st.reached_before_contact >= st.safe_success
    # The straight line reaches the goal first almost always, but is hit later in most episodes.
    assert st.reached_before_contact - st.safe_success >= 0.25
    ends = EnvConfig(n_obstacles=3, dynamic=True)
    default = rollout_episodes(policy, SafeReachEnv(robot="ur5", config=ends), seeds=seeds)
    assert [r.safe_success for r in default] == [r.reached_before_contact for r in records]
