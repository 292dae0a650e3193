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
from cara.shield.direction import Supports, directional_shares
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
    supports: Supports
    objects: np.ndarray  # (O,) geom ids
    person: np.ndarray  # (O,) bool: person capsules (the others: boxes, fixtures)
    checked: np.ndarray  # (G, O) bool: pairs the shield constrains
    margin: np.ndarray  # (G, O) m: contact margin + clearance
    reach: np.ndarray  # (O,) m: the person's reach over the horizon (0 for boxes, fixtures)
    slope: np.ndarray  # (O,) robot occupancy per metre of step travel, start bound (1 + brake)
    brake: np.ndarray  # (O,) braking travel per metre of step travel (the person only)
    n_boxes: int = 0
    scenario: object = None  # the scenario ``base`` was made for
    base: np.ndarray | None = None  # (G, O) m: reach + box reach + margin; -inf unchecked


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
    #: Conservative advancement stops once an advance is below this share of what is left
    #: (an arm pressed against a box gains little from more queries).
    min_advance: float = 0.01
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
        model = sim.model
        t = self._tables
        if t is None or t.model is not model:
            t = self._tables = self._build(sim)
        scenario = getattr(env, "scenario", None)
        if t.base is None or t.scenario is not scenario:
            reach = t.reach + _box_reach(scenario, t.n_boxes, len(t.objects), self._step_dt)
            t.base = np.where(t.checked, reach[None, :] + t.margin, -np.inf)
            t.scenario = scenario
        return t

    def _build(self, sim) -> _Tables:
        model, scene = sim.model, sim.scene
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
        return _Tables(
            model,
            sweep,
            Supports.from_model(model, sweep.geoms),
            objects,
            is_person,
            checked,
            margin,
            reach,
            1.0 + brake,
            brake,
            n_boxes=len(boxes),
        )

    # ------------------------------------------------------------------ the filter
    def __call__(self, env, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        t0, c0 = time.perf_counter(), time.thread_time()
        s = float(self.scale(env, q_from, q_to))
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
           ``d(q) > s k delta + reach + margin`` proves the share s for every pair (k = 1 for
           boxes; for the person k adds the braking after the step). If it proves s = 1,
           that is the answer.
        2. Boxes and fixtures (:meth:`_advance`): conservative advancement along the motion
           with, per pair, the larger of the travel bound's share and the directional bound's
           (:mod:`cara.shield.direction`): the share ``s_b`` proven for them.
        3. The person, if the start bound does not prove s_b for it: the motion is cut into
           ``substeps`` equal pieces and the cuts up to s_b are checked in order
           (:meth:`_pieces`); each piece's points lie within ``delta / (2 N)`` of one of its
           ends, so a piece whose two ends clear that (and, at its far end, the braking) is
           proven. The answer is the larger of the start bound's share and the last proven
           cut, at most s_b.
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
        fromto = np.empty((len(robot), len(objects), 6))
        d_start = clearances(sim, robot, objects, need, None, fromto)
        ok = d_start > need
        if ok.all():
            return 1.0
        static = ~t.person
        s_box = 1.0
        if not ok[:, static].all():
            s_box = self._advance(sim, t, q_from, q_to, delta, d_start, fromto)
        if ok[:, t.person].all():
            return s_box
        room = (d_start - t.base)[:, t.person]
        sl = slope[:, t.person]
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(sl > 0, room / sl, np.where(room > 0, np.inf, 0.0))
        lo = float(np.clip(np.min(bound[t.checked[:, t.person]], initial=1.0), 0.0, 1.0))
        if s_box <= lo:
            return s_box
        return max(lo, self._pieces(sim, t, q_from, q_to, delta, d_start, s_box))

    def _advance(self, sim, t: _Tables, q_from, q_to, delta, d_start, fromto) -> float:
        """The share of the motion proven clear of the boxes and fixtures by conservative
        advancement: from the last proven configuration, each failing pair allows the larger
        of its travel-bound share ``room / delta`` and its directional share
        (:func:`cara.shield.direction.directional_share`); the motion advances by the
        smallest over the pairs and is checked again there, at most ``advance_steps`` times
        (stops early when an advance is below :attr:`min_advance` of what is left)."""
        cols = np.flatnonzero(~t.person)
        base = t.base[:, cols]
        checked = t.checked[:, cols]
        robot, objects = t.sweep.geoms, t.objects[cols]
        sweep, arm = t.sweep, t.sweep.arm_qpos
        d = d_start[:, cols]
        ft = fromto[:, cols]
        delta = delta[:, 0]
        directional = sweep.directional
        done = 0.0  # share of the motion proven so far
        q = q_from
        open_ = checked.copy()  # pairs not yet proven for the rest of the motion
        for k in range(self.config.advance_steps):
            if k:
                q = q_from.copy()
                q[arm] = q_from[arm] + done * (q_to[arm] - q_from[arm])
                sim.kinematics(q)
                delta = sweep.travel(sim.data, q, q_to)
                ft = np.empty((len(robot), len(objects), 6))
                need = np.where(open_, delta[:, None] + base, -np.inf)
                d = clearances(sim, robot, objects, need, None, ft)
            # a pair clear of its travel for the rest of the motion stays proven
            open_ &= ~(d > delta[:, None] + base)
            if not open_.any():
                return 1.0
            ii, jj = np.nonzero(open_)
            room = d[ii, jj] - base[ii, jj]
            pos = room > 0
            if not pos.all():
                return done  # a pair already within its margin: no motion is proven
            shares = room / delta[ii]  # the travel bound's
            if directional:
                shares = np.maximum(
                    shares, self._directional(sim, t, q, q_to, ii, ft[ii, jj], room)
                )
            share = float(shares.min())
            if share >= 1.0:
                return 1.0
            done += share * (1.0 - done)
            if share < self.min_advance:
                return done
        return done

    def _directional(self, sim, t: _Tables, q, q_to, rows, fromto, room) -> np.ndarray:
        """(P,) the directional shares of the remaining motion ``q -> q_to`` for P pairs
        (robot geom rows ``rows``, witness points ``fromto`` (P, 6), ``room`` (P,) m the
        distance each may use up); 0 where the witness is unknown or degenerate."""
        sweep = t.sweep
        v, omega = sweep.velocity(sim.data, q, q_to)
        curv = sweep.curvature(q, q_to)[rows]
        n = fromto[:, 3:] - fromto[:, :3]
        norm = np.sqrt(np.einsum("pk,pk->p", n, n))
        good = norm > 1e-9  # False for NaN (no witness) too
        n = np.where(good[:, None], n / np.where(good, norm, 1.0)[:, None], 0.0)
        w = omega[rows]
        u = np.stack(
            [
                n[:, 1] * w[:, 2] - n[:, 2] * w[:, 1],
                n[:, 2] * w[:, 0] - n[:, 0] * w[:, 2],
                n[:, 0] * w[:, 1] - n[:, 1] * w[:, 0],
            ],
            axis=1,
        )
        c = np.einsum("pk,pk->p", n, v[rows])
        c += [t.supports(sim.data, int(i), u[p]) if good[p] else 0.0 for p, i in enumerate(rows)]
        return np.where(good, directional_shares(room, c, curv), 0.0)

    def _pieces(
        self, sim, t: _Tables, q_from, q_to, delta, d_start, limit: float, cols=None
    ) -> float:
        """The longest prefix ``[0, i / N]``, ``i / N <= limit``, of the motion proven for the
        person piece by piece (step 3 of :meth:`scale`, N = ``substeps``): the configurations
        at the cuts are checked in order until one fails."""
        n = self.config.substeps
        cols = t.person if cols is None else cols
        robot, objects, arm = t.sweep.geoms, t.objects[cols], t.sweep.arm_qpos
        base = t.base[:, cols]
        piece = delta / (2 * n)
        if not (d_start[:, cols] > piece + base).all():
            return 0.0
        brake = delta * t.brake[cols]  # (G, P)
        step = q_to[arm] - q_from[arm]
        q = q_from.copy()
        for i in range(1, n + 1):
            if i / n > limit:
                return (i - 1) / n
            q[arm] = q_from[arm] + (i / n) * step
            sim.kinematics(q)
            need = np.maximum(piece, (i / n) * brake) + base
            if not (clearances(sim, robot, objects, need) > need).all():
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


def _box_reach(scenario, n_boxes: int, n_objects: int, dt: float) -> np.ndarray:
    """(O,) m: how far each box slot can move during one step of ``dt`` s -- the scenario's
    ``dynamics.max_speed`` times ``dt`` for a moving box (``cara.scenarios.dynamics``: every
    velocity is clipped to it), 0 for static boxes, fixtures and the person's columns."""
    out = np.zeros(n_objects)
    if scenario is None:
        return out
    vmax = float(scenario.dynamics.max_speed)
    for k, ob in enumerate(scenario.obstacles[:n_boxes]):
        if ob.dynamic:
            out[k] = vmax * dt
    return out


def install_shield(env, config: ShieldConfig | None = None) -> Shield:
    """A new :class:`Shield` installed on ``env`` (one shield per env)."""
    return Shield(config if config is not None else ShieldConfig()).install(env)
