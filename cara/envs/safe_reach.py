"""SafeReachEnv: reach a goal with the TCP while avoiding box obstacles and a person (MuJoCo).

Action: (3,) in [-1, 1], the TCP displacement in the observation frame (below) scaled by
``EnvConfig.step_size`` metres; the commanded target is clipped to the cell's motion box and
reached by damped-least-squares IK with the home orientation held (:mod:`cara.envs.ik`).
Simulation is kinematic (see :mod:`cara.envs.scene`): joint positions are set and ``mj_forward``
computes contacts; contact forces are the solver's penetration response.

Observation (Dict, float64, metres / m/s, cell frame):
- ``achieved_goal`` (3,): TCP position; ``desired_goal`` (3,): goal.
- ``observation`` (6 + 10 K [+ 11 C],): TCP position (3), TCP velocity (3); per box slot k:
  centre minus TCP (3), velocity minus TCP velocity (3), half size (3), active flag (1); with a
  person, per capsule: midpoint minus TCP (3), half axis (3), radius (1), midpoint velocity
  minus TCP velocity (3), present flag (1). Empty slots are zeros.

Observation frame (``EnvConfig.observation_frame``): ``cell`` (default) -- every position,
velocity and the action in the cell frame. ``base`` / ``tcp`` -- in a frame the same for every
robot: z up, x the horizontal direction from the first arm joint (the shoulder) to the goal box
centre, origin at that joint (``base``) or at the TCP's home position (``tcp``); see
:meth:`SafeReachEnv.frame_pose`. Positions there are relative to that origin (the TCP and both
goals) or to the TCP (obstacles, person); both goals are transformed by the same rigid motion,
so distances, rewards and HER relabelling are unchanged. Box half sizes become the half sizes of
the box's axis-aligned bound in the yawed frame (exact for a yaw that is a multiple of 90 deg,
larger otherwise: the safe side). The observation holds no goal-relative entry (HER relabels
``desired_goal`` without touching ``observation``); the policy sees ``desired_goal -
achieved_goal`` through its goal inputs.

``info``: ``obstacle_forces`` (K [+1],) N (sum of the solver's normal forces per box, then the
person; a collision indicator, capped at :data:`FORCE_INDICATOR_CAP_N`), ``max_contact_force``
(their maximum), ``contact`` (K [+1],) bool and ``penetration_m`` (K [+1],) m (deepest overlap)
-- the honest quantities of a kinematic simulation --, ``collided``, ``cost`` (1.0 on a step
with a collision, else 0.0: safety-gymnasium's convention, contact meaning ``collided``),
``is_success`` (distance <= delta), ``safe_success`` (success with no collision in the episode
so far), ``distance``, ``min_obstacle_distance_m`` (m, signed, robot to nearest box or person
capsule, capped at :data:`DISTANCE_CAP_M`) and ``nearest_obstacle`` (its object, -1 if none),
``prev_min_obstacle_distance_m`` (the same at the previous step; at reset, the reset state's),
``reward_components``, ``fixture_contact`` (bool), ``fixture_penetration_m`` (m),
``fixture_contact_force`` (N, capped; table and fixtures, not in the reward), ``ik_error`` (m).

Episodes truncate at ``EnvConfig.max_steps``; with ``EnvConfig.end_at_success`` (default
``dynamic``: a scenario with a moving box or a person) they terminate at the first safe
success. Without ``scenarios``, episodes come from :func:`cara.scenarios.generate` on
:meth:`SafeReachEnv.scenario_context` (winnable scenarios; see docs/envs.md).
With a tool in the cell, the tool is part of the robot and the TCP is its tip.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cara.envs.cells import CellSpec, builtin_cell
from cara.envs.config import END_AT_SUCCESS, FORCE_INDICATOR_CAP_N, EnvConfig, RewardConfig
from cara.envs.ik import IKSolver
from cara.envs.state import EpisodeState
from cara.envs.task import SafeReachTask
from cara.errors import ScenarioError
from cara.scenarios.placement import capsules_enclosing_boxes

__all__ = [
    "DISTANCE_CAP_M",
    "END_AT_SUCCESS",
    "FORCE_INDICATOR_CAP_N",
    "KEEPOUT_MARGIN_M",
    "SafeReachEnv",
]

_BOX_FEATURES = 10
_CAPSULE_FEATURES = 11
#: |value| bound of every observation entry (metres or m/s; a cell is far smaller).
_OBS_BOUND = 100.0
#: Clearance (metres) between an obstacle's bounding sphere and the capsules around the robot's
#: home-pose collision geometry (:meth:`SafeReachEnv.home_keepout`), cara default.
KEEPOUT_MARGIN_M = 0.02
#: Upper bound (m) of the reported robot-obstacle distance (``info["min_obstacle_distance_m"]``):
#: it reads this value when no box or person capsule is nearer.
DISTANCE_CAP_M = 1.0
#: Largest number of scenarios the env's own sampler generates in one call.
_CHUNK_MAX = 64


def _n_capsules() -> int:
    from cara.scenarios.human import CAPSULE_NAMES

    return len(CAPSULE_NAMES)


class SafeReachEnv(gym.Env):
    """Goal-conditioned safe reaching (seed paper, section IV.A).

    robot : built-in robot id (``ur5``, ``panda``, ``fetch``, ``ur3``, ``ur10``), used when
        ``cell`` is None (default: ``config.robot``, itself ``ur5`` by default); cell : a :class:`CellSpec` (any robot file); config : :class:`EnvConfig`
        (overridden by the keyword shortcuts ``n_obstacles``, ``dynamic``, ``human``,
        ``reward_mode``, ``step_size``); scenarios : None (the internal sampler), a
        :class:`cara.scenarios.ScenarioBatch` or a sequence of :class:`cara.scenarios.Scenario`
        to draw from; render_mode : None or ``"rgb_array"``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(
        self,
        robot: str | None = None,
        cell: CellSpec | None = None,
        config: EnvConfig | None = None,
        scenarios=None,
        render_mode: str | None = None,
        n_obstacles: int | None = None,
        dynamic: bool | None = None,
        human: bool | None = None,
        reward_mode: str | None = None,
        step_size: float | None = None,
        width: int = 480,
        height: int = 480,
    ) -> None:
        super().__init__()
        cfg = config if config is not None else EnvConfig()
        overrides = {
            k: v
            for k, v in (
                ("n_obstacles", n_obstacles),
                ("dynamic", dynamic),
                ("human", human),
                ("step_size", step_size),
            )
            if v is not None
        }
        if reward_mode is not None:
            overrides["reward"] = (
                replace(cfg.reward, mode=reward_mode)
                if cfg.reward
                else RewardConfig(mode=reward_mode)
            )
        self.config = replace(cfg, **overrides) if overrides else cfg
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ScenarioError(
                "unsupported render mode",
                key_path="render_mode",
                found=repr(render_mode),
                expected="None | 'rgb_array'",
            )
        self.render_mode = render_mode
        self.cell = (
            cell if cell is not None else builtin_cell(robot if robot is not None else cfg.robot)
        )
        self.cell.check_scenario_set(scenarios)
        self._scenarios = scenarios
        self._width, self._height = int(width), int(height)
        self._ik = IKSolver(
            iterations=self.config.ik_iterations,
            damping=self.config.ik_damping,
            orientation_weight=self.config.orientation_weight,
        )
        k = self.config.n_obstacles
        c = _n_capsules() if self.config.human else 0
        self._k, self._c = k, c
        dim = 6 + _BOX_FEATURES * k + _CAPSULE_FEATURES * c
        inf = _OBS_BOUND
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-inf, inf, (dim,), dtype=np.float64),
                "achieved_goal": spaces.Box(-inf, inf, (3,), dtype=np.float64),
                "desired_goal": spaces.Box(-inf, inf, (3,), dtype=np.float64),
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
        self.task = SafeReachTask.from_config(self.config)
        self.n_components = self.task.n_components
        self._sim = None  # cara.envs.sim.Sim, built on first use
        self._frame: tuple[np.ndarray, np.ndarray] | None = None
        self._renderer = None
        self._state: EpisodeState | None = None
        self._keepout: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._winnability = None
        self._own = None  # (ScenarioContext, Strategy) of the env's own sampler
        self._queue: list = []  # scenarios drawn by the env's own sampler, not yet used
        self._chunk = 1
        #: Optional motion filter (``cara.shield``): ``motion_filter(env, q_from, q_to) -> q``
        #: is called in :meth:`step` with the full qpos vectors (nq,) before and after the
        #: step's IK (the filter may use ``sim.data`` freely: the env rewrites it) and returns
        #: the configuration the step commits (nq,). None:
        #: the IK result is committed. Its calls happen before the obstacles and the person
        #: move, so the filter sees the state the policy acted on.
        self.motion_filter = None

    @classmethod
    def from_layout(
        cls, layout, robot: str | None = None, task: str | None = None, scenarios=None, **kwargs
    ):
        """The environment of one robot and task of a layout file: this class on
        :func:`cara.envs.layout_cell.cell_from_layout` (``layout``, ``robot``, ``task``).

        layout : a path or a ``cara.layout.LoadedLayout``; robot, task : ids (default: the only
        one); scenarios : None (the env's own sampler on the task region), a
        ``cara.scenarios.ScenarioSet`` / ``ScenarioBatch`` / list of ``Scenario``, or the path
        of a ``cara.scenarios/1`` file; further keywords as for :class:`SafeReachEnv`
        (``config``, ``n_obstacles``, ``human``, ``reward_mode``, ``render_mode``...). The cell
        carries the layout's hash: scenarios made for another layout or table are refused
        (:meth:`cara.envs.cells.CellSpec.check_scenario`).
        """
        from cara.envs.layout_cell import cell_from_layout

        cell = cell_from_layout(layout, robot, task)
        if isinstance(scenarios, (str, Path)):
            from cara.scenarios import load_scenarios

            scenarios = load_scenarios(scenarios)
        return cls(cell=cell, scenarios=scenarios, **kwargs)

    # ----------------------------------------------------------------- simulation
    @property
    def sim(self):
        """The :class:`cara.envs.sim.Sim` (MuJoCo model and data), built on first use (also
        after unpickling)."""
        if self._sim is None:
            from cara.envs.sim import Sim

            self._sim = Sim(self.cell, self._k, self._c)
            if self._state is not None:
                self._sync()
        return self._sim

    @property
    def state(self) -> EpisodeState | None:
        """The current episode's :class:`cara.envs.state.EpisodeState` (None before the first
        ``reset``), the record the MuJoCo model mirrors. Read it; the env writes it."""
        return self._state

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_sim"] = None
        state["_renderer"] = None
        state["_winnability"] = None
        state["_own"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def _home_tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """``(position (3,) m, rotation (3, 3))`` of the home TCP, cell frame."""
        return self.sim.home_tcp()

    def winnability_check(self):
        """The :class:`cara.envs.winnable.WinnabilityCheck` of this env's cell (built on first
        use with its own MjModel / MjData, then reused; not pickled)."""
        if self._winnability is None:
            from cara.envs.winnable import WinnabilityCheck

            self._winnability = WinnabilityCheck(
                self.cell, n_obstacles=max(self._k, 3), config=self.config
            )
        return self._winnability

    def home_keepout(self, margin: float = KEEPOUT_MARGIN_M) -> tuple[np.ndarray, np.ndarray]:
        """Capsules around the robot's collision geometry in the home pose (cell frame, m).

        One capsule per robot (and tool) collision geom, enclosing the geom's bounding box
        (MuJoCo ``geom_aabb``) grown by ``margin``: obstacles that start outside all of them
        cannot touch the robot at the start of an episode. Returns
        ``(segments (J, 2, 3), radii (J,))``; cached per margin.
        """
        key = float(margin)
        cache = self._keepout
        if key not in cache:
            centers, rot, half = self.sim.home_geom_boxes()
            cache[key] = capsules_enclosing_boxes(centers, rot, half, key)
        return cache[key]

    def frame_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The observation frame in the cell frame: ``(origin (3,) m, rotation (3, 3))``.

        A point ``p_obs`` of the observation is ``origin + rotation @ p_obs`` in the cell frame;
        columns of ``rotation`` are the frame's axes. ``cell``: zeros and the identity.
        """
        if self._frame is None:
            self._frame = self._compute_frame()
        return self._frame

    def _compute_frame(self) -> tuple[np.ndarray, np.ndarray]:
        kind = self.config.observation_frame
        if kind == "cell":
            return np.zeros(3), np.eye(3)
        tcp, _ = self._home_tcp()
        shoulder = self.sim.home_shoulder()
        goal_mid = 0.5 * (np.asarray(self.cell.goal_lower) + np.asarray(self.cell.goal_upper))
        dx, dy = goal_mid[:2] - shoulder[:2]
        if np.hypot(dx, dy) < 1e-6:
            raise ScenarioError(
                "the goal box centre is straight above or below the first arm joint: the "
                "observation frame's x axis is undefined",
                key_path="env.observation_frame",
                found=f"horizontal distance {np.hypot(dx, dy):.2e} m",
                expected="'cell', or a goal box off the robot's vertical axis",
            )
        yaw = float(np.arctan2(dy, dx))
        c, s = np.cos(yaw), np.sin(yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        origin = shoulder if kind == "base" else tcp
        return origin, rot

    def scenario_context(self):
        """The :class:`cara.scenarios.ScenarioContext` of this env's cell (goal box, table, home
        keep-out, winnability check): :func:`cara.envs.scenario_source.cell_context`."""
        from cara.envs.scenario_source import cell_context

        return cell_context(self)

    def _sampler(self):
        if self._own is None:
            from cara.envs.scenario_source import training_strategy

            self._own = (self.scenario_context(), training_strategy(self.config))
        return self._own

    def _draw_scenario(self):
        src = self._scenarios
        if src is None:
            from cara.scenarios.generate import generate

            if not self._queue:
                # One generate() call per chunk (its check is vectorised); the chunk grows from
                # 1 after a seeded reset to _CHUNK_MAX, so seeded resets stay cheap.
                ctx, strategy = self._sampler()
                n, self._chunk = self._chunk, min(2 * self._chunk, _CHUNK_MAX)
                seed = int(self.np_random.integers(0, 2**63 - 1))
                self._queue = list(generate(ctx, strategy, "train", n, seed))[::-1]
            return self._queue.pop()
        n = len(src)
        if n == 0:
            raise ScenarioError(
                "the scenario set is empty",
                key_path="scenarios",
                found="0 scenarios",
                expected=">= 1",
            )
        return src[int(self.np_random.integers(n))]

    def _check_scenario(self, scenario) -> None:
        if len(scenario.obstacles) > self._k:
            raise ScenarioError(
                "scenario has more obstacles than the environment has slots",
                key_path="scenario.obstacles",
                found=str(len(scenario.obstacles)),
                expected=f"<= n_obstacles = {self._k}",
            )
        if scenario.human is not None and not self.config.human:
            raise ScenarioError(
                "scenario has a person but the environment was made without human=True",
                key_path="scenario.human",
                found=scenario.human.kind,
                expected="None, or an environment with human=True",
            )
        self.cell.check_scenario(scenario)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._queue, self._chunk = [], 1
        options = options or {}
        scenario = options.get("scenario")
        if scenario is None:
            scenario = self._draw_scenario()
        self._check_scenario(scenario)
        tcp, rot = self._home_tcp()
        self._state = EpisodeState.start(scenario, self._k, self.sim.scene.base_qpos, tcp, rot)
        self.scenario = scenario
        self._sync()
        obs = self._observation()
        info = self._info(obs)
        return obs, info

    def _sync(self) -> None:
        """Write the episode state into MuJoCo and run ``mj_forward``."""
        st = self._state
        caps = st.capsules() if self._c else None
        self._sim.sync(st.qpos, st.center, st.half, st.active, caps, st.goal)

    def step(self, action):
        if self._state is None:
            raise ScenarioError(
                "step() called before reset()", key_path="env", expected="reset() first"
            )
        st = self._state
        cfg = self.config
        sim = self.sim
        a = np.clip(np.asarray(action, dtype=float).reshape(3), -1.0, 1.0)
        _, rot = self.frame_pose()
        target = np.clip(
            st.tcp + rot @ a * cfg.step_size, self.cell.motion_lower, self.cell.motion_upper
        )
        q_from = st.qpos
        st.qpos, st.ik_error = sim.solve_ik(self._ik, q_from, target, st.rot)
        if self.motion_filter is not None:
            st.qpos = np.array(self.motion_filter(self, q_from, st.qpos.copy()))
        st.advance(cfg.control_dt, track_capsules=bool(self._c))
        self._sync()
        st.tcp_prev = st.tcp
        st.tcp = sim.tcp()
        obs = self._observation()
        info = self._info(obs)
        reward = float(np.sum(info["reward_components"]))
        terminated = self.task.terminates(info["safe_success"], st.moving)
        truncated = st.steps >= cfg.max_steps and not terminated
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ outputs
    def _observation(self) -> dict:
        st = self._state
        dt = self.config.control_dt
        tcp = st.tcp
        v_tcp = (tcp - st.tcp_prev) / dt
        act = st.active[:, None]
        rel = np.where(act, st.center - tcp, 0.0)
        rel_v = np.where(act, st.velocity - v_tcp, 0.0)
        half = np.where(act, st.half, 0.0)
        parts = [tcp, v_tcp, np.hstack([rel, rel_v, half, act.astype(float)]).reshape(-1)]
        if self._c:
            feat = np.zeros((self._c, _CAPSULE_FEATURES))
            caps = st.capsules()
            if caps is not None:
                seg, radii = caps
                n = min(len(radii), self._c)
                mid = 0.5 * seg[:n].sum(axis=1)
                prev = st.caps_prev if st.caps_prev is not None else mid
                feat[:n, 0:3] = mid - tcp
                feat[:n, 3:6] = 0.5 * (seg[:n, 1] - seg[:n, 0])
                feat[:n, 6] = radii[:n]
                feat[:n, 7:10] = (mid - prev[:n]) / dt - v_tcp
                feat[:n, 10] = 1.0
            parts.append(feat.reshape(-1))
        if self.config.observation_frame == "cell":
            return {
                "observation": np.concatenate(parts).astype(np.float64),
                "achieved_goal": tcp.astype(np.float64).copy(),
                "desired_goal": st.goal.astype(np.float64).copy(),
            }
        return self._to_frame(parts, tcp, st.goal)

    def _to_frame(self, parts: list, tcp: np.ndarray, goal: np.ndarray) -> dict:
        """The cell-frame observation ``parts`` expressed in :meth:`frame_pose`'s frame."""
        origin, rot = self.frame_pose()
        rt = rot.T
        absrt = np.abs(rt)

        def vec(a):  # (..., 3) free vectors (differences, velocities)
            return np.asarray(a, dtype=float) @ rt.T

        boxes = parts[2].reshape(self._k, _BOX_FEATURES).copy()
        boxes[:, 0:3] = vec(boxes[:, 0:3])
        boxes[:, 3:6] = vec(boxes[:, 3:6])
        boxes[:, 6:9] = boxes[:, 6:9] @ absrt.T  # AABB of the yawed box: contains it
        out = [vec(tcp - origin), vec(parts[1]), boxes.reshape(-1)]
        if self._c:
            caps = parts[3].reshape(self._c, _CAPSULE_FEATURES).copy()
            for sl in (slice(0, 3), slice(3, 6), slice(7, 10)):
                caps[:, sl] = vec(caps[:, sl])
            out.append(caps.reshape(-1))
        return {
            "observation": np.concatenate(out).astype(np.float64),
            "achieved_goal": vec(tcp - origin).astype(np.float64),
            "desired_goal": vec(goal - origin).astype(np.float64),
        }

    def _contacts(self):
        """The :class:`cara.envs.sim.Contacts` of the current state."""
        return self._sim.contacts(self.config.n_collision_objects)

    def _clearance(self) -> tuple[float, int]:
        """``(distance m, object)`` to the nearest box or person capsule
        (:meth:`cara.envs.sim.Sim.clearance`, capped at :data:`DISTANCE_CAP_M`)."""
        st = self._state
        return self._sim.clearance(st.active, st.human is not None, DISTANCE_CAP_M)

    def _info(self, obs: dict) -> dict:
        c = self._contacts()
        out = self.task.evaluate(obs["achieved_goal"], obs["desired_goal"], c.forces)
        st = self._state
        st.collided_so_far = bool(st.collided_so_far or out.collided)
        clearance, nearest = self._clearance()
        prev_clearance = clearance if st.clearance is None else st.clearance  # reset: its own
        st.clearance = clearance
        return {
            "obstacle_forces": out.forces,
            "max_contact_force": out.max_force,
            "contact": c.contact,
            "penetration_m": c.depth,
            "collided": out.collided,
            "cost": 1.0 if out.collided else 0.0,
            "is_success": out.success,
            "safe_success": out.success and not st.collided_so_far,
            "distance": out.distance,
            "min_obstacle_distance_m": clearance,
            "prev_min_obstacle_distance_m": prev_clearance,
            "nearest_obstacle": nearest,
            "reward_components": out.components,
            "fixture_contact": bool(c.fixture_contact),
            "fixture_penetration_m": float(c.fixture_depth),
            "fixture_contact_force": min(float(c.fixture_force), FORCE_INDICATOR_CAP_N),
            "ik_error": float(st.ik_error),
        }

    def compute_reward_components(self, achieved_goal, desired_goal, info) -> np.ndarray:
        """(batch, n_components) (or (n_components,) for one transition) reward components.

        The collision terms come from ``info["obstacle_forces"]`` (recorded at the step), so a
        relabelled ``desired_goal`` changes the goal term only
        (:meth:`cara.envs.task.SafeReachTask.compute_reward_components`).
        """
        return self.task.compute_reward_components(achieved_goal, desired_goal, info)

    def compute_reward(self, achieved_goal, desired_goal, info):
        """The step reward, vectorised: (batch,) float, or a float for one transition."""
        return self.task.compute_reward(achieved_goal, desired_goal, info)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from cara.envs.sim import make_renderer

        if self._renderer is None:
            self._renderer = make_renderer(self.sim.model, self._width, self._height)
        return self.sim.render(self._renderer)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
