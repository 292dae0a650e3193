"""Re-render a report from the files ``cara assess`` wrote (assessment.json, zones.npz)."""

from __future__ import annotations

from pathlib import Path

from cara.report.document import load_assessment, load_grids, resolve_assessment_path
from cara.report.html import write_report

__all__ = ["write_report_from_files"]


def write_report_from_files(
    assessment: str | Path, zones: str | Path | None = None, out: str | Path | None = None
) -> Path:
    """Write report.html from an assessment.json (or report folder) and its zones.npz.

    zones : defaults to ``zones.npz`` beside the assessment, if that file exists.
    out : defaults to ``report.html`` beside the assessment. Returns the path written.
    """
    path = resolve_assessment_path(assessment)
    document = load_assessment(path)
    if zones is None and (path.parent / "zones.npz").is_file():
        zones = path.parent / "zones.npz"
    grids = origin = voxel_size = None
    if zones is not None:
        grids, origin, voxel_size = load_grids(zones)
    out = Path(out) if out is not None else path.parent / "report.html"
    return write_report(out, document, grids, origin, voxel_size, file=path)
