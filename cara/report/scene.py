"""The 3D view's scene: layers of boxes, line loops and voxel boundary quads, as JSON data.

Every layer is drawn from the document or the grids as given; when the quads of all layers
exceed ``max_quads`` the largest voxel layers are coarsened (block-OR, a superset of the
voxels) until they fit, and the scene's ``notes`` say so.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from cara.report.geometry2d import object_corners
from cara.report.levels import level_colour
from cara.report.plan import OBJECT_STYLE, REACH_COLOUR
from cara.report.voxmesh import QuadMesh, boundary_quads, coarsen, encode_quads

__all__ = ["Scene", "build_scene", "DEFAULT_MAX_QUADS"]

#: Quads in all layers together; 12 bytes each (16 in base64). 300 000 quads ≈ 4.8 MB.
DEFAULT_MAX_QUADS = 300_000


@dataclass(frozen=True)
class Scene:
    """data: JSON-able dict for the viewer; quads: total quads; notes: approximations."""

    data: dict
    quads: int
    notes: tuple[str, ...]


def _rgb(hex_colour: str) -> list[float]:
    h = hex_colour.lstrip("#")
    return [round(int(h[i : i + 2], 16) / 255, 3) for i in (0, 2, 4)]


def _r(a) -> list[float]:
    return [round(float(v), 4) for v in np.asarray(a, dtype=float).reshape(-1)]


def _bounds_corners(bounds) -> list[float] | None:
    try:
        return _r(object_corners({"bounds": bounds}))
    except (TypeError, ValueError):
        return None


def build_scene(
    document: Mapping,
    grids: Mapping[str, np.ndarray] | None,
    origin: Sequence[float] | None,
    voxel_size: float | None,
    residual_levels: Mapping[str, str | None],
    max_quads: int = DEFAULT_MAX_QUADS,
) -> Scene:
    """Viewer layers for ``document`` (see :func:`cara.report.plan.floor_plan_svg` for args)."""
    grids = grids or {}
    notes: list[str] = []
    cell = document.get("cell") or {}
    layers: list[dict] = []
    pts: list[list[float]] = []

    loops = []
    floor = cell.get("floor") or []
    if len(floor) >= 3:
        loops.append(_r([[p[0], p[1], 0.0] for p in floor]))
        pts.extend([[p[0], p[1], 0.0] for p in floor])
    for area in cell.get("areas") or []:
        poly = area.get("polygon") or [] if isinstance(area, Mapping) else []
        if len(poly) >= 3:
            loops.append(_r([[p[0], p[1], 0.003] for p in poly]))
    layers.append(
        {
            "id": "floor",
            "label": "floor and access areas",
            "group": "floor",
            "color": _rgb("#1f5f99"),
            "loops": loops,
        }
    )

    by_kind: dict[str, list] = {}
    for obj in cell.get("objects") or []:
        if not isinstance(obj, Mapping):
            continue
        c = object_corners(obj)
        if c is not None:
            by_kind.setdefault(str(obj.get("kind", "box")), []).append(_r(c))
            pts.extend(c.tolist())
    for kind, boxes in by_kind.items():
        colour = OBJECT_STYLE.get(kind, ("#b0b8c1",))[0]
        layers.append(
            {
                "id": f"objects:{kind}",
                "label": f"{kind} objects",
                "group": "objects",
                "color": _rgb(colour),
                "boxes": boxes,
            }
        )

    bases = []
    for r in document.get("robots") or []:
        xyz = (r.get("base") or {}).get("xyz") if isinstance(r, Mapping) else None
        if xyz is not None:
            x, y, z = (float(v) for v in xyz)
            bases.append(
                _r(
                    object_corners(
                        {
                            "bounds": [
                                [x - 0.075, y - 0.075, max(z - 0.02, 0)],
                                [x + 0.075, y + 0.075, z + 0.09],
                            ]
                        }
                    )
                )
            )
    if bases:
        layers.append(
            {
                "id": "robot_bases",
                "label": "robot bases",
                "group": "robots",
                "color": _rgb("#17324d"),
                "boxes": bases,
            }
        )

    fields = []
    for meas in document.get("measures") or []:
        params = meas.get("parameters") if isinstance(meas, Mapping) else None
        if isinstance(params, Mapping) and len(params.get("protective_field") or []) >= 3:
            zf = float(params.get("mounting_height_m", 0.01) or 0.01)
            fields.append(_r([[p[0], p[1], zf] for p in params["protective_field"]]))
    if fields:
        layers.append(
            {
                "id": "scanner_fields",
                "label": "scanner protective fields",
                "group": "fields",
                "color": _rgb("#d81b60"),
                "loops": fields,
            }
        )

    voxel_layers: list[tuple[dict, np.ndarray]] = []
    for r in document.get("robots") or []:
        rid = str(r.get("id"))
        layer = {
            "id": f"{rid}_reach",
            "label": f"reach of {rid}",
            "group": "reach",
            "color": _rgb(REACH_COLOUR),
            "alpha": 0.2,
        }
        b = (r.get("reach") or {}).get("bounds")
        if b:
            pts.extend(b)
        if f"{rid}_reach" in grids:
            voxel_layers.append((layer, grids[f"{rid}_reach"]))
        elif b and _bounds_corners(b):
            layer["boxes"] = [_bounds_corners(b)]
            notes.append(f"Reach of {rid} shown as its bounds box (no grid given).")
        layers.append(layer)
    for z in document.get("hazard_zones") or []:
        zid = str(z.get("id"))
        layer = {
            "id": zid,
            "label": f"zone {zid}",
            "group": "zones",
            "color": _rgb(level_colour(residual_levels.get(zid))),
            "alpha": 0.5,
        }
        if zid in grids:
            voxel_layers.append((layer, grids[zid]))
        elif z.get("bounds") and _bounds_corners(z["bounds"]):
            layer["boxes"] = [_bounds_corners(z["bounds"])]
            notes.append(f"Hazard zone {zid} shown as its bounds box (no grid given).")
        layers.append(layer)

    meshes: list[QuadMesh] = []
    if voxel_layers:
        step = float(voxel_size)
        meshes = [boundary_quads(g, step) for _, g in voxel_layers]
        while sum(m.count for m in meshes) > max_quads:
            i = int(np.argmax([m.count for m in meshes]))
            f = meshes[i].factor + 1
            meshes[i] = boundary_quads(coarsen(voxel_layers[i][1], f), step * f, f)
        o = _r(origin)
        for (layer, _), mesh in zip(voxel_layers, meshes, strict=True):
            layer.update(origin=o, step=mesh.step, quads=encode_quads(mesh), factor=mesh.factor)
            if mesh.factor > 1:
                notes.append(
                    f"3D view: {layer['label']} drawn on a {mesh.step * 1000:.0f} mm grid "
                    f"(each shown voxel contains an occupied {step * 1000:.0f} mm voxel; a superset)."
                )
        hi_all = np.asarray(origin, float) + step * np.asarray(voxel_layers[0][1].shape)
        if not pts:
            pts = [list(origin), hi_all.tolist()]
    if not pts:
        pts = [[-1, -1, 0], [1, 1, 2]]
    a = np.asarray(pts, dtype=float)
    data = {"bounds": [_r(a.min(axis=0)), _r(a.max(axis=0))], "layers": layers}
    return Scene(data, sum(m.count for m in meshes), tuple(notes))
