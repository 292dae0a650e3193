"""The safety shield (cara.shield) on real MuJoCo envs: bound, distances, no contacts."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs import EnvConfig, SafeReachEnv
from cara.errors import ConfigError
from cara.scenarios import generate
from cara.shield import Shield, ShieldConfig, SweepBound, clearances, install_shield
from cara.shield.config import load_shield_config
from cara.shield.direction import Supports, directional_share, directional_shares
from cara.training.config import parse_config
from cara.training.validation import cell_context
from cara.verify import StraightLinePolicy, rollout_episodes
from cara.verify.baselines import RandomPolicy


def _geom_points(model, g: int) -> np.ndarray:
    """(P, 3) points of geom g in its own frame: mesh vertices, or box corners."""
    if int(model.geom_type[g]) == mujoco.mjtGeom.mjGEOM_MESH:
        mid = int(model.geom_dataid[g])
        a, n = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        return np.asarray(model.mesh_vert[a : a + n])
    h = np.asarray(model.geom_size[g])
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return signs * h


def _world_points(data, g: int, pts: np.ndarray) -> np.ndarray:
    return data.geom_xpos[g] + pts @ data.geom_xmat[g].reshape(3, 3).T


def _random_steps(robot: str, seed: int, n: int):
    """The env, its SweepBound, the geoms' points and ``n`` random steps ``(q0, q1)`` of up to
    0.3 rad per joint from random configurations; ``data`` holds the kinematics of each q0
    when it is yielded."""
    env = SafeReachEnv(robot=robot)
    env.reset(seed=0)
    m, d, sc = env.sim.model, env.sim.data, env.sim.scene
    env.sim.kinematics(sc.base_qpos)
    bound = SweepBound.from_sim(env.sim)
    pts = {int(g): _geom_points(m, int(g)) for g in bound.geoms}
    rng = np.random.default_rng(seed)
    arm = bound.arm_qpos
    for _ in range(n):
        q0 = sc.base_qpos.copy()
        q0[arm] = rng.uniform(np.maximum(sc.lower, -3), np.minimum(sc.upper, 3))
        q1 = q0.copy()
        q1[arm] += rng.uniform(-0.3, 0.3, len(arm))
        d.qpos[:] = q0
        mujoco.mj_kinematics(m, d)
        yield env, bound, pts, rng, q0, q1


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_sweep_bound_covers_every_vertex_path(robot):
    """No mesh vertex travels farther along a (finely sampled) linear joint path than the bound
    (the sum over pieces of the worst vertex's chord bounds every vertex's path from above),
    for random steps up to 0.3 rad per joint from random configurations."""
    worst = 0.0
    for env, bound, pts, _rng, q0, q1 in _random_steps(robot, 3, 25):
        m, d = env.sim.model, env.sim.data
        delta = bound.travel(d, q0, q1)
        start = {g: _world_points(d, g, p) for g, p in pts.items()}
        path = dict.fromkeys(pts, 0.0)
        prev = start
        for s in np.linspace(0, 1, 41)[1:]:
            d.qpos[:] = q0 + s * (q1 - q0)
            mujoco.mj_kinematics(m, d)
            now = {g: _world_points(d, g, p) for g, p in pts.items()}
            for g in pts:  # path length, summed over the worst vertex of each piece
                path[g] += float(np.max(np.linalg.norm(now[g] - prev[g], axis=1)))
            prev = now
        for i, g in enumerate(bound.geoms):
            g = int(g)
            moved = float(np.max(np.linalg.norm(prev[g] - start[g], axis=1)))
            assert moved <= path[g] + 1e-12
            assert path[g] <= delta[i] + 1e-9, (robot, m.geom(g).name, path[g], delta[i])
            worst = max(worst, moved / delta[i] if delta[i] > 0 else 0.0)
    assert worst > 0.3  # the bound is not absurdly loose either


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_directional_bound_covers_every_vertex_path(robot):
    """For random directions n and random steps up to 0.3 rad per joint, every mesh vertex's
    displacement along n stays below ``t c + a t^2`` (c: the origin's velocity along n plus the
    support of n x omega, a: SweepBound.curvature) at every sampled t, and the first-order
    term is tight (the bound without the a term fails somewhere)."""
    ts = np.linspace(0, 1, 21)[1:]
    used = 0.0
    supports = None
    for env, bound, pts, rng, q0, q1 in _random_steps(robot, 5, 20):
        m, d = env.sim.model, env.sim.data
        supports = supports or Supports.from_model(m, bound.geoms)
        v, omega = bound.velocity(d, q0, q1)
        curv = bound.curvature(q0, q1)
        normals = rng.normal(size=(len(bound.geoms), 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        start = {g: _world_points(d, g, p) for g, p in pts.items()}
        c = np.array(
            [
                normals[i] @ v[i] + supports(d, i, np.cross(normals[i], omega[i]))
                for i in range(len(bound.geoms))
            ]
        )
        for t in ts:
            d.qpos[:] = q0 + t * (q1 - q0)
            mujoco.mj_kinematics(m, d)
            for i, g in enumerate(bound.geoms):
                g = int(g)
                moved = float(np.max((_world_points(d, g, pts[g]) - start[g]) @ normals[i]))
                assert moved <= t * c[i] + curv[i] * t * t + 1e-9, (robot, m.geom(g).name, t)
                if curv[i] > 0:
                    used = max(used, (moved - t * c[i]) / (curv[i] * t * t))
    assert used > 0.01  # the second-order term is needed, and not absurdly loose


def test_directional_share_is_the_root_of_the_quadratic():
    assert directional_share(0.004, 0.0, 0.01) == pytest.approx(np.sqrt(0.4))
    assert directional_share(0.004, 0.002, 0.0) == pytest.approx(2.0)
    assert directional_share(0.004, -0.01, 0.0) == np.inf
    assert directional_share(0.0, -0.01, 0.01) == 0.0
    s = directional_share(0.003, 0.01, 0.02)
    assert 0.01 * s + 0.02 * s * s == pytest.approx(0.003)
    cases = [(0.004, 0.0, 0.01), (0.004, 0.002, 0.0), (0.004, -0.01, 0.0), (0.0, -0.01, 0.01)]
    cases += [(0.003, 0.01, 0.02), (-0.001, 0.01, 0.02)]
    np.testing.assert_allclose(
        directional_shares(*np.array(cases).T), [directional_share(*x) for x in cases]
    )


def test_clearances_are_lower_bounds_and_exact_below_the_threshold():
    env = SafeReachEnv(robot="ur5")
    env.reset(seed=4)
    m, d, sc = env.sim.model, env.sim.data, env.sim.scene
    robot = np.flatnonzero(sc.robot_geom)
    boxes = np.asarray(sc.obstacle_geom)
    exact = np.array(
        [[mujoco.mj_geomDistance(m, d, int(g), int(o), 10.0, None) for o in boxes] for g in robot]
    )
    need = np.full(exact.shape, 0.3)
    out = clearances(env.sim, robot, boxes, need)
    assert np.all(out <= exact + 1e-9)
    near = exact < 0.3
    assert near.any()
    np.testing.assert_allclose(out[near], exact[near], atol=1e-9)


def _grid(env, n, seed=0):
    grid = generate(cell_context(env, env.cell.robot.name), "static3", "validation", None, seed)
    return [grid[int(i)] for i in np.linspace(0, len(grid) - 1, n).round()]


class _Recorder(Shield):
    """A shield that records every committed motion (q_from, q_committed)."""

    def __call__(self, env, q_from, q_to):
        q = super().__call__(env, q_from, q_to)
        self.moves.append((np.array(q_from), np.array(q)))
        return q


def _min_path_distance(env, moves, geoms, samples=12) -> float:
    """Smallest robot-to-geoms distance over finely sampled linear paths of the moves."""
    m = env.sim.model
    d = mujoco.MjData(m)
    d.qpos[:] = env.sim.data.qpos
    d.mocap_pos[:] = env.sim.data.mocap_pos
    d.mocap_quat[:] = env.sim.data.mocap_quat
    robot = np.flatnonzero(env.sim.scene.robot_geom)
    best = np.inf
    for q0, q1 in moves:
        for s in np.linspace(0, 1, samples):
            d.qpos[:] = q0 + s * (q1 - q0)
            mujoco.mj_kinematics(m, d)
            for g in robot:
                for o in geoms:
                    best = min(best, mujoco.mj_geomDistance(m, d, int(g), int(o), 0.05, None))
    return best


def test_shield_keeps_random_and_straight_policies_off_the_boxes_along_the_whole_path():
    env = SafeReachEnv(robot="ur5")
    grid = _grid(env, 90)
    straight = StraightLinePolicy(env.config.step_size)
    free = rollout_episodes(straight, env, scenarios=grid)
    hit = [i for i, r in enumerate(free) if r.collided]
    # The grid episodes the straight line loses to a box, and as many it wins.
    won = [i for i in range(len(grid)) if i not in hit][: len(hit)]
    scenarios = [grid[i] for i in hit + won]
    free_random = rollout_episodes(RandomPolicy(1), env, scenarios=scenarios)
    assert len(hit) >= 3 and sum(r.collided for r in free_random) >= 3
    shield = _Recorder()
    shield.moves = []
    shield.install(env)
    for policy in (straight, RandomPolicy(1)):
        for scen in scenarios:
            shield.moves = []
            rec = rollout_episodes(policy, env, scenarios=[scen])[0]
            assert not rec.collided
            # Sound for the continuous motion, not only at the steps' ends.
            assert _min_path_distance(env, shield.moves, env.sim.scene.obstacle_geom) > 0.0
    st = shield.stats()
    assert st.steps > 0 and 0 < st.intervention_rate < 1 and st.ms_per_step > 0


def test_shield_leaves_a_free_motion_unchanged():
    """Without obstacles nothing is ever scaled: the records equal the unshielded ones."""
    env = SafeReachEnv(robot="ur5", config=EnvConfig(n_obstacles=0))
    policy = StraightLinePolicy(env.config.step_size)
    free = rollout_episodes(policy, env, seeds=range(4))
    shield = install_shield(env)
    assert rollout_episodes(policy, env, seeds=range(4)) == free
    assert shield.stats().interventions == 0


def test_shield_stops_before_a_box_on_the_straight_path():
    env = SafeReachEnv(robot="ur5", n_obstacles=1)
    env.reset(seed=0)
    tcp = env._home_tcp()[0]
    goal = np.asarray(env.scenario.goal, float)
    blocked = cell_scenario(env.cell, goal, [(0.5 * (tcp + goal), np.full(3, 0.03))])
    policy = StraightLinePolicy(env.config.step_size)
    assert rollout_episodes(policy, env, scenarios=[blocked])[0].collided
    shield = install_shield(env)
    rec = rollout_episodes(policy, env, scenarios=[blocked])[0]
    assert not rec.collided and not rec.success
    assert shield.stats().interventions > 0


def test_shield_uses_the_bounding_radii_of_the_current_episode():
    """Box sizes change per episode (Sim.sync rewrites geom_size and geom_rbound): a shield
    built in an episode with small boxes must see the large box of the next one."""
    env = SafeReachEnv(robot="ur5", n_obstacles=1)
    env.reset(seed=0)
    tcp = env._home_tcp()[0]
    goal = np.asarray(env.scenario.goal, float)
    small = cell_scenario(env.cell, goal, [(tcp + [0.0, 0.0, 0.4], np.full(3, 0.01))])
    policy = StraightLinePolicy(env.config.step_size)
    shield = _Recorder()
    shield.install(env)
    shield.moves = []
    rollout_episodes(policy, env, scenarios=[small])
    big = cell_scenario(env.cell, goal, [(0.5 * (tcp + goal), np.full(3, 0.08))])
    shield.moves = []
    rec = rollout_episodes(policy, env, scenarios=[big])[0]
    assert not rec.collided
    assert _min_path_distance(env, shield.moves, env.sim.scene.obstacle_geom) > 0.0


def test_shield_keeps_the_moving_arm_off_a_moving_box():
    """A box crossing the arm's workspace at 0.5 m/s (the scenario's dynamics bound 0.6 m/s):
    with the shield no step on which the arm moved ends in contact with it."""
    cfg = EnvConfig(n_obstacles=1, end_at_success="never")
    env = SafeReachEnv(robot="ur5", config=cfg)
    env.reset(seed=0)
    tcp = env._home_tcp()[0]
    goal = np.asarray(env.scenario.goal, float)
    start = 0.5 * (tcp + goal) + [0.0, 0.5, 0.0]
    scen = cell_scenario(env.cell, goal, [(start, np.full(3, 0.06))], velocities=[[0, -0.5, 0]])

    def run(seed):
        policy = StraightLinePolicy(env.config.step_size) if seed < 0 else RandomPolicy(seed)
        obs, _ = env.reset(options={"scenario": scen})
        moving, q = 0, env.sim.data.qpos.copy()
        for _ in range(100):
            a, _ = policy.predict(obs)
            obs, _, _, _, info = env.step(a)
            q_new = env.sim.data.qpos.copy()
            moving += bool(info["contact"][0] and not np.array_equal(q_new, q))
            q = q_new
        return moving

    free = sum(run(seed) for seed in (-1, 0, 1, 2))
    shield = install_shield(env)
    assert sum(run(seed) for seed in (-1, 0, 1, 2)) == 0
    assert free > 0 and shield.stats().interventions > 0


def _walker(env, start_x: float, speed: float):
    """A person walking along -x towards the robot's table at ``speed`` m/s."""
    from cara.scenarios.types import HumanMotion

    times = np.array([0.0, 4.0])
    root = np.array([[start_x, 0.0, 0.0], [start_x - speed * 4.0, 0.0, 0.0]])
    return HumanMotion(
        kind="sudden_approach",
        stature=1.75,
        times=times,
        root=root,
        yaw=np.array([np.pi, np.pi]),
        lean=np.zeros(2),
        hand_target=np.full((2, 3), np.nan),
    )


