"""The floor plan: an inline SVG of the cell seen from above (x right, y up, metres).

Drawn from the document's ``cell`` (floor, objects, areas, devices), the robots' bases, the
measures' scanner fields and, where grids are given, the floor footprints of the reach
envelopes and hazard zones (each voxel column with any occupied voxel, outlined). Without
grids, zones and reach are drawn as their bounds rectangles (marked as such).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from cara.report import escape
from cara.report.geometry2d import floor_outline, object_corners
from cara.report.levels import level_colour
from cara.report.voxmesh import footprint

__all__ = ["PlanSvg", "floor_plan_svg", "OBJECT_STYLE", "zone_anchor"]

#: fill, stroke per object kind.
OBJECT_STYLE: dict[str, tuple[str, str]] = {
    "table": ("#c8b59a", "#6d5a3f"),
    "fixture": ("#9aa7b5", "#3f4b59"),
    "machine": ("#8c9bab", "#2f3b47"),
    "wall": ("#5a5f66", "#2a2d31"),
    "fence": ("#3c4650", "#1b2127"),
    "box": ("#b0b8c1", "#4b5560"),
}
_DEFAULT_STYLE = ("#b0b8c1", "#4b5560")
REACH_COLOUR = "#1f6fb5"


def zone_anchor(index: int) -> str:
    """HTML id of the plan element of the ``index``-th hazard zone."""
    return f"plan-hz-{index}"


@dataclass(frozen=True)
class PlanSvg:
    """svg: the ``<svg>`` element; notes: what the plan approximates (shown under it)."""

    svg: str
    notes: tuple[str, ...]


def _f(v: float) -> str:
    s = f"{float(v):.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _pts(poly) -> str:
    return " ".join(f"{_f(x)},{_f(-y)}" for x, y in poly)


def _polygon(poly, paint: str, title: str, cls: str | None = None) -> str:
    """An SVG ``<polygon>`` of the floor points ``poly`` ((x, y) metres, cell frame) painted
    with the ``paint`` attributes (fill, stroke), its stroke not scaled with the view, and the
    tooltip ``title`` (escaped HTML); ``cls``: its class."""
    head = f'<polygon class="{cls}" ' if cls else "<polygon "
    return (
        f'{head}points="{_pts(poly)}" {paint} vector-effect="non-scaling-stroke">'
        f"<title>{title}</title></polygon>"
    )


def _poly_list(value) -> list[tuple[float, float]] | None:
    try:
        pts = [(float(p[0]), float(p[1])) for p in value]
    except (TypeError, ValueError, IndexError, KeyError):
        return None
    return pts if len(pts) >= 3 else None


def _footprint_paths(mask: np.ndarray, origin: np.ndarray, step: float) -> tuple[str, str]:
    """(fill path d, outline path d) of a grid's floor projection, SVG coordinates."""
    fp = footprint(mask)
    ox, oy = float(origin[0]), float(origin[1])
    fill = []
    for i0, j0, di, dj in fp.rects:
        x, y1 = ox + step * i0, oy + step * (j0 + dj)
        fill.append(f"M{_f(x)} {_f(-y1)}h{_f(step * di)}v{_f(step * dj)}h{_f(-step * di)}z")
    edges = []
    for i0, j0, i1, j1 in fp.edges:
        edges.append(
            f"M{_f(ox + step * i0)} {_f(-(oy + step * j0))}L{_f(ox + step * i1)} {_f(-(oy + step * j1))}"
        )
    return "".join(fill), "".join(edges)


def _bounds_rect(bounds) -> str | None:
    try:
        (x0, y0, _), (x1, y1, _) = bounds
        x0, y0, x1, y1 = float(x0), float(y0), float(x1), float(y1)
    except (TypeError, ValueError):
        return None
    return f"M{_f(x0)} {_f(-y1)}H{_f(x1)}V{_f(-y0)}H{_f(x0)}z"


