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


def print_summary(result, paths: dict, stream: TextIO = sys.stdout) -> None:
    """Hazards, risks and measures of an assessment as terminal tables."""
    doc = result.document
    stream.write(f"\n{doc['layout']['name']}  (layout sha256 {doc['layout']['sha256'][:12]})\n\n")
    risks = {r["hazard_zone"]: r for r in doc.get("risks", [])}
    rows = []
    key = result.risk_key
    for z in doc.get("hazard_zones", []):
        r = risks.get(z["id"], {})
        before = r.get("before", {}).get(key, "-")
        after = r.get("after", {}).get(key, "-")
        rows.append(
            [
                z["id"],
                z["type"],
                ", ".join(z["body_regions"]) or "-",
                f"{z['volume_m3']:.3f}",
                before,
                after,
                ", ".join(r.get("measures", [])) or "-",
            ]
        )
    stream.write(
        table(
            ["hazard zone", "type", "body regions", "m3", f"{key} before", "after", "measures"],
            rows,
        )
        + "\n\n"
    )
    for w in doc.get("warnings", []):
        stream.write(f"warning: {w}\n")
    for name, p in paths.items():
        stream.write(f"{name}: {p}\n")
