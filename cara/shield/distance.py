"""Lower bounds of the distances between robot geoms and obstacle geoms (the env's MuJoCo model).

:func:`clearances` returns, per (robot geom, object geom) pair, a number that is never above
the true signed distance (``Sim.geom_distance``: MuJoCo's ``mj_geomDistance`` on the geoms
the env collides, convex hulls for meshes; negative when they overlap): the bounding-sphere
bound ``|x_a - x_b| - rbound_a - rbound_b`` where it already clears the pair's threshold, the
exact distance (capped at the threshold) where it does not. Only pairs near their threshold
cost a narrow-phase query.
"""

from __future__ import annotations

import numpy as np

__all__ = ["clearances"]


def clearances(
    sim,
    robot: np.ndarray,
    objects: np.ndarray,
    need: np.ndarray,
    rsum: np.ndarray | None = None,
    fromto: np.ndarray | None = None,
) -> np.ndarray:
    """(G, O) metres, each entry <= the signed distance of its pair and exact below ``need``.

    sim : the env's :class:`cara.envs.sim.Sim` (geom poses of its ``data``: run
    ``Sim.kinematics`` first); robot : (G,) geom ids; objects : (O,) geom ids; need : (G, O)
    thresholds (m): an entry is refined by the narrow phase only while its bound is below its
    threshold; rsum : (G, O) the pairs' summed ``geom_rbound`` (computed when None); fromto :
    optional (G, O, 6) output: for each refined pair closer than its threshold, the witness
    points (robot geom's, then object's; world frame, m) of ``mj_geomDistance``, else NaN.
    """
    data = sim.data
    diff = data.geom_xpos[robot][:, None, :] - data.geom_xpos[objects][None, :, :]
    out = np.sqrt(np.einsum("gok,gok->go", diff, diff))
    if rsum is None:
        rb = sim.model.geom_rbound
        rsum = rb[robot][:, None] + rb[objects][None, :]
    out -= rsum
    if fromto is not None:
        fromto.fill(np.nan)
    for i, j in zip(*np.nonzero(out < need), strict=True):
        cap = float(need[i, j])
        if fromto is None:
            exact = sim.geom_distance(int(robot[i]), int(objects[j]), cap)
        else:
            exact = sim.geom_distance(int(robot[i]), int(objects[j]), cap, fromto[i, j])
            if not exact < cap:
                fromto[i, j] = np.nan
        exact = min(exact, cap)
        if exact > out[i, j]:
            out[i, j] = exact
    return out
