"""The sign-off parts of report.html: cover, revision history, risk table, safety-function
verification table, ISO 13849-2 validation plan, residual risks and information for use.

All from the assessment document (``document``, ``safety_functions[]``, ``risks[]``,
``measures[]``, ``hazard_zones[]``, ``cell``); nothing is computed here but wording. Every
string is escaped; a missing value prints "—" with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping

from cara.body import REGION_TITLES
from cara.report.escape import text as t
from cara.report.labels import (
    ANNEX_B_NOTE,
    class_label,
    hazard_type_label,
    humanise,
    measure_kind_label,
    phase_label,
)
from cara.report.levels import level_colour, level_of

__all__ = [
    "badge",
    "titled_list",
    "dash",
    "justification_for",
    "cover",
    "revision_history",
    "risk_table",
    "safety_function_table",
    "validation_plan",
    "residual_and_information",
    "hazard_tasks",
    "zone_safety_functions",
]

_STATUS = {
    "pass": ("#2e7d32", "meets the requirement"),
    "fail": ("#c62828", "falls short"),
    "incomplete": ("#ef6c00", "data missing"),
    "no requirement": ("#757575", "no requirement stated"),
}


_METHODS = {
    "iso13849": "ISO 13849-1 risk graph (PLr)",
    "iec62061": "IEC 62061 Annex A (SIL)",
    "hrn": "hazard rating number (HRN)",
}


def badge(level: str | None) -> str:
    """A coloured level (PLr, SIL, band); '?' in grey when None."""
    if level is None:
        return '<span class="level" style="background:#757575">?</span>'
    return f'<span class="level" style="background:{level_colour(level)}">{t(level)}</span>'


def status_badge(status: str | None) -> str:
    colour, words = _STATUS.get(str(status), ("#757575", str(status)))
    return f'<span class="level wide" style="background:{colour}">{t(status)}</span> {t(words)}'


def titled_list(title: str, items, cls: str = "") -> str:
    """``<h4>title</h4>`` and a tight list of the escaped ``items``; '' when there are none."""
    if not items:
        return ""
    li = "".join(f"<li class='{cls}'>{t(x)}</li>" for x in items)
    return f"<h4>{t(title)}</h4><ul class=tight>{li}</ul>"


def dash(why: str) -> str:
    """The shown value of something missing: an em dash and why."""
    return f'— <span class="note">({t(why)})</span>'


def _v(value, why: str) -> str:
    return t(value) if value not in (None, "") else dash(why)


def justification_for(params: Mapping | None, key: str) -> str:
    """The justification text (unescaped) of one risk parameter: the entries of the
    ``justification`` list that start with the parameter's value (``"S2: ..."``)."""
    j = (params or {}).get("justification") or []
    value = (params or {}).get(key)
    if isinstance(value, str) and value:
        hits = [str(x)[len(value) + 1 :].strip() for x in j if str(x).startswith(f"{value}:")]
        return humanise("; ".join(hits))
    return ""


# --------------------------------------------------------------------------- cover


