"""The voxel grid every volume of an assessment lives on.

Conventions (as in the layout format's ``zones.npz``): voxel ``(i, j, k)`` covers the
axis-aligned box ``origin + voxel_size * [i, j, k]`` to ``origin + voxel_size * [i+1, j+1, k+1]``
in the cell frame (metres, z up, floor at z = 0). All grids of one assessment share one
:class:`GridSpec`, so volumes can be combined with plain boolean numpy operations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GridSpec", "VoxelGrid", "read_grids_file"]


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a regular voxel grid.

    origin : (3,) float, metres, cell frame -- lower corner of voxel (0, 0, 0).
    voxel_size : float, metres -- edge length of a (cubic) voxel.
    shape : (nx, ny, nz) int.
    """

    origin: tuple[float, float, float]
    voxel_size: float
    shape: tuple[int, int, int]

    @staticmethod
    def covering(lo, hi, voxel_size: float) -> GridSpec:
        """Smallest grid, origin snapped to a multiple of ``voxel_size``, that covers the box.

        lo, hi : (3,) float, metres, cell frame.
        """
        if not voxel_size > 0:
            raise ValueError(f"voxel_size must be > 0, got {voxel_size!r}")
        lo = np.asarray(lo, dtype=float)
        hi = np.asarray(hi, dtype=float)
        i_lo = np.floor(lo / voxel_size + 1e-9).astype(np.int64)
        i_hi = np.ceil(hi / voxel_size - 1e-9).astype(np.int64)
        shape = np.maximum(i_hi - i_lo, 1)
        origin = i_lo * voxel_size
        return GridSpec(
            tuple(float(v) for v in origin), float(voxel_size), tuple(int(n) for n in shape)
        )

    @property
    def origin_array(self) -> np.ndarray:
        return np.asarray(self.origin, dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """(3,) float -- upper corner of the last voxel."""
        return self.origin_array + self.voxel_size * np.asarray(self.shape)

    @property
    def voxel_volume(self) -> float:
        return self.voxel_size**3

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Voxel-centre coordinates along x, y and z: three 1D float arrays (metres)."""
        o, s = self.origin_array, self.voxel_size
        return tuple(o[a] + s * (np.arange(self.shape[a]) + 0.5) for a in range(3))

    def centers(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Voxel centres, (n, 3) float, metres; all voxels in C order, or those where ``mask``."""
        if mask is None:
            idx = np.indices(self.shape).reshape(3, -1).T
        else:
            idx = np.argwhere(mask)
        return self.origin_array + self.voxel_size * (idx + 0.5)

    def index_of(self, points: np.ndarray) -> np.ndarray:
        """Integer voxel index of each point, (n, 3) int64; may be outside the grid."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        return np.floor((p - self.origin_array) / self.voxel_size).astype(np.int64)

    def inside(self, index: np.ndarray) -> np.ndarray:
        """(n,) bool -- which integer indices lie in the grid."""
        index = np.asarray(index)
        return np.all((index >= 0) & (index < np.asarray(self.shape)), axis=-1)

    def empty(self) -> np.ndarray:
        return np.zeros(self.shape, dtype=bool)


@dataclass(frozen=True)
class VoxelGrid:
    """A boolean occupancy on a :class:`GridSpec`.

    spec : GridSpec
    occupancy : (nx, ny, nz) bool
    """

    spec: GridSpec
    occupancy: np.ndarray

    def __post_init__(self) -> None:
        if self.occupancy.shape != tuple(self.spec.shape) or self.occupancy.dtype != bool:
            raise ValueError(
                f"occupancy must be bool of shape {self.spec.shape}, got "
                f"{self.occupancy.dtype} {self.occupancy.shape}"
            )

    @property
    def count(self) -> int:
        return int(np.count_nonzero(self.occupancy))

    @property
    def volume_m3(self) -> float:
        return self.count * self.spec.voxel_volume

    def bounds(self) -> list[list[float]] | None:
        """``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` of the occupied voxels, or None."""
        idx = np.argwhere(self.occupancy)
        if len(idx) == 0:
            return None
        lo = self.spec.origin_array + self.spec.voxel_size * idx.min(axis=0)
        hi = self.spec.origin_array + self.spec.voxel_size * (idx.max(axis=0) + 1)
        return [[float(v) for v in lo], [float(v) for v in hi]]

    def contains_points(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool -- whether each point (n, 3) lies in an occupied voxel."""
        idx = self.spec.index_of(points)
        ok = self.spec.inside(idx)
        out = np.zeros(len(idx), dtype=bool)
        i = idx[ok]
        out[ok] = self.occupancy[i[:, 0], i[:, 1], i[:, 2]]
        return out

    def __and__(self, other: VoxelGrid) -> VoxelGrid:
        self._same(other)
        return VoxelGrid(self.spec, self.occupancy & other.occupancy)

    def __or__(self, other: VoxelGrid) -> VoxelGrid:
        self._same(other)
        return VoxelGrid(self.spec, self.occupancy | other.occupancy)

    def _same(self, other: VoxelGrid) -> None:
        if self.spec != other.spec:
            raise ValueError(f"grids differ: {self.spec} vs {other.spec}")


def read_grids_file(path, error) -> tuple[dict[str, np.ndarray], np.ndarray, float]:
    """The one reader of ``zones.npz`` (``cara assess``'s grids): ``({name: (nx, ny, nz) bool},
    origin (3,) metres, voxel_size metres)``; the grids are ``<robot>_reach`` and one per hazard
    zone id. ``error``: the caller's :class:`cara.errors.CaraError` class, raised naming the file
    when it cannot be read or lacks ``origin`` / ``voxel_size``."""
    from cara.io import read_npz

    arrays = read_npz(
        path,
        error,
        what="grids file",
        expected="zones.npz written by cara assess (origin (3,), voxel_size and bool grids)",
        required=("origin", "voxel_size"),
    )
    origin = np.asarray(arrays.pop("origin"), dtype=float).reshape(-1)
    voxel_size = float(np.asarray(arrays.pop("voxel_size")).reshape(-1)[0])
    grids = {k: v.astype(bool) for k, v in arrays.items() if v.ndim == 3}
    return grids, origin, voxel_size
