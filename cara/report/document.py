"""The assessment document (``assessment.json``, ``cara.assessment/1``): building, reading
and checking it.

:func:`build_document` assembles it from the results of the assessment steps (it computes
nothing: every number comes from the step that computed it). The report and ``cara diff``
are strict about the fields they cannot render without and tolerant of every optional one. A
missing or mistyped required field raises :class:`AssessmentError` naming the file, the key
path, what was found and what was expected.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cara.errors import CaraError
from cara.geometry.grid import read_grids_file

__all__ = [
    "SCHEMA",
    "build_document",
    "jsonable",
    "AssessmentError",
    "check_document",
    "load_assessment",
    "load_grids",
    "resolve_assessment_path",
]

SCHEMA = "cara.assessment/1"


class AssessmentError(CaraError):
    """An assessment document (assessment.json) or its grids (zones.npz) is invalid."""


def _short(value: object) -> str:
    s = json.dumps(value, ensure_ascii=False, default=str) if value is not None else "nothing"
    return s if len(s) <= 80 else s[:77] + "..."


def _require(obj: Mapping, key: str, kind: type | tuple[type, ...], path: str, file, what: str):
    if key not in obj:
        raise AssessmentError(
            "missing required field",
            file=file,
            key_path=f"{path}{key}".lstrip("."),
            found="nothing",
            expected=what,
        )
    value = obj[key]
    if not isinstance(value, kind) or isinstance(value, bool) and bool not in _tuple(kind):
        raise AssessmentError(
            "wrong type",
            file=file,
            key_path=f"{path}{key}".lstrip("."),
            found=_short(value),
            expected=what,
        )
    return value


def _check_type(value, kind, key_path: str, file, what: str):
    """``value`` if it is a ``kind``; else AssessmentError("wrong type") naming ``key_path``."""
    if not isinstance(value, kind):
        raise AssessmentError(
            "wrong type", file=file, key_path=key_path, found=_short(value), expected=what
        )
    return value


def _tuple(kind) -> tuple:
    return kind if isinstance(kind, tuple) else (kind,)


def check_document(document: object, file: str | Path | None = None) -> None:
    """Check the fields the report needs; raise :class:`AssessmentError` on the first problem.

    Required: ``schema`` == ``"cara.assessment/1"``; ``layout.name``, ``layout.sha256``;
    ``robots[].id``; ``hazard_zones[].{id, robot, type}``; ``risks[].{hazard_zone, before}``;
    ``measures[].{id, kind}``. Everything else is optional.
    """
    if not isinstance(document, Mapping):
        raise AssessmentError(
            "not an assessment document",
            file=file,
            found=type(document).__name__,
            expected="a JSON object with schema 'cara.assessment/1'",
        )
    schema = _require(document, "schema", str, "", file, f"the string {SCHEMA!r}")
    if schema != SCHEMA:
        raise AssessmentError(
            "unsupported schema",
            file=file,
            key_path="schema",
            found=_short(schema),
            expected=repr(SCHEMA),
        )
    layout = _require(document, "layout", Mapping, "", file, "an object {name, sha256}")
    _require(layout, "name", str, "layout.", file, "the layout's name (string)")
    _require(layout, "sha256", str, "layout.", file, "the hex SHA-256 of the layout file")
    robots = _require(document, "robots", list, "", file, "a list of robots")
    for i, r in enumerate(robots):
        p = f"robots[{i}]"
        _check_type(r, Mapping, p, file, "an object with 'id'")
        _require(r, "id", str, p + ".", file, "the robot id (string)")
    zones = _require(document, "hazard_zones", list, "", file, "a list of hazard zones")
    zone_ids: set[str] = set()
    for i, z in enumerate(zones):
        p = f"hazard_zones[{i}]"
        _check_type(z, Mapping, p, file, "an object with 'id', 'robot', 'type'")
        zone_ids.add(_require(z, "id", str, p + ".", file, "the zone id (string)"))
        _require(z, "robot", str, p + ".", file, "the id of a robot")
        _require(z, "type", str, p + ".", file, "an ISO 12100 hazard type, e.g. 'impact'")
    risks = _require(document, "risks", list, "", file, "a list of risk estimates")
    for i, rk in enumerate(risks):
        p = f"risks[{i}]"
        _check_type(rk, Mapping, p, file, "an object with 'hazard_zone' and 'before'")
        hz = _require(rk, "hazard_zone", str, p + ".", file, "the id of a hazard zone")
        if hz not in zone_ids:
            raise AssessmentError(
                "unknown hazard zone",
                file=file,
                key_path=p + ".hazard_zone",
                found=_short(hz),
                expected="one of " + (", ".join(sorted(zone_ids)) or "(no zones)"),
            )
        _require(rk, "before", Mapping, p + ".", file, "the risk parameters before measures")
        if "after" in rk and rk["after"] is not None and not isinstance(rk["after"], Mapping):
            raise AssessmentError(
                "wrong type",
                file=file,
                key_path=p + ".after",
                found=_short(rk["after"]),
                expected="an object or null",
            )
    measures = _require(document, "measures", list, "", file, "a list of measures")
    for i, m in enumerate(measures):
        p = f"measures[{i}]"
        _check_type(m, Mapping, p, file, "an object with 'id' and 'kind'")
        _require(m, "id", str, p + ".", file, "the measure id (string)")
        _require(m, "kind", str, p + ".", file, "the kind of measure, e.g. 'ssm'")
        q = m.get("quantities", [])
        _check_type(q, list, p + ".quantities", file, "a list of computed-quantity records")


def resolve_assessment_path(path: str | Path) -> Path:
    """``path`` itself if a file, else ``path/assessment.json`` for a report folder."""
    path = Path(path)
    if path.is_dir():
        path = path / "assessment.json"
    if not path.is_file():
        raise AssessmentError(
            "no such assessment",
            file=path,
            found="no file",
            expected="an assessment.json file or a report folder that holds one",
        )
    return path


def load_assessment(path: str | Path) -> dict:
    """Read and check an assessment document from a file or a report folder."""
    path = resolve_assessment_path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise AssessmentError(
            "not UTF-8 text", file=path, found=str(exc), expected="a JSON file"
        ) from None
    except json.JSONDecodeError as exc:
        raise AssessmentError(
            "invalid JSON",
            file=path,
            line=exc.lineno,
            found=exc.msg,
            expected="a JSON object",
        ) from None
    check_document(document, file=path)
    return document


def load_grids(path: str | Path) -> tuple[dict[str, np.ndarray], np.ndarray, float]:
    """Read ``zones.npz``: ({name: (nx, ny, nz) bool}, origin (3,) metres, voxel_size metres);
    :func:`cara.geometry.grid.read_grids_file` raising :class:`AssessmentError`."""
    return read_grids_file(Path(path), AssessmentError)


# --------------------------------------------------------------------------- building


def jsonable(obj):
    """Plain JSON types (tuples → lists, numpy scalars → Python, non-finite → None)."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _pose_dict(pose) -> dict:
    if pose is None:
        return {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    return {"xyz": [float(v) for v in pose.xyz], "rpy": [float(v) for v in (pose.rpy or (0, 0, 0))]}


def _object_dict(o) -> dict:
    out = {"id": o.id, "kind": o.kind}
    if o.box is not None:
        out["box"] = {
            "size": list(o.box.size),
            "xyz": list(o.box.xyz),
            "rpy": list(o.box.rpy or (0, 0, 0)),
        }
    else:
        from cara.layout.schema import rpy_matrix
        from cara.robots.mesh_files import read_mesh

        m = read_mesh(o.mesh.file, float(o.mesh.scale or 1.0))
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(o.mesh.rpy or (0, 0, 0))
        T[:3, 3] = o.mesh.xyz
        m.apply_transform(T)
        out["bounds"] = [[float(v) for v in m.bounds[0]], [float(v) for v in m.bounds[1]]]
        out["mesh"] = Path(o.mesh.file).name
    return out


def _device_dict(d) -> dict:
    out = {"id": d.id, "kind": d.kind, "installed": True}
    if d.pose is not None:
        out["xyz"] = [float(v) for v in d.pose.xyz]
        out["rpy"] = [float(v) for v in (d.pose.rpy or (0, 0, 0))]
    if d.robots:
        out["robots"] = list(d.robots)
    for k in ("response_time", "detection_capability", "approach", "height", "performance_level"):
        v = getattr(d, k, None)
        if v is not None:
            out[k] = v
    if d.field:
        out["field"] = [list(map(float, p)) for p in d.field]
    return out


def _robot_dict(spec_r, robot, reach, note) -> dict:
    ds = {}
    if robot.datasheet is not None:
        for name, fig in robot.datasheet.figures().items():
            ds[name] = fig.to_dict()
    ds["effective_mass"] = note.effective_mass
    model = {
        "id": spec_r.model or (Path(spec_r.urdf or spec_r.mjcf).name),
        "name": getattr(robot.source, "title", None) or robot.name,
        "source": "builtin" if spec_r.model else ("urdf" if spec_r.urdf else "mjcf"),
        "datasheet": ds,
        "defaults_used": list(note.defaults_used),
    }
    tool = None
    if spec_r.tool is not None:
        tool = spec_r.tool.model_dump(mode="json", exclude_none=True)
    return {
        "id": spec_r.id,
        "model": model,
        "base": _pose_dict(spec_r.base),
        "tool": tool,
        "payload_kg": float(robot.payload),
        "tcp_speed": note.tcp_speed,
        "stopping": {"time": note.stopping[0], "distance": note.stopping[1]},
        "joint_limits": {
            n: [math.degrees(a), math.degrees(b)]
            for n, a, b in zip(robot.joint_names, robot.lower, robot.upper, strict=True)
        },
        "reach": {
            "volume_m3": round(reach.grid.volume_m3, 6),
            "bounds": reach.grid.bounds(),
            "voxel_size_m": reach.grid.spec.voxel_size,
            "dilation_m": reach.dilation_m,
            "method": reach.method,
        },
        "approximations": list(getattr(robot, "approximations", ())),
        "warnings": list(getattr(robot, "warnings", ())),
    }


def _warnings(loaded, rd, robots, reach_clipped, notes) -> list[str]:
    warnings = [str(w) for w in loaded.warnings] + [str(w) for w in rd.get("warnings", [])]
    for r in robots.values():
        warnings.extend(f"robot {r.name}: {w}" for w in getattr(r, "warnings", ()))
    for rid, clipped in reach_clipped.items():
        if clipped:
            warnings.append(f"robot {rid}: its reach extends beyond the assessment grid")
    warnings.extend(n.tcp_speed_note for n in notes.values() if n.tcp_speed_note)
    for m in rd.get("measures", []):
        chk = (m.get("parameters") or {}).get("installed_field_check")
        if chk and not chk.get("sufficient", True):
            warnings.append(f"measure {m['id']}: {chk['text']}")
    return warnings


def _assumptions(access, reaches, robots, notes, rd) -> list[dict]:
    texts = list(access.assumptions)
    texts.append(
        "The voxel grid starts at the floor (z = 0): the floor is solid, so neither the robot "
        "nor a person can be below it; reach below the floor is not represented."
    )
    for rid, rv in reaches.items():
        texts.append(
            f"Reach of {rid}: {rv.method}; proven dilation bound {rv.dilation_m * 1000:.1f} mm "
            "(over-approximates: every reachable point is inside, see docs/reach.md)."
        )
    for rid, robot in robots.items():
        texts.extend(f"Robot {rid}: {a}" for a in getattr(robot, "approximations", ()))
        ds = getattr(robot, "datasheet", None)
        texts.extend(f"Robot {rid} model: {n}" for n in (getattr(ds, "notes", ()) or ()))
    for rid, note in notes.items():
        texts.append(f"Effective mass of {rid} for PFL: {note.effective_mass['source']}.")
    out = [
        {"text": a, "source": "cara model", "unverified": "[unverified]" in a or "[M]" in a}
        for a in texts
    ]
    for rid, note in notes.items():
        if note.tcp_speed_note:
            out.append(
                {
                    "name": "tcp_speed",
                    "title": f"TCP speed of {rid}",
                    "value": note.tcp_speed,
                    "unit": "m/s",
                    "text": note.tcp_speed_note,
                    "source": "robot model (not in the layout)",
                    "unverified": True,
                }
            )
    out.extend(rd.get("assumptions", []))
    if getattr(access, "undeclared", None) is not None:
        from cara.rules.facts import WORST_EXPOSURE

        per_hour, duration = WORST_EXPOSURE
        out.append(
            {
                "name": "undeclared_floor",
                "title": "accessible floor outside the declared areas",
                "text": f"Exposure of the undeclared accessible floor (area '{access.undeclared}'): unknown, "
                f"so continuous presence is assumed ({per_hour:g} entries/h × {duration:g} s, 1 "
                "person; cara default: the worst case of the exposure element of ISO 12100:2010 "
                "5.5.2, F2 in the ISO 13849-1 risk graph). Declare the areas people use, with their exposure, or declare floor not "
                "accessible with the measure that ensures it, to replace this assumption.",
                "source": "cara default (cara.rules.facts.WORST_EXPOSURE), conservative",
                "unverified": False,
            }
        )
    return out


def _undeclared_area_dict(access) -> list[dict]:
    """The undeclared accessible floor as one more ``cell.areas`` entry (``declared: false``;
    no polygon, it has holes: its floor is ``cell.accessible_floor`` less the declared areas)."""
    from cara.rules.facts import undeclared_area

    area = undeclared_area(access)
    if area is None:
        return []
    return [
        {
            "id": area.id,
            "polygon": [],
            "activity": area.activity,
            "persons": area.persons,
            "exposure": None,
            "declared": False,
        }
    ]


def _floor_dict(access) -> dict:
    """``cell.accessible_floor`` (the floor people can walk onto), ``cell.enclosed_floor``
    (closed off by fences), ``cell.not_accessible`` (declared), ``cell.undeclared_area``: each
    floor a list of ``{exterior: [[x, y], ...], holes: [[[x, y], ...], ...]}`` (m, cell frame)."""
    from cara.hazards.field import polygons_dict

    fl = getattr(access, "floor", None)
    if fl is None:
        return {}
    return {
        "accessible_floor": polygons_dict(fl.standing),
        "enclosed_floor": polygons_dict(fl.enclosed),
        "not_accessible": polygons_dict(fl.closed),
        "undeclared_area": access.undeclared,
    }


def _population_source(lay) -> str:
    ha = lay.human_access
    pop = getattr(ha, "population", None) if ha is not None else None
    src = getattr(pop, "source", None)
    if src:
        return str(src)
    return (
        "cara default: P5 female to P95 male statures, British adults 19-65 (Pheasant, via "
        "CityU online anthropometry), +25 mm shoes"
    )


def _cell_dict(lay, access) -> dict:
    ha = lay.human_access
    return {
        "floor": [list(map(float, p)) for p in lay.cell.floor],
        "objects": [_object_dict(o) for o in lay.objects],
        "areas": [
            {
                "id": a.id,
                "polygon": [list(map(float, p)) for p in a.polygon],
                "activity": a.activity,
                "persons": a.persons,
                "exposure": a.exposure.model_dump(mode="json") if a.exposure else None,
            }
            for a in (ha.areas if ha is not None and ha.areas else ())
        ]
        + _undeclared_area_dict(access),
        "devices": [_device_dict(d) for d in lay.safety_devices or ()],
        **_floor_dict(access),
        "tasks": [
            {
                "id": t.id,
                "robot": t.robot,
                "region": t.region.model_dump(mode="json", exclude_none=True),
            }
            for t in lay.tasks
        ],
    }


def build_document(
    loaded,
    resolution: float,
    spec,
    robots: Mapping,
    reaches: Mapping,
    access,
    zones,
    risk,
    notes: Mapping,
    *,
    footprints: Mapping[str, list],
    reach_clipped: Mapping[str, bool],
    version: str,
) -> dict:
    """The JSON-able assessment document (``cara.assessment/1``, fields in
    ``docs/architecture.md``) of one run: ``loaded`` (LoadedLayout), the grid ``spec`` at
    voxel edge ``resolution`` (m), ``robots`` {id: RobotModel}, ``reaches`` {id: ReachVolume},
    ``access`` (AccessVolume), ``zones`` (HazardZone, ...), ``risk`` (RiskResult), ``notes``
    {robot id: :class:`cara.rules.facts.RobotNotes`}, ``footprints`` {zone id: (n, 2) hull},
    ``reach_clipped`` {robot id: whether its reach box leaves the grid}, cara ``version``.
    Without ``safety_functions[].verification`` and ``document`` (:mod:`cara.signoff`)."""
    lay = loaded.layout
    rd = risk.to_dict()
    doc = {
        "schema": SCHEMA,
        "cara_version": version,
        "generated": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        "layout": {"name": lay.name, "sha256": loaded.sha256, "path": str(loaded.path)},
        "assessment": {
            "method": lay.assessment.method,
            "resolution": resolution,
            "iso13855_edition": str(lay.assessment.iso13855_edition),
            "grid": {
                "origin": list(spec.origin),
                "voxel_size": spec.voxel_size,
                "shape": list(spec.shape),
            },
        },
        "cell": _cell_dict(lay, access),
        "robots": [_robot_dict(s, robots[s.id], reaches[s.id], notes[s.id]) for s in lay.robots],
        "hazard_zones": [z.as_dict() | {"footprint": footprints[z.id]} for z in zones],
        "findings": rd.get("findings", []),
        "risks": rd.get("risks", []),
        "measures": rd.get("measures", []),
        "safety_functions": rd.get("safety_functions", []),
        "warnings": _warnings(loaded, rd, robots, reach_clipped, notes),
        "assumptions": _assumptions(access, reaches, robots, notes, rd),
        "standards": rd.get("standards", []),
        "unverified": rd.get("unverified", []),
        "population": access.population.as_dict() | {"source": _population_source(lay)},
    }
    return jsonable(doc)
