"""Reaching over fences and walls by the tabulated distances of ISO 13855:2010 Table 1 (C_RO,
reaching over a vertical ESPE; `cara/data/standards/iso13855.yaml`, read through
:func:`cara.risk.tables.load_standard`).

The full ISO 13857 reach-over tables are not available to cara; the C_RO table is the verified
reach-over table we have, so the upper-limb envelope over a fence or wall is at least the
C_RO envelope: a hand can be at height a up to C_RO(a, b) horizontally beyond a barrier whose
top is at height b, less the distance the person stands from the barrier. Lookups are
conservative: b rounds down to the next tabulated column (a lower barrier is reached farther
over; below 900 mm the 900 mm column), a takes the largest C_RO of the rows the voxel's height
range touches, and distances get two voxel half-diagonals each.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from cara.geometry.grid import GridSpec

__all__ = ["CRoTable", "load_c_ro", "reach_over_mask"]


class CRoTable:
    """C_RO (metres) by hazard height a (rows) and barrier height b (columns), metres."""

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, edition: str, unverified):
        self.a = a  # (na,) ascending
        self.b = b  # (nb,) ascending
        self.c = c  # (na, nb)
        self.edition = edition
        self.unverified = tuple(unverified)

    def column(self, top: float) -> np.ndarray:
        """(na,) C_RO for a barrier of height ``top`` (next lower tabulated b; 900 mm below)."""
        j = int(np.searchsorted(self.b, top + 1e-9, side="right")) - 1
        return self.c[:, max(j, 0)]

    def for_range(self, col: np.ndarray, z_lo: float, z_hi: float) -> float:
        """Largest C_RO of the rows bracketing any height in [z_lo, z_hi] (0 above the table)."""
        if z_lo > self.a[-1]:
            return 0.0
        i_lo = max(int(np.searchsorted(self.a, z_lo, side="right")) - 1, 0)
        i_hi = min(int(np.searchsorted(self.a, z_hi, side="left")), len(self.a) - 1)
        return float(col[i_lo : i_hi + 1].max())


def load_c_ro() -> CRoTable:
    """The ISO 13855 Table 1 data shipped with cara (mm in the file, metres here)."""
    from cara.risk.tables import load_standard

    t = load_standard("iso13855")
    node = t["c_ro"]
    b = np.asarray(node["b"], dtype=float) / 1000.0
    rows = sorted((int(k), v) for k, v in node["rows"].items())
    a = np.asarray([k for k, _ in rows], dtype=float) / 1000.0
    c = np.asarray([v for _, v in rows], dtype=float) / 1000.0
    return CRoTable(a, b, c, t.edition.split("/")[0], node.get("unverified_cells", ()))


def reach_over_mask(
    spec: GridSpec,
    barrier_columns: np.ndarray,
    top: float,
    standing_columns: np.ndarray,
    table: CRoTable,
    max_stand_off: float,
) -> np.ndarray:
    """(nx, ny, nz) bool: voxels a hand can reach over one barrier by the C_RO table.

    barrier_columns : (nx, ny) bool, the barrier's floor footprint (its voxel columns).
    top : barrier height b, metres.
    standing_columns : (nx, ny) bool, where the person's body can be (floor + overhang).
    max_stand_off : barrier columns farther than this from the standing columns are not
        approached (metres).
    """
    s = spec.voxel_size
    out = spec.empty()
    col = table.column(top)
    if not barrier_columns.any() or not standing_columns.any() or col.max() <= 0:
        return out
    d_stand = ndimage.distance_transform_edt(~standing_columns, sampling=s)
    slack = 2.0 * np.sqrt(2.0) * s  # two centre-to-centre distances, each within s·√2
    z0 = spec.origin[2] + s * np.arange(spec.shape[2])
    c_layer = np.array([table.for_range(col, z, z + s) for z in z0])
    # bucket the barrier columns by their distance from where the person stands
    d_bar = np.where(barrier_columns, d_stand, np.inf)
    ok = d_bar <= max_stand_off + 1e-9
    if not ok.any():
        return out
    steps = np.floor(d_bar[ok] / s).astype(int)
    ij = np.argwhere(ok)
    # H = min over barrier columns of (distance to the column + the person's stand-off from it,
    # rounded down to whole voxels): a hand reaches v at layer z if H(v) <= C_RO(z)
    reach2d = np.full(barrier_columns.shape, np.inf)
    for k in np.unique(steps):
        src = np.zeros(barrier_columns.shape, dtype=bool)
        sel = ij[steps == k]
        src[sel[:, 0], sel[:, 1]] = True
        reach2d = np.minimum(reach2d, ndimage.distance_transform_edt(~src, sampling=s) + k * s)
    limit = np.where(c_layer > 0, c_layer + slack, -np.inf)  # no reach where C_RO = 0
    out[:] = reach2d[:, :, None] <= limit[None, None, :]
    return out
