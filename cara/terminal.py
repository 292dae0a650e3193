"""Terminal output of the CLI: step progress with timings, and summary tables."""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TextIO

__all__ = ["Progress", "table", "print_summary"]


@dataclass
class Progress:
    """Prints ``name ... 0.42 s`` for each long step (to stderr by default)."""

    enabled: bool = True
    stream: TextIO = sys.stderr

    @contextlib.contextmanager
    def step(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        if self.enabled:
            self.stream.write(f"  {name} ...")
            self.stream.flush()
        try:
            yield
        except BaseException:
            if self.enabled:
                self.stream.write(" failed\n")
            raise
        if self.enabled:
            self.stream.write(f" {time.perf_counter() - t0:.2f} s\n")
            self.stream.flush()


def table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A plain-text table with columns padded to their widest cell."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _regions(ids) -> str:
    from cara.body import BODY_REGIONS

    ids = list(ids)
    if not ids:
        return "-"
    if len(ids) == len(BODY_REGIONS):
        return "all 12"
    text = ", ".join(ids)
    return text if len(text) <= 40 else f"{len(ids)}: " + ", ".join(i.split("_")[0] for i in ids)


def _headline(m) -> str:
    """The one number of a measure a reader looks for first."""
    p = m.get("parameters", {})
    if m["kind"] == "ssm" and "field_depth_m" in p:
        return f"protective field depth {p['field_depth_m']:.2f} m"
    if "reduced_speed_m_s" in p:
        return f"TCP speed <= {p['reduced_speed_m_s']:.2f} m/s"
    if m["kind"] == "axis_limits":
        chk = p.get("geometry_check") or {}
        if chk.get("confirmed"):
            return f"{chk['joint']} in [{chk['lower_deg']:.0f}, {chk['upper_deg']:.0f}] deg (confirmed)"
        return "not feasible" if chk else str(p.get("status", ""))[:50]
    q = (m.get("quantities") or [{}])[0]
    if q.get("value") is not None:
        return f"{q.get('name')} = {q['value']:.4g} {q.get('unit', '')}"
    return ""


def print_summary(result, paths: dict, stream: TextIO = sys.stdout) -> None:
    """Hazards, risks and measures of an assessment as terminal tables."""
    doc = result.document
    stream.write(f"\n{doc['layout']['name']}  (layout sha256 {doc['layout']['sha256'][:12]})\n")
    for r in doc.get("robots", []):
        stream.write(
            f"  robot {r['id']}: reach {r['reach']['volume_m3']:.2f} m3 "
            f"(dilation bound {r['reach']['dilation_m'] * 1000:.1f} mm)\n"
        )
    stream.write("\n")
    risks = {r["hazard_zone"]: r for r in doc.get("risks", [])}
    key = result.risk_key
    rows = []
    for z in doc.get("hazard_zones", []):
        r = risks.get(z["id"], {})
        rows.append(
            [
                z["id"],
                z["type"],
                _regions(z["body_regions"]),
                f"{z['volume_m3']:.3f}",
                r.get("before", {}).get(key, "-"),
                r.get("after", {}).get(key, "-"),
                len(r.get("measures", [])),
            ]
        )
    stream.write(
        table(
            ["hazard zone", "type", "body regions", "m3", f"{key} before", "after", "measures"],
            rows,
        )
        + "\n\n"
    )
    if doc.get("measures"):
        mrows = [[m["id"], m["kind"], _headline(m)] for m in doc["measures"]]
        stream.write(table(["measure", "kind", "result"], mrows) + "\n\n")
    n_warn = len(doc.get("warnings", []))
    if n_warn:
        stream.write(f"{n_warn} warning(s): see the report\n")
    for name, p in paths.items():
        stream.write(f"{name}: {p}\n")
