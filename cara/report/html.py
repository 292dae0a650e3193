"""report.html: one self-contained page from an assessment document and its voxel grids.

The page has no external resource (no CDN, fonts or images); CSS and the WebGL viewer are
inlined from ``cara/report/assets``. Every string from the document is escaped
(:mod:`cara.report.escape`). Nothing is computed here: numbers are shown as the document
gives them.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path

import numpy as np

from cara.body import REGION_TITLES
from cara.io import atomic_write_text
from cara.report import signoff_html as so
from cara.report.document import AssessmentError, check_document
from cara.report.escape import script_json
from cara.report.escape import text as t
from cara.report.labels import (
    HIDDEN_PARAMS,
    PARAM_LABELS,
    class_label,
    humanise,
    measure_kind_label,
)
from cara.report.levels import level_colour, level_of, level_rank
from cara.report.plan import OBJECT_STYLE, REACH_COLOUR, floor_plan_svg, zone_anchor
from cara.report.scene import DEFAULT_MAX_QUADS, build_scene
from cara.report.signoff_html import badge, justification_for
from cara.report.static_view import static_view
from cara.report.verification_html import verification_section

__all__ = ["render_report", "write_report", "check_grids"]

_RISK_PARAMS = ("severity", "frequency", "avoidance", "probability", "exposure")


def _asset(name: str) -> str:
    return resources.files("cara.report").joinpath("assets", name).read_text(encoding="utf-8")


def check_grids(
    grids: Mapping[str, np.ndarray] | None, origin, voxel_size
) -> tuple[dict[str, np.ndarray], np.ndarray | None, float | None]:
    """Validate the grids: 3-D, one shape, bool-able; origin (3,); voxel_size > 0."""
    if not grids:
        return {}, None, None
    if origin is None or voxel_size is None:
        raise AssessmentError(
            "grids need their origin and voxel_size",
            key_path="origin",
            found="nothing",
            expected="origin (3,) metres and voxel_size > 0",
        )
    o = np.asarray(origin, dtype=float).reshape(-1)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise AssessmentError(
            "bad grid origin",
            key_path="origin",
            found=repr(origin),
            expected="3 finite numbers (metres)",
        )
    vs = float(voxel_size)
    if not vs > 0:
        raise AssessmentError(
            "bad voxel size",
            key_path="voxel_size",
            found=repr(voxel_size),
            expected="a voxel edge in metres > 0",
        )
    out: dict[str, np.ndarray] = {}
    shape = None
    for name, g in grids.items():
        a = np.asarray(g)
        if a.ndim != 3 or (shape is not None and a.shape != shape):
            raise AssessmentError(
                "bad grid",
                key_path=str(name),
                found=f"shape {a.shape}",
                expected=f"a 3-D bool array{'' if shape is None else f' of shape {shape}'}",
            )
        shape = a.shape
        out[str(name)] = a.astype(bool, copy=False)
    return out, o, vs


def _num(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"  # 4 significant digits: more than any input of a cell layout supports
    return t(v)


def _sig3(v) -> str:
    """A volume to 3 significant digits (a voxel grid supports no more)."""
    return f"{v:.3g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else "—"


def _mm(v) -> str:
    """A length in metres shown in millimetres, 1 decimal."""
    return f"{float(v) * 1000:.1f} mm" if isinstance(v, (int, float)) else t(v)


def _value(v) -> str:
    """Any JSON value as escaped HTML (nested objects as small tables)."""
    if isinstance(v, Mapping):
        if not v:
            return "—"
        rows = "".join(f"<tr><th>{t(k)}</th><td>{_value(x)}</td></tr>" for k, x in v.items())
        return f"<table>{rows}</table>"
    if isinstance(v, (list, tuple)):
        if all(isinstance(x, (int, float, str)) and not isinstance(x, bool) for x in v):
            if all(isinstance(x, str) for x in v):
                return ", ".join(t(x) for x in v) if v else "—"
            return "[" + ", ".join(_num(x) for x in v) + "]"
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if v is None:
        return "—"
    return _num(v)


_level = badge


def _levels(document: Mapping) -> tuple[dict[str, str | None], dict[str, str | None]]:
    before, after = {}, {}
    for rk in document.get("risks") or []:
        zid = rk["hazard_zone"]
        before[zid] = level_of(rk.get("before"))
        after[zid] = level_of(rk.get("after")) if rk.get("after") else None
    return before, after


def _quantity(q: Mapping) -> str:
    if not isinstance(q, Mapping):
        return f"<p>{_value(q)}</p>"
    flags = ' <span class="tag unverified">unverified</span>' if q.get("unverified") else ""
    head = (
        f"<h4><b>{t(q.get('name', '?'))}</b> {t(q.get('title', ''))} = "
        f"<b>{_num(q.get('value'))} {t(q.get('unit', ''))}</b>{flags}</h4>"
    )
    rows = []
    for name, inp in (q.get("inputs") or {}).items():
        if isinstance(inp, Mapping):
            rows.append(
                f"<tr><td>{t(name)}</td><td class=num>{_num(inp.get('value'))}</td>"
                f"<td>{t(inp.get('unit', ''))}</td><td>{t(inp.get('source', ''))}</td></tr>"
            )
        else:
            rows.append(
                f"<tr><td>{t(name)}</td><td class=num>{_value(inp)}</td><td></td><td></td></tr>"
            )
    std = " ".join(x for x in (t(q.get("standard", "")), t(q.get("clause", ""))) if x)
    notes = "".join(f"<li>{t(n)}</li>" for n in q.get("notes") or [])
    return (
        f'<div class="quantity">{head}<p>Formula: <span class="formula">{t(q.get("formula", "—"))}</span>'
        f"{' · ' + std if std else ''}</p>"
        + (
            "<table><tr><th>input</th><th>value</th><th>unit</th><th>source</th></tr>"
            + "".join(rows)
            + "</table>"
            if rows
            else ""
        )
        + (f'<ul class="tight note">{notes}</ul>' if notes else "")
        + "</div>"
    )


def _measure(m: Mapping, anchor: bool) -> str:
    mid = t(m.get("id"))
    params = {k: v for k, v in (m.get("parameters") or {}).items()}
    qs = "".join(_quantity(q) for q in m.get("quantities") or [])
    ident = f' id="measure-{mid}"' if anchor else ""
    return (
        f'<div class="card"{ident}><h3>{t(m.get("title") or m.get("id"))} '
        f'<span class="tag">{t(m.get("kind"))}</span></h3>'
        f"<p>id <code>{mid}</code> · standard {t(m.get('standard', '—'))}</p>"
        + (f"<h4>Parameters</h4>{_value(params)}" if params else "")
        + (f"<h4>Computed quantities</h4>{qs}" if qs else "")
        + "</div>"
    )


def _summary(document: Mapping, before: Mapping, after: Mapping) -> str:
    cell = document.get("cell") or {}
    out = ["<section id=summary><h2>Summary</h2><div class=grid2><div>"]
    floor = cell.get("floor") or []
    if floor:
        a = np.asarray(floor, dtype=float)
        ext = a.max(axis=0) - a.min(axis=0)
        out.append(f"<p>Cell floor {ext[0]:.2f} m × {ext[1]:.2f} m; ")
    else:
        out.append("<p>")
    out.append(
        f"{len(cell.get('objects') or [])} objects, {len(cell.get('areas') or [])} access areas, "
        f"{len(document.get('robots') or [])} robots, {len(document.get('hazard_zones') or [])} "
        f"hazard zones, {len(document.get('measures') or [])} measures.</p>"
    )
    method = (document.get("assessment") or {}).get("method")
    if method:
        out.append(f"<p>Risk estimation: <b>{t(method)}</b>.</p>")
    # counts by level
    levels = sorted(
        {lv for lv in list(before.values()) + list(after.values()) if lv is not None},
        key=lambda s: (level_rank(s) is None, level_rank(s) or 0, s),
    )
    cb, ca = Counter(before.values()), Counter(after.values())
    out.append("<table><tr><th>risk level</th><th>before</th><th>after</th></tr>")
    for lv in levels:
        out.append(
            f"<tr><td>{_level(lv)}</td><td class=num>{cb.get(lv, 0)}</td>"
            f"<td class=num>{ca.get(lv, 0)}</td></tr>"
        )
    if ca.get(None):
        out.append(f"<tr><td>no estimate after</td><td></td><td class=num>{ca[None]}</td></tr>")
    out.append("</table>")
    n = max(len(before), 1)
    out.append('<div class="bars">')
    for label, counts in (("before", cb), ("after", ca)):
        spans = "".join(
            f'<span style="width:{100 * counts.get(lv, 0) / n:.2f}%;background:{level_colour(lv)}" '
            f'title="{t(lv)}: {counts.get(lv, 0)}"></span>'
            for lv in levels
        )
        out.append(f"<div>{label}</div><div class=bar>{spans}</div>")
    out.append("</div></div><div>")
    # robots
    for r in document.get("robots") or []:
        model = r.get("model") or {}
        mname = model.get("name") or model.get("id")
        out.append(f"<h3>Robot <code>{t(r['id'])}</code>: {t(mname or '')}</h3>")
        base = r.get("base") or {}
        reach = r.get("reach") or {}
        out.append(
            f"<p>base xyz {_value(base.get('xyz'))} m, rpy {_value(base.get('rpy', [0, 0, 0]))}°; "
            f"reach volume {_sig3(reach.get('volume_m3'))} m³, bounds {_metres(reach.get('bounds'))} m"
            f"{', proven dilation bound ' + _mm(reach.get('dilation_m')) if 'dilation_m' in reach else ''}</p>"
        )
        sheet = model.get("datasheet") or {}
        used = model.get("defaults_used") or []
        out.append(_robot_used_table(r, used))
        if sheet:
            out.append(
                "<p class=note>Model figures (for reference; the values used are above):</p>"
                "<table><tr><th>figure</th><th>value</th><th>unit</th><th>source</th></tr>"
            )
            for name, fig in sheet.items():
                if isinstance(fig, Mapping):
                    tag = (
                        ' <span class="tag default">cara default</span>'
                        if fig.get("default")
                        else ""
                    )
                    out.append(
                        f"<tr><td>{t(name)}{tag}</td><td class=num>{_num(fig.get('value'))}</td>"
                        f"<td>{t(fig.get('unit', ''))}</td><td>{t(fig.get('source', ''))}</td></tr>"
                    )
                else:
                    out.append(
                        f"<tr><td>{t(name)}</td><td class=num>{_value(fig)}</td><td></td><td></td></tr>"
                    )
            out.append("</table>")
        if used:
            out.append(
                "<p class=warn>Defaults used: "
                + ", ".join(f'<span class="tag default">{t(d)}</span>' for d in used)
                + "</p>"
            )
    out.append("</div></div></section>")
    return "".join(out)


#: The robot values an assessment uses: (label, document key path, unit, defaults_used name).
_USED_FIGURES = (
    ("TCP speed", ("tcp_speed",), "m/s", "tcp_speed"),
    ("stopping time", ("stopping", "time"), "s", "stopping.time"),
    ("stopping distance", ("stopping", "distance"), "m", "stopping.distance"),
    ("payload", ("payload_kg",), "kg", "payload"),
    ("tool mass", ("tool", "mass"), "kg", None),
    ("tool edges", ("tool", "edges"), "", None),
)


def _robot_used_table(robot: Mapping, defaults_used) -> str:
    """The stop data, speed, payload and tool the assessment used, each marked as given in
    the layout or a default (the model's datasheet figures below are for reference only)."""
    rows = []
    for label, path, unit, default_name in _USED_FIGURES:
        value: object = robot
        for key in path:
            value = value.get(key) if isinstance(value, Mapping) else None
        if value is None:
            continue
        if default_name is not None and default_name in defaults_used:
            src = '<span class="tag default">default</span> not in the layout'
        else:
            src = "layout"
        cell = _num(value) if isinstance(value, (int, float)) else t(value)
        rows.append(
            f"<tr><td>{t(label)}</td><td class=num>{cell}</td><td>{t(unit)}</td><td>{src}</td></tr>"
        )
    if not rows:
        return ""
    return (
        "<table><tr><th>used in this assessment</th><th>value</th><th>unit</th><th>from</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def _plan(document, grids, origin, voxel_size, after_or_before) -> str:
    plan = floor_plan_svg(document, grids, origin, voxel_size, after_or_before)
    items = [
        ("#f1f3f5", "cell floor"),
        ("#cfe0f0", "access area (hatched)"),
        (REACH_COLOUR + "40", "reach envelope (floor projection, dashed)"),
        ("#d81b6033", "required scanner protective field (dashed)"),
        ("#ef8f0033", "scanner warning field (dotted)"),
        ("#17324d", "robot base"),
        ("#ffd54f", "installed safety device / its field (solid)"),
    ]
    items += [(OBJECT_STYLE[k][0], f"{k}") for k in ("table", "fixture", "fence")]
    items += [(level_colour(lv), f"hazard zone, residual {lv}") for lv in "abcde"]
    legend = "".join(f'<span><i style="background:{c}"></i>{t(label)}</span>' for c, label in items)
    notes = "".join(f"<li>{t(n)}</li>" for n in plan.notes)
    return (
        f"<section id=plan class=plan><h2>Floor plan</h2><div class=legend>{legend}</div>{plan.svg}"
        f"<ul class='tight note'>{notes}</ul></section>"
    )


def _viewer(scene) -> str:
    notes = "".join(f"<li>{t(n)}</li>" for n in scene.notes)
    return (
        "<section id=view3d class=viewer><h2>3D view</h2>"
        "<p class=note>Drag to orbit, shift-drag or right-drag to pan, wheel to zoom. "
        "Tick layers to show or hide them.</p><div id=cara-layers></div>"
        '<canvas id="cara-canvas" aria-label="3D view of the cell"></canvas>'
        '<div id="cara-fallback">The 3D view needs WebGL, which this browser does not offer. '
        "The floor plan and the tables hold the same information.</div>"
        f"<ul class='tight note'>{notes}</ul>"
        f'<script type="application/json" id="cara-scene">{script_json(scene.data)}</script>'
        "</section>"
    )


def _justification(params: Mapping | None, key: str) -> str:
    return t(justification_for(params, key))


def _metres(v) -> str:
    """Coordinates / lengths in metres rounded to the centimetre (what a 1-2 cm grid supports)."""
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_metres(x) for x in v) + "]"
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return f"{v:.2f}"
    return _value(v)


def _zone_rows(z: Mapping) -> str:
    regions = ", ".join(t(REGION_TITLES.get(r, r)) for r in z.get("body_regions") or []) or "—"
    vol = z.get("volume_m3")
    rows = [
        f"<tr><th>body regions</th><td>{regions}</td></tr>",
        f"<tr><th>access areas</th><td>{_value(z.get('areas') or []) if z.get('areas') else so.dash('no access area reaches it')}</td></tr>",
        f"<tr><th>volume</th><td>{f'{vol:.3g} m³' if isinstance(vol, (int, float)) else so.dash('not in the document')}</td></tr>",
        f"<tr><th>bounds</th><td>{_metres(z.get('bounds')) + ' m' if z.get('bounds') else so.dash('not in the document')}</td></tr>",
    ]
    for key, label, why in (
        ("height_range_m", "height range", "not in the document"),
        (
            "clamping_objects",
            "clamping objects",
            "none: no fixed object within the clamping distance",
        ),
        ("min_gap_m", "minimum gap", "no clamping: impact only"),
        ("nearest_approach_m", "nearest approach", "not in the document"),
    ):
        if key not in z:
            continue
        v = z[key]
        if v is None or v == []:
            cell = so.dash(why)
        elif key == "clamping_objects":
            cell = _value(v)
        else:
            cell = _metres(v) + " m"
        rows.append(f"<tr><th>{label}</th><td>{cell}</td></tr>")
    return "".join(rows)


def _risk_rows(b: Mapping, a: Mapping) -> str:
    """The scheme's parameters with human labels; internal fields hidden; the graph PLr only
    where the PLr differs from it."""
    keys = [k for k in _RISK_PARAMS if k in b or k in a]
    keys += [
        k
        for k in list(b) + list(a)
        if k not in keys
        and k not in HIDDEN_PARAMS
        and not isinstance((b.get(k) if k in b else a.get(k)), (dict, list))
    ]
    out = [
        "<table><tr><th>parameter</th><th>before</th><th>reason</th>"
        "<th>after</th><th>reason</th></tr>"
    ]
    level_keys = ("plr", "sil", "band", "level")
    for k in dict.fromkeys(keys):

        def cell(params, k=k):
            if not params:
                return so.dash("no estimate")
            v = params.get(k)
            if v is None:
                return so.dash("not set")
            return _level(v) if k in level_keys else t(class_label(v))

        def why(params, k=k):
            text = _justification(params, k)
            if text or not params or k not in level_keys:
                return text
            return '<span class="note">from the parameters above</span>'

        out.append(
            f"<tr><th>{t(PARAM_LABELS.get(k, k))}</th><td>{cell(b)}</td><td>{why(b)}</td>"
            f"<td>{cell(a)}</td><td>{why(a)}</td></tr>"
        )
    out.append("</table>")
    for params, when in ((b, "before"), (a, "after")):
        g, plr = params.get("graph_plr"), params.get("plr")
        if g is not None and plr is not None and g != plr:
            out.append(
                f"<p class=note>{when}: the risk graph gives PL {t(g)}; PLr {t(plr)} after the "
                "adjustment stated in the reasons.</p>"
            )
        std = params.get("standard")
        if std:
            out.append(f"<p class=note>{when}: estimated by {t(std)}.</p>")
    return "".join(out)


def _other_reasons(params: Mapping, keys) -> list[str]:
    """Justification entries not tied to a parameter row (rule trail, adjustments)."""
    j = params.get("justification") or []
    values = [str(params.get(k)) for k in keys if params.get(k) is not None]
    return [str(x) for x in j if not any(str(x).startswith(f"{v}:") for v in values)]


def _hazards(document: Mapping, before, after) -> str:
    risks = {rk["hazard_zone"]: rk for rk in document.get("risks") or []}
    measures = {m["id"]: m for m in document.get("measures") or []}
    sfs = so.zone_safety_functions(document)
    findings: dict[str, list] = {}
    for f in document.get("findings") or []:
        if isinstance(f, Mapping) and f.get("hazard_zone"):
            findings.setdefault(str(f["hazard_zone"]), []).append(f)
    out = ["<section id=hazards><h2>Hazards</h2>"]
    for i, z in enumerate(document["hazard_zones"]):
        zid = z["id"]
        lv = after.get(zid) or before.get(zid)
        tasks = so.hazard_tasks(document, z)
        out.append(
            f'<div class="hazard" id="hazard-{i}" style="border-left-color:{level_colour(lv)}">'
            f"<h3>H{i + 1} {t(zid)} — {t(z['type'])} <span class=note>robot {t(z['robot'])}</span> "
            f"{_level(before.get(zid))} → {_level(after.get(zid))}</h3>"
            f'<p><a href="#{zone_anchor(i)}">show on plan</a> · <a href="#risk-{i}">risk table</a> · '
            f'<a href="#view3d" class="noprint" data-cara-highlight="{t(zid)}">highlight in 3D</a></p>'
            "<table>"
            f"<tr><th>task / activity</th><td>{'<br>'.join(t(x) for x in tasks) or so.dash('no task or area for this robot')}</td></tr>"
            + _zone_rows(z)
        )
        out.append("</table>")
        rk = risks.get(zid)
        if rk is None:
            out.append("<p class=warn>No risk estimate for this zone in the document.</p>")
        else:
            b, a = rk.get("before") or {}, rk.get("after") or {}
            out.append(_risk_rows(b, a))
            for params, when in ((b, "before"), (a, "after")):
                rest = _other_reasons(params, _RISK_PARAMS)
                if rest:
                    items = "".join(f"<li>{t(humanise(x))}</li>" for x in rest)
                    out.append(
                        f"<p><b>Further reasons ({when}):</b></p><ul class=tight>{items}</ul>"
                    )
            if isinstance(rk.get("clamping_ok"), Mapping):
                out.append(
                    "<h4>Clamping (quasi-static contact)</h4>" + _quantity(rk["clamping_ok"])
                )
            res = rk.get("residual")
            if isinstance(res, Mapping) and res.get("text"):
                out.append(
                    f"<p><b>Residual risk</b> ({t(res.get('standard', ''))} "
                    f"{t(res.get('clause', ''))}): {t(res['text'])}</p>"
                )
            links = []
            for mid in rk.get("measures") or []:
                m = measures.get(mid)
                if m is None:
                    links.append(
                        f"<li class=warn>Measure <code>{t(mid)}</code> is not in the document.</li>"
                    )
                else:
                    links.append(
                        f'<li><a href="#measure-{t(mid)}">{t(m.get("title") or measure_kind_label(m.get("kind")))}</a> '
                        f"<span class=note>({t(mid)})</span></li>"
                    )
            if links:
                out.append(f"<h4>Measures</h4><ul class=tight>{''.join(links)}</ul>")
            out.append(so.titled_list("Needs attention", rk.get("attention") or [], "warn"))
        if sfs.get(zid):
            out.append("<h4>Safety functions</h4><p>" + so._sf_cell(sfs[zid]) + "</p>")
        fs = findings.get(zid, [])
        if fs:
            out.append("<h4>Findings</h4><ul class=tight>")
            for f in fs:
                out.append(
                    f"<li>{t(humanise(f.get('text', '')))} <span class=note>({t(f.get('rule'))}; "
                    f"{t(f.get('standard', ''))} {t(f.get('clause', ''))})</span></li>"
                )
            out.append("</ul>")
        out.append("</div>")
    out.append("</section>")
    return "".join(out)


def _assumption(a) -> str:
    """One ``assumptions[]`` entry, ``{text, source, unverified}``."""
    flag = ' <span class="tag unverified">unverified</span>' if a.get("unverified") else ""
    src = f" <span class=note>(source: {t(a.get('source'))})</span>" if a.get("source") else ""
    return f"{t(a.get('text', ''))}{src}{flag}"


def _lists(document: Mapping, report_notes: Sequence[str]) -> str:
    out = ["<section id=findings><h2>Findings</h2>"]
    fs = [f for f in document.get("findings") or [] if isinstance(f, Mapping)]
    if fs:
        out.append(
            "<table><tr><th>rule</th><th>standard</th><th>clause</th><th>zone</th><th>finding</th><th>facts</th></tr>"
        )
        for f in fs:
            out.append(
                f"<tr><td><code>{t(f.get('rule'))}</code></td><td>{t(f.get('standard', ''))}</td>"
                f"<td>{t(f.get('clause', ''))}</td><td>{t(f.get('hazard_zone') or '—')}</td>"
                f"<td>{t(f.get('text', ''))}</td><td>{_value(f.get('facts') or {})}</td></tr>"
            )
        out.append("</table>")
    else:
        out.append("<p>No findings.</p>")
    out.append("</section><section id=measures><h2>Measures</h2>")
    for m in document["measures"]:
        out.append(_measure(m, anchor=True))
    out.append("</section><section id=assumptions><h2>Assumptions, defaults and warnings</h2>")
    out.append("<h3>Assumptions</h3><ul class=tight>")
    out.extend(f"<li>{_assumption(a)}</li>" for a in document.get("assumptions") or [])
    pop = document.get("population")
    if isinstance(pop, Mapping) and pop.get("source"):
        out.append(f"<li>Statures of the people considered from: {t(pop['source'])}</li>")
    out.append("</ul><h3>Defaults used</h3><ul class=tight>")
    any_default = False
    for r in document.get("robots") or []:
        for d in (r.get("model") or {}).get("defaults_used") or []:
            any_default = True
            out.append(f"<li><code>{t(r['id'])}</code>: {t(d)}</li>")
    if not any_default:
        out.append("<li>none</li>")
    out.append("</ul><h3>Warnings</h3><ul class=tight>")
    warnings = document.get("warnings") or []
    out.extend(f"<li class=warn>{t(w)}</li>" for w in warnings)
    if not warnings:
        out.append("<li>none</li>")
    out.append("</ul><h3>How this report approximates</h3><ul class=tight>")
    out.extend(f"<li>{t(n)}</li>" for n in report_notes)
    out.append("</ul></section><section id=standards><h2>Standards applied</h2>")
    out.append("<table><tr><th>standard</th><th>edition</th><th>unverified values</th></tr>")
    for s in document.get("standards") or []:
        if isinstance(s, Mapping):
            uv = s.get("unverified_values") or []
            cell = "".join(f'<span class="tag unverified">{t(v)}</span>' for v in uv) or "none"
            out.append(
                f"<tr><td>{t(s.get('id'))}</td><td>{t(s.get('edition', '?'))}</td><td>{cell}</td></tr>"
            )
    out.append("</table>")
    unverified = [
        (m["id"], q)
        for m in document["measures"]
        for q in m.get("quantities") or []
        if isinstance(q, Mapping) and q.get("unverified")
    ]
    out.append("<h3>Unverified computed values</h3>")
    if unverified:
        out.append(
            "<table><tr><th>measure</th><th>quantity</th><th>value</th><th>standard</th></tr>"
        )
        for mid, q in unverified:
            out.append(
                f"<tr><td>{t(mid)}</td><td>{t(q.get('name'))} {t(q.get('title', ''))}</td>"
                f"<td class=num>{_num(q.get('value'))} {t(q.get('unit', ''))}</td>"
                f"<td>{t(q.get('standard', ''))} {t(q.get('clause', ''))}</td></tr>"
            )
        out.append("</table>")
    else:
        out.append("<p>None of the computed quantities is marked unverified.</p>")
    out.append("</section>")
    return "".join(out)


def render_report(
    document: Mapping,
    grids: Mapping[str, np.ndarray] | None = None,
    origin: Sequence[float] | np.ndarray | None = None,
    voxel_size: float | None = None,
    *,
    max_quads: int = DEFAULT_MAX_QUADS,
    file: str | Path | None = None,
) -> str:
    """The report page for ``document`` (an ``assessment.json`` dict) as one HTML string.

    grids : {name: (nx, ny, nz) bool} -- ``<robot>_reach`` and ``<zone id>`` grids from
        ``zones.npz``, or None (zones and reach then drawn from their bounds).
    origin : (3,) metres, cell frame, lower corner of voxel (0, 0, 0); voxel_size : metres.
    max_quads : budget of boundary rectangles in the 3D view (keeps the file small).
    file : the document's path, used in error messages only.

    Raises :class:`~cara.report.document.AssessmentError` if a required field is missing.
    """
    check_document(document, file=file)
    grids, o, vs = check_grids(grids, origin, voxel_size)
    before, after = _levels(document)
    residual = {
        z["id"]: after.get(z["id"]) or before.get(z["id"]) for z in document["hazard_zones"]
    }
    scene = build_scene(document, grids, o, vs, residual, max_quads=max_quads)
    layout = document["layout"]
    generated = document.get("generated") or "unknown"
    title = f"Risk assessment: {layout['name']}"
    report_notes = [
        "The report renders the assessment document as written; it computes no risk, "
        "distance or speed.",
        "Zone colours show the residual risk (after measures; before, where no after is given).",
        *scene.notes,
    ]
    meta = (
        f"layout <code>{t(layout.get('path', ''))}</code> · sha256 <code>{t(layout['sha256'])}</code>"
        f"<br>cara {t(document.get('cara_version', '?'))} · generated {t(generated)} · "
        f"schema {t(document['schema'])}"
    )
    res = (document.get("assessment") or {}).get("resolution")
    if res is not None:
        meta += f" · resolution {_num(res)} m"
    parts = [
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">",
        '<link rel="icon" href="data:,">',
        f"<title>{t(title)}</title><style>{_asset('report.css')}</style></head><body>",
        f'<header class="top"><h1>{t(title)}</h1><div class="meta">{meta}</div></header>',
        '<nav class="toc"><a href="#cover">Cover</a><a href="#revisions">Revisions</a>'
        '<a href="#summary">Summary</a><a href="#risktable">Risk table</a>'
        '<a href="#safetyfunctions">Safety functions</a><a href="#plan">Floor plan</a>'
        '<a href="#view3d">3D view</a><a href="#hazards">Hazards</a>'
        '<a href="#verification">Verification</a><a href="#findings">Findings</a>'
        '<a href="#measures">Measures</a><a href="#validation">Validation plan</a>'
        '<a href="#residual">Residual risks</a><a href="#assumptions">Assumptions</a>'
        '<a href="#standards">Standards</a></nav><main>',
        so.cover(document),
        so.revision_history(document),
        _summary(document, before, after),
        so.risk_table(document),
        so.safety_function_table(document),
        _plan(document, grids, o, vs, residual),
        _viewer(scene),
        static_view(document, residual),
        _hazards(document, before, after),
        verification_section(document),
        _lists(document, report_notes),
        so.validation_plan(document),
        so.residual_and_information(document),
        f"<footer>Layout sha256 {t(layout['sha256'])} · cara {t(document.get('cara_version', '?'))}"
        f" · assessed {t(generated)}</footer></main>",
        f"<script>{_asset('viewer.js')}</script></body></html>",
    ]
    return "".join(parts)


def write_report(
    path: str | Path,
    document: Mapping,
    grids: Mapping[str, np.ndarray] | None = None,
    origin: Sequence[float] | np.ndarray | None = None,
    voxel_size: float | None = None,
    **kwargs,
) -> Path:
    """Render and write report.html atomically (see :func:`render_report`); returns the path."""
    html = render_report(document, grids, origin, voxel_size, **kwargs)
    path = Path(path)
    atomic_write_text(path, html)
    return path
