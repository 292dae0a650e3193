"""Shapes of the document's objects for drawing: box corners and floor outlines.

Poses follow the layout format: ``xyz`` the box centre (metres, cell frame), ``rpy`` degrees,
fixed-axis XYZ (R = Rz(yaw) · Ry(pitch) · Rx(roll)). Converted to radians here.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import shapely

__all__ = ["rotation_rpy_deg", "object_corners", "floor_outline"]


def rotation_rpy_deg(rpy) -> np.ndarray:
    """(3, 3) rotation from roll, pitch, yaw in degrees (fixed-axis XYZ)."""
    r, p, y = np.deg2rad(np.asarray(rpy, dtype=float).reshape(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def object_corners(obj: Mapping) -> np.ndarray | None:
    """(8, 3) corners of an object's box (index ix + 2 iy + 4 iz), metres, cell frame.

    Reads ``box: {size, xyz, rpy}`` or ``bounds: [[lo], [hi]]``; None when neither is present
    (e.g. a mesh object the document gives no box for).
    """
    signs = np.array([[ix, iy, iz] for iz in (-1, 1) for iy in (-1, 1) for ix in (-1, 1)], float)
    box = obj.get("box")
    if isinstance(box, Mapping) and "size" in box:
        half = 0.5 * np.asarray(box["size"], dtype=float).reshape(3)
        centre = np.asarray(box.get("xyz", [0, 0, 0]), dtype=float).reshape(3)
        rot = rotation_rpy_deg(box.get("rpy") or [0, 0, 0])
        return centre + (signs * half) @ rot.T
    bounds = obj.get("bounds")
    if bounds is not None:
        lo, hi = (np.asarray(b, dtype=float).reshape(3) for b in bounds)
        return 0.5 * (lo + hi) + signs * 0.5 * (hi - lo)
    return None


def floor_outline(corners: np.ndarray) -> np.ndarray:
    """(n, 2) convex floor outline (counter-clockwise) of box corners (8, 3)."""
    hull = shapely.convex_hull(shapely.MultiPoint(corners[:, :2]))
    if hull.geom_type != "Polygon":
        hull = hull.buffer(1e-4)
    return np.asarray(shapely.geometry.polygon.orient(hull).exterior.coords)[:-1]
