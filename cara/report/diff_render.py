"""``cara diff`` output: a terminal table and a self-contained HTML page of an AssessmentDiff."""

from __future__ import annotations

from importlib import resources

from cara.report.diff import AssessmentDiff, ZoneChange
from cara.report.escape import text as t
from cara.report.levels import level_colour

__all__ = ["format_diff_text", "render_diff_html", "summary_line"]


def summary_line(diff: AssessmentDiff) -> str:
    """``1 appeared, 0 disappeared, 2 changed (1 in risk, 1 in place or extent), 3 unchanged;
    2 measures to revise; 1 layout input changed`` (and ``; 3 verification figures changed``
    when the verification sections differ)."""
    n_in = len(diff.inputs)
    n_v = len(diff.verification)
    return (
        f"{len(diff.appeared)} appeared, {len(diff.disappeared)} disappeared, "
        f"{len(diff.changed)} changed ({len(diff.risk_changed)} in risk, "
        f"{len(diff.reshaped)} in place or extent), {len(diff.by_status('same'))} unchanged; "
        f"{len(diff.measures)} measures to revise; "
        f"{n_in} layout input{'' if n_in == 1 else 's'} changed"
        + (f"; {n_v} verification figure{'' if n_v == 1 else 's'} changed" if n_v else "")
    )


def _lv(v: str | None) -> str:
    return "-" if v is None else str(v)


def _risk(z: ZoneChange) -> tuple[str, str]:
    old = f"{_lv(z.old_before)}→{_lv(z.old_after)}" if z.old_id is not None else ""
    new = f"{_lv(z.new_before)}→{_lv(z.new_after)}" if z.new_id is not None else ""
    return old, new


def _table(rows: list[list[str]]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    out = []
    for k, r in enumerate(rows):
        out.append("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
        if k == 0:
            out.append("  ".join("-" * w for w in widths))
    return out


def format_diff_text(diff: AssessmentDiff) -> str:
    """Plain-text report: summary line, hazards table, measures to revise."""
    lines = [
        f"old: {diff.old_layout.get('name')} (sha256 {str(diff.old_layout.get('sha256'))[:12]})",
        f"new: {diff.new_layout.get('name')} (sha256 {str(diff.new_layout.get('sha256'))[:12]})",
        f"hazards: {summary_line(diff)}",
        "verdict: "
        + ("identical (exit 0)" if diff.identical else "the assessments differ (exit 1)"),
    ]
    if diff.robots_added or diff.robots_removed:
        lines.append(
            f"robots: added {', '.join(diff.robots_added) or '-'}; "
            f"removed {', '.join(diff.robots_removed) or '-'}"
        )
    rows = [["status", "zone", "robot", "type", "old risk", "new risk", "matched by", "details"]]
    for z in diff.zones:
        old, new = _risk(z)
        rows.append([z.status, z.id, z.robot, z.type, old, new, z.match, "; ".join(z.details)])
    lines += ["", "Hazard zones (risk before→after measures)", *_table(rows)]
    if diff.inputs:
        lines += ["", "Layout inputs that changed"] + [f"  {c}" for c in diff.inputs]
    if diff.measures:
        lines += ["", "Measures that must change"]
        for m in diff.measures:
            lines.append(f"  {m.status:<12} {m.id} ({m.kind})")
            for q in m.quantities:
                lines.append(f"      {q.describe()}")
            for p in m.parameters:
                lines.append(f"      {p}")
    if diff.verification:
        lines += ["", "Verification in simulation (measured, not a PL)"]
        lines += [f"  {c.describe()}" for c in diff.verification]
    return "\n".join(lines) + "\n"


def _level(v: str | None) -> str:
    if v is None:
        return "–"
    return f'<span class="level" style="background:{level_colour(v)}">{t(v)}</span>'


def _significance(sig: bool | None) -> str:
    if sig is None:
        return ""
    return "95 % intervals disjoint" if sig else "95 % intervals overlap"


def render_diff_html(diff: AssessmentDiff) -> str:
    """A self-contained HTML page of ``diff`` (inline CSS, no script, everything escaped)."""
    css = resources.files("cara.report").joinpath("assets", "report.css").read_text("utf-8")
    o, n = diff.old_layout, diff.new_layout
    title = f"Assessment diff: {o.get('name')} → {n.get('name')}"
    rows = []
    for z in diff.zones:
        rows.append(
            f"<tr><td>{t(z.status)}</td><td><code>{t(z.id)}</code></td><td>{t(z.robot)}</td>"
            f"<td>{t(z.type)}</td><td>{_level(z.old_before)} → {_level(z.old_after)}</td>"
            f"<td>{_level(z.new_before)} → {_level(z.new_after)}</td><td>{t(z.match)}</td>"
            f"<td>{'<br>'.join(t(d) for d in z.details)}</td></tr>"
        )
    meas = []
    for m in diff.measures:
        items = [q.describe() for q in m.quantities] + list(m.parameters)
        meas.append(
            f"<tr><td>{t(m.status)}</td><td><code>{t(m.id)}</code></td><td>{t(m.kind)}</td>"
            f"<td>{'<br>'.join(t(i) for i in items)}</td></tr>"
        )
    robots = ""
    if diff.robots_added or diff.robots_removed:
        robots = (
            f"<p>Robots added: {t(', '.join(diff.robots_added) or '–')}; removed: "
            f"{t(', '.join(diff.robots_removed) or '–')}</p>"
        )
    return (
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>"
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        'style-src \'unsafe-inline\'"><link rel="icon" href="data:,">'
        f"<title>{t(title)}</title><style>{css}</style></head><body>"
        f'<header class="top"><h1>{t(title)}</h1><div class="meta">old sha256 '
        f"<code>{t(o.get('sha256'))}</code><br>new sha256 <code>{t(n.get('sha256'))}</code>"
        "</div></header><main>"
        f"<h2>Hazard zones</h2><p>{t(summary_line(diff))}.</p>{robots}"
        "<table><tr><th>status</th><th>zone</th><th>robot</th><th>type</th><th>old risk</th>"
        "<th>new risk</th><th>matched by</th><th>details</th></tr>"
        + "".join(rows)
        + "</table><h2>Measures that must change</h2>"
        + (
            "<table><tr><th>status</th><th>measure</th><th>kind</th><th>what changes</th></tr>"
            + "".join(meas)
            + "</table>"
            if meas
            else "<p>None.</p>"
        )
        + "<h2>Layout inputs that changed</h2>"
        + (
            "<ul>" + "".join(f"<li><code>{t(c)}</code></li>" for c in diff.inputs) + "</ul>"
            if diff.inputs
            else "<p>None.</p>"
        )
        + "<h2>Verification in simulation (measured, not a PL)</h2>"
        + (
            "<table><tr><th>scope</th><th>figure</th><th>old</th><th>new</th><th>change</th></tr>"
            + "".join(
                f"<tr><td>{t(c.scope)}</td><td>{t(c.item)}</td><td>{t(c.old)}</td>"
                f"<td>{t(c.new)}</td><td>{t(_significance(c.significant))}</td></tr>"
                for c in diff.verification
            )
            + "</table>"
            if diff.verification
            else "<p>No change.</p>"
        )
        + "</main></body></html>"
    )