def _extent(document: Mapping, grids_ok: bool, origin, voxel_size, shape) -> np.ndarray:
    pts = []
    cell = document.get("cell") or {}
    floor = _poly_list(cell.get("floor") or [])
    if floor:
        pts.extend(floor)
    for obj in cell.get("objects") or []:
        c = object_corners(obj) if isinstance(obj, Mapping) else None
        if c is not None:
            pts.extend(c[:, :2].tolist())
    for r in document.get("robots") or []:
        b = (r.get("reach") or {}).get("bounds")
        if b:
            pts.extend([b[0][:2], b[1][:2]])
    for m in document.get("measures") or []:
        for key in ("protective_field", "warning_field"):
            poly = _poly_list((m.get("parameters") or {}).get(key) or [])
            if poly:
                pts.extend(poly)
    if not pts and grids_ok:
        o = np.asarray(origin, float)
        pts = [o[:2], o[:2] + voxel_size * np.asarray(shape[:2])]
    if not pts:
        pts = [(-1.0, -1.0), (1.0, 1.0)]
    a = np.asarray(pts, dtype=float)
    return np.array([a.min(axis=0), a.max(axis=0)])


def _scale_bar_length(width: float) -> float:
    for v in (0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0, 10.0, 20.0, 50.0):
        if v >= width / 6:
            return v
    return 100.0