def cover(document: Mapping) -> str:
    """Cover block: title, identification, revision, author, date, approval lines."""
    info = document.get("document") or {}
    layout = document["layout"]
    m = info.get("machine") or {}
    rows = [
        ("cell / machine id", _v(info.get("cell_id"), "not given: document.cell_id")),
        ("cell", t(layout["name"])),
        ("manufacturer", _v(m.get("manufacturer"), "not given: document.machine.manufacturer")),
        ("type", _v(m.get("type"), "not given: document.machine.type")),
        ("serial number", _v(m.get("serial_number"), "not given: document.machine.serial_number")),
        ("year of construction", _v(m.get("year"), "not given: document.machine.year")),
        ("location", _v(m.get("location"), "not given: document.machine.location")),
        ("intended use", _v(m.get("intended_use"), "not given: document.machine.intended_use")),
        ("revision", _v(info.get("revision"), "not given: document.revision")),
        ("author", _v(info.get("author"), "not given: document.author")),
        (
            "date",
            (
                t(info.get("date"))
                + (
                    ' <span class="note">(date of the run)</span>'
                    if info.get("date_is_default")
                    else ""
                )
                if info.get("date")
                else dash("not given")
            ),
        ),
        (
            "risk estimation",
            t(_METHODS.get(str((document.get("assessment") or {}).get("method")), "—")),
        ),
        ("layout file", f"<code>{t(layout.get('path', '—'))}</code>"),
        ("layout sha256", f"<code class=wrap>{t(layout['sha256'])}</code>"),
        ("cara", t(document.get("cara_version", "—"))),
    ]
    body = "".join(f"<tr><th>{t(k)}</th><td>{v}</td></tr>" for k, v in rows)
    approvals = info.get("approvals") or [
        {"role": "prepared"},
        {"role": "checked"},
        {"role": "approved"},
    ]
    sig = "".join(
        f"<tr><td>{t(a.get('role', ''))}</td><td>{t(a.get('name') or '')}</td>"
        f"<td class=sigline></td><td>{t(a.get('date') or '')}</td></tr>"
        for a in approvals
        if isinstance(a, Mapping)
    )
    title = info.get("title") or f"Risk assessment: {layout['name']}"
    return (
        f'<section id=cover class="cover"><h1 class=cover-title>{t(title)}</h1>'
        f"<table class=cover-table>{body}</table>"
        "<h3>Approval</h3><table class=signatures><tr><th>role</th><th>name</th>"
        f"<th>signature</th><th>date</th></tr>{sig}</table>"
        "<p class=note>The signatures confirm that the hazards, the measures, the verified "
        "safety functions and the residual risks below were reviewed; cara's computation "
        "does not replace that review.</p></section>"
    )


def revision_history(document: Mapping) -> str:
    info = document.get("document") or {}
    rows = []
    for r in info.get("revisions") or []:
        rows.append(
            f"<tr><td>{_v(r.get('revision'), 'no revision id')}</td><td>{t(r.get('date') or '—')}</td>"
            f"<td>{t(r.get('author') or '—')}</td><td>{t(r.get('text') or '—')}</td></tr>"
        )
    prev = info.get("previous")
    changes = "this assessment"
    if isinstance(prev, Mapping):
        items = "".join(f"<li>{t(x)}</li>" for x in prev.get("summary") or [])
        changes = (
            f"changes against revision {t(prev.get('revision') or '—')} "
            f"(<code>{t(prev.get('path', ''))}</code>, assessed {t(prev.get('generated') or '—')}):"
            f"<ul class=tight>{items}</ul>"
        )
    rows.append(
        f"<tr><td>{_v(info.get('revision'), 'not given: document.revision')}</td>"
        f"<td>{t(info.get('date') or '—')}</td><td>{t(info.get('author') or '—')}</td>"
        f"<td>{changes}</td></tr>"
    )
    note = (
        ""
        if isinstance(prev, Mapping)
        else "<p class=note>No previous assessment given (document.previous_assessment): "
        "no change summary.</p>"
    )
    return (
        "<section id=revisions><h2>Revision history</h2><table class=full><tr><th>revision</th>"
        f"<th>date</th><th>author</th><th>changes</th></tr>{''.join(rows)}</table>{note}</section>"
    )


# --------------------------------------------------------------------------- risk table


def hazard_tasks(document: Mapping, zone: Mapping) -> list[str]:
    """The tasks of the zone's robot and the activities of the zone's areas."""
    cell = document.get("cell") or {}
    out = [
        f"task {tk['id']} (robot {tk.get('robot')})"
        for tk in cell.get("tasks") or []
        if isinstance(tk, Mapping) and tk.get("robot") == zone.get("robot")
    ]
    areas = {a.get("id"): a for a in cell.get("areas") or [] if isinstance(a, Mapping)}
    for aid in zone.get("areas") or []:
        a = areas.get(aid) or {}
        ex = a.get("exposure") or {}
        what = a.get("activity") or "activity not given"
        freq = (
            f", {ex['per_hour']:g}/h × {ex['duration_s']:g} s"
            if isinstance(ex.get("per_hour"), (int, float))
            and isinstance(ex.get("duration_s"), (int, float))
            else ""
        )
        out.append(f"{aid}: {what}{freq}")
    return out


