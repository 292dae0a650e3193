"""A directional lower bound of a robot geom's distance to a static convex obstacle along a step.

The travel bound of :class:`cara.shield.sweep.SweepBound` does not know where the motion goes:
an arm passing a box tangentially at 3 mm is bounded as if it drove straight at it. This
module bounds the distance along the separating direction instead (docs/shield.md, "The
directional bound"):

- at the step's start the geom G and the box B (both convex: MuJoCo collides a mesh by its
  convex hull) are ``d0`` apart, with witness points ``a`` in G and ``b`` in B, ``n = (b - a) /
  |b - a|``; the plane through ``b`` normal to ``n`` has B on its far side and G on its near
  side, so at any later instant ``dist(G(t), B) >= d0 - max_{p in G} n . (p(t) - p(0))``;
- along the straight joint path ``q + t dq`` (t in [0, 1]) every point of G satisfies
  ``n . (p(t) - p(0)) <= t n . p'(0) + t^2 / 2 * max |p''|``;
- ``max_{p in G} n . p'(0) = n . v + h_G(n x omega)``: ``v`` the velocity of G's frame origin,
  ``omega`` its angular velocity (per unit t, :meth:`cara.shield.sweep.SweepBound.velocity`),
  ``h_G(u) = max_{p in G} (p - x_G) . u`` G's support function about its origin
  (:class:`Supports`: hull vertices of a mesh, closed forms for primitives);
- ``|p''| <= 3 W L`` (:meth:`cara.shield.sweep.SweepBound.curvature`; hinge arms only).

So ``dist(G(t), B) >= d0 - (c t + a t^2)`` with ``c = n . v + h_G(n x omega)``, ``a = 1.5 W L``,
and :func:`directional_share` returns the largest share ``s`` of the step for which that
stays above the required clearance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.envs.sim import GEOM_TYPES

__all__ = ["Supports", "directional_share", "directional_shares"]

_BOX, _SPHERE, _CAPSULE, _CYLINDER, _ELLIPSOID, _MESH = (
    GEOM_TYPES[k] for k in ("box", "sphere", "capsule", "cylinder", "ellipsoid", "mesh")
)


def _hull_vertices(model, g: int) -> np.ndarray:
    """(V, 3) vertices of the convex hull MuJoCo collides for mesh geom ``g``, in the geom's
    frame (``mesh_graph``'s vertex ids; every mesh vertex when MuJoCo kept no hull)."""
    mid = int(model.geom_dataid[g])
    a, n = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
    verts = np.asarray(model.mesh_vert[a : a + n], dtype=float)
    adr = int(model.mesh_graphadr[mid])
    if adr < 0:
        return verts
    graph = model.mesh_graph
    nv = int(graph[adr])
    ids = np.asarray(graph[adr + 2 + nv : adr + 2 + 2 * nv], dtype=int)
    return verts[ids]


@dataclass(frozen=True)
class Supports:
    """Support functions ``h_G(u) = max_{p in G} (p - x_G) . u`` of the robot geoms.

    geoms : (G,) geom ids (the rows of :class:`cara.shield.sweep.SweepBound`); kinds : (G,)
    MuJoCo geom types; sizes : (G, 3) ``geom_size``; rbound : (G,) m; verts : per row the
    (V, 3) hull vertices of a mesh in its geom frame, else None.
    """

    geoms: np.ndarray
    kinds: np.ndarray
    sizes: np.ndarray
    rbound: np.ndarray
    verts: tuple

    @classmethod
    def from_model(cls, model, geoms: np.ndarray) -> Supports:
        geoms = np.asarray(geoms, dtype=int)
        kinds = np.asarray(model.geom_type[geoms], dtype=int)
        verts = tuple(
            _hull_vertices(model, int(g)) if k == _MESH else None
            for g, k in zip(geoms, kinds, strict=True)
        )
        return cls(
            geoms=geoms,
            kinds=kinds,
            sizes=np.asarray(model.geom_size[geoms], dtype=float),
            rbound=np.asarray(model.geom_rbound[geoms], dtype=float),
            verts=verts,
        )

    def __call__(self, data, i: int, u: np.ndarray) -> float:
        """``h_G(u)`` (m per unit of ``u``) of row ``i`` at the poses in ``data``; ``u`` (3,)
        in the world frame. Exact for meshes (hull vertices), boxes, spheres, capsules and
        cylinders; ``rbound |u|`` (an upper bound) for any other geom type."""
        kind = int(self.kinds[i])
        g = int(self.geoms[i])
        loc = data.geom_xmat[g].reshape(3, 3).T @ u  # u in the geom frame
        size = self.sizes[i]
        if kind == _MESH:
            return float(np.max(self.verts[i] @ loc))
        if kind == _BOX:
            return float(np.abs(loc) @ size)
        if kind == _SPHERE:
            return float(size[0] * np.linalg.norm(loc))
        if kind == _CAPSULE:
            return float(size[0] * np.linalg.norm(loc) + size[1] * abs(loc[2]))
        if kind == _CYLINDER:
            return float(size[0] * np.hypot(loc[0], loc[1]) + size[1] * abs(loc[2]))
        if kind == _ELLIPSOID:
            return float(np.linalg.norm(size * loc))
        return float(self.rbound[i] * np.linalg.norm(u))


def directional_share(room: float, c: float, a: float) -> float:
    """The largest ``s`` in [0, inf] with ``c t + a t^2 <= room`` for every t in [0, s]
    (``room`` m the distance that may be used up, ``c`` m the first-order approach per unit
    step, ``a >= 0`` m the second-order bound); 0 when ``room <= 0``."""
    if room <= 0.0:
        return 0.0
    if a <= 0.0:
        return float("inf") if c <= 0.0 else room / c
    return float((-c + np.sqrt(c * c + 4.0 * a * room)) / (2.0 * a))


def directional_shares(room: np.ndarray, c: np.ndarray, a: np.ndarray) -> np.ndarray:
    """:func:`directional_share` over arrays of equal shape (one entry per pair)."""
    room, c, a = (np.asarray(x, dtype=float) for x in (room, c, a))
    with np.errstate(divide="ignore", invalid="ignore"):
        quad = (-c + np.sqrt(c * c + 4.0 * a * np.maximum(room, 0.0))) / (2.0 * a)
        lin = np.where(c <= 0.0, np.inf, room / c)
    out = np.where(a > 0.0, quad, lin)
    return np.where(room > 0.0, out, 0.0)