def floor_plan_svg(
    document: Mapping,
    grids: Mapping[str, np.ndarray] | None,
    origin: Sequence[float] | None,
    voxel_size: float | None,
    residual_levels: Mapping[str, str | None],
) -> PlanSvg:
    """The floor plan of ``document``.

    grids : {name: (nx, ny, nz) bool} or None -- ``<robot>_reach`` and ``<zone id>`` grids.
    origin : (3,) metres, cell frame; voxel_size : metres (both required when grids given).
    residual_levels : {zone id: level after measures (or before, if no after)} for colours.
    """
    notes: list[str] = []
    grids = grids or {}
    shape = next(iter(grids.values())).shape if grids else None
    o = np.asarray(origin, dtype=float) if origin is not None else None
    lo, hi = _extent(document, bool(grids), o, voxel_size, shape)
    span = hi - lo
    size = float(max(span.max(), 0.5))
    m = 0.06 * size
    x0, y0 = lo[0] - m, lo[1] - m
    w, h = span[0] + 2 * m, span[1] + 2 * m + 0.06 * size  # room for the scale bar
    u = size / 100.0  # one plan "unit" for text and marks
    cell = document.get("cell") or {}
    out: list[str] = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{_f(x0)} {_f(-(hi[1] + m))} '
        f'{_f(w)} {_f(h)}" role="img" aria-label="floor plan" '
        f'font-family="Arial, Helvetica, sans-serif" font-size="{_f(2.2 * u)}">'
    ]
    out.append(
        '<defs><pattern id="hatch" patternUnits="userSpaceOnUse" '
        f'width="{_f(2 * u)}" height="{_f(2 * u)}" patternTransform="rotate(45)">'
        f'<line x1="0" y1="0" x2="0" y2="{_f(2 * u)}" stroke="#1f5f99" stroke-width="{_f(0.35 * u)}"/>'
        "</pattern></defs>"
    )
    floor = _poly_list(cell.get("floor") or [])
    if floor:
        paint = 'fill="#f1f3f5" stroke="#8a949e" stroke-width="1.2"'
        out.append(_polygon(floor, paint, "cell floor", "floor"))
    else:
        notes.append("The document gives no cell floor polygon.")
    # access areas
    for area in cell.get("areas") or []:
        poly = _poly_list(area.get("polygon") or []) if isinstance(area, Mapping) else None
        if not poly:
            continue
        label = escape.text(area.get("id", "area"))
        act = escape.text(area.get("activity", ""))
        paint = (
            'fill="url(#hatch)" fill-opacity="0.35" stroke="#1f5f99" stroke-dasharray="6 3" '
            'stroke-width="1.2"'
        )
        out.append('<g class="area">' + _polygon(poly, paint, f"access area {label}: {act}"))
        cx = min(p[0] for p in poly) + u
        cy = max(p[1] for p in poly) - 3 * u
        out.append(f'<text x="{_f(cx)}" y="{_f(-cy)}" fill="#1f5f99">{label}</text></g>')
    # reach footprints
    robots = [r for r in document.get("robots") or [] if isinstance(r, Mapping)]
    for r in robots:
        rid = str(r.get("id"))
        key = f"{rid}_reach"
        title = f"reach envelope of {escape.text(rid)}"
        if key in grids and o is not None:
            fill, edge = _footprint_paths(grids[key], o, float(voxel_size))
            out.append(
                f'<g class="reach"><title>{title} (floor projection)</title>'
                f'<path d="{fill}" fill="{REACH_COLOUR}" fill-opacity="0.07"/>'
                f'<path d="{edge}" fill="none" stroke="{REACH_COLOUR}" stroke-width="1.2" '
                f'stroke-dasharray="5 3" vector-effect="non-scaling-stroke"/></g>'
            )
        else:
            d = _bounds_rect((r.get("reach") or {}).get("bounds"))
            if d:
                notes.append(f"Reach of {rid} drawn as its bounds rectangle (no grid given).")
                out.append(
                    f'<path class="reach" d="{d}" fill="none" stroke="{REACH_COLOUR}" stroke-width="1.2" '
                    f'stroke-dasharray="5 3" vector-effect="non-scaling-stroke"><title>{title} '
                    f"(bounds)</title></path>"
                )
    # hazard zones
    zones = [z for z in document.get("hazard_zones") or [] if isinstance(z, Mapping)]
    for i, z in enumerate(zones):
        zid = str(z.get("id"))
        colour = level_colour(residual_levels.get(zid))
        title = (
            f"{escape.text(zid)}: {escape.text(z.get('type'))}, residual "
            f"{escape.text(residual_levels.get(zid) or '?')}"
        )
        if zid in grids and o is not None:
            fill, edge = _footprint_paths(grids[zid], o, float(voxel_size))
        else:
            fill = edge = _bounds_rect(z.get("bounds")) or ""
            if fill:
                notes.append(f"Hazard zone {zid} drawn as its bounds rectangle (no grid given).")
        if not fill:
            continue
        out.append(
            f'<g class="zone" id="{zone_anchor(i)}"><title>{title}</title>'
            f'<path d="{fill}" fill="{colour}" fill-opacity="0.42"/>'
            f'<path class="outline" d="{edge}" fill="none" stroke="{colour}" stroke-width="1.4" '
            f'vector-effect="non-scaling-stroke"/></g>'
        )
    # objects
    for obj in cell.get("objects") or []:
        if not isinstance(obj, Mapping):
            continue
        corners = object_corners(obj)
        oid = escape.text(obj.get("id", "object"))
        if corners is None:
            notes.append(f"Object {obj.get('id')} has no box or bounds in the document; not drawn.")
            continue
        fill, stroke = OBJECT_STYLE.get(str(obj.get("kind")), _DEFAULT_STYLE)
        poly = floor_outline(corners)
        paint = f'fill="{fill}" fill-opacity="0.85" stroke="{stroke}" stroke-width="1"'
        kind = escape.text(obj.get("kind", ""))
        title = f"{oid} ({kind}), top at {_f(corners[:, 2].max())} m"
        out.append('<g class="object">' + _polygon(poly, paint, title))
        c = poly.mean(axis=0)
        if str(obj.get("kind")) not in ("fence", "wall"):
            out.append(
                f'<text x="{_f(c[0])}" y="{_f(-c[1])}" text-anchor="middle" fill="#222">{oid}</text>'
            )
        out.append("</g>")
    # scanner fields
    for meas in document.get("measures") or []:
        params = meas.get("parameters") if isinstance(meas, Mapping) else None
        if not isinstance(params, Mapping):
            continue
        for key, colour, dash in (
            ("warning_field", "#ef8f00", "2 3"),
            ("protective_field", "#d81b60", "8 3"),
        ):
            poly = _poly_list(params.get(key) or [])
            if poly:
                paint = (
                    f'fill="{colour}" fill-opacity="0.06" stroke="{colour}" stroke-width="1.6" '
                    f'stroke-dasharray="{dash}"'
                )
                title = f"{escape.text(meas.get('id'))}: {key.replace('_', ' ')}"
                out.append(_polygon(poly, paint, title, key.replace("_", "-")))
    # devices
    for dev in cell.get("devices") or []:
        if not isinstance(dev, Mapping):
            continue
        label = f"{escape.text(dev.get('id'))} ({escape.text(dev.get('kind', 'device'))})"
        field = dev.get("field")
        if field and len(field) >= 3:  # the installed device's own field, as in the layout
            paint = 'fill="#ffd54f" fill-opacity="0.18" stroke="#b08800" stroke-width="2"'
            title = f"{label}: installed field (layout)"
            out.append(_polygon(field, paint, title, "device-field"))
        line = dev.get("line")
        if line and len(line) == 2:
            (ax, ay), (bx_, by_) = line
            out.append(
                f'<line class="device-line" x1="{_f(ax)}" y1="{_f(-ay)}" x2="{_f(bx_)}" '
                f'y2="{_f(-by_)}" stroke="#b08800" stroke-width="3" '
                f'vector-effect="non-scaling-stroke"><title>{label}</title></line>'
            )
        xyz = dev.get("xyz") or (dev.get("pose") or {}).get("xyz")
        if xyz is None:
            continue
        x, y = float(xyz[0]), float(xyz[1])
        out.append(
            f'<g class="device"><rect x="{_f(x - u)}" y="{_f(-y - u)}" width="{_f(2 * u)}" '
            f'height="{_f(2 * u)}" fill="#ffd54f" stroke="#6d4c00" stroke-width="1" '
            f'vector-effect="non-scaling-stroke"><title>{escape.text(dev.get("id"))} '
            f"({escape.text(dev.get('kind', 'device'))})</title></rect></g>"
        )
    # robot bases
    for r in robots:
        xyz = (r.get("base") or {}).get("xyz")
        if xyz is None:
            continue
        x, y = float(xyz[0]), float(xyz[1])
        rid = escape.text(r.get("id"))
        out.append(
            f'<g class="robot"><circle cx="{_f(x)}" cy="{_f(-y)}" r="{_f(2.2 * u)}" fill="#17324d" '
            f'stroke="#fff" stroke-width="1" vector-effect="non-scaling-stroke"><title>robot {rid} '
            f"base</title></circle>"
            f'<text x="{_f(x + 3 * u)}" y="{_f(-y + 3.5 * u)}" fill="#17324d" font-weight="bold">'
            f"{rid}</text></g>"
        )
    # scale bar and axes
    bar = _scale_bar_length(span[0] + 2 * m)
    bx, by = x0 + m * 0.5, -(y0 - 0.02 * size)
    out.append(
        f'<g class="scale"><rect x="{_f(bx)}" y="{_f(by)}" width="{_f(bar)}" height="{_f(0.8 * u)}" '
        f'fill="#222"/><text x="{_f(bx + bar + u)}" y="{_f(by + 0.9 * u)}" fill="#222">'
        f"{_f(bar)} m</text>"
        f'<path d="M{_f(bx + bar + 14 * u)} {_f(by + 0.4 * u)}h{_f(6 * u)}M{_f(bx + bar + 14 * u)} '
        f'{_f(by + 0.4 * u)}v{_f(-6 * u)}" stroke="#222" stroke-width="1.2" '
        f'vector-effect="non-scaling-stroke" fill="none"/>'
        f'<text x="{_f(bx + bar + 21 * u)}" y="{_f(by + 1.2 * u)}" fill="#222">x</text>'
        f'<text x="{_f(bx + bar + 13 * u)}" y="{_f(by - 6.6 * u)}" fill="#222">y</text></g>'
    )
    out.append("</svg>")
    if grids:
        notes.append(
            "Reach envelopes and hazard zones are floor projections of their voxel grids: a "
            "column is drawn where any voxel at any height is occupied."
        )
    return PlanSvg("".join(out), tuple(notes))
