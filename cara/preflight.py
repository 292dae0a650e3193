"""Everything ``cara assess`` checks before it computes any geometry, in one place.

:func:`prepare` is the one validation path: ``cara check`` runs it and stops, and
:func:`cara.pipeline.assess` runs it and goes on. It reads and validates the layout
(:mod:`cara.layout`: YAML bounds, schema, ids, files, floor geometry), loads every robot model
(joint names of ``joint_limits``, URDF/MJCF and their meshes, the tool), builds the grid spec
from the floor and the robots' conservative reach boxes, estimates the memory the grids will
take and refuses a grid that does not fit (before anything is allocated), and adds the sanity
warnings that need a loaded robot (a task region outside the robot's reach box).

Nothing here allocates a voxel grid.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from cara.errors import ConfigError, LayoutError

__all__ = [
    "Prepared",
    "MemoryEstimate",
    "prepare",
    "load_layout_robot",
    "estimate_memory",
    "default_memory_limit",
    "parse_memory",
    "format_bytes",
    "BYTES_PER_CELL",
    "BYTES_PER_CELL_PER_ROBOT",
    "FIXED_BYTES",
    "MEMORY_SHARE",
]

#: Grid bytes per cell shared by all robots (human-access region grids, fixed objects, the
#: distance transforms of the access computation) and per cell per robot (reach, its sweeps,
#: zone grids). Measured peak RSS of ``cara assess layouts/ur5_workbench.yaml`` grows by
#: ~140 B per cell (1 robot, 0.06 → 0.03 m) and that of the two-robot held-out layout by
#: ~100 B per cell; the model (100 + 60·robots) lies above both (docs/qa.md).
BYTES_PER_CELL = 100
BYTES_PER_CELL_PER_ROBOT = 60
#: Interpreter, robot models, meshes and libraries (peak RSS at a 0.06 m grid: ~250 MB).
FIXED_BYTES = 300 * 2**20
#: Default limit: this share of the machine's memory (the smaller of physical memory and the
#: cgroup limit), leaving the rest to the system and to other work.
MEMORY_SHARE = 0.5

_UNITS = {"": 2**30, "b": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


def format_bytes(n: float) -> str:
    """``12.3 GiB``, ``512 MiB``."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def parse_memory(text: str, key_path: str = "--max-memory") -> int:
    """Bytes of a size such as ``8G``, ``512M``, ``1.5GiB``, ``2e9B`` (K, M, G, T are powers
    of 1024; a bare number is GiB). Raises :class:`ConfigError` for anything else."""
    m = re.fullmatch(
        r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([kKmMgGtT]?)(?:i?[bB])?\s*", str(text)
    )
    if m is None or not math.isfinite(float(m.group(1))) or float(m.group(1)) <= 0:
        raise ConfigError(
            "bad memory size",
            key_path=key_path,
            found=repr(text),
            expected="a size > 0 such as 8G, 512M or 1.5GiB (a bare number is GiB)",
        )
    unit = m.group(2).lower()
    if unit == "" and str(text).strip()[-1:] in "bB":
        unit = "b"
    return int(float(m.group(1)) * _UNITS[unit])


def _cgroup_limit() -> int | None:
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 2**60:
            return int(text)
    return None


