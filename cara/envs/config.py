"""Frozen options of the safe-reach environments (reward and environment).

All lengths in metres, times in seconds. The defaults follow the seed paper (section IV.A:
sparse goal/collision rewards, 100 steps per episode, Cartesian displacement actions) where
it gives a value, and gymnasium-robotics FetchReach where it does not (0.05 m goal threshold,
0.05 m per step, 0.04 s per step); each field says which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cara.errors import ConfigError
from cara.robots.builtin import BUILTIN_MODEL_IDS

__all__ = [
    "END_AT_SUCCESS",
    "FORCE_INDICATOR_CAP_N",
    "OBSERVATION_FRAMES",
    "REWARD_MODES",
    "RewardConfig",
    "EnvConfig",
    "check_end_at_success",
]

#: Upper bound (N) of the contact-force indicators in ``info`` (``obstacle_forces``,
#: ``max_contact_force``, ``fixture_contact_force``). The arm is kinematic (set joint
#: positions), so the solver's "force" grows without physical bound with the penetration and the
#: link inertias (1e17 N occurs); it is a collision indicator only. Capping it keeps reports and
#: aggregates finite; 1e4 N is far above any ISO/TS 15066 limit, so a capped value still reads
#: as "collision", never as a measured force. Use ``info["contact"]`` and
#: ``info["penetration_m"]`` for the honest quantities.
FORCE_INDICATOR_CAP_N = 1.0e4

#: ``sparse``: eq. (5) of the paper, one component (the sum); ``hra2``: eq. (6), goal and
#: collision components; ``hran``: eq. (7), goal plus one component per obstacle slot.
REWARD_MODES: tuple[str, ...] = ("sparse", "hra2", "hran")

#: Frame of the positions in the observation and of the action (see :class:`EnvConfig`):
#: ``cell`` (the cell frame), ``base`` (origin at the robot's first arm joint, yawed so x points
#: horizontally from there to the goal box centre, z up) and ``tcp`` (the same axes, origin at
#: the TCP's home position).
OBSERVATION_FRAMES: tuple[str, ...] = ("cell", "base", "tcp")

#: When episodes end at their first safe success (see :class:`EnvConfig`).
END_AT_SUCCESS: tuple[str, ...] = ("dynamic", "always", "never")


def _one_of(key_path: str, what: str, value: object, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ConfigError(
            f"unknown {what}", key_path=key_path, found=repr(value), expected=" | ".join(choices)
        )


def check_end_at_success(rule: str) -> None:
    """Raise ConfigError unless ``rule`` is one of :data:`END_AT_SUCCESS`."""
    _one_of("env.end_at_success", "end_at_success rule", rule, END_AT_SUCCESS)


def _positive(owner: str, name: str, value: float, allow_zero: bool = False) -> None:
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        raise ConfigError(
            f"{owner}.{name} is invalid",
            key_path=f"{owner}.{name}",
            found=repr(value),
            expected="a finite number " + (">= 0" if allow_zero else "> 0"),
        )


@dataclass(frozen=True)
class RewardConfig:
    """Reward of eq. (5)-(7): ``r = -alpha_goal [d > distance_threshold] - alpha_collision [max f > force_threshold]``.

    mode : one of :data:`REWARD_MODES`.
    alpha_goal : weight a1 of the goal term (paper: a trade-off coefficient; default 1).
    alpha_collision : weight a2 (the paper's "punish weight"; 1 in its human-model run).
    distance_threshold : delta, metres (the paper writes d in cm and leaves delta open;
        default 0.05 m as in FetchReach).
    force_threshold : newtons; a contact counts as a collision when its force exceeds this
        (paper: f > 0).
    """

    mode: str = "sparse"
    alpha_goal: float = 1.0
    alpha_collision: float = 1.0
    distance_threshold: float = 0.05
    force_threshold: float = 0.0

    def __post_init__(self) -> None:
        _one_of("reward.mode", "reward mode", self.mode, REWARD_MODES)
        _positive("reward", "alpha_goal", self.alpha_goal, allow_zero=True)
        _positive("reward", "alpha_collision", self.alpha_collision, allow_zero=True)
        _positive("reward", "distance_threshold", self.distance_threshold)
        _positive("reward", "force_threshold", self.force_threshold, allow_zero=True)
        if self.force_threshold >= FORCE_INDICATOR_CAP_N:
            raise ConfigError(
                "reward.force_threshold is at or above the force indicator's cap: no contact "
                "would ever count as a collision",
                key_path="reward.force_threshold",
                found=repr(self.force_threshold),
                expected=f"< {FORCE_INDICATOR_CAP_N:g} N",
            )

    def n_components(self, n_obstacles: int) -> int:
        """Number of reward components for ``n_obstacles`` obstacle slots."""
        return {"sparse": 1, "hra2": 2, "hran": 1 + n_obstacles}[self.mode]


@dataclass(frozen=True)
class EnvConfig:
    """Options of :class:`cara.envs.SafeReachEnv`.

    n_obstacles : box obstacle slots (paper: 1 or 3).
    dynamic : whether the env's scenario sampler (:mod:`cara.scenarios`) draws moving obstacles.
    human : reserve capsule slots for a person (one per capsule of
        :data:`cara.scenarios.human.CAPSULE_NAMES`); HRA-n then has one extra component for it.
    step_size : metres of end-effector displacement per unit action (FetchReach: 0.05).
    max_steps : steps per episode (paper: T = 100).
    control_dt : seconds per step, used to move obstacles and the person (FetchReach: 0.04).
    ik_iterations, ik_damping : damped-least-squares iterations per step and damping (metres).
    orientation_weight : metres per radian weighting the fixed-orientation error against the
        position error (0: position only).
    reward : :class:`RewardConfig`.
    observation_frame : one of :data:`OBSERVATION_FRAMES` (default ``cell``: positions in the
        cell frame, as before). ``base`` and ``tcp`` express every position, velocity and the
        action in a robot-independent frame -- z up, x horizontal from the first arm joint
        towards the goal box centre -- with its origin at that joint (``base``) or at the home
        TCP (``tcp``), so a reach policy learned on one arm reads the same numbers on another.
        ``achieved_goal`` and ``desired_goal`` are transformed alike (a rigid motion keeps the
        goal distance, hence the reward and HER relabelling).
    end_at_success : one of :data:`END_AT_SUCCESS`: when an episode ends (``terminated``) at
        its first *safe success* -- the goal reached (distance <= delta) with no collision in
        the episode so far, the paper's metric. ``dynamic`` (default): episodes with a moving
        box or a person (holding the goal among moving obstacles is not the task the paper
        scores); ``always``; ``never`` (every episode runs ``max_steps``).
    strategy : None (the env's sampler draws ``n_obstacles`` boxes, all static or all dynamic
        per ``dynamic``, with cara.scenarios' default bands, sizes and clearances), or a
        ``cara.scenarios`` strategy name or YAML path for the env's own sampler.
    robot : built-in robot id (:data:`cara.robots.BUILTIN_MODEL_IDS`) whose built-in cell an
        env given no ``cell`` and no ``robot`` argument uses (a training config's
        ``env.robot``); with ``layout``, the layout's robot id.
    layout, task, layout_scenarios : a training config's layout run
        (:mod:`cara.training.layout_source`): the layout file, its task id (None: the only
        one) and the size of the training set drawn from its hazard zones (``strategy``, None:
        ``human`` with ``human``, else ``static3``). The env itself does not read them.
    """

    n_obstacles: int = 3
    dynamic: bool = False
    human: bool = False
    step_size: float = 0.05
    max_steps: int = 100
    control_dt: float = 0.04
    ik_iterations: int = 6
    ik_damping: float = 0.02
    orientation_weight: float = 0.2
    reward: RewardConfig = field(default_factory=RewardConfig)
    observation_frame: str = "cell"
    strategy: str | None = None
    end_at_success: str = "dynamic"
    robot: str = "ur5"
    layout: str | None = None
    task: str | None = None
    layout_scenarios: int = 20_000

    def __post_init__(self) -> None:
        if self.layout is None:  # a layout's robot id is checked against the layout
            _one_of("env.robot", "built-in robot", self.robot, BUILTIN_MODEL_IDS)
        if self.layout is None and self.task is not None:
            raise ConfigError(
                "env.task needs env.layout",
                key_path="env.task",
                found=repr(self.task),
                expected="env.layout: LAYOUT.yaml beside it, or no env.task",
            )
        check_end_at_success(self.end_at_success)
        _one_of(
            "env.observation_frame", "observation frame", self.observation_frame, OBSERVATION_FRAMES
        )
        for name in ("n_obstacles", "max_steps", "ik_iterations", "layout_scenarios"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ConfigError(
                    f"env.{name} is invalid",
                    key_path=f"env.{name}",
                    found=repr(value),
                    expected="a non-negative integer",
                )
        for name in ("max_steps", "ik_iterations", "layout_scenarios"):
            if getattr(self, name) < 1:
                raise ConfigError(
                    f"env.{name} must be at least 1",
                    key_path=f"env.{name}",
                    found=repr(getattr(self, name)),
                    expected=">= 1",
                )
        _positive("env", "step_size", self.step_size)
        _positive("env", "control_dt", self.control_dt)
        _positive("env", "ik_damping", self.ik_damping)
        _positive("env", "orientation_weight", self.orientation_weight, allow_zero=True)
        if not isinstance(self.reward, RewardConfig):
            raise ConfigError(
                "env.reward must be a RewardConfig",
                key_path="env.reward",
                found=type(self.reward).__name__,
                expected="RewardConfig",
            )

    @property
    def n_collision_objects(self) -> int:
        """Obstacles the collision terms count: the boxes, plus the person as one."""
        return self.n_obstacles + (1 if self.human else 0)
