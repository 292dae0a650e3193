"""The parts of the assessment document a report needs to be signed: the verified safety
functions and the document block (cover, revisions, life-cycle phases, information for use).

``verify_safety_functions(layout, document)`` turns the layout's ``safety_functions[]``
chains into :class:`cara.risk.plverify.Subsystem` records (device data, robot built-in data,
inline data) and verifies each against the PLr (or SIL) of the hazards whose measures it
implements. Safety functions already in the document (``safety_functions[]``: ``id``,
``measure``, ``hazard_zones``, ``plr``, from the risk reasoning) get their ``verification``
filled in; a layout chain that matches none of them is added. ``document_section(loaded,
document)`` gives the ``document`` block. Both return plain JSON-able data; nothing here
touches geometry.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from cara.report.labels import phase_label
from cara.risk.plverify import (
    PL_ORDER,
    SIL_ORDER,
    Subsystem,
    builtin_component,
    builtin_for_robot,
    verify_safety_function,
)

__all__ = [
    "verify_safety_functions",
    "document_section",
    "subsystems_of",
    "record_unverified",
]

_DATA_FIELDS = (
    "pl",
    "pfh",
    "sil",
    "category",
    "mttfd",
    "b10d",
    "operations_per_year",
    "dcavg",
    "ccf",
    "ccf_measures",
    "source",
)


def _merge(data: dict, model) -> None:
    """Fields given in ``model`` (a SafetyData) override ``data``; ``builtin`` first."""
    if model is None:
        return
    if model.builtin:
        _merge_builtin(data, model.builtin)
    for k in _DATA_FIELDS:
        v = getattr(model, k, None)
        if v not in (None, ""):
            data[k] = v
            if k == "pfh":
                data["pfh_bound"] = bool(model.pfh_bound)
            if k == "source":
                data["unverified"] = False  # the user's own data replaces the built-in mark


def _merge_builtin(data: dict, name: str) -> None:
    c = builtin_component(name)
    for k in ("pl", "pfh", "sil", "category"):
        if c.get(k) is not None:
            data[k] = c[k]
    data["pfh_bound"] = bool(c.get("pfh_bound", False))
    data["source"] = " ".join(str(c.get("source", "")).split())
    data["unverified"] = c.get("mark") == "M"
    data["builtin"] = name
    data.setdefault("label", c.get("name", name))
    if c.get("note"):
        data.setdefault("notes", []).append(" ".join(str(c["note"]).split()))


def subsystems_of(lay, sf) -> list[Subsystem]:
    """The :class:`Subsystem` records of one layout safety function (``SafetyFunctionSpec``)."""
    devices = {d.id: d for d in lay.safety_devices}
    robots = {r.id: r for r in lay.robots}
    out = []
    for j, sub in enumerate(sf.subsystems):
        data: dict = {}
        label = sub.name
        if sub.device is not None:
            dev = devices[sub.device]
            if dev.performance_level is not None:
                data["pl"] = dev.performance_level
                data["source"] = f"layout: safety_devices {dev.id} performance_level"
            _merge(data, dev.safety)
            label = label or f"{dev.id} ({dev.kind.replace('_', ' ')})"
        if sub.robot is not None:
            model = robots[sub.robot].model
            builtin = builtin_for_robot(model)
            if builtin is not None and sub.builtin is None:
                _merge_builtin(data, builtin)
            label = label or (
                f"robot {sub.robot} ({model or 'custom model'}): {sub.function or 'safety function'}"
            )
        _merge(data, sub)
        out.append(
            Subsystem(
                id=f"{sf.id}.{j}",
                role=sub.role,
                label=label or data.get("label") or f"{sub.role} {j + 1}",
                pl=data.get("pl"),
                pfh=data.get("pfh"),
                pfh_bound=bool(data.get("pfh_bound", False)) and data.get("pfh") is not None,
                sil=data.get("sil"),
                category=data.get("category"),
                mttfd=data.get("mttfd"),
                b10d=data.get("b10d"),
                n_op=data.get("operations_per_year"),
                dcavg=data.get("dcavg"),
                ccf=data.get("ccf"),
                ccf_measures=tuple(data.get("ccf_measures") or ()),
                source=data.get("source", ""),
                unverified=bool(data.get("unverified", False)),
                notes=tuple(data.get("notes", ())),
            )
        )
    return out


def _max_level(values, order) -> str | None:
    vals = [v for v in values if v in order]
    return max(vals, key=order.index) if vals else None


def _zones_of(implements, measures) -> tuple[list[str], list[str]]:
    """(measure ids, hazard zones) of the measures named by id or kind in ``implements``."""
    ids, zones = [], []
    for m in measures:
        if m.get("id") in implements or m.get("kind") in implements:
            ids.append(m["id"])
            if m.get("hazard_zone"):
                zones.append(m["hazard_zone"])
    return ids, list(dict.fromkeys(zones))


def _as_list(v) -> list:
    if v is None:
        return []
    return list(v) if isinstance(v, (list, tuple)) else [v]


def verify_safety_functions(lay, document: Mapping) -> list[dict]:
    """``safety_functions[]`` of the document with a ``verification`` each (see module doc)."""
    method = (document.get("assessment") or {}).get("method", "iso13849")
    measures = [m for m in document.get("measures") or [] if isinstance(m, Mapping)]
    mkind = {m["id"]: m.get("kind") for m in measures}
    risks = {r["hazard_zone"]: r for r in document.get("risks") or [] if isinstance(r, Mapping)}
    existing = [
        dict(sf) for sf in document.get("safety_functions") or [] if isinstance(sf, Mapping)
    ]
    chains = list(lay.safety_functions)
    used: set[str] = set()

    def chain_for(sf: Mapping):
        keys = {str(sf.get("id"))}
        for m in (
            _as_list(sf.get("measure"))
            + _as_list(sf.get("measures"))
            + _as_list(sf.get("measure_ids"))
        ):
            keys.add(str(m))
            if mkind.get(m):
                keys.add(str(mkind[m]))
        for c in chains:
            if keys & set(c.implements) or c.id == sf.get("id"):
                return c
        return None

    out = []
    for sf in existing:
        chain = chain_for(sf)
        if chain is not None:
            used.add(chain.id)
        out.append(sf | {"verification": _verify(lay, sf, chain, method, risks)})
    for c in chains:
        if c.id in used:
            continue
        mids, zones = _zones_of(set(c.implements), measures)
        sf = {
            "id": c.id,
            "title": c.title,
            "measure": mids,
            "hazard_zones": zones,
            "plr": _max_level(
                [(risks.get(z) or {}).get("before", {}).get("plr") for z in zones], PL_ORDER
            ),
            "origin": "layout",
        }
        out.append(sf | {"verification": _verify(lay, sf, c, method, risks)})
    return out


def _verify(lay, sf: Mapping, chain, method: str, risks) -> dict:
    zones = _as_list(sf.get("hazard_zones"))
    plr = sf.get("plr")
    notes = []
    if chain is not None and chain.plr is not None:
        if plr is None or PL_ORDER.index(chain.plr) > PL_ORDER.index(plr):
            if plr is not None:
                notes.append(f"the layout states PLr {chain.plr}, above the assessed PLr {plr}")
            plr = chain.plr
    sil_req = None
    req = sf.get("required") if isinstance(sf.get("required"), Mapping) else {}
    if method == "iec62061" and req.get("scheme") == "iec62061" and req.get("level") in SIL_ORDER:
        sil_req = req["level"]
    elif method == "iec62061":
        sil_req = _max_level(
            [(risks.get(z) or {}).get("before", {}).get("sil") for z in zones], SIL_ORDER
        )
    if chain is None:
        return {
            "status": "incomplete",
            "plr": plr,
            "pl": None,
            "method": "—",
            "subsystems": [],
            "missing": [
                f"no chain in the layout for safety function {sf.get('id')}: add "
                f"safety_functions[] with implements: [{sf.get('id')}] and its subsystems "
                "(sensor, logic, actuator or robot) with their datasheet values"
            ],
            "shortfall": [],
            "remedies": [],
            "unverified": [],
            "notes": notes,
        }
    v = verify_safety_function(
        chain.id,
        subsystems_of(lay, chain),
        plr=plr,
        title=chain.title or str(sf.get("title") or ""),
        scheme="iec62061" if method == "iec62061" else "iso13849",
        sil_required=sil_req,
    ).to_dict()
    v["layout_id"] = chain.id
    v["notes"] = notes
    return v


def record_unverified(document: dict, safety_functions: list[dict]) -> None:
    """Add the [M] values the verification used to ``unverified[]`` (as
    ``"<safety function>: <value>"``) and one ``standards[]`` entry for the PL verification."""
    used: dict[str, None] = {}
    for sf in safety_functions:
        for u in (sf.get("verification") or {}).get("unverified") or []:
            used.setdefault(str(u))
            line = f"{sf['id']}: {u} (ISO 13849-1 PL verification)"
            if line not in document.setdefault("unverified", []):
                document["unverified"].append(line)
    if safety_functions:
        document.setdefault("standards", []).append(
            {
                "id": "ISO 13849-1 PL verification",
                "edition": "2023 (simplified method; Table 11 of 2015); IEC 62061:2021 SIL bands",
                "unverified_values": list(used),
            }
        )


# --------------------------------------------------------------------------- document block


def document_section(loaded, document: Mapping) -> dict:
    """The ``document`` block of ``assessment.json`` from the layout's ``document`` section:
    title, identification, revision, author, date (default: the run date), approvals,
    revisions (+ the ``cara diff`` summary against ``previous_assessment``), phases,
    information for use."""
    info = loaded.layout.document
    date = info.date or str(document.get("generated", ""))[:10]
    out = {
        "title": info.title or f"Risk assessment: {loaded.layout.name}",
        "cell_id": info.cell_id,
        "machine": info.machine.model_dump(mode="json"),
        "revision": info.revision,
        "author": info.author,
        "date": date,
        "date_is_default": not info.date,
        "approvals": [a.model_dump(mode="json") for a in info.approvals],
        "revisions": [r.model_dump(mode="json") for r in info.revisions],
        "phases": [_phase_id(p) for p in info.phases],
        "phase_titles": {_phase_id(p): phase_label(_phase_id(p)) for p in info.phases},
        "phase_areas": {
            p.phase: list(p.areas) for p in info.phases if not isinstance(p, str) and p.areas
        },
        "phase_notes": {p.phase: p.note for p in info.phases if not isinstance(p, str) and p.note},
        "information_for_use": list(info.information_for_use),
        "previous": None,
    }
    if info.previous_assessment is not None:
        out["previous"] = _previous(Path(info.previous_assessment), document)
    return out


def _phase_id(p) -> str:
    return p if isinstance(p, str) else p.phase


def _previous(path: Path, document: Mapping) -> dict:
    from cara.report import diff_assessments
    from cara.report.document import load_assessment

    old = load_assessment(path)
    d = diff_assessments(old, document)
    lines = []
    for label, zs in (
        ("appeared", d.appeared),
        ("disappeared", d.disappeared),
        ("changed risk", d.changed),
    ):
        if zs:
            lines.append(f"{len(zs)} hazard zone(s) {label}: " + ", ".join(z.id for z in zs))
    if d.reshaped:
        lines.append(
            f"{len(d.reshaped)} zone(s) reshaped, same risk: " + ", ".join(z.id for z in d.reshaped)
        )
    for m in d.measures:
        what = "; ".join([q.describe() for q in m.quantities] + list(m.parameters))
        lines.append(f"measure {m.id} ({m.kind}) {m.status}" + (f": {what}" if what else ""))
    if d.robots_added:
        lines.append("robots added: " + ", ".join(d.robots_added))
    if d.robots_removed:
        lines.append("robots removed: " + ", ".join(d.robots_removed))
    if d.identical:
        lines.append("no hazard or measure changed")
    return {
        "path": str(path),
        "layout_sha256": (old.get("layout") or {}).get("sha256"),
        "generated": old.get("generated"),
        "revision": ((old.get("document") or {}).get("revision")) or "",
        "summary": lines,
    }