def default_memory_limit() -> tuple[int, str]:
    """(bytes, where it comes from): :data:`MEMORY_SHARE` of the machine's memory."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        source = "this machine's"
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        total, source = 8 * 2**30, "an assumed"
    cg = _cgroup_limit()
    if cg is not None and cg < total:
        total, source = cg, "this container's"
    share = int(total * MEMORY_SHARE)
    return share, f"{MEMORY_SHARE:.0%} of {source} {format_bytes(total)} memory"


@dataclass(frozen=True)
class MemoryEstimate:
    """Estimated peak memory of an assessment grid.

    shape : (nx, ny, nz) voxels; cells : their product; robots : how many; resolution : voxel
    edge (m); bytes : the estimate (:data:`FIXED_BYTES` + cells · (:data:`BYTES_PER_CELL` +
    robots · :data:`BYTES_PER_CELL_PER_ROBOT`)); limit, limit_source : the refusal threshold.
    """

    shape: tuple[int, int, int]
    cells: int
    robots: int
    resolution: float
    bytes: int
    limit: int
    limit_source: str

    @property
    def fits(self) -> bool:
        return self.bytes <= self.limit

    def finest_resolution(self) -> float | None:
        """The smallest voxel edge (m, rounded up to the mm) whose grid fits the limit, or None
        when not even the fixed part fits."""
        room = self.limit - FIXED_BYTES
        if room <= 0:
            return None
        per = BYTES_PER_CELL + self.robots * BYTES_PER_CELL_PER_ROBOT
        ext = np.asarray(self.shape, dtype=float) * self.resolution  # metres covered
        r = self.resolution * ((self.cells * per) / room) ** (1.0 / 3.0)
        for _ in range(200):  # cells(r) = prod(ceil(ext / r)) may exceed the cube estimate
            r = math.ceil(r * 1000.0 - 1e-9) / 1000.0
            if float(np.prod(np.ceil(ext / r - 1e-9))) * per <= room:
                return r
            r += 0.001
        return r

    def describe(self) -> str:
        nx, ny, nz = self.shape
        return (
            f"grid {nx} x {ny} x {nz} = {self.cells:,} voxels at {self.resolution:g} m for "
            f"{self.robots} robot(s): about {format_bytes(self.bytes)} "
            f"(limit {format_bytes(self.limit)}, {self.limit_source})"
        )


def estimate_memory(
    shape, n_robots: int, resolution: float, limit: int | None = None, source: str | None = None
) -> MemoryEstimate:
    """The :class:`MemoryEstimate` of a grid of ``shape`` for ``n_robots`` robots; ``limit``
    in bytes (default :func:`default_memory_limit`)."""
    if limit is None:
        limit, source = default_memory_limit()
    cells = int(np.prod([int(s) for s in shape], dtype=object))
    need = FIXED_BYTES + cells * (BYTES_PER_CELL + n_robots * BYTES_PER_CELL_PER_ROBOT)
    return MemoryEstimate(
        tuple(int(s) for s in shape),
        cells,
        int(n_robots),
        float(resolution),
        int(need),
        int(limit),
        source or "--max-memory",
    )


@dataclass(frozen=True)
class Prepared:
    """A layout validated as far as possible without geometry.

    loaded : the LoadedLayout (its ``warnings`` include the robot-dependent ones added here);
    resolution : voxel edge (m) in use; resolution_source : ``assessment.resolution`` or
    ``--resolution``; robots : {id: RobotModel} in layout order; spec : the GridSpec of every
    grid (from the floor up); memory : its :class:`MemoryEstimate` (fits the limit).
    """

    loaded: object
    resolution: float
    resolution_source: str
    robots: Mapping
    spec: object
    memory: MemoryEstimate


def _resolution(lay, resolution, file) -> tuple[float, str]:
    if resolution is None:
        res, key = lay.assessment.resolution, "assessment.resolution"
    else:
        res, key = resolution, "--resolution"
    try:
        res = float(res)
    except (TypeError, ValueError):
        res = float("nan")
    if not (math.isfinite(res) and res > 0):
        raise ConfigError(
            "bad resolution",
            file=file if key != "--resolution" else None,
            key_path=key,
            found=repr(resolution if resolution is not None else lay.assessment.resolution),
            expected="a voxel edge in metres > 0, e.g. 0.02",
        )
    return res, key


def _task_warnings(lay, boxes) -> list[str]:
    """A task region that does not meet its robot's conservative reach box (``boxes``: {robot
    id: (lo, hi)} of :func:`cara.geometry.reach.reach_bounds`, which contains everything the
    robot can reach) cannot be reached."""
    from cara.layout.checks import box_corners

    out = []

    for i, task in enumerate(lay.tasks):
        if task.robot not in boxes or task.region.box is None:
            continue
        lo, hi = boxes[task.robot]
        b = task.region.box
        c = box_corners(b.size, b.xyz, b.rpy)
        if np.any(c.max(axis=0) < lo) or np.any(c.min(axis=0) > hi):
            out.append(
                f"tasks[{i}].region: task {task.id!r} lies outside everything robot "
                f"{task.robot!r} can reach (its reach box x {lo[0]:.2f}..{hi[0]:.2f}, "
                f"y {lo[1]:.2f}..{hi[1]:.2f}, z {lo[2]:.2f}..{hi[2]:.2f} m): the robot "
                "cannot do this task where it stands"
            )
    return out


def load_layout_robot(loaded, i, spec_r):
    """Robot ``i`` of the layout (``spec_r``, its entry); without a layout ``payload`` the
    model's rated payload (its worst case) is carried, so the effective mass and the PFL
    speeds are on the safe side."""
    from cara.robots import load_robot_entry

    robot = load_robot_entry(loaded, i, spec_r)
    ds = getattr(robot, "datasheet", None)
    rated = getattr(ds, "payload", None) if ds is not None else None
    if spec_r.payload is None and rated is not None and float(rated.value) > 0:
        spec_r = spec_r.model_copy(update={"payload": float(rated.value)})
        robot = load_robot_entry(loaded, i, spec_r)
    return robot


def prepare(layout, *, resolution: float | None = None, max_memory: int | None = None) -> Prepared:
    """Validate ``layout`` (a path or a LoadedLayout) and everything ``cara assess`` needs
    before computing: raises a :class:`cara.errors.CaraError` naming the file and key path.

    resolution : voxel edge (m) overriding ``assessment.resolution``.
    max_memory : refuse grids estimated above this many bytes (default
        :func:`default_memory_limit`).
    """
    from cara.layout import load_layout

    loaded = load_layout(layout) if isinstance(layout, (str, Path)) else layout
    # geometry and models only once the layout is valid (a bad layout is refused fast)
    from cara.geometry.cell import assessment_grid_spec
    from cara.geometry.reach import reach_bounds

    lay = loaded.layout
    res, res_key = _resolution(lay, resolution, loaded.path)
    robots = {r.id: load_layout_robot(loaded, i, r) for i, r in enumerate(lay.robots)}
    boxes = {rid: reach_bounds(robot) for rid, robot in robots.items()}
    spec = assessment_grid_spec(lay.cell.floor, robots.values(), res, bounds=list(boxes.values()))
    if max_memory is None:
        mem = estimate_memory(spec.shape, len(robots), res)
    else:
        mem = estimate_memory(spec.shape, len(robots), res, max_memory, "--max-memory")
    if not mem.fits:
        finest = mem.finest_resolution()
        raise LayoutError(
            f"the assessment grid would not fit in memory: {mem.describe()}",
            file=loaded.path,
            key_path="assessment.resolution",
            found=f"{res:g} m" + (" (from --resolution)" if res_key == "--resolution" else ""),
            expected=(
                f"a voxel edge of at least {finest:g} m (fits the limit), or a larger --max-memory"
                if finest is not None
                else "a larger --max-memory"
            ),
        )
    extra = _task_warnings(lay, boxes)
    if extra:
        loaded = replace(loaded, warnings=tuple(loaded.warnings) + tuple(extra))
    return Prepared(loaded, res, res_key, robots, spec, mem)
