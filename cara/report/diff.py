"""What changed between two assessments of a cell (``cara diff OLD NEW``).

Hazard zones are matched across runs by robot and type first, then by how much their bounds
overlap (intersection over union of the bounds boxes) and which body regions they share; the
zone id only breaks ties. So a zone renamed by a re-run, or one that moved a little, is the
same hazard; a zone whose robot or type differs is a new one. A matched zone is ``changed``
when its risk differs, or its volume moved by more than one voxel (``s³``) or a bound by more
than one voxel edge ``s`` (the coarser grid of the two), or its body regions or areas differ;
else ``same``. Measures are matched by id, else by kind. The layout inputs the documents
record (assessment options, cell floor, objects, areas, devices, tasks, and each robot's
model, base, tool, payload, speed, stopping and joint limits) are compared entry by entry, and
so are the ``verification`` sections (:mod:`cara.report.diff_verification`). Nothing is re-assessed: levels and quantities are compared as the documents give them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from cara.report.diff_verification import VerificationChange, verification_changes
from cara.report.document import check_document
from cara.report.levels import level_of, level_rank

__all__ = [
    "ZoneChange",
    "QuantityChange",
    "MeasureChange",
    "AssessmentDiff",
    "diff_assessments",
    "bounds_iou",
    "input_changes",
    "voxel_size_of",
]


@dataclass(frozen=True)
class _Paired:
    """Something of the old run paired with its counterpart in the new one: ``status`` (what
    became of it), ``old_id`` and ``new_id`` (None on the side where it is absent)."""

    status: str
    old_id: str | None
    new_id: str | None

    @property
    def id(self) -> str:
        """The new id, or the old one where it disappeared."""
        return self.new_id if self.new_id is not None else str(self.old_id)


@dataclass(frozen=True)
class ZoneChange(_Paired):
    """One hazard across the two runs.

    status : ``appeared`` | ``disappeared`` | ``changed`` (risk before or after differs, or
        the zone moved or resized by more than one voxel, or its body regions or areas
        differ) | ``same``.
    old_id, new_id : the zone ids (None where absent); robot, type: as in the documents.
    old_before, old_after, new_before, new_after : risk levels (e.g. PLr), None if absent.
    match : how the zones were paired (``id``, ``overlap 0.83``, ``body regions``, or '').
    details : human-readable differences (risk parameters, volume, body regions, areas).
    reshaped : the zone's volume or bounds moved by more than one voxel, or its body regions
        or areas differ: the hazard is not where it was (re-check the layout of the measures,
        e.g. a scanner field drawn for the old zone). ``risk_changed``: its risk differs.
    """

    robot: str
    type: str
    old_before: str | None
    old_after: str | None
    new_before: str | None
    new_after: str | None
    match: str
    details: tuple[str, ...]
    reshaped: bool = False
    risk_changed: bool = False


@dataclass(frozen=True)
class QuantityChange:
    """A computed quantity of a measure whose value (or unit) differs, or that came or went."""

    name: str
    title: str
    old: float | None
    new: float | None
    unit: str

    def describe(self) -> str:
        label = f"{self.name} ({self.title})" if self.title else self.name
        if self.old is None:
            return f"{label}: new, {_n(self.new)} {self.unit}"
        if self.new is None:
            return f"{label}: removed (was {_n(self.old)} {self.unit})"
        try:
            verb = "grew" if float(self.new) > float(self.old) else "shrank"
        except (TypeError, ValueError):
            verb = "changed"
        return f"{label} {verb} from {_n(self.old)} to {_n(self.new)} {self.unit}"


@dataclass(frozen=True)
class MeasureChange(_Paired):
    """status: ``appeared`` | ``disappeared`` | ``changed``; the measure must be revised."""

    kind: str
    quantities: tuple[QuantityChange, ...]
    parameters: tuple[str, ...]


@dataclass(frozen=True)
class AssessmentDiff:
    """The differences between an ``old`` and a ``new`` assessment document."""

    old_layout: Mapping
    new_layout: Mapping
    zones: tuple[ZoneChange, ...]
    measures: tuple[MeasureChange, ...]
    robots_added: tuple[str, ...]
    robots_removed: tuple[str, ...]
    inputs: tuple[str, ...] = ()
    voxel_size: float | None = None
    verification: tuple[VerificationChange, ...] = ()

    @property
    def reshaped(self) -> tuple[ZoneChange, ...]:
        """Changed zones whose geometry, body regions or areas changed."""
        return tuple(z for z in self.zones if z.status == "changed" and z.reshaped)

    @property
    def risk_changed(self) -> tuple[ZoneChange, ...]:
        """Changed zones whose risk (before or after measures) differs."""
        return tuple(z for z in self.zones if z.status == "changed" and z.risk_changed)

    def by_status(self, status: str) -> tuple[ZoneChange, ...]:
        return tuple(z for z in self.zones if z.status == status)

    @property
    def appeared(self) -> tuple[ZoneChange, ...]:
        return self.by_status("appeared")

    @property
    def disappeared(self) -> tuple[ZoneChange, ...]:
        return self.by_status("disappeared")

    @property
    def changed(self) -> tuple[ZoneChange, ...]:
        return self.by_status("changed")

    @property
    def identical(self) -> bool:
        """True when no hazard appeared, disappeared or changed, no measure changed and no
        layout input and no figure of the verification sections differs (``cara diff`` exits
        0 exactly then, else 1)."""
        return not (
            self.appeared
            or self.disappeared
            or self.changed
            or self.measures
            or self.robots_added
            or self.robots_removed
            or self.inputs
            or self.verification
        )

    def to_dict(self) -> dict:
        return asdict(self) | {"identical": self.identical}


#: Used only where a document gives no voxel size: relative volume change above which a zone
#: counts as changed.
RESHAPE_TOL = 0.05


def _n(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _short(v) -> str:
    s = json.dumps(v, ensure_ascii=False, default=str)
    return s if len(s) <= 60 else s[:57] + "..."


def bounds_iou(a, b) -> float:
    """Intersection over union of two bounds boxes ``[[lo], [hi]]``; 0 if either is missing."""
    try:
        a = np.asarray(a, dtype=float).reshape(2, 3)
        b = np.asarray(b, dtype=float).reshape(2, 3)
    except (TypeError, ValueError):
        return 0.0
    inter = np.prod(np.clip(np.minimum(a[1], b[1]) - np.maximum(a[0], b[0]), 0, None))
    va, vb = np.prod(np.clip(a[1] - a[0], 0, None)), np.prod(np.clip(b[1] - b[0], 0, None))
    union = va + vb - inter
    return float(inter / union) if union > 0 else 0.0


def _jaccard(a, b) -> float:
    a, b = set(a or []), set(b or [])
    return len(a & b) / len(a | b) if a | b else 0.0


def _risks(doc: Mapping) -> dict[str, Mapping]:
    return {rk["hazard_zone"]: rk for rk in doc["risks"]}


def _match_zones(old: list, new: list) -> list[tuple[Mapping | None, Mapping | None, str]]:
    candidates = []
    for i, zo in enumerate(old):
        for j, zn in enumerate(new):
            if zo["robot"] != zn["robot"] or zo["type"] != zn["type"]:
                continue
            iou = bounds_iou(zo.get("bounds"), zn.get("bounds"))
            jac = _jaccard(zo.get("body_regions"), zn.get("body_regions"))
            same_id = zo["id"] == zn["id"]
            if iou > 0 or same_id or (jac > 0 and not (zo.get("bounds") and zn.get("bounds"))):
                how = f"overlap {iou:.2f}" if iou > 0 else ("id" if same_id else "body regions")
                candidates.append((iou + 0.25 * jac + (0.01 if same_id else 0.0), i, j, how))
    candidates.sort(key=lambda c: (-c[0], c[1], c[2]))
    used_o, used_n, pairs = set(), set(), []
    for _, i, j, how in candidates:
        if i in used_o or j in used_n:
            continue
        used_o.add(i)
        used_n.add(j)
        pairs.append((old[i], new[j], how))
    pairs += [(zo, None, "") for i, zo in enumerate(old) if i not in used_o]
    pairs += [(None, zn, "") for j, zn in enumerate(new) if j not in used_n]
    return pairs


def _param_changes(old: Mapping | None, new: Mapping | None, prefix: str = "") -> list[str]:
    old, new = old or {}, new or {}
    out = []
    for k in list(dict.fromkeys([*old, *new])):
        if k == "justification":
            continue
        a, b = old.get(k), new.get(k)
        if a != b:
            out.append(f"{prefix}{k} {_short(a)} → {_short(b)}")
    return out


def _zone_change(zo, zn, how, ro, rn, voxel: float | None) -> ZoneChange:
    z = zn or zo
    bo, ao = (ro or {}).get("before"), (ro or {}).get("after")
    bn, an = (rn or {}).get("before"), (rn or {}).get("after")
    details: list[str] = []
    reshaped = risk_changed = False
    if zo is None:
        status = "appeared"
    elif zn is None:
        status = "disappeared"
    else:
        details += _param_changes(bo, bn, "before: ") + _param_changes(ao, an, "after: ")
        risk_changed = bool(details)
        if zo["id"] != zn["id"]:
            details.append(f"id {zo['id']} → {zn['id']}")
        vo, vn = zo.get("volume_m3"), zn.get("volume_m3")
        if vo != vn and vo is not None and vn is not None:
            dv = abs(float(vn) - float(vo))
            tol = voxel**3 if voxel else RESHAPE_TOL * max(abs(float(vo)), 1e-12)
            if dv > tol + 1e-12:
                details.append(
                    f"volume {_n(vo)} → {_n(vn)} m³"
                    + (f" ({dv / voxel**3:.0f} voxels)" if voxel else "")
                )
                reshaped = True
        if zo.get("bounds") is not None and zn.get("bounds") is not None:
            moved = _bounds_shift(zo["bounds"], zn["bounds"])
            if moved is None or moved > (voxel or 0.0) + 1e-9:
                iou = bounds_iou(zo["bounds"], zn["bounds"])
                details.append(
                    f"bounds moved {moved:.3g} m (extent overlap {iou:.2f})"
                    if moved is not None
                    else f"bounds {_short(zo['bounds'])} → {_short(zn['bounds'])}"
                )
                reshaped = True
        ro_, rn_ = set(zo.get("body_regions") or []), set(zn.get("body_regions") or [])
        if ro_ != rn_:
            diff = [f"+{r}" for r in sorted(rn_ - ro_)] + [f"−{r}" for r in sorted(ro_ - rn_)]
            details.append("body regions " + " ".join(diff))
            reshaped = True
        if set(zo.get("areas") or []) != set(zn.get("areas") or []):
            details.append(f"areas {_short(zo.get('areas'))} → {_short(zn.get('areas'))}")
            reshaped = True
        if zo.get("min_gap_m") != zn.get("min_gap_m") and "min_gap_m" in zn:
            details.append(f"min gap {_n(zo.get('min_gap_m'))} → {_n(zn.get('min_gap_m'))} m")
        status = "changed" if risk_changed or reshaped else "same"
    return ZoneChange(
        status=status,
        old_id=zo["id"] if zo else None,
        new_id=zn["id"] if zn else None,
        robot=z["robot"],
        type=z["type"],
        old_before=level_of(bo),
        old_after=level_of(ao),
        new_before=level_of(bn),
        new_after=level_of(an),
        match=how,
        details=tuple(details),
        reshaped=reshaped,
        risk_changed=risk_changed,
    )


def _bounds_shift(a, b) -> float | None:
    """Largest move (m) of any face of two bounds boxes ``[[lo], [hi]]``; None if unreadable."""
    try:
        a = np.asarray(a, dtype=float).reshape(2, 3)
        b = np.asarray(b, dtype=float).reshape(2, 3)
    except (TypeError, ValueError):
        return None
    d = np.abs(a - b)
    return float(d.max()) if np.isfinite(d).all() else None


def voxel_size_of(doc: Mapping) -> float | None:
    """The voxel edge (m) of an assessment document: ``assessment.grid.voxel_size``, else
    ``assessment.resolution``, else the robots' ``reach.voxel_size_m``; None if none is a
    positive number."""
    a = doc.get("assessment") if isinstance(doc.get("assessment"), Mapping) else {}
    grid = a.get("grid") if isinstance(a.get("grid"), Mapping) else {}
    cands = [grid.get("voxel_size"), a.get("resolution")]
    for r in doc.get("robots") or []:
        reach = r.get("reach") if isinstance(r, Mapping) else None
        if isinstance(reach, Mapping):
            cands.append(reach.get("voxel_size_m"))
    for v in cands:
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0:
            return float(v)
    return None


#: The layout inputs the assessment document records, compared by ``cara diff``.
_ROBOT_INPUTS = ("model", "base", "tool", "payload_kg", "tcp_speed", "stopping", "joint_limits")
_ASSESSMENT_INPUTS = ("method", "resolution", "iso13855_edition")
_CELL_INPUTS = ("floor", "objects", "areas", "devices", "tasks")


def _keyed(items) -> dict | None:
    """{id: item} of a list of objects that all have distinct ids, else None."""
    if not isinstance(items, list) or not all(
        isinstance(i, Mapping) and isinstance(i.get("id"), str) for i in items
    ):
        return None
    out = {i["id"]: i for i in items}
    return out if len(out) == len(items) else None


def _value_changes(a, b, path: str, out: list[str]) -> None:
    if a == b:
        return
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        for k in dict.fromkeys([*a, *b]):
            _value_changes(a.get(k), b.get(k), f"{path}.{k}", out)
        return
    ka, kb = _keyed(a), _keyed(b)
    if ka is not None and kb is not None:
        for k in dict.fromkeys([*ka, *kb]):
            if k not in ka:
                out.append(f"{path}[{k}]: added")
            elif k not in kb:
                out.append(f"{path}[{k}]: removed")
            else:
                _value_changes(ka[k], kb[k], f"{path}[{k}]", out)
        return
    out.append(f"{path}: {_short(a)} → {_short(b)}")


def _model_id(r: Mapping):
    m = r.get("model")
    return m.get("id") if isinstance(m, Mapping) else m


def input_changes(old: Mapping, new: Mapping) -> tuple[str, ...]:
    """The layout inputs that differ, each ``key.path: old → new`` (robots and list entries
    by id, e.g. ``robots[ur5].joint_limits.shoulder_pan_joint: [-120, 120] → [-90, 90]``)."""
    out: list[str] = []
    ao = old.get("assessment") if isinstance(old.get("assessment"), Mapping) else {}
    an = new.get("assessment") if isinstance(new.get("assessment"), Mapping) else {}
    for k in _ASSESSMENT_INPUTS:
        _value_changes(ao.get(k), an.get(k), f"assessment.{k}", out)
    co = old.get("cell") if isinstance(old.get("cell"), Mapping) else {}
    cn = new.get("cell") if isinstance(new.get("cell"), Mapping) else {}
    for k in _CELL_INPUTS:
        _value_changes(co.get(k), cn.get(k), f"cell.{k}", out)
    ro = {r["id"]: r for r in old.get("robots") or []}
    rn = {r["id"]: r for r in new.get("robots") or []}
    for rid in ro.keys() & rn.keys():
        for k in _ROBOT_INPUTS:
            a, b = ro[rid].get(k), rn[rid].get(k)
            if k == "model":
                a, b = _model_id(ro[rid]), _model_id(rn[rid])
            _value_changes(a, b, f"robots[{rid}].{k}", out)
    return tuple(out)


def _quantity_key(q: Mapping) -> tuple[str, str]:
    return (str(q.get("name")), str(q.get("title", "")))


def _extent(poly) -> np.ndarray | None:
    """(2,) x, y extent of a polygon in metres, or None."""
    try:
        a = np.asarray(poly, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        return None
    return a.max(axis=0) - a.min(axis=0) if len(a) else None


def _field_change(key: str, a, b) -> str | None:
    ea, eb = _extent(a), _extent(b)
    if ea is None or eb is None:
        return None
    verb = "grew" if np.all(eb >= ea) else "shrank" if np.all(eb <= ea) else "changed"
    return (
        f"{key.replace('_', ' ')} {verb} from {ea[0] * 1000:.0f} × {ea[1] * 1000:.0f} mm "
        f"to {eb[0] * 1000:.0f} × {eb[1] * 1000:.0f} mm"
    )


def _params_diff(a: Mapping, b: Mapping, prefix: str, out: list[str]) -> None:
    for k in dict.fromkeys([*a, *b]):
        va, vb = a.get(k), b.get(k)
        if va == vb:
            continue
        key = f"{prefix}{k}"
        if isinstance(va, Mapping) and isinstance(vb, Mapping):
            _params_diff(va, vb, key + ".", out)
            continue
        field = _field_change(str(k), va, vb) if str(k).endswith("_field") else None
        out.append(field or f"{key} {_short(va)} → {_short(vb)}")


def _measure_change(mo, mn) -> MeasureChange | None:
    m = mn or mo
    qo = {_quantity_key(q): q for q in (mo or {}).get("quantities") or [] if isinstance(q, Mapping)}
    qn = {_quantity_key(q): q for q in (mn or {}).get("quantities") or [] if isinstance(q, Mapping)}
    qchanges = []
    for key in dict.fromkeys([*qo, *qn]):
        a, b = qo.get(key), qn.get(key)
        va = a.get("value") if a else None
        vb = b.get("value") if b else None
        unit = str((b or a).get("unit", ""))
        if a is None or b is None or va != vb or a.get("unit") != b.get("unit"):
            qchanges.append(QuantityChange(key[0], key[1], va, vb, unit))
    pchanges: list[str] = []
    po, pn = (mo or {}).get("parameters") or {}, (mn or {}).get("parameters") or {}
    if mo and mn:
        _params_diff(po, pn, "", pchanges)
    if mo and mn and not qchanges and not pchanges and mo.get("standard") == mn.get("standard"):
        return None
    if mo and mn and mo.get("standard") != mn.get("standard"):
        pchanges.append(f"standard {mo.get('standard')} → {mn.get('standard')}")
    status = "appeared" if mo is None else "disappeared" if mn is None else "changed"
    return MeasureChange(
        status=status,
        old_id=mo["id"] if mo else None,
        new_id=mn["id"] if mn else None,
        kind=m["kind"],
        quantities=tuple(qchanges) if mo and mn else (),
        parameters=tuple(pchanges),
    )


def _match_measures(old: list, new: list):
    by_id = {m["id"]: m for m in new}
    pairs, used = [], set()
    rest = []
    for mo in old:
        mn = by_id.get(mo["id"])
        if mn is not None:
            pairs.append((mo, mn))
            used.add(mn["id"])
        else:
            rest.append(mo)
    left = [m for m in new if m["id"] not in used]
    for mo in rest:
        same_kind = [m for m in left if m["kind"] == mo["kind"]]
        if len(same_kind) == 1:
            pairs.append((mo, same_kind[0]))
            left.remove(same_kind[0])
        else:
            pairs.append((mo, None))
    pairs += [(None, mn) for mn in left]
    return pairs


def diff_assessments(old: Mapping, new: Mapping) -> AssessmentDiff:
    """Compare two assessment documents (both checked with :func:`check_document`)."""
    check_document(old, file="OLD")
    check_document(new, file="NEW")
    ro, rn = _risks(old), _risks(new)
    vo, vn = voxel_size_of(old), voxel_size_of(new)
    voxel = max(v for v in (vo, vn, 0.0) if v is not None) or None
    zones = [
        _zone_change(
            zo,
            zn,
            how,
            ro.get(zo["id"]) if zo else None,
            rn.get(zn["id"]) if zn else None,
            voxel,
        )
        for zo, zn, how in _match_zones(list(old["hazard_zones"]), list(new["hazard_zones"]))
    ]
    order = {"appeared": 0, "disappeared": 1, "changed": 2, "same": 3}
    zones.sort(
        key=lambda z: (order[z.status], -(level_rank(z.new_after or z.old_after) or 0), z.id)
    )
    measures = [
        c
        for mo, mn in _match_measures(list(old["measures"]), list(new["measures"]))
        if (c := _measure_change(mo, mn)) is not None
    ]
    ids_o = [r["id"] for r in old["robots"]]
    ids_n = [r["id"] for r in new["robots"]]
    return AssessmentDiff(
        old_layout=dict(old["layout"]),
        new_layout=dict(new["layout"]),
        zones=tuple(zones),
        measures=tuple(measures),
        robots_added=tuple(r for r in ids_n if r not in ids_o),
        robots_removed=tuple(r for r in ids_o if r not in ids_n),
        inputs=input_changes(old, new),
        voxel_size=voxel,
        verification=verification_changes(old, new, [(z.old_id, z.new_id) for z in zones]),
    )
