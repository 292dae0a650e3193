"""The one reader of what ``cara assess`` wrote into a folder: ``assessment.json`` (the checked
document, :func:`cara.report.document.load_assessment`) and ``zones.npz`` (the grids,
:func:`cara.geometry.grid.read_grids_file`), for ``cara scenarios --zones``, ``cara verify
--zones / --assessment``, ``cara train`` on a layout and ``cara report``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara.report.document import AssessmentError, load_assessment, load_grids
from cara.report.document import resolve_assessment_path as _resolve

__all__ = ["AssessmentOutputs", "read_outputs"]


@dataclass(frozen=True)
class AssessmentOutputs:
    """The files of one assessment.

    document_path, document : ``assessment.json`` and its checked content (None: no file).
    zones_path : ``zones.npz`` (None: no file); grids : {name: (nx, ny, nz) bool} (the
        ``<robot>_reach`` grids and one per hazard zone id), origin : (3,) metres, voxel_size :
        metres (all None without ``zones.npz``).
    """

    document_path: Path | None
    document: dict | None
    zones_path: Path | None
    grids: dict[str, np.ndarray] | None
    origin: np.ndarray | None
    voxel_size: float | None

    def hazard_zone(self, zone_id: str) -> dict:
        """The document's ``hazard_zones`` entry of ``zone_id`` ({} without one or without a
        document)."""
        for zone in (self.document or {}).get("hazard_zones", []):
            if zone.get("id") == zone_id:
                return zone
        return {}


def read_outputs(
    assessment: str | Path | None = None, zones: str | Path | None = None
) -> AssessmentOutputs:
    """Read an assessment's files: ``assessment`` (an ``assessment.json`` or the folder holding
    one) and ``zones`` (a ``zones.npz``); each must exist when given, and the one not given is
    read from beside the other when it is there. AssessmentError (exit 2) names the file, the
    key path, what was found and what was expected."""
    if assessment is None and zones is None:
        raise AssessmentError(
            "no assessment files", found="nothing", expected="assessment.json or zones.npz"
        )
    document_path = _resolve(assessment) if assessment is not None else None
    zones_path = Path(zones) if zones is not None else None
    if document_path is None and (zones_path.parent / "assessment.json").is_file():
        document_path = zones_path.parent / "assessment.json"
    if zones_path is None and (document_path.parent / "zones.npz").is_file():
        zones_path = document_path.parent / "zones.npz"
    document = None if document_path is None else load_assessment(document_path)
    grids = origin = voxel_size = None
    if zones_path is not None:
        grids, origin, voxel_size = load_grids(zones_path)
    return AssessmentOutputs(document_path, document, zones_path, grids, origin, voxel_size)