def test_shield_stops_the_robot_before_the_person_can_reach_it():
    cfg = EnvConfig(n_obstacles=0, human=True, end_at_success="never")
    env = SafeReachEnv(robot="ur5", config=cfg)
    env.reset(seed=0)
    goal = np.array([0.65, -0.35, 0.88])
    scen = cell_scenario(env.cell, goal, human=_walker(env, 1.8, 1.0))
    k = env.config.n_obstacles  # the person's collision-object index

    def run():
        policy = RandomPolicy(5)  # keeps the arm moving all the time
        obs, _ = env.reset(options={"scenario": scen})
        moving_contact, moved, q = 0, 0, env.sim.data.qpos.copy()
        for _ in range(100):
            a, _ = policy.predict(obs)
            obs, _, term, trunc, info = env.step(a)
            q_new = env.sim.data.qpos.copy()
            step_moved = not np.array_equal(q_new, q)
            moved += step_moved
            moving_contact += bool(step_moved and info["contact"][k])
            q = q_new
            if term or trunc:
                break
        return moved, moving_contact, info

    shield = install_shield(env, ShieldConfig(stop_time_s=0.1))
    moved, moving_contact, info = run()
    assert moved > 0 and moving_contact == 0
    assert shield.stats().stops > 0  # it stopped for the person
    # Without the shield the arm keeps moving while the person walks into it.
    env.motion_filter = None
    assert run()[1] > 0


