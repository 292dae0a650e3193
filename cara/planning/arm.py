"""The arm as the planner sees it: an own MuJoCo copy of an env's cell, whole-arm contact checks.

The safe-reach envs move the TCP by Cartesian displacements resolved by damped-least-squares IK
that holds the home TCP orientation (:mod:`cara.envs.ik`). The configurations an env can put the
arm in are therefore the IK solutions at that orientation: for a 6-axis arm a 3-dimensional set
parameterised by the TCP position (one IK branch, the home pose's), for a 7-axis arm the same
up to the IK's null-space drift. :class:`ArmModel` maps a TCP position (cell frame, m) to that
joint configuration (:meth:`ArmModel.configuration`: IK from the home pose, as the env's IK
but iterated to convergence) and tells whether the *whole arm* (every robot and tool collision
geom) touches an obstacle box or a fixture there (:meth:`ArmModel.touches`), in a MuJoCo model
of its own (the env's model and data are never touched).

Obstacle boxes are grown by ``margin`` metres per side in that model, so a plan keeps that far
from the real boxes (the safe side: it may miss narrow passages). Near the *anchors* (the start
and the goal of a plan, :meth:`ArmModel.set_anchors`) the growth tapers linearly to 0 within
``taper`` metres of TCP distance, so a goal that lies closer to a box than the margin stays
reachable; only there does the plan rely on the exact boxes.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ArmModel"]


class ArmModel:
    """Whole-arm collision model of a :class:`cara.envs.SafeReachEnv`'s cell (own MuJoCo model).

    env : the env whose cell, obstacle slots and IK settings are copied.
    margin : metres added to every obstacle box's half sizes (>= 0).
    ik_iterations : IK iterations from the home pose per :meth:`configuration` call.
    """

    def __init__(self, env, margin: float = 0.01, ik_iterations: int = 60) -> None:
        from cara.envs.ik import IKSolver
        from cara.envs.sim import Sim

        if not margin >= 0:
            raise ValueError(f"margin must be >= 0 m; got {margin!r}")
        self.margin = float(margin)
        self.sim = Sim(env.cell, env.config.n_obstacles, 0)
        self.scene = self.sim.scene
        self.model = self.sim.model
        self.data = self.sim.data
        cfg = env.config
        self._ik = IKSolver(
            iterations=int(ik_iterations),
            damping=cfg.ik_damping,
            orientation_weight=cfg.orientation_weight,
            tolerance=1e-5,
        )
        self.home_tcp, self.home_rot = self.sim.home_tcp()
        self.home_q = self.data.qpos.copy()
        self._anchors = np.zeros((0, 3))
        self._taper = 0.0
        self._grown = -1.0
        self.set_obstacles(np.zeros((0, 3)), np.zeros((0, 3)))

    def set_anchors(self, points: np.ndarray, taper: float) -> None:
        """TCP points (k, 3), cell frame, m, within ``taper`` m of which the margin shrinks
        linearly to 0 (none: the full margin everywhere)."""
        self._anchors = np.asarray(points, float).reshape(-1, 3)
        self._taper = float(taper)

    def _grow(self, growth: float) -> None:
        if growth == self._grown:
            return
        m, sc = self.model, self.scene
        for j, g in enumerate(sc.obstacle_geom):
            h = self._half[j] + growth
            m.geom_size[g] = h
            m.geom_rbound[g] = float(np.linalg.norm(h))
            m.geom_aabb[g, 3:] = h
        self._grown = growth

    def growth_at(self, tcp: np.ndarray) -> float:
        """The box growth (m) used at TCP position ``tcp``: ``margin``, tapered near anchors."""
        if self._taper <= 0 or len(self._anchors) == 0:
            return self.margin
        d = float(np.min(np.linalg.norm(self._anchors - np.asarray(tcp, float), axis=1)))
        return self.margin * min(1.0, d / self._taper)

    def set_obstacles(self, centers: np.ndarray, half_sizes: np.ndarray) -> None:
        """Place the boxes: ``centers`` (n, 3) and ``half_sizes`` (n, 3), metres, cell frame,
        n <= the env's obstacle slots; the rest are parked below the floor."""
        centers = np.asarray(centers, float).reshape(-1, 3)
        half = np.asarray(half_sizes, float).reshape(-1, 3)
        d, sc = self.data, self.scene
        k = len(sc.obstacle_geom)
        if len(centers) > k:
            raise ValueError(f"{len(centers)} obstacles for {k} slots")
        self._half = np.full((k, 3), 0.01)
        self._half[: len(half)] = half
        for j in range(k):
            mid = sc.obstacle_mocap[j]
            d.mocap_pos[mid] = centers[j] if j < len(centers) else (0.0, 0.0, -10.0 - j)
        self._grown = -1.0
        self._grow(self.margin)

    def set_scenario(self, scenario) -> None:
        """Place the boxes of a :class:`cara.scenarios.Scenario` at their start positions
        (a plan against moving boxes ignores their motion)."""
        obs = scenario.obstacles
        self.set_obstacles(
            np.array([o.center for o in obs]).reshape(-1, 3),
            np.array([o.half_size for o in obs]).reshape(-1, 3),
        )

    def configuration(self, tcp: np.ndarray) -> tuple[np.ndarray, float]:
        """``(qpos (nq,), position error m)``: the IK solution with the TCP at ``tcp`` (3,) and
        the home orientation, iterated from the home pose."""
        return self.sim.solve_ik(self._ik, self.home_q, np.asarray(tcp, float), self.home_rot)

    def touches(self, qpos: np.ndarray) -> bool:
        """Whether any robot geom touches an obstacle box (as last grown) or a fixture. In this
        model (no person slots) every contact MuJoCo reports is one (only robot geoms have a
        contype: ``cara.envs.scene``), so it is :meth:`cara.envs.sim.Sim.contact_free`."""
        self.data.qpos[:] = qpos
        return not self.sim.contact_free(np.asarray(qpos)[self.scene.arm_qpos])

    def reached(self, qpos: np.ndarray) -> np.ndarray:
        """(3,) TCP position of ``qpos``, cell frame, m."""
        self.sim.kinematics(qpos)
        return self.sim.tcp()

    def free_at(self, tcp: np.ndarray, tolerance: float = 5e-3) -> bool:
        """Whether the env's IK reaches ``tcp`` (within ``tolerance`` m) with the whole arm clear."""
        q, err = self.configuration(tcp)
        if err > tolerance:
            return False
        self._grow(self.growth_at(tcp))
        return not self.touches(q)
