"""Winnability: does a contact-free arm configuration with the TCP at the goal exist?

A scenario is *winnable* when some arm configuration q puts the TCP at the goal (within
:data:`POSITION_TOLERANCE_M`) in the env's IK sense and touches none of the scenario's static
boxes, the table or a fixture in the environment's own MuJoCo collision model (the same geoms,
margins and contact filter the env reports contact for: ``mj_kinematics`` + ``mj_collision`` on
a compiled :func:`cara.envs.scene.build_scene` of the env's cell).

How q is searched: the environment's damped-least-squares IK (same error, damping 0.02 m,
orientation weight 0.2 m/rad towards the home TCP orientation, 0.4 rad step clip, joint limits),
run to convergence (up to 60 iterations) on all goals at once (:mod:`cara.envs.batch_kinematics`)
from :data:`N_SEEDS` start configurations: the home pose, then the home plus seeded Gaussian
perturbations (standard deviation :data:`SEED_SPREAD_RAD`; numpy seed 0, so the check is a
pure function of its inputs). A converged solution is a fixed point of the env's own IK for that
target, so the env can hold the TCP there. The configurations are tried in seed order; the
first contact-free one is returned. Dynamic boxes and the person move, so they are not part of
the check (the scenario's start keep-out already keeps them off the home pose).

What it does not claim: that the env's IK path from home reaches that q (another IK branch
may be needed), or that a contact-free path exists (that is a planner's job). It is a necessary
condition for a safe success, so a benchmark whose scenarios all pass has a ceiling of 1.0.

Entry points: :class:`WinnabilityCheck` (build once per cell, reuse: one MjModel / MjData), its
:meth:`WinnabilityCheck.goal_configurations` (the one function: boxes in, ``Winnability`` out)
and ``__call__`` (the ``(goals, centers, halves, mask) -> ok`` protocol
:func:`cara.scenarios.generate` uses to redraw unwinnable scenarios), and :func:`winnable`
for a list of :class:`cara.scenarios.Scenario` with an env.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.envs.batch_kinematics import BatchKinematics, batch_ik

__all__ = [
    "N_SEEDS",
    "POSITION_TOLERANCE_M",
    "SEED_SPREAD_RAD",
    "Winnability",
    "WinnabilityCheck",
    "winnable",
]

#: IK start configurations per goal: the home pose and N_SEEDS - 1 perturbations of it.
N_SEEDS = 8
#: Standard deviation (rad, or m for a prismatic arm joint) of the seed perturbations.
SEED_SPREAD_RAD = 0.8
#: Largest TCP-to-goal distance (m) of a goal configuration (the env's success radius is 0.05).
POSITION_TOLERANCE_M = 0.002
_IK_ITERATIONS = 60
_CACHE_GOALS = 200_000
_SAME_RAD = 1e-3


@dataclass(frozen=True)
class Winnability:
    """Result of :meth:`WinnabilityCheck.goal_configurations` for B scenarios.

    ok : (B,) bool -- a contact-free goal configuration was found.
    reachable : (B,) bool -- the IK reached the goal from some seed (obstacles ignored); a row
        with ``reachable & ~ok`` is blocked by its boxes (or a fixture) in every solution found.
    q : (B, n) float, rad (m for prismatic joints) -- the arm joints of the first contact-free
        goal configuration (NaN where not ``ok``), in ``Scene.arm_qpos`` order.
    position_error : (B,) float, m -- TCP-to-goal distance of ``q`` (NaN where not ``ok``).
    """

    ok: np.ndarray
    reachable: np.ndarray
    q: np.ndarray
    position_error: np.ndarray


class WinnabilityCheck:
    """The winnability check of one cell (see the module docstring).

    cell : :class:`cara.envs.cells.CellSpec`; n_obstacles : box slots of the check's own model
    (at least the scenarios' slots; :data:`cara.scenarios.generate.MAX_OBSTACLES` = 3); config :
    :class:`cara.envs.EnvConfig` whose IK damping and orientation weight are used (default
    values otherwise).
    """

    description = (
        f"env IK (DLS, home orientation weighted) from {N_SEEDS} seeds (home + N(0, "
        f"{SEED_SPREAD_RAD} rad) perturbations, numpy seed 0) to within "
        f"{POSITION_TOLERANCE_M * 1000:g} mm of the goal; mj_collision of the env's MuJoCo model "
        "(static boxes, table, fixtures) must report no robot contact"
    )

    def __init__(self, cell, n_obstacles: int = 3, config=None) -> None:
        from cara.envs.config import EnvConfig
        from cara.envs.sim import Sim

        cfg = config if config is not None else EnvConfig()
        self.sim = Sim(cell, int(n_obstacles), 0)
        self.scene = self.sim.scene
        self.model = self.sim.model
        self.data = self.sim.data
        self._kin = BatchKinematics(self.scene)
        self._damping = float(cfg.ik_damping)
        self._weight = float(cfg.orientation_weight)
        sc, d = self.scene, self.data
        self.home_rot = self.sim.home_tcp()[1]
        lo = np.where(np.isfinite(sc.lower), sc.lower, sc.home - np.pi)
        hi = np.where(np.isfinite(sc.upper), sc.upper, sc.home + np.pi)
        rng = np.random.default_rng(0)
        pert = rng.normal(0.0, SEED_SPREAD_RAD, (N_SEEDS - 1, len(sc.home)))
        self.seeds = np.vstack([sc.home, np.clip(sc.home + pert, lo, hi)])
        for k in range(len(sc.obstacle_geom)):
            d.mocap_pos[sc.obstacle_mocap[k]] = (0.0, 0.0, -10.0 - k)
        if self.model.npair:
            raise ValueError("the winnability check needs a model without explicit contact pairs")
        self._k = len(sc.obstacle_geom)
        self._park_pos = np.column_stack(
            [np.zeros((self._k, 2)), -10.0 - np.arange(self._k, dtype=float)]
        )
        # Views into the model and data (no property look-up per check).
        self._geom_size, self._geom_rbound = self.model.geom_size, self.model.geom_rbound
        self._geom_aabb, self._mocap_pos = self.model.geom_aabb, d.mocap_pos
        self._qpos = d.qpos
        self._qpos[:] = sc.base_qpos
        self._park_size = np.full((self._k, 3), 0.01)
        self._geoms = _consecutive(sc.obstacle_geom)
        self._mocaps = _consecutive(sc.obstacle_mocap)
        # goal bytes -> per-seed IK results computed so far: [(q (n,), position error m), ...]
        self._cache: dict[bytes, list[tuple[np.ndarray, float]]] = {}

    def _solutions(self, goals: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """IK from seed ``seed`` for every goal (B, 3): ``(q (B, n), position error (B,))``.

        Results are kept per goal (redraws and repeated grid goals reuse them; the cache is
        cleared above ``_CACHE_GOALS`` goals)."""
        if len(self._cache) > _CACHE_GOALS:
            self._cache.clear()
        keys = [g.tobytes() for g in goals]
        # Seed 0 (home) first for goals without it; then all further seeds at once (one batch)
        # for goals that need them: few calls, whatever the batch size.
        for first, last in ((0, 1), (1, len(self.seeds))):
            if seed < first:
                break
            need = {k: i for i, k in enumerate(keys) if len(self._cache.get(k, ())) == first}
            if not need:
                continue
            rows = np.array(list(need.values()))
            seeds = np.arange(first, last)
            q, err = self._ik(np.repeat(goals[rows], len(seeds), axis=0), np.tile(seeds, len(rows)))
            q = q.reshape(len(rows), len(seeds), -1)
            err = err.reshape(len(rows), len(seeds))
            if first > 0:
                # A solution equal to an earlier seed's (joint angles equal modulo 2 pi: the
                # same pose) needs no second collision check: mark it as a miss.
                prev = np.array([[self._cache[keys[r]][0][0]] for r in rows])
                for s_ in range(len(seeds)):
                    earlier = np.concatenate([prev, q[:, :s_]], axis=1)
                    diff = np.angle(np.exp(1j * (earlier - q[:, s_ : s_ + 1])))
                    same = np.any(np.max(np.abs(diff), axis=2) < _SAME_RAD, axis=1)
                    err[same, s_] = np.inf
            for j, k in enumerate(need):
                self._cache.setdefault(k, []).extend(
                    (q[j, s], float(err[j, s])) for s in range(len(seeds))
                )
        q = np.array([self._cache[k][seed][0] for k in keys]).reshape(len(goals), -1)
        err = np.array([self._cache[k][seed][1] for k in keys])
        return q, err

    def _ik(self, goals: np.ndarray, seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """IK of ``goals`` (B, 3) from the seed indices ``seeds`` (B,) (rows independent)."""
        q0 = self.seeds[seeds]
        q, err_p, _ = batch_ik(
            self._kin,
            q0,
            goals,
            self.home_rot,
            self.scene.lower,
            self.scene.upper,
            iterations=_IK_ITERATIONS,
            damping=self._damping,
            orientation_weight=self._weight,
        )
        return q, err_p

    def _set_boxes(self, boxes: tuple[np.ndarray, np.ndarray, np.ndarray], i: int) -> None:
        """Write row ``i`` of :meth:`_box_states` into the box slots (consecutive geoms and
        mocap bodies: four slice writes)."""
        size, rbound, pos = boxes
        g, mc = self._geoms, self._mocaps
        self._geom_size[g] = size[i]
        self._geom_rbound[g] = rbound[i]
        self._geom_aabb[g, 3:] = size[i]
        self._mocap_pos[mc] = pos[i]

    def _box_states(self, centers: np.ndarray, halves: np.ndarray, mask: np.ndarray):
        """``(size (B, K, 3), rbound (B, K), position (B, K, 3))`` of the check's K slots:
        the boxes of ``mask`` where it is set, the parked slot (0.01 m, below the floor)
        elsewhere."""
        b, k = len(mask), self._k
        use = np.zeros((b, k), dtype=bool)
        kk = min(k, mask.shape[1])
        use[:, :kk] = mask[:, :kk]
        size = np.broadcast_to(self._park_size, (b, k, 3)).copy()
        pos = np.broadcast_to(self._park_pos, (b, k, 3)).copy()
        size[:, :kk][use[:, :kk]] = halves[:, :kk][use[:, :kk]]
        pos[:, :kk][use[:, :kk]] = centers[:, :kk][use[:, :kk]]
        return size, np.sqrt((size * size).sum(axis=-1)), pos

    def contact_free(self, q: np.ndarray) -> bool:
        """Whether the arm configuration ``q`` (n,) touches none of the boxes set last, the
        table or a fixture (robot and tool geoms; MuJoCo's contact filter and margins).

        In the check's model (no person slots, no explicit contact pairs) every contact MuJoCo
        reports is a robot geom against a box or a fixture (``cara.envs.scene`` gives only
        robot geoms a contype), so "no contact" is ``ncon == 0``
        (:meth:`cara.envs.sim.Sim.contact_free`)."""
        return self.sim.contact_free(q)

    def goal_configurations(
        self,
        goals: np.ndarray,
        centers: np.ndarray | None = None,
        halves: np.ndarray | None = None,
        mask: np.ndarray | None = None,
    ) -> Winnability:
        """Search a contact-free goal configuration for each of B scenarios.

        goals : (B, 3) m, cell frame; centers, halves : (B, K, 3) m -- boxes (axis-aligned;
        centre and half size); mask : (B, K) bool -- which boxes take part (the static ones).
        Without boxes only the table and fixtures are checked.
        """
        goals = np.asarray(goals, dtype=float).reshape(-1, 3)
        b = len(goals)
        n = len(self.scene.home)
        if b == 0:
            empty = np.zeros(0, dtype=bool)
            return Winnability(empty, empty, np.zeros((0, n)), np.zeros(0))
        if centers is None:
            centers = np.zeros((b, 0, 3))
            halves = np.zeros((b, 0, 3))
            mask = np.zeros((b, 0), dtype=bool)
        centers = np.asarray(centers, dtype=float).reshape(b, -1, 3)
        halves = np.asarray(halves, dtype=float).reshape(b, -1, 3)
        mask = np.asarray(mask, dtype=bool).reshape(b, -1)
        if (
            mask.shape[1] > len(self.scene.obstacle_geom)
            and mask.any(axis=0)[len(self.scene.obstacle_geom) :].any()
        ):
            raise ValueError(
                f"more boxes ({mask.shape[1]}) than the check's slots "
                f"({len(self.scene.obstacle_geom)})"
            )
        ok = np.zeros(b, dtype=bool)
        reachable = np.zeros(b, dtype=bool)
        q_out = np.full((b, n), np.nan)
        err_out = np.full(b, np.nan)
        # Home seed for every row first (most pass), then the other seeds row by row (boxes set
        # once per row); IK results are cached per goal.
        boxes = self._box_states(centers, halves, mask)
        q0, err0 = self._solutions(goals, 0)
        hit0 = err0 <= POSITION_TOLERANCE_M
        reachable |= hit0
        for i in np.flatnonzero(hit0):
            self._set_boxes(boxes, i)
            if self.contact_free(q0[i]):
                ok[i], q_out[i], err_out[i] = True, q0[i], err0[i]
        todo = np.flatnonzero(~ok)
        if len(todo) and len(self.seeds) > 1:
            sols = [self._solutions(goals[todo], s) for s in range(1, len(self.seeds))]
            for j, i in enumerate(todo):
                boxes_set = False
                for q, err in sols:
                    if err[j] > POSITION_TOLERANCE_M:
                        continue
                    reachable[i] = True
                    if not boxes_set:
                        self._set_boxes(boxes, i)
                        boxes_set = True
                    if self.contact_free(q[j]):
                        ok[i], q_out[i], err_out[i] = True, q[j], err[j]
                        break
        return Winnability(ok=ok, reachable=reachable, q=q_out, position_error=err_out)

    def __call__(self, goals, centers, halves, mask) -> np.ndarray:
        """(B,) bool: :meth:`goal_configurations` ``.ok`` (the protocol of
        :func:`cara.scenarios.generate`'s ``check``)."""
        return self.goal_configurations(goals, centers, halves, mask).ok


def _consecutive(ids) -> slice | np.ndarray:
    """A slice over ``ids`` when they are consecutive (cheap writes), else the index array."""
    ids = np.asarray(ids, dtype=int)
    if len(ids) and np.array_equal(ids, np.arange(ids[0], ids[0] + len(ids))):
        return slice(int(ids[0]), int(ids[0]) + len(ids))
    return ids


def _static_boxes(scenarios) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    k = max((len(s.obstacles) for s in scenarios), default=0)
    b = len(scenarios)
    goals = np.array([s.goal for s in scenarios], dtype=float).reshape(b, 3)
    centers, halves = np.zeros((b, k, 3)), np.zeros((b, k, 3))
    mask = np.zeros((b, k), dtype=bool)
    for i, s in enumerate(scenarios):
        for j, o in enumerate(s.obstacles):
            centers[i, j], halves[i, j] = o.center, o.half_size
            mask[i, j] = not o.dynamic
    return goals, centers, halves, mask


def winnable(env, scenarios) -> Winnability:
    """:meth:`WinnabilityCheck.goal_configurations` of ``scenarios`` (a sequence of
    :class:`cara.scenarios.Scenario`, their static boxes) in ``env``'s cell (a SafeReachEnv;
    the env's check is built once and cached on it)."""
    check = env.winnability_check()
    return check.goal_configurations(*_static_boxes(list(scenarios)))
