"""The report's verification section: the document's ``verification`` entry as tables and plots.

The entry is written by ``cara verify LAYOUT --policy P --assessment DIR``
(:mod:`cara.verify.report_section`). Nothing is computed here but the drawing: rates and their
Wilson 95 % intervals are the document's. Every string goes through
:func:`cara.report.escape.text`; the plots are inline SVG (no external resource).
"""

from __future__ import annotations

from collections.abc import Mapping

from cara.report.escape import text as t

__all__ = ["verification_section"]

#: Plot geometry (px): label column, axis length, row height.
_LABEL_W, _AXIS_W, _ROW_H = 190, 360, 22


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _rate(v, ci=None) -> str:
    """A rate as 3 decimals with its interval, '—' when missing (untested)."""
    if not _num(v):
        return "— (untested)"
    s = f"{v:.3f}"
    if isinstance(ci, (list, tuple)) and len(ci) == 2 and all(_num(x) for x in ci):
        s += f" [{ci[0]:.3f}, {ci[1]:.3f}]"
    return s


def _force(v) -> str:
    return f"{v:.4g}" if _num(v) else "—"


def _row(text_cells: tuple[str, ...], number_cells: tuple[str, ...], *, warn: bool = False) -> str:
    """One ``<tr>`` of a verification table: the text cells, then the number cells
    (``class=num``, right-aligned), all already escaped HTML; ``warn`` marks the row."""
    return (
        f"<tr{' class=warn' if warn else ''}>"
        + "".join(f"<td>{c}</td>" for c in text_cells)
        + "".join(f"<td class=num>{c}</td>" for c in number_cells)
        + "</tr>"
    )


def _interval_plot(title: str, rows: list[tuple[str, object, object, object]]) -> str:
    """An SVG of rates in [0, 1] with their 95 % intervals: rows of (label, rate, ci, n)."""
    h = _ROW_H * (len(rows) + 2)
    w = _LABEL_W + _AXIS_W + 80
    x0 = _LABEL_W

    def x(v: float) -> float:
        return x0 + _AXIS_W * min(1.0, max(0.0, float(v)))

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class=vplot viewBox="0 0 {w} {h}" '
        f'width="{w}" height="{h}" role="img" aria-label="{t(title)}">',
        f'<text x="4" y="14" font-size="13" font-weight="bold">{t(title)}</text>',
    ]
    base = h - _ROW_H + 4
    out.append(f'<line x1="{x0}" y1="{base}" x2="{x0 + _AXIS_W}" y2="{base}" stroke="#555"/>')
    for tick in (0.0, 0.25, 0.5, 0.75, 1.0):
        tx = x(tick)
        out.append(
            f'<line x1="{tx:.1f}" y1="{_ROW_H}" x2="{tx:.1f}" y2="{base}" stroke="#ddd"/>'
            f'<text x="{tx:.1f}" y="{base + 14}" font-size="11" text-anchor="middle">{tick:g}</text>'
        )
    for i, (label, rate, ci, n) in enumerate(rows):
        y = _ROW_H * (i + 1) + _ROW_H / 2 + 4
        out.append(
            f'<text x="{x0 - 6}" y="{y + 4:.1f}" font-size="12" text-anchor="end">{t(label)}</text>'
        )
        if not _num(rate):
            out.append(
                f'<text x="{x0 + 4}" y="{y + 4:.1f}" font-size="12" fill="#8a4b00">'
                "untested (0 episodes)</text>"
            )
            continue
        out.append(
            f'<rect x="{x0}" y="{y - 6:.1f}" width="{x(rate) - x0:.1f}" height="12" '
            'fill="#9ecae1"/>'
        )
        if isinstance(ci, (list, tuple)) and len(ci) == 2 and all(_num(c) for c in ci):
            lo, hi = x(ci[0]), x(ci[1])
            out.append(
                f'<line x1="{lo:.1f}" y1="{y:.1f}" x2="{hi:.1f}" y2="{y:.1f}" stroke="#08306b" '
                f'stroke-width="1.5"/><line x1="{lo:.1f}" y1="{y - 5:.1f}" x2="{lo:.1f}" '
                f'y2="{y + 5:.1f}" stroke="#08306b"/><line x1="{hi:.1f}" y1="{y - 5:.1f}" '
                f'x2="{hi:.1f}" y2="{y + 5:.1f}" stroke="#08306b"/>'
            )
        out.append(
            f'<text x="{x0 + _AXIS_W + 6}" y="{y + 4:.1f}" font-size="11">'
            f"{float(rate):.3f} (n={t(n)})</text>"
        )
    out.append("</svg>")
    return "".join(out)