def zone_safety_functions(document: Mapping) -> dict[str, list[Mapping]]:
    out: dict[str, list[Mapping]] = {}
    for sf in document.get("safety_functions") or []:
        if not isinstance(sf, Mapping):
            continue
        zs = sf.get("hazard_zones") or []
        for z in zs if isinstance(zs, list) else [zs]:
            out.setdefault(str(z), []).append(sf)
    return out


def _sf_cell(sfs: list[Mapping]) -> str:
    if not sfs:
        return dash("no safety function for this hazard in the document")
    items = []
    for sf in sfs:
        v = sf.get("verification") or {}
        chain = v.get("layout_id")
        name = t(sf.get("id")) + (f" ({t(chain)})" if chain and chain != sf.get("id") else "")
        items.append(
            f'<a href="#sf-{t(sf.get("id"))}">{name}</a>: PL {t(v.get("pl") or "—")} '
            f"vs PLr {t(v.get('plr') or sf.get('plr') or '—')} {status_badge(v.get('status'))}"
        )
    return "<br>".join(items)


def _spf(before: Mapping, key: str) -> str:
    value = before.get(key)
    if value is None:
        return ""
    why = justification_for(before, key)
    return f"<b>{t(class_label(value))}</b>" + (
        f'<br><span class="note">{t(why)}</span>' if why else ""
    )


def _phases_cell(phases, phase_areas: Mapping, phase_notes: Mapping, zone: Mapping) -> str:
    """The phases in which people are in one of the zone's areas (a phase without areas is
    cell-wide), each with its note."""
    zone_areas = set(zone.get("areas") or [])
    out = []
    for p in phases:
        limited = phase_areas.get(p)
        if limited and not zone_areas & set(limited):
            continue
        note = phase_notes.get(p)
        where = f" ({', '.join(limited)})" if limited else ""
        out.append(
            t(phase_label(p) + where) + (f'<br><span class="note">{t(note)}</span>' if note else "")
        )
    return "<br>".join(out)


def risk_table(document: Mapping) -> str:
    """One row per hazard: Annex B type, location, task, phases, S/F/P with reasons, PLr,
    measures (links), safety functions with PL achieved, residual risk."""
    risks = {rk["hazard_zone"]: rk for rk in document.get("risks") or []}
    measures = {m["id"]: m for m in document.get("measures") or []}
    sfs = zone_safety_functions(document)
    info = document.get("document") or {}
    phases = info.get("phases") or ["operation"]
    phase_areas = info.get("phase_areas") or {}
    phase_notes = info.get("phase_notes") or {}
    method = (document.get("assessment") or {}).get("method", "iso13849")
    keys = {
        "iso13849": ("severity", "frequency", "avoidance"),
        "iec62061": ("Se", "Fr", "Pr", "Av"),
        "hrn": ("LO", "FE", "DPH", "NP"),
    }.get(method, ())
    level_key = {"iso13849": "PLr", "iec62061": "SIL", "hrn": "HRN band"}.get(method, "level")
    rows = []
    for i, z in enumerate(document["hazard_zones"]):
        zid = z["id"]
        rk = risks.get(zid) or {}
        b = rk.get("before") or {}
        a = rk.get("after") or {}
        regions = ", ".join(REGION_TITLES.get(r, r) for r in z.get("body_regions") or []) or "—"
        tasks = hazard_tasks(document, z)
        spf = "".join(f"<div>{_spf(b, k)}</div>" for k in keys if b.get(k) is not None)
        if not spf:
            spf = dash("no risk estimate in the document")
        mlinks = [
            f'<a href="#measure-{t(mid)}">{t(measure_kind_label((measures.get(mid) or {}).get("kind", mid)))}</a>'
            for mid in rk.get("measures") or []
        ]
        residual = level_of(a) if a else None
        attention = rk.get("attention") or []
        rows.append(
            f'<tr id="risk-{i}"><td>H{i + 1}</td><td>{t(hazard_type_label(z["type"]))}</td>'
            f'<td><a href="#hazard-{i}">{t(zid)}</a><br><span class=note>{t(regions)}; '
            f"areas {t(', '.join(z.get('areas') or []) or '—')}</span></td>"
            f"<td>{'<br>'.join(t(x) for x in tasks) or dash('no task or area for this robot')}</td>"
            f"<td>{_phases_cell(phases, phase_areas, phase_notes, z) or dash('no phase uses its areas')}</td>"
            f"<td>{spf}</td><td>{badge(level_of(b)) if b else dash('not estimated')}</td>"
            f"<td>{'<br>'.join(mlinks) or dash('no measure')}</td>"
            f"<td>{_sf_cell(sfs.get(zid, []))}</td>"
            f"<td>{badge(residual) if residual else dash('no estimate after measures')}"
            + (f"<br><a class=note href='#residual-{i}'>what remains</a>" if attention else "")
            + "</td></tr>"
        )
    return (
        "<section id=risktable class=landscape-ok><h2>Risk table</h2>"
        f"<p class=note>{t(ANNEX_B_NOTE)} The risk estimate is made for the exposure of the "
        "access areas (normal operation); the same hazard zone applies in every phase listed: "
        "setting, cleaning and maintenance are done with the robot in a mode the layout does "
        "not describe and must be checked against the task (ISO 12100 5.4).</p>"
        '<table class="full risk-table"><colgroup><col style="width:4%"><col style="width:9%"><col style="width:14%"><col style="width:11%"><col style="width:10%"><col style="width:17%"><col style="width:5%"><col style="width:10%"><col style="width:12%"><col style="width:8%"></colgroup><tr><th>no.</th><th>hazard (ISO 12100 Annex B)</th>'
        "<th>location (zone)</th><th>task / activity</th><th>life-cycle phases</th>"
        f"<th>S / F / P (reasons)</th><th>{t(level_key)}</th><th>measures</th>"
        f"<th>safety functions (PL achieved)</th><th>residual</th></tr>{''.join(rows)}</table>"
        "</section>"
    )


