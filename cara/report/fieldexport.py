"""The scanner protective fields of the assessment, exported for the vendor's configuration
tool: each field polygon in the frame of the scanner that guards it (x along the scanner's
0° direction, y 90° to the left, origin at the scanner; millimetres), as JSON and CSV.

The field is the measure's ``parameters.protective_field_scanner`` (already in the scanner's
frame, parts with holes, from :mod:`cara.hazards.field`) where the assessment gives it, else
its ``parameters.protective_field`` (cell frame, metres) transformed here. It is grown by 1 mm
(holes shrink by 1 mm) before the corners are rounded to whole millimetres, so the exported
field is never smaller than the computed one. Only the scanner's yaw is used (a scan plane is horizontal); a
scanner mounted with roll or pitch is reported. Without an installed laser scanner with a
pose, the field is exported in the cell frame, and the record says so.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping

import numpy as np
import shapely

__all__ = ["scanner_fields", "field_csv", "field_files"]


def _robot_of(document: Mapping, measure: Mapping) -> str | None:
    zones = {z["id"]: z for z in document.get("hazard_zones") or []}
    z = zones.get(measure.get("hazard_zone"))
    return z.get("robot") if z else None


def _scanners(document: Mapping, robot: str | None) -> list[Mapping]:
    out = []
    for d in (document.get("cell") or {}).get("devices") or []:
        if not isinstance(d, Mapping) or d.get("kind") != "laser_scanner" or d.get("xyz") is None:
            continue
        robots = d.get("robots") or []
        if robots and robot not in robots:
            continue
        out.append(d)
    return out


def _grown_mm(exterior_m, holes_m=()) -> list[dict]:
    """A polygon (metres, with holes) grown by 1 mm (holes shrink by 1 mm), corners rounded to
    whole millimetres: [{exterior: [[x, y], ...], holes: [[[x, y], ...], ...]}, ...]."""
    poly = shapely.Polygon(
        np.asarray(exterior_m, dtype=float) * 1000.0,
        [np.asarray(h, dtype=float) * 1000.0 for h in holes_m],
    )
    grown = poly.buffer(1.0, join_style="mitre", mitre_limit=10.0)
    parts = list(getattr(grown, "geoms", [grown]))

    def ring(r):
        return np.round(np.asarray(r.coords)[:-1]).astype(int).tolist()

    return [
        {"exterior": ring(g.exterior), "holes": [ring(h) for h in g.interiors]}
        for g in sorted(parts, key=lambda g: -g.area)
    ]


def _record(base: dict, polygons_mm: list[dict], **extra) -> dict:
    return base | extra | {"polygons_mm": polygons_mm, "points_mm": polygons_mm[0]["exterior"]}


def _from_assessment(base: dict, params: Mapping, scanners: list[Mapping]) -> dict | None:
    """The field the assessment already gives in the scanner's frame
    (``parameters.protective_field_scanner``: ``{device, polygons: [{exterior, holes}]}``, m)."""
    pfs = params.get("protective_field_scanner")
    if not isinstance(pfs, Mapping) or not pfs.get("polygons"):
        return None
    polys = []
    for part in pfs["polygons"]:
        polys.extend(_grown_mm(part["exterior"], part.get("holes") or ()))
    dev = next((d for d in scanners if d.get("id") == pfs.get("device")), {})
    rpy = [float(v) for v in (dev.get("rpy") or [0.0, 0.0, 0.0])]
    return _record(
        base,
        sorted(polys, key=lambda p: -shapely.Polygon(p["exterior"]).area),
        scanner=pfs.get("device"),
        frame=f"scanner {pfs.get('device')}: origin at the scanner, x at its 0° direction, "
        "y 90° to the left (the scanner's mounting pose), millimetres",
        scanner_pose={"xyz": [float(v) for v in dev.get("xyz", [])], "yaw_deg": rpy[2]}
        if dev
        else None,
        notes=[],
        source="measures[].parameters.protective_field_scanner (scanner frame, metres)",
    )


def scanner_fields(document: Mapping) -> list[dict]:
    """One record per (field, scanner): ``measure``, ``hazard_zone``, ``scanner`` (id or None),
    ``frame``, ``scanner_pose`` (xyz m, yaw °), ``points_mm`` [[x, y], ...], ``notes``."""
    out = []
    for m in document.get("measures") or []:
        field = ((m.get("parameters") or {}) if isinstance(m, Mapping) else {}).get(
            "protective_field"
        )
        if not field or len(field) < 3:
            continue
        poly = np.asarray(field, dtype=float)
        robot = _robot_of(document, m)
        scanners = _scanners(document, robot)
        base = {
            "measure": m["id"],
            "hazard_zone": m.get("hazard_zone"),
            "robot": robot,
            "field_depth_m": (m.get("parameters") or {}).get("field_depth_m"),
            "source": "measures[].parameters.protective_field (cell frame, metres)",
        }
        given = _from_assessment(base, m.get("parameters") or {}, scanners)
        if given is not None:
            out.append(given)
            continue
        if not scanners:
            out.append(
                _record(
                    base,
                    _grown_mm(poly),
                    scanner=None,
                    frame="cell",
                    scanner_pose=None,
                    notes=[
                        "no installed laser scanner with a pose for this robot: points in the "
                        "cell frame; transform them into the scanner's frame before entering them"
                    ],
                )
            )
            continue
        for d in scanners:
            xyz = [float(v) for v in d["xyz"]]
            rpy = [float(v) for v in (d.get("rpy") or [0.0, 0.0, 0.0])]
            yaw = math.radians(rpy[2])
            c, s = math.cos(yaw), math.sin(yaw)
            local = (poly - np.asarray(xyz[:2])) @ np.array([[c, -s], [s, c]])
            notes = []
            if abs(rpy[0]) > 1e-6 or abs(rpy[1]) > 1e-6:
                notes.append(
                    f"scanner mounted with roll {rpy[0]:g}° / pitch {rpy[1]:g}°: only its yaw "
                    "is used (a horizontal scan plane is assumed)"
                )
            if len(scanners) > 1:
                notes.append(
                    f"{len(scanners)} scanners guard this robot: each must cover its part of "
                    "the field; the whole field is given in each one's frame"
                )
            out.append(
                _record(
                    base,
                    _grown_mm(local),
                    scanner=d.get("id"),
                    frame=f"scanner {d.get('id')}: origin at the scanner, x at its 0° "
                    "direction (the pose's yaw), y 90° to the left, millimetres",
                    scanner_pose={"xyz": xyz, "yaw_deg": rpy[2]},
                    notes=notes,
                )
            )
    return out


def field_csv(record: Mapping) -> str:
    """CSV text: ``polygon,ring,point,x_mm,y_mm`` rows in the record's frame (``ring`` is
    ``exterior`` or ``hole<n>``; polygons largest first)."""
    rows = ["polygon,ring,point,x_mm,y_mm"]
    for k, poly in enumerate(record["polygons_mm"]):
        rings = [("exterior", poly["exterior"])]
        rings += [(f"hole{j + 1}", h) for j, h in enumerate(poly["holes"])]
        for name, pts in rings:
            rows += [f"{k + 1},{name},{i + 1},{x},{y}" for i, (x, y) in enumerate(pts)]
    return "\n".join(rows) + "\n"


def field_files(document: Mapping) -> dict[str, bytes]:
    """{file name: bytes}: ``scanner_fields.json`` (every record) and one CSV per record
    (``scanner_field_<measure>[_<scanner>].csv``); empty when there is no field."""
    records = scanner_fields(document)
    if not records:
        return {}
    files = {
        "scanner_fields.json": json.dumps(
            {
                "schema": "cara.scanner_fields/1",
                "layout": (document.get("layout") or {}).get("name"),
                "units": "mm",
                "note": "each field enlarged by 1 mm before rounding to whole millimetres",
                "fields": records,
            },
            indent=1,
            ensure_ascii=False,
        ).encode("utf-8")
    }
    for r in records:
        name = f"scanner_field_{r['measure']}" + (f"_{r['scanner']}" if r["scanner"] else "")
        files[f"{name}.csv"] = field_csv(r).encode("utf-8")
    return files