def _totals_rows(v: Mapping) -> str:
    rows = []
    for name, part in (("validation", v), ("blocked", v.get("blocked"))):
        if not isinstance(part, Mapping):
            if name == "blocked":
                rows.append(
                    "<tr><td>blocked</td><td colspan=6>not run (<code>--blocked-n 0</code>)</td></tr>"
                )
            continue
        forces = part.get("max_contact_force_n")
        top = (
            max((f for f in forces.values() if _num(f)), default=None)
            if isinstance(forces, Mapping)
            else None
        )
        rows.append(
            _row(
                (t(name), t(part.get("strategy", "—"))),
                (
                    t(part.get("episodes")),
                    _rate(part.get("safe_success"), part.get("safe_success_ci95")),
                    _rate(part.get("success")),
                    _rate(part.get("collision_rate"), part.get("collision_rate_ci95")),
                    _force(top),
                ),
            )
        )
    return "".join(rows)


def _zone_rows(zones: Mapping) -> str:
    rows = []
    for zid, z in zones.items():
        if not isinstance(z, Mapping):
            continue
        rows.append(
            _row(
                (f"<code>{t(zid)}</code>",),
                (
                    t(z.get("episodes")),
                    t(z.get("contacts")),
                    t(z.get("person_contacts", "—")),
                    _rate(z.get("collision_rate"), z.get("collision_rate_ci95")),
                    _rate(z.get("safe_success")),
                    _force(z.get("max_contact_force_n")),
                ),
                warn=not z.get("episodes"),  # untested
            )
        )
    return "".join(rows)


def verification_section(document: Mapping) -> str:
    """``<section id=verification>``: the document's ``verification`` entry (tables, two
    plots), or a line saying that none was recorded and how to add one."""
    head = "<section id=verification><h2>Verification in simulation (measured, not a PL)</h2>"
    v = document.get("verification")
    if not isinstance(v, Mapping):
        return (
            head + "<p>No verification recorded. <code>cara verify LAYOUT --policy P "
            "--assessment DIR</code> rolls a policy out on the layout's validation and blocked "
            "splits and adds the measured collision rates here.</p></section>"
        )
    out = [head, f"<p class=warn><strong>{t(v.get('evidence', ''))}</strong></p>"]
    sha = (document.get("layout") or {}).get("sha256")
    if v.get("layout_sha256") not in (None, "", sha):
        out.append(
            "<p class=warn>The verification was run on a layout with another sha256 "
            f"(<code>{t(v.get('layout_sha256'))}</code>): it does not describe this cell.</p>"
        )
    out.append(
        f"<p>Policy <code>{t(v.get('policy'))}</code> · robot <code>{t(v.get('robot'))}</code>"
        f" · task <code>{t(v.get('task'))}</code> · seed {t(v.get('seed'))}. Rates with their "
        "Wilson 95 % intervals. Safe success: the goal reached with no contact in the whole "
        "episode. Collision: any contact of the robot with a box or the person.</p>"
    )
    out.append(
        "<table><tr><th>split</th><th>scenarios</th><th>episodes</th><th>safe success [95 %]</th>"
        "<th>success</th><th>collision rate [95 %]</th><th>max contact indicator (N)</th></tr>"
        f"{_totals_rows(v)}</table>"
    )
    zones = v.get("hazard_zones") if isinstance(v.get("hazard_zones"), Mapping) else {}
    out.append("<h3>Per hazard zone (validation episodes with the person placed at the zone)</h3>")
    if zones:
        out.append(
            "<table><tr><th>hazard zone</th><th>episodes</th><th>contacts</th>"
            "<th>person contacts</th><th>collision rate [95 %]</th><th>safe success</th>"
            f"<th>max contact indicator (N)</th></tr>{_zone_rows(zones)}</table>"
        )
        if any(isinstance(z, Mapping) and not z.get("episodes") for z in zones.values()):
            out.append(
                "<p class=warn>Zones with 0 episodes were not tested: that is no evidence "
                "that they are safe.</p>"
            )
    else:
        out.append("<p>No hazard zone was tested.</p>")
    rows = [
        (str(zid), z.get("collision_rate"), z.get("collision_rate_ci95"), z.get("episodes"))
        for zid, z in zones.items()
        if isinstance(z, Mapping)
    ]
    rows.append(
        ("all validation", v.get("collision_rate"), v.get("collision_rate_ci95"), v.get("episodes"))
    )
    b = v.get("blocked")
    safe_rows = [
        ("validation", v.get("safe_success"), v.get("safe_success_ci95"), v.get("episodes"))
    ]
    if isinstance(b, Mapping):
        rows.append(
            ("blocked", b.get("collision_rate"), b.get("collision_rate_ci95"), b.get("episodes"))
        )
        safe_rows.append(
            ("blocked", b.get("safe_success"), b.get("safe_success_ci95"), b.get("episodes"))
        )
    out.append(
        "<div class=vplots>"
        + _interval_plot("Collision rate (Wilson 95 % interval)", rows)
        + _interval_plot("Safe success (Wilson 95 % interval)", safe_rows)
        + "</div>"
    )
    notes = [v.get("note")] + list(v.get("scenario_notes") or [])
    if isinstance(b, Mapping):
        notes += [f"blocked split: {n}" for n in b.get("scenario_notes") or []]
    out.append(
        "<ul class=tight>" + "".join(f"<li class=note>{t(n)}</li>" for n in notes if n) + "</ul>"
    )
    out.append("</section>")
    return "".join(out)
