"""The run-time safety shield: a motion filter between any policy and the arm.

:class:`Shield` is installed as the env's ``motion_filter`` (:meth:`Shield.install`). Each step
the env's IK turns the policy's Cartesian action into a joint change ``q -> q'``; before it is
committed the shield checks the motion of the whole arm against

- the boxes (and with ``ShieldConfig.fixtures`` the table and fixtures): no point of any robot
  geom may come within the clearance of them anywhere along the step, and
- the person (verified separation monitoring, as SaRA-shield does): the robot's occupancy over
  the step *and* a full stop after it must stay clear of every place the person's capsules can
  reach until that stop ends (ISO 13855 speeds over the reaction plus stopping time),

with distances from the env's own MuJoCo geoms (:func:`cara.shield.distance.clearances`) and the
swept-motion bound of :class:`cara.shield.sweep.SweepBound`. A motion that fails is scaled in
joint space, ``q + s (q' - q)`` with the largest ``s`` the bound proves safe (then refined by
bisection); ``s = 0`` is a stop. docs/shield.md gives the argument and its assumptions.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from cara.shield.config import ShieldConfig, default_stop_time
from cara.shield.distance import clearances
from cara.shield.sweep import SweepBound

__all__ = ["Shield", "ShieldStats", "install_shield"]


@dataclass(frozen=True)
class ShieldStats:
    """Counters of a shield since its last :meth:`Shield.reset_stats`.

    steps : motions checked; interventions : motions scaled down or stopped (s < 1);
    stops : motions replaced by a stop (s = 0); mean_scale : mean s over the steps;
    ms_per_step : mean shield time per checked step, ms (wall clock, ``perf_counter``);
    max_ms : the largest; cpu_ms_per_step : mean CPU time of the calling thread per step, ms
    (``thread_time``: what one core spends, less sensitive to a loaded machine).
    """

    steps: int
    interventions: int
    stops: int
    mean_scale: float
    ms_per_step: float
    max_ms: float
    cpu_ms_per_step: float = 0.0

    @property
    def intervention_rate(self) -> float:
        return self.interventions / self.steps if self.steps else 0.0

    @classmethod
    def combine(cls, parts) -> ShieldStats:
        """The totals of several shields' stats (e.g. one per env of a batch)."""
        parts = list(parts)
        steps = sum(p.steps for p in parts)
        w = max(steps, 1)
        return cls(
            steps=steps,
            interventions=sum(p.interventions for p in parts),
            stops=sum(p.stops for p in parts),
            mean_scale=sum(p.mean_scale * p.steps for p in parts) / w if steps else 1.0,
            ms_per_step=sum(p.ms_per_step * p.steps for p in parts) / w,
            max_ms=max([0.0, *(p.max_ms for p in parts)]),
            cpu_ms_per_step=sum(p.cpu_ms_per_step * p.steps for p in parts) / w,
        )

    def to_dict(self) -> dict:
        out = asdict(self)
        out["intervention_rate"] = self.intervention_rate
        out["stop_rate"] = self.stops / self.steps if self.steps else 0.0
        return out


@dataclass
class _Tables:
    """What the shield derives once per MuJoCo model (rebuilt if the env rebuilds its model).

    (G, O) arrays pair the robot geoms with the objects (boxes, [fixtures], person capsules);
    unconstrained pairs have ``base = -inf``, so every test on them passes."""

    model: object
    sweep: SweepBound
    objects: np.ndarray  # (O,) geom ids
    checked: np.ndarray  # (G, O) bool: pairs the shield constrains
    base: np.ndarray  # (G, O) m: object reach + contact margin + clearance; -inf unchecked
    slope: np.ndarray  # (O,) robot occupancy per metre of step travel, start bound (1 + brake)
    brake: np.ndarray  # (O,) braking travel per metre of step travel (the person only)
    rsum: np.ndarray  # (G, O) m: summed bounding-sphere radii