# --------------------------------------------------------------------------- safety functions


def _pfh_text(rec: Mapping) -> str:
    txt = rec.get("pfh_text")
    if txt and txt != "—":
        return t(txt) + " /h"
    return dash(
        "no PFH: "
        + (
            "enter the datasheet value"
            if rec.get("method") != "simplified"
            else "Annex K not reproduced"
        )
    )


def safety_function_table(document: Mapping) -> str:
    sfs = [sf for sf in document.get("safety_functions") or [] if isinstance(sf, Mapping)]
    method = (document.get("assessment") or {}).get("method", "iso13849")
    out = ["<section id=safetyfunctions><h2>Safety functions: PL verification</h2>"]
    if not sfs:
        out.append(
            "<p class=warn>No safety function in the document: describe the chains in the "
            "layout (safety_functions[], docs/layout-format.md) to verify them.</p></section>"
        )
        return "".join(out)
    out.append(
        "<p>Measures carried out by the control system are safety functions: each must achieve "
        "the PLr of the hazards it protects against (the risk graph before the function; it "
        "cannot lower its own PLr). cara verifies the chain of subsystems the layout gives for "
        "each (docs/safety-functions.md).</p>"
    )
    summary = []
    for sf in sfs:
        v = sf.get("verification") or {}
        sil = (
            f"<td>{t(v.get('sil_required') or '—')}</td><td>{t(v.get('sil') or '—')}</td>"
            if method == "iec62061"
            else ""
        )
        summary.append(
            f'<tr><td><a href="#sf-{t(sf.get("id"))}">{t(sf.get("id"))}</a></td>'
            f"<td>{t(_what(sf, v))}</td>"
            f"<td>{t(_zones_text(sf))}</td>"
            f"<td>{badge(v.get('plr')) if v.get('plr') else dash('no PLr')}</td>"
            f"<td>{badge(v.get('pl')) if v.get('pl') else dash('not determined')}</td>"
            f"<td>{_pfh_text(v) if v.get('pfh') is not None else '—'}</td>"
            f"<td>{t(v.get('method') or '—')}</td>{sil}<td>{status_badge(v.get('status'))}</td></tr>"
        )
    sil_head = "<th>SIL required</th><th>SIL</th>" if method == "iec62061" else ""
    out.append(
        '<table class="full sf-table"><tr><th>safety function</th><th>what it does</th>'
        "<th>hazard zones</th><th>PLr</th><th>PL achieved</th><th>PFH</th><th>method</th>"
        f"{sil_head}<th>status</th></tr>{''.join(summary)}</table>"
    )
    for sf in sfs:
        out.append(_sf_card(sf))
    out.append("</section>")
    return "".join(out)


