"""The scanner protective fields of the assessment, exported for the vendor's configuration
tool: each field polygon in the frame of the scanner that guards it (x along the scanner's
0° direction, y 90° to the left, origin at the scanner; millimetres), as JSON and CSV.

The field is the measure's ``parameters.protective_field`` (cell frame, metres). It is enlarged
by 1 mm before the corners are rounded to whole millimetres, so the exported field is never
smaller than the computed one. Only the scanner's yaw is used (a scan plane is horizontal); a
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


def _mm_outward(poly_m: np.ndarray) -> np.ndarray:
    """(n, 2) metres → (k, 2) whole millimetres, the polygon grown by 1 mm first."""
    p = shapely.Polygon(poly_m * 1000.0).buffer(1.0, join_style="mitre", mitre_limit=10.0)
    if p.geom_type != "Polygon":
        p = p.convex_hull
    return np.round(np.asarray(p.exterior.coords)[:-1]).astype(int)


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
        if not scanners:
            out.append(
                base
                | {
                    "scanner": None,
                    "frame": "cell",
                    "scanner_pose": None,
                    "points_mm": _mm_outward(poly).tolist(),
                    "notes": [
                        "no installed laser scanner with a pose for this robot: points in the "
                        "cell frame; transform them into the scanner's frame before entering them"
                    ],
                }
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
                base
                | {
                    "scanner": d.get("id"),
                    "frame": f"scanner {d.get('id')}: origin at the scanner, x at its 0° "
                    "direction (the pose's yaw), y 90° to the left, millimetres",
                    "scanner_pose": {"xyz": xyz, "yaw_deg": rpy[2]},
                    "points_mm": _mm_outward(local).tolist(),
                    "notes": notes,
                }
            )
    return out


def field_csv(record: Mapping) -> str:
    """CSV text: ``point,x_mm,y_mm`` rows in the record's frame."""
    rows = ["point,x_mm,y_mm"]
    rows += [f"{i + 1},{x},{y}" for i, (x, y) in enumerate(record["points_mm"])]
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
