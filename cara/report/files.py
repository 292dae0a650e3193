"""Re-render a report from the files ``cara assess`` wrote (assessment.json, zones.npz)."""

from __future__ import annotations

from pathlib import Path

from cara.report.html import write_report
from cara.report.outputs import read_outputs

__all__ = ["write_report_from_files"]


def write_report_from_files(
    assessment: str | Path, zones: str | Path | None = None, out: str | Path | None = None
) -> Path:
    """Write report.html from an assessment.json (or report folder) and its zones.npz.

    zones : defaults to ``zones.npz`` beside the assessment, if that file exists.
    out : defaults to ``report.html`` beside the assessment. Returns the path written.
    """
    files = read_outputs(assessment, zones)
    path = files.document_path
    out = Path(out) if out is not None else path.parent / "report.html"
    return write_report(out, files.document, files.grids, files.origin, files.voxel_size, file=path)