def _what(sf: Mapping, v: Mapping) -> str:
    """What the function does: the layout chain's title, else the assessment's wording."""
    return str(v.get("title") or sf.get("title") or sf.get("function") or "—")


def _zones_text(sf: Mapping) -> str:
    by_zone = sf.get("plr_by_zone")
    if isinstance(by_zone, Mapping) and by_zone:
        return ", ".join(f"{z} (PLr {p})" for z, p in by_zone.items())
    return ", ".join(sf.get("hazard_zones") or []) or "—"


def _sf_card(sf: Mapping) -> str:
    v = sf.get("verification") or {}
    rows = []
    for s in v.get("subsystems") or []:
        data = []
        if s.get("method") == "simplified":
            data.append(
                f"Cat {t(s.get('category') or '—')}, MTTFd {t(s.get('mttfd_years') or '—')} y "
                f"({t(s.get('mttfd_band') or '—')}), DCavg "
                + (f"{100 * s['dcavg']:.0f} %" if isinstance(s.get("dcavg"), (int, float)) else "—")
                + f" ({t(s.get('dc_band') or '—')}), CCF {t(s.get('ccf') if s.get('ccf') is not None else '—')}"
                + (f", T10d {t(s['t10d_years'])} y" if s.get("t10d_years") is not None else "")
            )
        else:
            data.append(f"Cat {t(s.get('category') or '—')}")
        src = s.get("source") or ""
        flag = ' <span class="tag unverified">unverified</span>' if s.get("data_unverified") else ""
        probs = "".join(
            f"<li class=warn>{t(p)}</li>"
            for p in (s.get("problems") or []) + (s.get("missing") or [])
        )
        rows.append(
            f"<tr><td>{t(s.get('role'))}</td><td>{t(s.get('label'))}{flag}</td>"
            f"<td>{badge(s.get('pl')) if s.get('pl') else dash('not determined')}</td>"
            f"<td>{_pfh_text(s)}</td><td>{data[0]}</td>"
            f"<td class=src>{t(src) if src else dash('no source: enter it')}"
            + (f"<ul class=tight>{probs}</ul>" if probs else "")
            + "</td></tr>"
        )
    lists = [
        titled_list(
            "How each subsystem's PL was found",
            [
                f"{sub.get('label')}: {step}"
                for sub in v.get("subsystems") or []
                for step in sub.get("steps") or []
            ],
        )
    ]
    for key, title, cls in (
        ("steps", "How the safety function's PL was found", ""),
        ("shortfall", "Shortfall", "warn"),
        ("remedies", "What would close it", ""),
        ("missing", "Data to enter", "warn"),
        ("notes", "Notes", "note"),
    ):
        lists.append(titled_list(title, v.get(key) or [], cls))
    unv = v.get("unverified") or []
    if unv:
        lists.append(
            "<p>Unverified values used: "
            + "".join(f'<span class="tag unverified">{t(u)}</span>' for u in unv)
            + "</p>"
        )
    meas = sf.get("measure_ids") or sf.get("measure")
    meas = meas if isinstance(meas, list) else ([meas] if meas else [])
    mlinks = ", ".join(f'<a href="#measure-{t(m)}">{t(m)}</a>' for m in meas) or "—"
    return (
        f'<div class="card sf" id="sf-{t(sf.get("id"))}"><h3>{t(sf.get("id"))}: '
        f"{t(_what(sf, v))} {status_badge(v.get('status'))}</h3>"
        + (
            f"<p class=note>Assessment: {t(sf.get('function'))}"
            + (f" ({t(sf['applies_if'])})" if sf.get("applies_if") else "")
            + (
                f"; verified by the layout's chain <code>{t(v['layout_id'])}</code>"
                if v.get("layout_id")
                else ""
            )
            + (
                f"; {t(sf.get('standard', ''))} {t(sf.get('clause', ''))}"
                if sf.get("standard")
                else ""
            )
            + "</p>"
            if sf.get("function")
            else ""
        )
        + f"<p>hazards {t(_zones_text(sf))}</p>"
        f"<p>PLr {t(v.get('plr') or '—')} · PL achieved {t(v.get('pl') or '—')} · "
        f"PFH {t(v.get('pfh_text') or '—')} · method {t(v.get('method') or '—')} · "
        f"measures {mlinks}</p>"
        '<table class=full><colgroup><col style="width:8%"><col style="width:20%"><col style="width:6%"><col style="width:13%"><col style="width:17%"><col style="width:36%"></colgroup><tr><th>role</th><th>subsystem</th><th>PL</th><th>PFH</th>'
        f"<th>data</th><th>source</th></tr>{''.join(rows)}</table>{''.join(lists)}</div>"
    )


