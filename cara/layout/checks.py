"""Checks of a structurally valid :class:`~cara.layout.schema.Layout` that need more than one
field, the file system, or the geometry: ids and references, files and the folder-tree rule,
shapes against the cell floor, and the warnings (legal but suspicious input).

Every finding is a :class:`Finding` with the key path as a ``loc`` tuple; the loader adds the
YAML line and renders it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara.errors import LayoutError
from cara.layout.schema import Layout, ObjectSpec, rpy_matrix
from cara.robots.mesh_files import mesh_vertices

__all__ = [
    "Finding",
    "check_layout",
    "box_corners",
    "object_bounds",
    "HUGE_CELL_M",
    "RESOLUTION_WARN",
    "FLOAT_TOL_M",
    "AREA_OVERLAP_M2",
]

#: A cell side longer than this (metres) is suspicious (a unit mix-up: millimetres?).
HUGE_CELL_M = 50.0
#: Voxel edges outside this range (metres) are legal but suspicious.
RESOLUTION_WARN = (0.005, 0.1)
#: Tolerance (metres) for "resting on the floor / on another object" and "inside the floor".
FLOAT_TOL_M = 0.01


@dataclass(frozen=True)
class Finding:
    """One problem (``error=True``) or warning at a key path."""

    loc: tuple
    message: str
    found: str | None = None
    expected: str | None = None
    error: bool = True


def box_corners(size, xyz, rpy) -> np.ndarray:
    """(8, 3) float corners of a box, metres, cell frame (``xyz`` = centre, rpy degrees)."""
    half = np.asarray(size, dtype=float) / 2.0
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return (signs * half) @ rpy_matrix(rpy).T + np.asarray(xyz, dtype=float)


def object_bounds(obj: ObjectSpec) -> np.ndarray:
    """(2, 3) float axis-aligned bounds [[xmin, ymin, zmin], [xmax, ymax, zmax]] of an object,
    metres, cell frame. Mesh objects are read from disk (``mesh.file`` must be absolute)."""
    if obj.box is not None:
        pts = box_corners(obj.box.size, obj.box.xyz, obj.box.rpy)
    else:
        pts = mesh_vertices(obj.mesh.file, error=LayoutError) * obj.mesh.scale
        pts = pts @ rpy_matrix(obj.mesh.rpy).T + np.asarray(obj.mesh.xyz)
    return np.stack([pts.min(axis=0), pts.max(axis=0)])


def _inside(path: Path, roots: Iterable[Path]) -> bool:
    real = path.resolve()
    return any(real == r or r in real.parents for r in roots)


def _check_file(
    loc: tuple, path: Path, roots: list[Path], where: str, *, directory: bool = False
) -> list[Finding]:
    try:
        return _check_file_unsafe(loc, path, roots, where, directory=directory)
    except (OSError, ValueError) as exc:  # name too long, NUL byte, loop of links, ...
        reason = getattr(exc, "strerror", None) or str(exc)
        shown = str(path) if len(str(path)) <= 120 else str(path)[:117] + "..."
        return [Finding(loc, f"cannot use this path ({reason})", shown, "a usable file path")]


def _check_file_unsafe(
    loc: tuple, path: Path, roots: list[Path], where: str, *, directory: bool
) -> list[Finding]:
    if not path.exists():
        return [
            Finding(
                loc, "file not found", str(path), f"an existing {'folder' if directory else 'file'}"
            )
        ]
    if directory and not path.is_dir():
        return [Finding(loc, "not a folder", str(path), "a folder")]
    if not directory and not path.is_file():
        return [Finding(loc, "not a file", str(path), "a file")]
    if not _inside(path, roots):
        return [
            Finding(
                loc,
                "file lies outside the layout's folder tree (refused: a shared layout must "
                "not read arbitrary files)",
                str(path.resolve()),
                f"a file inside {where}",
            )
        ]
    return []


def _ids(layout: Layout) -> list[Finding]:
    out: list[Finding] = []
    seen: dict[str, str] = {}
    groups = [
        ("robots", layout.robots),
        ("objects", layout.objects),
        ("human_access.areas", layout.human_access.areas if layout.human_access else ()),
        (
            "human_access.not_accessible",
            layout.human_access.not_accessible if layout.human_access else (),
        ),
        ("tasks", layout.tasks),
        ("safety_devices", layout.safety_devices),
    ]
    for name, items in groups:
        for i, item in enumerate(items):
            where = f"{name}[{i}]"
            if item.id in seen:
                out.append(
                    Finding(
                        (*name.split("."), i, "id"),
                        "duplicate id",
                        f"{item.id!r} (already used by {seen[item.id]})",
                        "ids unique across robots, objects, areas, tasks and safety devices",
                    )
                )
            else:
                seen[item.id] = where
    robot_ids = [r.id for r in layout.robots]
    object_ids = [o.id for o in layout.objects]
    for i, task in enumerate(layout.tasks):
        if task.robot not in robot_ids:
            out.append(
                Finding(
                    ("tasks", i, "robot"), "unknown robot", repr(task.robot), f"one of {robot_ids}"
                )
            )
    for i, dev in enumerate(layout.safety_devices):
        for j, rid in enumerate(dev.robots or ()):
            if rid not in robot_ids:
                out.append(
                    Finding(
                        ("safety_devices", i, "robots", j),
                        "unknown robot",
                        repr(rid),
                        f"one of {robot_ids}",
                    )
                )
        if dev.object is not None and dev.object not in object_ids:
            out.append(
                Finding(
                    ("safety_devices", i, "object"),
                    "unknown object",
                    repr(dev.object),
                    f"one of {object_ids}",
                )
            )
    for i, na in enumerate(layout.human_access.not_accessible if layout.human_access else ()):
        if na.object is not None and na.object not in object_ids:
            out.append(
                Finding(
                    ("human_access", "not_accessible", i, "object"),
                    "unknown object",
                    repr(na.object),
                    f"one of {object_ids}",
                )
            )
    return out


def _files(layout: Layout, root: Path) -> list[Finding]:
    out: list[Finding] = []
    tree = [root.resolve()]
    where = f"the layout's folder {root}"
    for i, robot in enumerate(layout.robots):
        pkg_roots = []
        for j, pd in enumerate(robot.package_dirs):
            found = _check_file(
                ("robots", i, "package_dirs", j), pd, [Path("/")], "", directory=True
            )
            out += found
            if not found:
                pkg_roots.append(pd.resolve())
                if not _inside(pd, tree):
                    out.append(
                        Finding(
                            ("robots", i, "package_dirs", j),
                            f"package folder outside the layout's folder: files of robot "
                            f"{robot.id!r} may be read from {pd.resolve()}",
                            error=False,
                        )
                    )
        roots = tree + pkg_roots
        rwhere = where + (" or the robot's package_dirs" if robot.package_dirs else "")
        for key in ("urdf", "mjcf"):
            path = getattr(robot, key)
            if path is not None:
                out += _check_file(("robots", i, key), path, roots, rwhere)
        if robot.tool is not None and robot.tool.mesh is not None:
            out += _check_file(
                ("robots", i, "tool", "mesh", "file"), robot.tool.mesh.file, roots, rwhere
            )
    for i, obj in enumerate(layout.objects):
        if obj.mesh is not None:
            out += _check_file(("objects", i, "mesh", "file"), obj.mesh.file, tree, where)
    for i, rule in enumerate(layout.assessment.rules):
        out += _check_file(("assessment", "rules", i), rule, tree, where)
    return out


def _geometry(layout: Layout, bounds: dict[int, np.ndarray]) -> list[Finding]:
    from shapely.geometry import MultiPoint, Point
    from shapely.geometry import Polygon as ShPolygon

    out: list[Finding] = []
    floor = ShPolygon(layout.cell.floor)
    floor_tol = floor.buffer(FLOAT_TOL_M)
    lo, hi = np.min(layout.cell.floor, axis=0), np.max(layout.cell.floor, axis=0)
    if np.max(hi - lo) > HUGE_CELL_M:
        out.append(
            Finding(
                ("cell", "floor"),
                f"huge cell: {hi[0] - lo[0]:g} m x {hi[1] - lo[1]:g} m (over {HUGE_CELL_M:g} m a "
                "side; lengths are metres, not millimetres)",
                error=False,
            )
        )
    res = layout.assessment.resolution
    if not RESOLUTION_WARN[0] <= res <= RESOLUTION_WARN[1]:
        what = (
            "coarse: small gaps and body parts are lost"
            if res > RESOLUTION_WARN[1]
            else ("fine: memory and time grow with 1/resolution^3")
        )
        out.append(
            Finding(
                ("assessment", "resolution"),
                f"resolution {res:g} m is very {what} (usual: {RESOLUTION_WARN[0]:g} to "
                f"{RESOLUTION_WARN[1]:g} m)",
                error=False,
            )
        )
    for i, task in enumerate(layout.tasks):
        b = task.region.box
        corners = box_corners(b.size, b.xyz, b.rpy)
        hull = MultiPoint([tuple(p) for p in corners[:, :2]]).convex_hull
        if not floor_tol.covers(hull):
            out.append(
                Finding(
                    ("tasks", i, "region", "box"),
                    "task region lies outside the cell floor",
                    f"x {corners[:, 0].min():g}..{corners[:, 0].max():g}, "
                    f"y {corners[:, 1].min():g}..{corners[:, 1].max():g}",
                    "a region whose footprint is inside cell.floor",
                )
            )
        if corners[:, 2].min() < -FLOAT_TOL_M:
            out.append(
                Finding(
                    ("tasks", i, "region", "box"),
                    "task region reaches below the floor",
                    f"lowest z {corners[:, 2].min():g} m",
                    "z >= 0 (floor at z = 0)",
                )
            )
    if layout.human_access is not None:
        for i, area in enumerate(layout.human_access.areas):
            poly = ShPolygon(area.polygon)
            loc = ("human_access", "areas", i, "polygon")
            if not poly.intersects(floor) or poly.intersection(floor).area <= 1e-9:
                out.append(
                    Finding(
                        loc,
                        "area lies outside the cell floor",
                        str([list(p) for p in area.polygon]),
                        "a polygon overlapping cell.floor",
                    )
                )
            elif not floor_tol.covers(poly):
                out.append(
                    Finding(
                        loc,
                        f"area {area.id!r} lies partly outside the cell floor (only the part on the floor is used)",
                        error=False,
                    )
                )
    for i, robot in enumerate(layout.robots):
        x, y, z = robot.base.xyz
        loc = ("robots", i, "base", "xyz")
        if not floor_tol.covers(Point(x, y)):
            out.append(
                Finding(
                    loc,
                    f"robot {robot.id!r} base is outside the cell floor (people and hazards "
                    "are assessed on the floor only: a robot outside it gives no zones)",
                    f"x {x:g}, y {y:g}",
                    f"a point inside cell.floor (x {lo[0]:g}..{hi[0]:g}, y {lo[1]:g}..{hi[1]:g})",
                )
            )
        inside = _containing_object(layout, (x, y, z), bounds)
        if inside is not None:
            j, obj, top, exact = inside
            out.append(
                Finding(
                    loc,
                    f"robot {robot.id!r} base is inside object {obj.id!r} ({obj.kind}, top at "
                    f"z = {top:g} m)",
                    f"[{x:g}, {y:g}, {z:g}]",
                    f"the base on the object's top (z = {top:g}) or clear of it",
                    error=exact,  # a mesh's bounding box is only an upper bound: warn
                )
            )
        elif z > FLOAT_TOL_M and not _supported_point(x, y, z, bounds):
            out.append(
                Finding(
                    loc,
                    f"robot {robot.id!r} base at z = {z:g} m stands on no object of the layout "
                    "(pedestal or table not modelled: crushing against it is not assessed)",
                    error=False,
                )
            )
    if layout.human_access is not None:
        out += _areas_in_objects(layout, bounds)
    for i, obj in enumerate(layout.objects):
        if i not in bounds:
            continue
        zmin = bounds[i][0, 2]
        if zmin < -FLOAT_TOL_M:
            out.append(
                Finding(
                    ("objects", i),
                    f"object {obj.id!r} reaches below the floor (z = {zmin:g} m)",
                    error=False,
                )
            )
        elif zmin > FLOAT_TOL_M and not _supported_box(i, bounds):
            out.append(
                Finding(
                    ("objects", i),
                    f"object {obj.id!r} floats: its lowest point is at z = {zmin:g} m and it "
                    "rests on no other object",
                    error=False,
                )
            )
    return out


def _containing_object(layout: Layout, p, bounds: dict[int, np.ndarray]):
    """(index, object, top z, exact) of an object whose inside (deeper than
    :data:`FLOAT_TOL_M`) holds point ``p``, or None. Boxes are tested exactly (in the box
    frame); meshes by their bounding box (``exact`` False)."""
    p = np.asarray(p, dtype=float)
    for j, obj in enumerate(layout.objects):
        if j not in bounds:
            continue
        top = float(bounds[j][1, 2])
        if obj.box is not None:
            b = obj.box
            local = rpy_matrix(b.rpy).T @ (p - np.asarray(b.xyz, dtype=float))
            if np.all(np.abs(local) < np.asarray(b.size, dtype=float) / 2.0 - FLOAT_TOL_M):
                return j, obj, top, True
        elif np.all(p > bounds[j][0] + FLOAT_TOL_M) and np.all(p < bounds[j][1] - FLOAT_TOL_M):
            return j, obj, top, False
    return None


#: An area overlapping an object standing on the floor by more than this (m²) is warned about.
AREA_OVERLAP_M2 = 1e-3


def _areas_in_objects(layout: Layout, bounds: dict[int, np.ndarray]) -> list[Finding]:
    """Warnings for areas whose polygon overlaps the footprint of an object that stands on
    the floor (nobody stands inside a solid object: that part of the area is not standing
    room, and the area was probably drawn in the wrong place). Fences and walls are left
    out: areas are drawn up to and across them, and the access model removes their
    footprints from the areas."""
    from shapely.geometry import MultiPoint
    from shapely.geometry import Polygon as ShPolygon

    out = []
    feet = {}
    for j, obj in enumerate(layout.objects):
        if j not in bounds or bounds[j][0, 2] > FLOAT_TOL_M:
            continue  # a raised object (shelf, beam): people may stand under it
        if obj.kind in ("fence", "wall"):
            continue  # barriers are drawn along area edges; their footprint is taken out
        if obj.box is not None:
            c = box_corners(obj.box.size, obj.box.xyz, obj.box.rpy)
            feet[j] = MultiPoint([tuple(q) for q in c[:, :2]]).convex_hull
        else:
            (x0, y0, _), (x1, y1, _) = bounds[j]
            feet[j] = ShPolygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    for i, area in enumerate(layout.human_access.areas):
        poly = ShPolygon(area.polygon)
        if not poly.is_valid:
            continue
        for j, foot in feet.items():
            overlap = poly.intersection(foot).area
            if overlap > AREA_OVERLAP_M2:
                obj = layout.objects[j]
                out.append(
                    Finding(
                        ("human_access", "areas", i, "polygon"),
                        f"area {area.id!r} overlaps object {obj.id!r} ({obj.kind}) by "
                        f"{overlap:.3g} m² of its {poly.area:.3g} m²: nobody stands inside a "
                        "solid object (that part is not standing room; is the area drawn "
                        "where people stand?)",
                        error=False,
                    )
                )
    return out


def _supported_point(x: float, y: float, z: float, bounds: dict[int, np.ndarray]) -> bool:
    for b in bounds.values():
        if (
            abs(b[1, 2] - z) <= FLOAT_TOL_M
            and b[0, 0] - FLOAT_TOL_M <= x <= b[1, 0] + FLOAT_TOL_M
            and (b[0, 1] - FLOAT_TOL_M <= y <= b[1, 1] + FLOAT_TOL_M)
        ):
            return True
    return False


def _supported_box(i: int, bounds: dict[int, np.ndarray]) -> bool:
    me = bounds[i]
    for j, b in bounds.items():
        if j == i:
            continue
        if (
            abs(b[1, 2] - me[0, 2]) <= FLOAT_TOL_M
            and b[0, 0] < me[1, 0]
            and me[0, 0] < b[1, 0]
            and b[0, 1] < me[1, 1]
            and me[0, 1] < b[1, 1]
        ):
            return True
    return False


def _defaults(layout: Layout) -> list[Finding]:
    out: list[Finding] = []
    if layout.human_access is None:
        out.append(
            Finding(
                ("human_access",),
                "no human_access given: people are assumed anywhere on the cell floor not "
                "closed off by objects and fences",
                error=False,
            )
        )
    for i, robot in enumerate(layout.robots):
        missing = [k for k in ("stopping", "tcp_speed", "payload") if getattr(robot, k) is None]
        if missing:
            source = (
                f"the worst-case defaults of built-in model {robot.model!r}"
                if robot.model
                else "cara's conservative defaults (no datasheet for a URDF/MJCF robot)"
            )
            out.append(
                Finding(
                    ("robots", i),
                    f"robot {robot.id!r}: {', '.join(missing)} not given: {source} are used",
                    error=False,
                )
            )
        if robot.tool is None:
            out.append(
                Finding(
                    ("robots", i, "tool"),
                    f"robot {robot.id!r} has no tool: the bare flange is assessed and its "
                    "contact edges are taken as 'pointed' (the most conservative)",
                    error=False,
                )
            )
        elif "edges" not in robot.tool.model_fields_set:
            out.append(
                Finding(
                    ("robots", i, "tool"),
                    f"robot {robot.id!r}: tool edges not given: 'pointed' (the most conservative) is used",
                    error=False,
                )
            )
    return out


#: ESPE resolution d (mm) and scan-plane height H (mm) assumed for a laser scanner that gives
#: none (``cara.measures.Options`` defaults: floor level, and the coarsest d allowed there; a
#: scanner with a mounting pose but no height has H = its z).
SCANNER_DEFAULT_D_MM = 50.0
SCANNER_DEFAULT_H_MM = 0.0


def _devices(layout: Layout) -> list[Finding]:
    """Warnings for laser scanners whose scan-plane height H is outside the ISO 13855
    parallel-approach range 15·(d − 50) <= H <= 1000 mm for their detection capability d: the
    installation does not comply (the assessment sizes the field for the nearest legal H)."""
    out: list[Finding] = []
    if not any(dev.kind == "laser_scanner" for dev in layout.safety_devices):
        return out  # (cara.measures pulls in the rule engine: import it only when needed)
    from cara.measures.iso13855 import parallel_height_range

    edition = layout.assessment.iso13855_edition
    for i, dev in enumerate(layout.safety_devices):
        if dev.kind != "laser_scanner":
            continue
        given_d = dev.detection_capability is not None
        d_mm = dev.detection_capability * 1000.0 if given_d else SCANNER_DEFAULT_D_MM
        h_mm = dev.height * 1000.0 if dev.height is not None else SCANNER_DEFAULT_H_MM
        if dev.height is None and dev.pose is not None:
            h_mm = max(0.0, float(dev.pose.xyz[2]) * 1000.0)
        lo, hi = parallel_height_range(d_mm, edition=edition)
        if not lo <= h_mm <= hi:
            out.append(
                Finding(
                    ("safety_devices", i, "height"),
                    f"scanner {dev.id!r}: scan plane at {h_mm / 1000.0:g} m"
                    + ("" if dev.height is not None else " (default)")
                    + f" is outside the ISO 13855:{edition} range {lo / 1000.0:g} to "
                    f"{hi / 1000.0:g} m for d = {d_mm:g} mm"
                    + ("" if given_d else " (default)")
                    + " (15·(d − 50) <= H <= 1000 mm): the installation does not comply; "
                    f"the field is sized for H = {min(max(h_mm, lo), hi) / 1000.0:g} m",
                    error=False,
                )
            )
    return out


def _safety_functions(layout: Layout, root: Path) -> list[Finding]:
    """References of ``safety_functions[].subsystems`` (devices, robots, built-in data) and the
    ``document.previous_assessment`` file (inside the layout's folder tree)."""
    from cara.risk.plverify import builtin_component_names

    out: list[Finding] = []
    device_ids = [d.id for d in layout.safety_devices]
    robot_ids = [r.id for r in layout.robots]
    known = builtin_component_names()
    seen: set[str] = set()

    def check_builtin(loc, name):
        if name is not None and name not in known:
            out.append(
                Finding(
                    loc, "unknown built-in safety component", repr(name), f"one of {list(known)}"
                )
            )

    for i, dev in enumerate(layout.safety_devices):
        if dev.safety is not None:
            check_builtin(("safety_devices", i, "safety", "builtin"), dev.safety.builtin)
    for i, sf in enumerate(layout.safety_functions):
        if sf.id in seen:
            out.append(
                Finding(
                    ("safety_functions", i, "id"),
                    "duplicate id",
                    repr(sf.id),
                    "unique safety function ids",
                )
            )
        seen.add(sf.id)
        for j, sub in enumerate(sf.subsystems):
            loc = ("safety_functions", i, "subsystems", j)
            check_builtin((*loc, "builtin"), sub.builtin)
            if sub.device is not None and sub.device not in device_ids:
                out.append(
                    Finding(
                        (*loc, "device"),
                        "unknown safety device",
                        repr(sub.device),
                        f"one of {device_ids}",
                    )
                )
            if sub.robot is not None and sub.robot not in robot_ids:
                out.append(
                    Finding(
                        (*loc, "robot"), "unknown robot", repr(sub.robot), f"one of {robot_ids}"
                    )
                )
            if sub.device is not None and sub.robot is not None:
                out.append(
                    Finding(
                        loc,
                        "a subsystem is one device or one robot",
                        "device and robot",
                        "one of device, robot",
                    )
                )
    area_ids = [a.id for a in (layout.human_access.areas if layout.human_access else ())]
    for i, ph in enumerate(layout.document.phases):
        for j, aid in enumerate(getattr(ph, "areas", ()) or ()):
            if aid not in area_ids:
                out.append(
                    Finding(
                        ("document", "phases", i, "areas", j),
                        "unknown access area",
                        repr(aid),
                        f"one of {area_ids}",
                    )
                )
    prev = layout.document.previous_assessment
    if prev is not None:
        out += _check_file(
            ("document", "previous_assessment"),
            Path(prev),
            [root.resolve()],
            "the layout's folder tree",
        )
    return out


def check_layout(layout: Layout, root: Path) -> list[Finding]:
    """Every cross-field, file and geometry finding of ``layout`` (file paths absolute).

    root : the folder of the layout file. Geometry checks run only when the files are fine.
    """
    findings = _ids(layout) + _files(layout, root) + _safety_functions(layout, root)
    bounds: dict[int, np.ndarray] = {}
    if not any(f.error for f in findings):
        for i, obj in enumerate(layout.objects):
            try:
                bounds[i] = object_bounds(obj)
            except LayoutError as exc:  # the mesh reader's words on the file
                issue = exc.issues[0]
                findings.append(
                    Finding(
                        ("objects", i, "mesh", "file"),
                        f"cannot read mesh ({issue.found})",
                        str(obj.mesh.file),
                        issue.expected,
                    )
                )
        findings += _geometry(layout, bounds)
    return findings + _devices(layout) + _defaults(layout)