#: The smallest training config (cara.training.config), for its ``shield:`` settings.
TRAIN = {"name": "t", "env": {"robot": "ur5"}, "agent": {"algo": "her_ddpg"}, "total_steps": 200}


@pytest.mark.parametrize(
    "text,key,found",
    [
        ("clearance_m: -0.1", "clearance_m", "-0.1"),
        ("stop_time_s: .nan", "stop_time_s", "nan"),
        ("reaction_time_s: 0", "reaction_time_s", "0"),
        ("substeps: 0", "substeps", "0"),
        ("substeps: 2.5", "substeps", "2.5"),
        ("fixtures: 1", "fixtures", "1"),
        ("walking_speed: true", "walking_speed", "True"),
        ("stop_tme_s: 0.3", "stop_tme_s", "'stop_tme_s'"),
    ],
)
def test_bad_shield_settings_name_the_file_line_and_key(tmp_path, text, key, found):
    path = tmp_path / "shield.yaml"
    path.write_text("braking_factor: 1.0\n" + text + "\n", encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_shield_config(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}:2: {key}: ") and f"; found {found}" in msg, msg
    # The same settings inside a training config: the key path under ``shield``.
    with pytest.raises(ConfigError) as cfg_err:
        parse_config({**TRAIN, "shield": {key: 0 if "sub" in key else -1}})
    assert f"shield.{key}" in str(cfg_err.value)


def test_shield_settings_file_and_training_config_give_the_settings(tmp_path):
    path = tmp_path / "shield.yaml"
    path.write_text("stop_time_s: 0.3\nfixtures: true\nsubsteps: 2\n", encoding="utf-8")
    want = ShieldConfig(stop_time_s=0.3, fixtures=True, substeps=2)
    assert load_shield_config(path) == want
    empty = tmp_path / "empty.yaml"
    empty.write_text("", encoding="utf-8")
    assert load_shield_config(empty) == ShieldConfig()
    settings = {"stop_time_s": 0.3, "fixtures": True, "substeps": 2}
    assert parse_config({**TRAIN, "shield": settings}).shield == want
    assert parse_config({**TRAIN, "shield": True}).shield == ShieldConfig()
    assert parse_config({**TRAIN, "shield": False}).shield is None
