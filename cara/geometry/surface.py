"""Point samples of a collision mesh's surface with a proven covering radius.

A triangle whose longest edge is at most ``L`` has every point within ``2L/3`` of one of its
vertices: for ``p = a A + b B + c C`` (barycentric), the vertex with the largest weight
``w >= 1/3`` is at distance ``|p - V| <= (1 - w) L <= 2L/3``. Subdividing every face until its
edges are at most ``L`` (trimesh's ``subdivide_to_size``) and taking the vertices therefore
gives a sample whose covering radius is ``2L/3``.
"""

from __future__ import annotations

import numpy as np
import trimesh

from cara.errors import GeometryError

__all__ = ["surface_samples", "solid_mesh"]


def solid_mesh(mesh: trimesh.Trimesh, link: str) -> tuple[trimesh.Trimesh, bool]:
    """The mesh whose enclosed volume stands for the link's solid, and whether it was replaced.

    A mesh that is not watertight encloses no well-defined solid; its convex hull (which
    contains it) is used instead (safe side) and the second value is True.
    """
    if mesh is None or len(mesh.faces) == 0:
        raise GeometryError(
            "collision mesh has no triangles",
            key_path=f"link {link}",
            found="an empty mesh",
            expected="a triangle mesh",
        )
    if mesh.is_watertight:
        return mesh, False
    return mesh.convex_hull, True


def surface_samples(mesh: trimesh.Trimesh, max_edge: float) -> tuple[np.ndarray, float]:
    """Points of a regular subdivision of every face into ``n^2`` similar triangles with
    edges of at most ``max_edge`` (metres; ``n = ceil(longest edge / max_edge)``).

    Returns ``points`` (m, 3) float in the mesh's frame and ``radius`` = 2/3 max_edge: every
    point of the surface lies within ``radius`` of a returned point.
    """
    if not max_edge > 0:
        raise ValueError(f"max_edge must be > 0, got {max_edge!r}")
    tri = np.asarray(mesh.triangles, dtype=float)  # (f, 3, 3)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    longest = np.max(
        np.stack(
            [
                np.linalg.norm(b - a, axis=1),
                np.linalg.norm(c - b, axis=1),
                np.linalg.norm(a - c, axis=1),
            ]
        ),
        axis=0,
    )
    n_sub = np.maximum(1, np.ceil(longest / max_edge - 1e-12)).astype(np.int64)
    out = [np.asarray(mesh.vertices, dtype=float)]
    for n in np.unique(n_sub):
        if n == 1:
            continue
        sel = n_sub == n
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = (i + j) <= n
        wi, wj = (i[keep] / n)[None, :, None], (j[keep] / n)[None, :, None]
        A, B, C = a[sel][:, None], b[sel][:, None], c[sel][:, None]
        out.append((A + wi * (B - A) + wj * (C - A)).reshape(-1, 3))
    # points shared by neighbouring faces are kept twice: deduplicating costs more than the
    # duplicates do downstream (they fall into the same profile cells)
    return np.concatenate(out), 2.0 * max_edge / 3.0
