"""cara.report: renders the assessment document and its voxel grids; computes nothing.

- :func:`render_report` / :func:`write_report`: the self-contained ``report.html``.
- :func:`diff_assessments`: what changed between two assessments (``cara diff``).
- :func:`load_assessment`, :func:`load_grids`: read ``assessment.json`` / ``zones.npz``.
"""

from cara.report.diff import AssessmentDiff, diff_assessments
from cara.report.document import AssessmentError, check_document, load_assessment, load_grids
from cara.report.files import write_report_from_files
from cara.report.html import render_report, write_report

__all__ = [
    "AssessmentDiff",
    "AssessmentError",
    "diff_assessments",
    "write_report_from_files",
    "check_document",
    "load_assessment",
    "load_grids",
    "render_report",
    "write_report",
]