# --------------------------------------------------------------------------- validation plan


def _device_checks(document: Mapping, sub: Mapping) -> list[str]:
    label = sub.get("label", "")
    role = sub.get("role")
    out = []
    if role == "sensor":
        if "laser scanner" in label:
            out.append(
                f"{label}: with a test piece of the detection capability's diameter, enter the "
                "protective field at its edges and corners at the scan height: the robot stops "
                "every time; compare the configured field with the exported field "
                "(scanner_fields.json)"
            )
        elif "light curtain" in label or "light beam" in label:
            out.append(
                f"{label}: interrupt each beam / the test rod along the whole field: the robot stops"
            )
        else:
            out.append(f"{label}: actuate the device: the robot stops")
    elif role == "logic":
        out.append(
            f"{label}: check the wiring against the circuit diagram and the category; "
            "a fault in one channel is detected and prevents a restart (Cat 3/4)"
        )
    elif role == "actuator":
        out.append(
            f"{label}: check the switching elements drop out on demand; monitor the "
            "feedback contacts (EDM)"
        )
    elif role == "robot":
        out.append(
            f"{label}: compare the robot's safety configuration (limit values, "
            "safety checksum) with the values this assessment used, and trigger the function"
        )
    return out


def validation_plan(document: Mapping) -> str:
    """The checks each safety function needs (ISO 13849-2: validation by analysis and test)."""
    sfs = [sf for sf in document.get("safety_functions") or [] if isinstance(sf, Mapping)]
    robots = {r["id"]: r for r in document.get("robots") or []}
    out = [
        "<section id=validation><h2>Validation plan (ISO 13849-2)</h2>"
        "<p class=note>Validation by analysis and by testing, per safety function. The clause "
        "structure of ISO 13849-2:2012 is quoted from memory (unverified); the fault lists are "
        "those of its Annexes A to D for the technologies used.</p>"
    ]
    if not sfs:
        out.append("<p>No safety functions to validate.</p></section>")
        return "".join(out)
    for sf in sfs:
        v = sf.get("verification") or {}
        subs = v.get("subsystems") or []
        steps = [
            f"Specification: {_what(sf, v)}; PLr "
            f"{v.get('plr') or '—'}; hazards {', '.join(sf.get('hazard_zones') or []) or '—'}.",
            "Analysis: check each subsystem's PL, PFH, category, MTTFd, DCavg and CCF against "
            "its datasheet or calculation (sources in the safety-function table): "
            + "; ".join(str(s.get("label")) for s in subs)
            + ".",
        ]
        cats = {s.get("category") for s in subs}
        if cats & {"2", "3", "4"}:
            steps.append(
                "Fault analysis: list the faults of the fault lists for each technology, justify "
                "each fault exclusion, and test single faults: for Category 3 and 4 a single "
                "fault does not lose the safety function and is detected."
            )
        for s in subs:
            steps.extend(_device_checks(document, s))
        for rid, r in robots.items():
            if any(f"robot {rid}" in (s.get("label") or "") for s in subs):
                st = r.get("stopping") or {}
                used = (r.get("model") or {}).get("defaults_used")
                default = any(str(d).startswith("stopping") for d in used or [])
                steps.append(
                    f"Stopping of {rid}: measure stop time and distance at the worst pose, speed and "
                    f"payload; they must not exceed the {st.get('time', '—')} s / "
                    f"{st.get('distance', '—')} m the separation distances use"
                    + (" (these are cara's defaults: measure them)" if default else "")
                    + "."
                )
        steps.append(
            "Record the results with device serial numbers, software versions and configuration "
            "checksums; repeat the validation after any change to the cell or the configuration."
        )
        items = "".join(f"<li><span class=box>☐</span> {t(s)}</li>" for s in steps)
        out.append(
            f'<div class="card"><h3>{t(sf.get("id"))} {status_badge(v.get("status"))}</h3>'
            f"<ol class=checks>{items}</ol><p>Done by: ______________________ Date: __________ "
            "Result: ☐ passed ☐ failed</p></div>"
        )
    out.append("</section>")
    return "".join(out)


