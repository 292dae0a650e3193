"""The one place that chains the assessment steps.

``assess(layout)``: layout → robots → grid → reach volumes → human access → hazard zones →
facts → rules, risk and measures → axis limits → the assessment document (``assessment.json``)
and the voxel grids (``zones.npz``). ``write_outputs`` renders ``report.html`` and writes the
files as one set, only after everything was computed (a failed or killed run leaves an
earlier report untouched). This module computes nothing itself: each step is a function of
its module (``docs/architecture.md``), called here in order.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cara.risk.levels import RISK_KEYS, fail_on_rank
from cara.version import __version__

__all__ = [
    "Assessment",
    "assess",
    "write_outputs",
    "residual_at_or_above",
    "fail_on_rank",
    "RISK_KEYS",
    "OPTIONAL_OUTPUTS",
]


@dataclass(frozen=True)
class Assessment:
    """A complete assessment.

    loaded : the LoadedLayout; spec : the GridSpec every grid lives on; robots {id: RobotModel};
    reaches {id: ReachVolume}; access : AccessVolume; zones : tuple of HazardZone;
    risk : RiskResult (axis-limit checks applied); document : the JSON-able assessment
    document (``assessment.json``); axis_checks {measure id: AxisLimitCheck | None}.
    """

    loaded: object
    spec: object
    robots: Mapping
    reaches: Mapping
    access: object
    zones: tuple
    risk: object
    document: dict
    axis_checks: Mapping = field(default_factory=dict)

    @property
    def method(self) -> str:
        return self.document["assessment"]["method"]

    @property
    def risk_key(self) -> str:
        return RISK_KEYS[self.method]

    def to_dict(self) -> dict:
        return self.document

    def grids(self) -> dict[str, np.ndarray]:
        """The arrays of ``zones.npz``: ``<robot>_reach``, ``<zone id>``, ``origin``, ``voxel_size``."""
        out: dict[str, np.ndarray] = {}
        for rid, rv in self.reaches.items():
            out[f"{rid}_reach"] = rv.grid.occupancy
        for z in self.zones:
            out[z.id] = z.grid.occupancy
        out["origin"] = np.asarray(self.spec.origin, dtype=float)
        out["voxel_size"] = np.asarray(self.spec.voxel_size, dtype=float)
        return out


class _NoProgress:
    @contextlib.contextmanager
    def step(self, name: str):
        yield


def assess(
    layout, *, resolution: float | None = None, progress=None, max_memory: int | None = None
) -> Assessment:
    """Assess a cell layout (a path, a ``LoadedLayout`` or a :class:`cara.preflight.Prepared`).

    resolution : voxel edge (m), overrides ``assessment.resolution``.
    progress : an object with a ``step(name)`` context manager (``cara.terminal.Progress``).
    max_memory : refuse grids estimated above this many bytes (default: a share of the
        machine's memory, :func:`cara.preflight.default_memory_limit`).
    Raises a :class:`cara.errors.CaraError` for bad input; every check that needs no geometry
    runs first, in :func:`cara.preflight.prepare` (the same checks as ``cara check``).
    """
    from cara.access import accessible_volume, fixed_objects_grid, scene_from_layout
    from cara.axis_limits import check_axis_limits
    from cara.geometry.cell import (
        cell_solids,
        footprint_hull,
        joint_cell_options,
        reach_leaves_grid,
    )
    from cara.geometry.reach import ReachCache, reach_volume
    from cara.hazards import hazard_zones
    from cara.hazards.field import zone_footprint
    from cara.measures import Options, apply_axis_checks, evaluate
    from cara.preflight import Prepared, prepare
    from cara.report.document import build_document, jsonable
    from cara.rules.facts import cell_facts, zone_facts
    from cara.signoff import document_section, record_unverified, verify_safety_functions

    progress = progress or _NoProgress()
    with progress.step("loading layout"):
        if not isinstance(layout, Prepared):
            layout = prepare(layout, resolution=resolution, max_memory=max_memory)
        loaded, res, spec = layout.loaded, layout.resolution, layout.spec
        lay = loaded.layout
        robots = dict(layout.robots)
        scene = scene_from_layout(loaded)
        reach_kw = {"solids": cell_solids(lay, scene, spec), "joint_cells": joint_cell_options(lay)}
    # the access volume first: its temporaries are the largest, and are freed before the
    # reach sweeps kept for the axis-limit re-runs accumulate
    with progress.step("human-accessible volume"):
        access = accessible_volume(loaded, spec)
    reaches = {}
    # joint sweeps reused by the axis-limit re-runs (they narrow only the base joint)
    reach_cache = ReachCache(outermost_only=True)
    for rid, robot in robots.items():
        with progress.step(f"reach volume of {rid}"):
            reaches[rid] = reach_volume(robot, spec, cache=reach_cache, **reach_kw)
    with progress.step("hazard zones"):
        # (the object grids are not bound here: freed with the step, not kept to the end)
        zones = hazard_zones(
            loaded,
            list(robots),
            {k: v.grid for k, v in reaches.items()},
            access,
            spec,
            fixed_objects_grid(scene, spec),
        )
        footprints = {z.id: footprint_hull(z.grid) for z in zones}
        floors = {
            z.id: zone_footprint(z.grid.occupancy, spec.origin, spec.voxel_size) for z in zones
        }
    with progress.step("risk estimation and measures"):
        cell, notes = cell_facts(lay, robots, reaches, access)
        zfacts = tuple(
            zone_facts(z, robots[z.robot], footprints[z.id], floors[z.id]) for z in zones
        )
        # ISO 13849-1:2023 (current edition); its one-PL downgrade for a low probability of
        # occurrence applies only where the rules lower the probability (after measures).
        options = Options(
            rule_files=tuple(Path(p) for p in (getattr(lay.assessment, "rules", None) or ())),
            iso13849_edition="2023",
            low_probability_downgrade=True,
        )
        risk = evaluate(cell, zfacts, options)
    axis_checks = {}
    if any(m.kind == "axis_limits" for m in risk.measures):
        with progress.step("axis limits: re-running the reach geometry"):
            axis_checks = check_axis_limits(
                lay,
                spec,
                robots,
                reaches,
                zones,
                risk.measures,
                reach_cache=reach_cache,
                reach_kw=reach_kw,
            )
        risk = apply_axis_checks(risk, axis_checks)
    document = build_document(
        loaded,
        res,
        spec,
        robots,
        reaches,
        access,
        zones,
        risk,
        notes,
        footprints=footprints,
        reach_clipped={rid: reach_leaves_grid(robots[rid], spec) for rid in reaches},
        version=__version__,
    )
    document["safety_functions"] = jsonable(verify_safety_functions(lay, document))
    record_unverified(document, document["safety_functions"])
    document["document"] = jsonable(document_section(loaded, document))
    return Assessment(
        loaded, spec, robots, reaches, access, tuple(zones), risk, document, axis_checks
    )


# --------------------------------------------------------------------------- outputs


#: Files of an assessment's output set that a run writes only sometimes (``--pdf``, installed
#: scanners): a run that does not write one removes an earlier run's copy.
OPTIONAL_OUTPUTS = ("report.pdf", "scanner_fields.json", "scanner_field_*.csv")


def write_outputs(result: Assessment, out_dir: str | Path, *, pdf: bool = False) -> dict[str, Path]:
    """Render the report, then write ``report.html``, ``assessment.json`` and ``zones.npz`` to
    ``out_dir`` as one set (:func:`cara.io.write_file_set`: written into a fresh sibling folder
    that replaces ``out_dir`` in one step, so a reader, or a run killed at any point, never
    leaves files of two runs together). The scanner fields (``scanner_fields.json``, CSV) and,
    with ``pdf``, ``report.pdf`` (headless Chromium, :func:`cara.report.pdf.html_to_pdf`) are
    part of the set. Returns {name: path}."""
    from cara.io import json_bytes, npz_bytes, write_file_set
    from cara.report import render_report

    grids = result.grids()
    html = render_report(
        result.document,
        {k: v for k, v in grids.items() if k not in ("origin", "voxel_size")},
        grids["origin"],
        float(grids["voxel_size"]),
    )
    from cara.report.fieldexport import field_files

    fields = field_files(result.document)  # scanner protective fields, scanner frame (mm)
    if pdf:
        from cara.report.pdf import pdf_bytes

        fields["report.pdf"] = pdf_bytes(html)
    written = write_file_set(
        out_dir,
        {
            "assessment.json": json_bytes(result.document),
            "zones.npz": npz_bytes(grids),
            "report.html": html.encode("utf-8"),
            **fields,
        },
        owned=OPTIONAL_OUTPUTS,
    )
    return {
        "assessment": written["assessment.json"],
        "zones": written["zones.npz"],
        "report": written["report.html"],
    } | {("pdf" if name == "report.pdf" else name): written[name] for name in fields}


def residual_at_or_above(result: Assessment, level: str) -> bool:
    """Whether any residual (``after``) risk is at or above ``level`` in the assessment's
    scheme (:func:`cara.risk.levels.residual_at_or_above`). Raises ConfigError naming the
    choices for an unknown level."""
    from cara.risk.levels import residual_at_or_above as at_or_above

    return at_or_above(result.document, level)
