"""The one reader of mesh files (STL, OBJ, PLY, ...): robot collision meshes, layout tool
meshes and layout object meshes, for the assessment, the report, the envs and ``cara check``.

:func:`read_mesh` returns a trimesh ``Trimesh`` in the file's own frame, scaled from file
units to metres; :func:`mesh_vertices` gives only the vertices and reads a plain binary STL
without trimesh (most of ``cara check``'s start-up otherwise). trimesh is imported on first
use. Errors are the caller's :class:`~cara.errors.CaraError` class, naming the file that
names the mesh (a layout) and the key path there, or the mesh file itself.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cara.errors import CaraError, GeometryError

__all__ = ["read_mesh", "mesh_vertices", "binary_stl_vertices"]

_EXPECTED = "a mesh format trimesh reads (STL, OBJ, PLY, ...)"


def read_mesh(
    path: str | Path,
    scale=1.0,
    *,
    error: type[CaraError] = GeometryError,
    file: str | Path | None = None,
    key_path: str = "",
):
    """The triangle mesh of the file ``path`` (``trimesh.Trimesh``, merged vertices), each
    axis multiplied by ``scale`` (a number or (3,), file units to metres).

    error : the :class:`CaraError` class raised for an unreadable file or one without
    triangles; file, key_path : where the mesh is named (a layout file and its key path),
    None for the mesh file itself.
    """
    import trimesh

    def refuse(message: str, found: str, expected: str) -> CaraError:
        if file is not None:  # the layout names the mesh: say which mesh file
            found = f"{path}: {found}"
        return error(message, file=file or path, key_path=key_path, found=found, expected=expected)

    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many exception types for bad files
        raise refuse("cannot read the mesh file", str(exc)[:200], _EXPECTED) from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise refuse("the mesh file holds no triangles", "an empty mesh", "a triangle mesh")
    scale = np.broadcast_to(np.asarray(scale, dtype=float), (3,))
    if not np.allclose(scale, 1.0):
        mesh.apply_transform(np.diag([*scale, 1.0]))
    return mesh


def mesh_vertices(path: str | Path, **where) -> np.ndarray:
    """(n, 3) float vertices of the mesh file ``path`` in file units (the same bounds as
    :func:`read_mesh`'s mesh); a binary STL is read without trimesh. ``where``: error, file,
    key_path as :func:`read_mesh` takes them."""
    v = binary_stl_vertices(Path(path))
    if v is None:  # not a plain binary STL: trimesh reads every format
        v = np.asarray(read_mesh(path, **where).vertices, dtype=float)
    return v


def binary_stl_vertices(path: Path) -> np.ndarray | None:
    """(3n, 3) float vertices of a binary STL file (the triangle corners, as trimesh reads them,
    without merging: the same bounds), or None when the file is not a binary STL of exactly
    84 + 50·n bytes (n > 0) with finite coordinates (then trimesh decides)."""
    if path.suffix.lower() != ".stl":
        return None
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if len(data) < 84:
        return None
    n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    if n == 0 or len(data) != 84 + 50 * n:
        return None
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    v = np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].reshape(-1, 3).astype(float)
    return v if np.isfinite(v).all() else None