@dataclass
class _Counters:
    steps: int = 0
    interventions: int = 0
    stops: int = 0
    scale_sum: float = 0.0
    seconds: float = 0.0
    max_seconds: float = 0.0
    cpu_seconds: float = 0.0


@dataclass
class Shield:
    """A motion filter keeping the arm off the obstacles and clear of the person.

    config : :class:`ShieldConfig`. ``stop_time_s`` / ``reaction_time_s`` are resolved at
    :meth:`install` (the robot's datasheet, the env's ``control_dt``) and recorded in
    :meth:`describe`. Call it as the env does: ``shield(env, q_from, q_to) -> q``.
    """

    config: ShieldConfig = field(default_factory=ShieldConfig)
    stop_time_s: float | None = None
    stop_time_source: str = ""
    reaction_time_s: float | None = None
    #: The share of the last checked motion the shield let through (1.0: unchanged).
    last_scale: float = 1.0
    _tables: _Tables | None = field(default=None, repr=False)
    _n: _Counters = field(default_factory=_Counters, repr=False)

    # ------------------------------------------------------------------ set-up
    def install(self, env) -> Shield:
        """Make this shield ``env.motion_filter`` (the env must be a ``SafeReachEnv``)."""
        cfg = self.config
        if cfg.stop_time_s is not None:
            self.stop_time_s, self.stop_time_source = float(cfg.stop_time_s), "shield.stop_time_s"
        else:
            self.stop_time_s, self.stop_time_source = default_stop_time(env.cell.robot.name)
        dt = float(env.config.control_dt)
        self.reaction_time_s = dt if cfg.reaction_time_s is None else float(cfg.reaction_time_s)
        self._step_dt = dt
        self._tables = None
        env.motion_filter = self
        return self

    def describe(self) -> dict:
        """The shield's settings with their sources (JSON-able)."""
        out = self.config.model_dump()
        out["stop_time_s"] = self.stop_time_s
        out["stop_time_source"] = self.stop_time_source
        out["reaction_time_s"] = self.reaction_time_s
        return out

    def _prepare(self, env) -> _Tables:
        sim = env.sim
        model, scene = sim.model, sim.scene
        t = self._tables
        if t is not None and t.model is model:
            return t
        from cara.scenarios.human import CAPSULE_NAMES

        cfg = self.config
        sim.kinematics(sim.data.qpos.copy())
        sweep = SweepBound.from_sim(sim)
        boxes = np.asarray(scene.obstacle_geom, dtype=int)
        fixtures = np.flatnonzero(scene.fixture_geom) if cfg.fixtures else np.zeros(0, int)
        person = np.asarray(scene.human_geom, dtype=int)
        objects = np.concatenate([boxes, fixtures, person]).astype(int)
        is_person = np.zeros(len(objects), dtype=bool)
        is_person[len(boxes) + len(fixtures) :] = True
        speed = np.array(
            [
                cfg.hand_arm_speed if ("arm" in n or "hand" in n) else cfg.walking_speed
                for n in CAPSULE_NAMES[: len(person)]
            ]
        )
        reach = np.zeros(len(objects))
        reach[is_person] = speed * (self.reaction_time_s + self.stop_time_s)
        reach[is_person] += cfg.person_uncertainty_m
        brake = np.where(is_person, cfg.braking_factor * self.stop_time_s / self._step_dt, 0.0)
        gm = np.asarray(model.geom_margin)
        margin = np.maximum(gm[sweep.geoms][:, None], gm[objects][None, :]) + cfg.clearance_m
        checked = sweep.moved[:, None] | is_person[None, :]
        base = np.where(checked, reach[None, :] + margin, -np.inf)
        rb = np.asarray(model.geom_rbound)
        rsum = rb[sweep.geoms][:, None] + rb[objects][None, :]
        t = _Tables(model, sweep, objects, checked, base, 1.0 + brake, brake, rsum)
        self._tables = t
        return t

    # ------------------------------------------------------------------ the filter
    def __call__(self, env, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        t0, c0 = time.perf_counter(), time.thread_time()
        s = self.scale(env, q_from, q_to)
        self.last_scale = s
        q = q_to if s >= 1.0 else q_from + s * (q_to - q_from)
        dt = time.perf_counter() - t0
        n = self._n
        n.cpu_seconds += time.thread_time() - c0
        n.steps += 1
        n.scale_sum += s
        n.interventions += s < 1.0
        n.stops += s <= 0.0
        n.seconds += dt
        n.max_seconds = max(n.max_seconds, dt)
        return q

    def scale(self, env, q_from: np.ndarray, q_to: np.ndarray) -> float:
        """The share s in [0, 1] of the motion ``q_from -> q_to`` (full qpos (nq,)) that is
        proven safe (1: unchanged, 0: stop). Leaves ``env.sim.data`` at an unspecified
        configuration (the env rewrites it).

        1. Start bound: every point stays within ``s k delta`` of where it is now, so
           ``d(q) > s k delta + reach + margin`` proves the share s (k = 1 for boxes; for the
           person k adds the braking after the step).
        2. If that does not prove s = 1: the motion is cut into ``substeps`` equal pieces and
           the configurations at the cuts are checked in order (:meth:`_pieces`); each piece's
           points lie within ``delta / (2 N)`` of one of its ends, so a piece whose two ends
           clear that (and, at its far end, the braking for the person) is proven. The motion
           up to the last proven cut is kept if it beats the start bound.
        """
        t = self._prepare(env)
        sim = env.sim
        robot, objects = t.sweep.geoms, t.objects
        sim.kinematics(q_from)
        delta = t.sweep.travel(sim.data, q_from, q_to)[:, None]  # (G, 1) m
        if not delta.any():
            return 1.0
        slope = delta * t.slope  # (G, O)
        need = slope + t.base
        d_start = clearances(sim, robot, objects, need, t.rsum)
        if (d_start > need).all():
            return 1.0
        room = d_start - t.base
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(slope > 0, room / slope, np.where(room > 0, np.inf, 0.0))
        lo = float(np.clip(np.min(bound[t.checked], initial=1.0), 0.0, 1.0))
        return max(lo, self._pieces(sim, t, q_from, q_to, delta, d_start))

    def _pieces(self, sim, t: _Tables, q_from, q_to, delta, d_start) -> float:
        """The longest prefix ``[0, i / N]`` of the motion proven piece by piece (step 2 of
        :meth:`scale`, N = ``substeps``): the configurations at the cuts are checked in order
        until one fails."""
        n = self.config.substeps
        robot, objects, arm = t.sweep.geoms, t.objects, t.sweep.arm_qpos
        piece = delta / (2 * n)
        if not (d_start > piece + t.base).all():
            return 0.0
        brake = delta * t.brake  # (G, O), zero for boxes
        step = q_to[arm] - q_from[arm]
        q = q_from.copy()
        for i in range(1, n + 1):
            q[arm] = q_from[arm] + (i / n) * step
            sim.kinematics(q)
            need = np.maximum(piece, (i / n) * brake) + t.base
            if not (clearances(sim, robot, objects, need, t.rsum) > need).all():
                return (i - 1) / n
        return 1.0

    # ------------------------------------------------------------------ statistics
    def stats(self) -> ShieldStats:
        n = self._n
        steps = max(n.steps, 1)
        return ShieldStats(
            steps=n.steps,
            interventions=n.interventions,
            stops=n.stops,
            mean_scale=n.scale_sum / steps if n.steps else 1.0,
            ms_per_step=1e3 * n.seconds / steps,
            max_ms=1e3 * n.max_seconds,
            cpu_ms_per_step=1e3 * n.cpu_seconds / steps,
        )

    def reset_stats(self) -> None:
        self._n = _Counters()


def install_shield(env, config: ShieldConfig | None = None) -> Shield:
    """A new :class:`Shield` installed on ``env`` (one shield per env)."""
    return Shield(config if config is not None else ShieldConfig()).install(env)