# --------------------------------------------------------------------------- residual risks


def residual_and_information(document: Mapping) -> str:
    risks = {rk["hazard_zone"]: rk for rk in document.get("risks") or []}
    measures = {m["id"]: m for m in document.get("measures") or []}
    sfs = zone_safety_functions(document)
    rows = []
    for i, z in enumerate(document["hazard_zones"]):
        rk = risks.get(z["id"]) or {}
        a = rk.get("after") or {}
        notes = [str(x) for x in rk.get("attention") or []]
        res = rk.get("residual")
        if isinstance(res, Mapping) and res.get("text"):
            notes.insert(0, str(res["text"]))
        for sf in sfs.get(z["id"], []):
            v = sf.get("verification") or {}
            if v.get("status") in ("fail", "incomplete"):
                notes.append(
                    f"safety function {sf.get('id')} {v.get('status')}: the residual risk "
                    "assumes it works as required"
                )
        rows.append(
            f"<tr id='residual-{i}'><td>H{i + 1} <a href='#hazard-{i}'>{t(z['id'])}</a></td>"
            f"<td>{badge(level_of(a)) if a else dash('no estimate after measures')}</td>"
            f"<td>{'<br>'.join(t(n) for n in notes) or 'none beyond the level shown'}</td></tr>"
        )
    info = document.get("document") or {}
    ifu = [str(x) for x in info.get("information_for_use") or []]
    kinds = {m.get("kind") for m in measures.values()}
    if "ssm" in kinds:
        ifu.append(
            "Configure the scanner protective field at least as large as the exported field "
            "(scanner_fields.json / .csv) and never reduce it; re-validate after any change."
        )
    if "reduced_speed" in kinds:
        ifu.append(
            "Keep the safety-rated reduced speed configured as the measure states; do "
            "not raise the programmed TCP speed above it inside the hazard zones."
        )
    if "axis_limits" in kinds:
        ifu.append("Keep the safety-rated axis limits configured; a change needs a new assessment.")
    for r in document.get("robots") or []:
        used = (r.get("model") or {}).get("defaults_used")
        if used:
            ifu.append(
                f"Robot {r['id']}: {', '.join(used)} are cara defaults: measure them and "
                "re-run the assessment before use."
            )
    areas = [a for a in (document.get("cell") or {}).get("areas") or [] if isinstance(a, Mapping)]
    for a in areas:
        ifu.append(
            f"Instruct the persons at {a.get('id')} ({a.get('activity') or 'activity not given'}) "
            "about the residual risks above; PPE as the residual risks require."
        )
    items = "".join(f"<li>{t(x)}</li>" for x in ifu)
    return (
        "<section id=residual><h2>Residual risks and information for use</h2>"
        "<table class=full><tr><th>hazard</th><th>residual</th><th>what remains</th></tr>"
        f"{''.join(rows)}</table><h3>Information for use</h3><ul class=tight>{items}</ul></section>"
    )
