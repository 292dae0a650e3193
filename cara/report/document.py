"""Reading and checking an assessment document (``assessment.json``, ``cara.assessment/1``).

The report and ``cara diff`` are strict about the fields they cannot render without and
tolerant of every optional one. A missing or mistyped required field raises
:class:`AssessmentError` naming the file, the key path, what was found and what was expected.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cara.errors import CaraError

__all__ = [
    "SCHEMA",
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
    """Read ``zones.npz``: ({name: (nx, ny, nz) bool}, origin (3,) metres, voxel_size metres)."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise AssessmentError(
            "cannot read grids",
            file=path,
            found=str(exc),
            expected="an NPZ file written by cara assess",
        ) from None
    for key in ("origin", "voxel_size"):
        if key not in arrays:
            raise AssessmentError(
                "missing array",
                file=path,
                key_path=key,
                found="nothing",
                expected="origin (3,) and voxel_size arrays",
            )
    origin = np.asarray(arrays.pop("origin"), dtype=float).reshape(-1)
    voxel_size = float(np.asarray(arrays.pop("voxel_size")).reshape(-1)[0])
    grids = {k: v.astype(bool) for k, v in arrays.items() if v.ndim == 3}
    return grids, origin, voxel_size
