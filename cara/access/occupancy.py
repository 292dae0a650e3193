"""Conservative voxelisation of fixed objects on a :class:`~cara.geometry.grid.GridSpec`.

Conservative means: every point of the object's solid lies in an occupied voxel (the occupancy
over-approximates the object by less than one voxel). Boxes are tested exactly (axis-aligned:
interval overlap; rotated: distance from the voxel centre to the box at most the voxel's
half-diagonal). Meshes are subdivided until every edge is at most one voxel, the voxels of the
vertices are dilated by one voxel (every surface point is then covered) and, for watertight
meshes, the enclosed interior is filled.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy import ndimage

from cara.access.scene import Obstacle, Scene, scene_from_layout
from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = ["voxelize_obstacle", "fixed_objects_grid", "obstacles_grid"]

_EPS = 1e-9


def _crop(spec: GridSpec, lo: np.ndarray, hi: np.ndarray, pad: int) -> tuple[np.ndarray, ...]:
    i_lo = np.floor((lo - spec.origin_array) / spec.voxel_size).astype(int) - pad
    i_hi = np.floor((hi - spec.origin_array) / spec.voxel_size).astype(int) + 1 + pad
    i_lo = np.clip(i_lo, 0, spec.shape)
    i_hi = np.clip(i_hi, 0, spec.shape)
    return i_lo, i_hi


def _box_mask(spec: GridSpec, size: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = spec.empty()
    corners = trimesh.bounds.corners(np.array([-size / 2, size / 2]))
    world = corners @ t[:3, :3].T + t[:3, 3]
    i_lo, i_hi = _crop(spec, world.min(axis=0), world.max(axis=0), 1)
    if np.any(i_hi <= i_lo):
        return out
    s = spec.voxel_size
    o = spec.origin_array
    rot = t[:3, :3]
    if np.allclose(np.abs(rot), np.eye(3), atol=1e-12):
        lo_b, hi_b = world.min(axis=0), world.max(axis=0)
        sel = []
        for a in range(3):
            k = np.arange(i_lo[a], i_hi[a])
            v_lo, v_hi = o[a] + s * k, o[a] + s * (k + 1)
            sel.append(k[(v_lo < hi_b[a] - _EPS) & (v_hi > lo_b[a] + _EPS)])
        if all(len(x) for x in sel):
            out[np.ix_(*sel)] = True
        return out
    idx = np.stack(
        np.meshgrid(*[np.arange(i_lo[a], i_hi[a]) for a in range(3)], indexing="ij"), axis=-1
    ).reshape(-1, 3)
    centres = o + s * (idx + 0.5)
    local = (centres - t[:3, 3]) @ rot
    d = np.linalg.norm(np.maximum(np.abs(local) - size / 2, 0.0), axis=1)
    hit = idx[d <= s * np.sqrt(3) / 2 + _EPS]
    out[hit[:, 0], hit[:, 1], hit[:, 2]] = True
    return out


def _mesh_mask(spec: GridSpec, mesh: trimesh.Trimesh) -> np.ndarray:
    out = spec.empty()
    s = spec.voxel_size
    v, f = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces, max_edge=s * 0.99)
    idx = spec.index_of(v)
    i_lo, i_hi = _crop(spec, v.min(axis=0), v.max(axis=0), 2)
    if np.any(i_hi <= i_lo):
        return out
    local = idx - i_lo
    shape = tuple(int(n) for n in i_hi - i_lo)
    # pad by one so that cells just outside the grid still dilate into it
    sub = np.zeros(tuple(n + 2 for n in shape), dtype=bool)
    ok = np.all((local >= -1) & (local <= np.asarray(shape)), axis=1)
    li = local[ok] + 1
    sub[li[:, 0], li[:, 1], li[:, 2]] = True
    sub = ndimage.binary_dilation(sub, structure=np.ones((3, 3, 3), dtype=bool))
    if mesh.is_watertight:
        sub = ndimage.binary_fill_holes(sub)
    out[i_lo[0] : i_hi[0], i_lo[1] : i_hi[1], i_lo[2] : i_hi[2]] = sub[1:-1, 1:-1, 1:-1]
    return out


def voxelize_obstacle(obstacle: Obstacle, spec: GridSpec) -> VoxelGrid:
    """Conservative occupancy of one obstacle (bool (nx, ny, nz) on ``spec``)."""
    if obstacle.box is not None:
        size, t = obstacle.box
        return VoxelGrid(spec, _box_mask(spec, np.asarray(size, float), np.asarray(t, float)))
    return VoxelGrid(spec, _mesh_mask(spec, obstacle.mesh))


def obstacles_grid(scene: Scene, spec: GridSpec) -> dict[str, VoxelGrid]:
    """{object id: conservative occupancy} for every obstacle of ``scene``."""
    return {o.id: voxelize_obstacle(o, spec) for o in scene.obstacles}


def fixed_objects_grid(layout, spec: GridSpec) -> dict[str, VoxelGrid]:
    """{object id: conservative occupancy on ``spec``} of every object of a layout.

    ``layout`` : a :class:`cara.layout.Layout`, a ``LoadedLayout`` or a :class:`Scene`.
    """
    scene = layout if isinstance(layout, Scene) else scene_from_layout(layout)
    return obstacles_grid(scene, spec)
