"""The static picture that replaces the WebGL view in print: an axonometric SVG of the cell.

Objects are drawn as their boxes (or bounds), hazard zones as their floor footprint (the
convex hull of the occupied columns) extruded over their height range (else their bounding
boxes), coloured by the residual level, each robot's reach bounds as a dashed wireframe, the floor polygon at
z = 0. View from (+x, −y, +z) (front right, above); painter's order by depth, back faces
culled. Display only: the boxes over-approximate the zones, which the caption says.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from cara.report.escape import text as t
from cara.report.geometry2d import object_corners
from cara.report.levels import level_colour
from cara.report.plan import OBJECT_STYLE

__all__ = ["static_view", "project"]

_V = np.array([1.0, -1.0, 1.0]) / np.sqrt(3.0)  # towards the viewer
_R = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)  # screen right
_U = np.cross(_V, _R)  # screen up
_FACES = ((0, 2, 6, 4), (1, 3, 7, 5), (0, 1, 5, 4), (2, 3, 7, 6), (0, 1, 3, 2), (4, 5, 7, 6))
_EDGES = (
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
)


def project(points) -> np.ndarray:
    """(n, 3) metres, cell frame → (n, 2) screen coordinates (SVG: y down), metres."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return np.stack([p @ _R, -(p @ _U)], axis=1)


def _bounds_corners(bounds) -> np.ndarray | None:
    try:
        return object_corners({"bounds": bounds})
    except (TypeError, ValueError):
        return None


def _fmt(a: np.ndarray) -> str:
    return " ".join(f"{x:.4f},{y:.4f}" for x, y in a)


def static_view(document: Mapping, residual: Mapping[str, str | None]) -> str:
    """The print-only section with the SVG picture."""
    faces: list[tuple[float, str]] = []  # (depth, svg)
    lines: list[str] = []
    allpts = []
    cell = document.get("cell") or {}
    floor = cell.get("floor") or []
    floor_svg = ""
    if len(floor) >= 3:
        f3 = np.c_[np.asarray(floor, dtype=float), np.zeros(len(floor))]
        allpts.append(f3)
        floor_svg = (
            f'<polygon points="{_fmt(project(f3))}" fill="#f1f3f5" stroke="#98a2ad" '
            'stroke-width="0.006"/>'
        )

    def box(corners, fill, stroke, opacity):
        c = corners.mean(axis=0)
        for f in _FACES:
            q = corners[list(f)]
            n = q.mean(axis=0) - c
            if float(n @ _V) <= 1e-9:
                continue
            faces.append(
                (
                    float(q.mean(axis=0) @ _V),
                    f'<polygon points="{_fmt(project(q))}" fill="{fill}" fill-opacity="{opacity}" '
                    f'stroke="{stroke}" stroke-width="0.004"/>',
                )
            )
        allpts.append(corners)

    for o in cell.get("objects") or []:
        if not isinstance(o, Mapping):
            continue
        corners = object_corners(o)
        if corners is None:
            continue
        fill, stroke = OBJECT_STYLE.get(str(o.get("kind")), ("#b0b8c1", "#4b5560"))
        box(corners, fill, stroke, 0.9)

    def prism(poly, z0, z1, fill, opacity):
        """A floor polygon (n, 2) extruded from z0 to z1: sides facing the viewer and top."""
        a = np.asarray(poly, dtype=float)
        if 0.5 * np.sum(a[:, 0] * np.roll(a[:, 1], -1) - np.roll(a[:, 0], -1) * a[:, 1]) < 0:
            a = a[::-1]  # counter-clockwise: the outward normal of edge i is (dy, -dx)
        for i in range(len(a)):
            p0, p1 = a[i], a[(i + 1) % len(a)]
            n = np.array([p1[1] - p0[1], p0[0] - p1[0], 0.0])
            if float(n @ _V) <= 1e-12:
                continue
            q = np.array([[*p0, z0], [*p1, z0], [*p1, z1], [*p0, z1]])
            faces.append(
                (
                    float(q.mean(axis=0) @ _V),
                    f'<polygon points="{_fmt(project(q))}" fill="{fill}" '
                    f'fill-opacity="{opacity}" stroke="none"/>',
                )
            )
        top = np.c_[a, np.full(len(a), z1)]
        faces.append(
            (
                float(top.mean(axis=0) @ _V),
                f'<polygon points="{_fmt(project(top))}" fill="{fill}" fill-opacity="{opacity}" '
                f'stroke="{fill}" stroke-width="0.004"/>',
            )
        )
        allpts.append(np.r_[np.c_[a, np.full(len(a), z0)], top])

    for z in document.get("hazard_zones") or []:
        colour = level_colour(residual.get(z["id"]))
        hr = z.get("height_range_m")
        fp = z.get("footprint")
        if fp and len(fp) >= 3 and isinstance(hr, (list, tuple)) and len(hr) == 2:
            prism(fp, float(hr[0]), float(hr[1]), colour, 0.4)
            continue
        corners = _bounds_corners(z.get("bounds")) if z.get("bounds") else None
        if corners is not None:
            box(corners, colour, colour, 0.4)
    for r in document.get("robots") or []:
        b = (r.get("reach") or {}).get("bounds")
        corners = _bounds_corners(b) if b else None
        if corners is not None:
            s = project(corners)
            allpts.append(corners)
            for i, j in _EDGES:
                lines.append(
                    f'<line x1="{s[i, 0]:.4f}" y1="{s[i, 1]:.4f}" x2="{s[j, 0]:.4f}" '
                    f'y2="{s[j, 1]:.4f}" stroke="#1f6fb5" stroke-width="0.006" '
                    'stroke-dasharray="0.03 0.02"/>'
                )
        xyz = (r.get("base") or {}).get("xyz")
        if xyz is not None:
            p = project([xyz])[0]
            lines.append(
                f'<circle cx="{p[0]:.4f}" cy="{p[1]:.4f}" r="0.04" fill="#17324d">'
                f"<title>robot {t(r['id'])}</title></circle>"
            )
    if not allpts:
        return ""
    pts = project(np.concatenate(allpts))
    lo, hi = pts.min(axis=0) - 0.1, pts.max(axis=0) + 0.1
    size = hi - lo
    body = floor_svg + "".join(svg for _, svg in sorted(faces, key=lambda f: f[0])) + "".join(lines)
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{lo[0]:.4f} {lo[1]:.4f} '
        f'{size[0]:.4f} {size[1]:.4f}" role="img" aria-label="static view of the cell">{body}</svg>'
    )
    return (
        '<section id=view-static class="print-only static-view"><h2>Cell view (static)</h2>'
        f"{svg}<p class=note>Axonometric view from the front right (+x, −y, above). Objects "
        "as boxes; hazard zones as their floor footprint extended over their height range (a "
        "superset of the zone voxels), coloured "
        "by the residual risk; reach bounds dashed; robot bases as dots. The interactive "
        "3D view of report.html shows the voxels.</p></section>"
    )
