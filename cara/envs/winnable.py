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
        import mujoco

        from cara.envs.config import EnvConfig
        from cara.envs.scene import build_scene

        cfg = config if config is not None else EnvConfig()
        self.scene = build_scene(cell, int(n_obstacles), 0)
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self._kin = BatchKinematics(self.scene)
        self._damping = float(cfg.ik_damping)
        self._weight = float(cfg.orientation_weight)
        sc, d = self.scene, self.data
        d.qpos[:] = sc.base_qpos
        mujoco.mj_kinematics(self.model, d)
        self.home_rot = d.site_xmat[sc.ee_site].reshape(3, 3).copy()
        lo = np.where(np.isfinite(sc.lower), sc.lower, sc.home - np.pi)
        hi = np.where(np.isfinite(sc.upper), sc.upper, sc.home + np.pi)
        rng = np.random.default_rng(0)
        pert = rng.normal(0.0, SEED_SPREAD_RAD, (N_SEEDS - 1, len(sc.home)))
        self.seeds = np.vstack([sc.home, np.clip(sc.home + pert, lo, hi)])
        for k in range(len(sc.obstacle_geom)):
            d.mocap_pos[sc.obstacle_mocap[k]] = (0.0, 0.0, -10.0 - k)
        # goal bytes -> per-seed IK results computed so far: [(q (n,), position error m), ...]
        self._cache: dict[bytes, list[tuple[np.ndarray, float]]] = {}

    def _solutions(self, goals: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """IK from seed ``seed`` for every goal (B, 3): ``(q (B, n), position error (B,))``.

        Seeds are solved in order and kept per goal (redraws and repeated grid goals reuse them;
        the cache is cleared above :data:`_CACHE_GOALS` goals)."""
        if len(self._cache) > _CACHE_GOALS:
            self._cache.clear()
        keys = [g.tobytes() for g in goals]
        for s in range(seed + 1):
            need = [i for i, k in enumerate(keys) if len(self._cache.get(k, ())) == s]
            if not need:
                continue
            uniq = {keys[i]: i for i in need}
            rows = np.array(list(uniq.values()))
            q, err = self._ik(goals[rows], s)
            for j, k in enumerate(uniq):
                self._cache.setdefault(k, []).append((q[j], float(err[j])))
        q = np.array([self._cache[k][seed][0] for k in keys]).reshape(len(goals), -1)
        err = np.array([self._cache[k][seed][1] for k in keys])
        return q, err

    def _ik(self, goals: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
        q0 = np.broadcast_to(self.seeds[seed], (len(goals), len(self.seeds[seed])))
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

    def _set_boxes(self, centers: np.ndarray, halves: np.ndarray, mask: np.ndarray) -> None:
        m, d, sc = self.model, self.data, self.scene
        k = len(sc.obstacle_geom)
        use = np.zeros(k, dtype=bool)
        use[: len(mask)] = mask[:k]
        size = np.full((k, 3), 0.01)
        pos = np.column_stack([np.zeros((k, 2)), -10.0 - np.arange(k)])
        size[use] = halves[:k][use[: len(halves)]]
        pos[use] = centers[:k][use[: len(centers)]]
        m.geom_size[sc.obstacle_geom] = size
        m.geom_rbound[sc.obstacle_geom] = np.linalg.norm(size, axis=1)
        m.geom_aabb[sc.obstacle_geom, 3:] = size
        d.mocap_pos[sc.obstacle_mocap] = pos

    def contact_free(self, q: np.ndarray) -> bool:
        """Whether the arm configuration ``q`` (n,) touches none of the boxes set last, the
        table or a fixture (robot and tool geoms; MuJoCo's contact filter and margins)."""
        import mujoco

        m, d, sc = self.model, self.data, self.scene
        d.qpos[:] = sc.base_qpos
        d.qpos[sc.arm_qpos] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        n = d.ncon
        if n == 0:
            return True
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        robot = sc.robot_geom[g1] | sc.robot_geom[g2]
        other = (sc.geom_object[g1] >= 0) | (sc.geom_object[g2] >= 0)
        other |= sc.fixture_geom[g1] | sc.fixture_geom[g2]
        return not bool(np.any(robot & other))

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
        n = len(self.scene.home)
        ok = np.zeros(b, dtype=bool)
        reachable = np.zeros(b, dtype=bool)
        q_out = np.full((b, n), np.nan)
        err_out = np.full(b, np.nan)
        todo = np.arange(b)
        for seed in range(len(self.seeds)):
            if len(todo) == 0:
                break
            q, err = self._solutions(goals[todo], seed)
            hit = err <= POSITION_TOLERANCE_M
            reachable[todo[hit]] = True
            for j in np.flatnonzero(hit):
                i = todo[j]
                self._set_boxes(centers[i], halves[i], mask[i])
                if self.contact_free(q[j]):
                    ok[i] = True
                    q_out[i] = q[j]
                    err_out[i] = err[j]
            todo = todo[~ok[todo]]
        return Winnability(ok=ok, reachable=reachable, q=q_out, position_error=err_out)

    def __call__(self, goals, centers, halves, mask) -> np.ndarray:
        """(B,) bool: :meth:`goal_configurations` ``.ok`` (the protocol of
        :func:`cara.scenarios.generate`'s ``check``)."""
        return self.goal_configurations(goals, centers, halves, mask).ok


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
