"""Collision geometry as trimesh meshes that *contain* the true shape (safe side).

Primitives are tessellated circumscribed: a sphere, cylinder or capsule is replaced by a
convex polyhedron whose faces lie outside the exact surface, so the mesh over-approximates
the volume by at most ``1 - cos`` of the tessellation angle (< 1 % of the radius here).
Boxes and mesh files (read by :mod:`cara.robots.mesh_files`) are exact. All lengths in metres.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import trimesh

from cara.errors import ModelLoadError
from cara.robots.mesh_files import read_mesh

__all__ = [
    "sphere_mesh",
    "capsule_mesh",
    "cylinder_mesh",
    "box_mesh",
    "description_mesh",
]

_SPHERE_SUBDIVISIONS = 3
_CYLINDER_SECTIONS = 48


@lru_cache(maxsize=4)
def _unit_outer_sphere_vertices(subdivisions: int) -> np.ndarray:
    """Vertices of an icosphere scaled so that every face lies outside the unit sphere."""
    ico = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    normals = ico.face_normals
    d = np.einsum("ij,ij->i", normals, ico.vertices[ico.faces[:, 0]])
    v = ico.vertices / float(d.min())
    v.setflags(write=False)
    return v


def sphere_mesh(radius: float, center=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """Convex mesh containing the ball of ``radius`` around ``center`` (3,)."""
    v = _unit_outer_sphere_vertices(_SPHERE_SUBDIVISIONS) * radius + np.asarray(center)
    return trimesh.convex.convex_hull(v)


def capsule_mesh(radius: float, p0, p1) -> trimesh.Trimesh:
    """Convex mesh containing all points within ``radius`` of the segment p0-p1 (3,) each."""
    v = _unit_outer_sphere_vertices(_SPHERE_SUBDIVISIONS) * radius
    return trimesh.convex.convex_hull(np.vstack([v + np.asarray(p0), v + np.asarray(p1)]))


def cylinder_mesh(radius: float, half_length: float) -> trimesh.Trimesh:
    """Convex prism containing the cylinder of ``radius`` along z from -half_length to +."""
    n = _CYLINDER_SECTIONS
    r = radius / np.cos(np.pi / n)
    a = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
    v = np.vstack(
        [
            np.column_stack([ring, np.full(n, -half_length)]),
            np.column_stack([ring, np.full(n, half_length)]),
        ]
    )
    return trimesh.convex.convex_hull(v)


def box_mesh(size, center=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """Box of edge lengths ``size`` (3,) centred at ``center`` (3,)."""
    T = np.eye(4)
    T[:3, 3] = center
    return trimesh.creation.box(extents=np.asarray(size, dtype=float), transform=T)


def description_mesh(desc) -> trimesh.Trimesh:
    """Mesh of a :class:`~cara.robots.pin_model.GeometryDescription`, in its link frame."""
    p = desc.params
    if desc.kind == "mesh":
        mesh = read_mesh(p["path"], p["scale"], error=ModelLoadError)
    elif desc.kind == "box":
        mesh = box_mesh(2 * np.asarray(p["half_extents"]))
    elif desc.kind == "sphere":
        mesh = sphere_mesh(p["radius"])
    elif desc.kind == "cylinder":
        mesh = cylinder_mesh(p["radius"], p["half_length"])
    elif desc.kind == "capsule":
        h = p["half_length"]
        mesh = capsule_mesh(p["radius"], (0, 0, -h), (0, 0, h))
    else:  # pragma: no cover - pin_model only emits the kinds above
        raise ValueError(f"unknown geometry kind {desc.kind!r}")
    mesh.apply_transform(desc.placement)
    return mesh
