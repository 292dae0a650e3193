"""What cara.access needs from a layout, in cara's own types: obstacles as trimesh meshes in the
cell frame, standing areas as shapely polygons, and the population.

:func:`scene_from_layout` is the one place that reads a :class:`cara.layout.Layout`; the
access and hazard computations work on a :class:`Scene`. Lengths in metres, cell frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import trimesh
from shapely.geometry import Polygon

from cara.access.anthropometry import Anthropometry, Person, Population, load_anthropometry
from cara.errors import GeometryError
from cara.robots.mesh_files import read_mesh

__all__ = [
    "Obstacle",
    "StandingArea",
    "ClosedFloor",
    "Scene",
    "scene_from_layout",
    "box_obstacle",
]

#: Object kinds that close off floor (people cannot walk through them).
BARRIER_KINDS = frozenset({"fence", "wall"})


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A fixed rigid object.

    mesh : trimesh.Trimesh in the cell frame (metres).
    box : ``(size (3,), transform (4, 4))`` when the object is a box, else None; the voxeliser
        uses it for an exact test.
    arm_passes : the upper limbs can pass through it (openings whose ISO 13857 Table 4
        distance is 850 mm or that exceed the table: no barrier for reaching; conservative).
    reach_through : metres hands and lower arms reach through its smaller openings
        (ISO 13857 Table 4 s_r), 0 without openings.
    body_passes : a whole body can pass (openings over 180 mm, or a door in it).
    key_path : where the object is in the layout (for messages), e.g. ``objects[2]``.
    """

    id: str
    kind: str
    mesh: trimesh.Trimesh
    box: tuple[np.ndarray, np.ndarray] | None = None
    arm_passes: bool = False
    body_passes: bool = False
    key_path: str = ""
    reach_through: float = 0.0

    @property
    def bottom(self) -> float:
        return float(self.mesh.bounds[0, 2])

    @property
    def top(self) -> float:
        return float(self.mesh.bounds[1, 2])

    def footprint(self) -> Polygon:
        """Exact floor projection of the mesh (union of the projected triangles)."""
        tri = self.mesh.triangles[:, :, :2]
        polys = shapely.polygons(tri)
        polys = polys[shapely.area(polys) > 1e-12]
        if len(polys) == 0:
            return Polygon()
        return shapely.union_all(polys).buffer(0)


@dataclass(frozen=True, eq=False)
class StandingArea:
    """A floor polygon where people stand or walk (metres, cell frame)."""

    id: str
    polygon: Polygon


@dataclass(frozen=True, eq=False)
class ClosedFloor:
    """Floor the layout declares not accessible (``human_access.not_accessible``), with the
    measure that ensures it: ``ensured_by`` guard | locked_door | organisational, ``measure``
    (text), ``object`` (id of the guard or door, or None), ``key_path`` for messages."""

    id: str
    polygon: Polygon
    ensured_by: str
    measure: str
    object: str | None = None
    key_path: str = ""


@dataclass(frozen=True, eq=False)
class Scene:
    """Inputs of the access computation.

    floor : the cell floor polygon.
    obstacles : fixed objects.
    areas : the layout's declared access areas, or None (none declared). Either way every
        floor people can walk onto is accessible (:func:`cara.access.floor.accessible_floor`).
    population : statures used.
    file : the layout file (for messages), or None.
    closed : floor declared not accessible, each with the measure that ensures it.
    """

    floor: Polygon
    obstacles: tuple[Obstacle, ...]
    areas: tuple[StandingArea, ...] | None
    population: Population
    file: Path | None = None
    closed: tuple[ClosedFloor, ...] = ()


def box_obstacle(
    obj_id: str,
    kind: str,
    size,
    xyz,
    rotation: np.ndarray | None = None,
    *,
    arm_passes: bool = False,
    body_passes: bool = False,
    key_path: str = "",
    reach_through: float = 0.0,
) -> Obstacle:
    """A box obstacle: ``size`` (3,) edge lengths, centre ``xyz`` (3,), ``rotation`` (3, 3)."""
    t = np.eye(4)
    if rotation is not None:
        t[:3, :3] = rotation
    t[:3, 3] = np.asarray(xyz, dtype=float)
    size = np.asarray(size, dtype=float)
    mesh = trimesh.creation.box(extents=size, transform=t)
    return Obstacle(obj_id, kind, mesh, (size, t), arm_passes, body_passes, key_path, reach_through)


def _door_objects(layout) -> set[str]:
    return {
        d.object
        for d in getattr(layout, "safety_devices", ())
        if d.kind == "interlocked_guard" and d.object is not None
    }


def scene_from_layout(layout, *, anthropometry: Anthropometry | None = None) -> Scene:
    """Build a :class:`Scene` from a :class:`cara.layout.Layout` or a ``LoadedLayout``.

    Mesh files are read by :func:`cara.robots.mesh_files.read_mesh` (paths are already
    absolute in a loaded layout). A fence with ``openings`` lets hands and lower arms reach through by the ISO 13857 Table 4 distance,
    lets arms through where that distance is 850 mm or the opening exceeds the table (120 mm),
    and a body through above 180 mm (§7 of standards.md); a fence or wall named by an
    ``interlocked_guard`` safety device is a door (people can walk through it when open).
    """
    file = getattr(layout, "path", None)
    model = getattr(layout, "layout", layout)
    anthro = anthropometry or load_anthropometry()
    doors = _door_objects(model)
    obstacles = []
    for i, obj in enumerate(model.objects):
        key = f"objects[{i}]"
        e = obj.openings.size if obj.openings is not None else None
        s_r = anthro.reach_through(e, obj.openings.shape) if e is not None else 0.0
        arm = e is not None and (
            s_r is None or s_r >= anthro.figure("upper_limb_from_shoulder").value
        )
        through = 0.0 if (arm or s_r is None) else s_r
        body = (e is not None and e > 0.180) or obj.id in doors
        if obj.box is not None:
            pose = obj.box.pose
            obstacles.append(
                box_obstacle(
                    obj.id,
                    obj.kind,
                    obj.box.size,
                    pose.xyz,
                    pose.rotation(),
                    arm_passes=arm,
                    body_passes=body,
                    key_path=key,
                    reach_through=through,
                )
            )
            continue
        mesh = read_mesh(
            obj.mesh.file,
            obj.mesh.scale,
            error=GeometryError,
            file=file,
            key_path=f"{key}.mesh.file",
        )
        mesh.apply_transform(obj.mesh.pose.matrix())
        obstacles.append(Obstacle(obj.id, obj.kind, mesh, None, arm, body, key, through))
    areas = None
    closed: tuple[ClosedFloor, ...] = ()
    population = anthro.default_population
    ha = model.human_access
    if ha is not None:
        areas = tuple(StandingArea(a.id, Polygon(a.polygon)) for a in ha.areas)
        closed = tuple(
            ClosedFloor(
                c.id,
                Polygon(c.polygon),
                c.ensured_by,
                c.measure,
                c.object,
                f"human_access.not_accessible[{i}]",
            )
            for i, c in enumerate(getattr(ha, "not_accessible", ()))
        )
        pop = ha.population
        population = Population(
            (Person("smallest", float(pop.stature[0])), Person("tallest", float(pop.stature[1]))),
            float(pop.shoes + pop.helmet),
        )
    return Scene(Polygon(model.cell.floor), tuple(obstacles), areas, population, file, closed)
