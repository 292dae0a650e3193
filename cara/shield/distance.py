"""Lower bounds of the distances between robot geoms and obstacle geoms (the env's MuJoCo model).

:func:`clearances` returns, per (robot geom, object geom) pair, a number that is never above
the true signed distance (MuJoCo's ``mj_geomDistance`` on the geoms the env collides, convex
hulls for meshes; negative when they overlap): the bounding-sphere bound
``|x_a - x_b| - rbound_a - rbound_b`` where it already clears the pair's threshold, the exact
distance (capped at the threshold) where it does not. Only pairs near their threshold cost a
narrow-phase query.
"""

from __future__ import annotations

import numpy as np

__all__ = ["clearances"]


def clearances(model, data, robot: np.ndarray, objects: np.ndarray, need: np.ndarray) -> np.ndarray:
    """(G, O) metres, each entry <= the signed distance of its pair and exact below ``need``.

    robot : (G,) geom ids; objects : (O,) geom ids; need : (G, O) thresholds (m): an entry is
    only refined by the narrow phase while its bound is below its threshold. Uses the geom
    poses in ``data`` (run ``mj_kinematics`` first).
    """
    import mujoco

    xr = data.geom_xpos[robot]
    xo = data.geom_xpos[objects]
    diff = xr[:, None, :] - xo[None, :, :]
    out = np.sqrt((diff * diff).sum(axis=-1))
    out -= model.geom_rbound[robot][:, None]
    out -= model.geom_rbound[objects][None, :]
    for i, j in zip(*np.nonzero(out < need), strict=True):
        cap = float(need[i, j])
        exact = mujoco.mj_geomDistance(model, data, int(robot[i]), int(objects[j]), cap, None)
        out[i, j] = max(float(out[i, j]), min(float(exact), cap))
    return out
