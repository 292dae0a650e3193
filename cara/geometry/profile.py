"""Revolution profiles: the set swept by a revolute joint, stored in cylindrical cells.

A point ``x`` in the joint's child frame has cylindrical coordinates about the joint axis
``u`` (through the frame origin): height ``h = x.u``, radius ``rho = |x - h u|`` and angle
``psi`` about ``u`` (from a fixed reference direction ``e1``). Rotating the joint by ``q`` only
adds ``q`` to ``psi``. A :class:`Profile` marks cells ``(rho cell, h cell, psi bin)`` (cell edge
``cell`` metres, ``bins`` angle bins over a full turn) so that every point within the given
radius of an added point, rotated by any ``q`` in ``[lo, hi]``, lies in a marked cell.

Why this is conservative: the map ``x -> (rho, h)`` is 1-Lipschitz, so a point within ``r`` of
``x`` has ``(rho, h)`` within ``r`` of ``x``'s (the cells hit by that disc are marked with a
stencil), and its angle is within ``asin(r / rho)`` of ``x``'s (a full turn when
``r >= rho``); the rotation range shifts the angle interval by ``[lo, hi]``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Profile", "disc_stencil", "perpendicular_basis"]

_TWO_PI = 2.0 * np.pi


def perpendicular_basis(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``e1, e2`` (3,) with ``(e1, e2, u)`` right-handed orthonormal."""
    u = np.asarray(u, dtype=float)
    t = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = t - (t @ u) * u
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def disc_stencil(radius: float, cell: float) -> np.ndarray:
    """(m, 2) int offsets of every cell whose square can meet a disc of ``radius`` centred in
    cell (0, 0): the gap between the two squares, ``cell * |max(|o| - 1, 0)|``, is <= radius."""
    s = int(np.ceil(radius / cell)) + 1
    o = np.arange(-s, s + 1)
    oi, oj = np.meshgrid(o, o, indexing="ij")
    gap = cell * np.hypot(np.maximum(np.abs(oi) - 1, 0), np.maximum(np.abs(oj) - 1, 0))
    keep = gap <= radius
    return np.column_stack([oi[keep], oj[keep]])


class Profile:
    """Marked cylindrical cells of a joint's swept set (a builder, then read-only arrays).

    axis : (3,) unit axis in the child frame; lo, hi : joint range (rad); cell : metres;
    bins : angle bins (1 when the range covers a full turn); rho_max, h_lo, h_hi : metres,
    bounds of everything that will be added (points plus their radius).
    """

    def __init__(self, axis, lo: float, hi: float, cell: float, bins: int, rho_max, h_lo, h_hi):
        self.u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.e1, self.e2 = perpendicular_basis(self.u)
        self.full = (hi - lo) >= _TWO_PI - 1e-12
        shift = _TWO_PI * np.floor((lo + np.pi) / _TWO_PI)  # lo in [-pi, pi)
        self.lo, self.hi = float(lo - shift), float(hi - shift)
        self.cell = float(cell)
        self.bins = 1 if self.full else int(bins)
        self.h0 = float(h_lo) - 2 * cell
        self.nr = int(np.ceil(rho_max / cell)) + 3
        self.nh = int(np.ceil((h_hi - self.h0) / cell)) + 3
        self.mask = np.zeros((self.nr, self.nh, self.bins), dtype=bool)

    def coordinates(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rho, h, psi) of points (n, 3) in the child frame; psi in [0, 2 pi)."""
        h = pts @ self.u
        x, y = pts @ self.e1, pts @ self.e2
        return np.hypot(x, y), h, np.mod(np.arctan2(y, x), _TWO_PI)

    def add(self, pts: np.ndarray, radius: float) -> None:
        """Mark the sweep of every point within ``radius`` of ``pts`` (n, 3), child frame."""
        if len(pts) == 0:
            return
        rho, h, psi = self.coordinates(pts)
        ir = np.floor(rho / self.cell).astype(np.int64)
        ih = np.floor((h - self.h0) / self.cell).astype(np.int64)
        if self.full:
            k = np.zeros(len(pts), dtype=np.int64)
        else:
            k = np.minimum((psi / (_TWO_PI / self.bins)).astype(np.int64), self.bins - 1)
        raw = np.zeros_like(self.mask)
        raw[ir, ih, k] = True
        if not self.full:
            raw = self._spread_angles(raw, radius)
        st = disc_stencil(radius, self.cell)
        out = np.zeros_like(raw)
        nr, nh = self.nr, self.nh
        for di, dj in st:  # shifted OR; cells shifted below rho = 0 are dropped (rho >= 0)
            a0, a1 = max(0, di), min(nr, nr + di)
            b0, b1 = max(0, dj), min(nh, nh + dj)
            out[a0:a1, b0:b1] |= raw[a0 - di : a1 - di, b0 - dj : b1 - dj]
        self.mask |= out

    def _spread_angles(self, raw: np.ndarray, radius: float) -> np.ndarray:
        """Widen each row's angle bins by the dilation's angular extent and the joint range."""
        w = _TWO_PI / self.bins
        r_lo = np.arange(self.nr) * self.cell
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha = np.where(radius < r_lo, np.arcsin(np.minimum(radius / r_lo, 1.0)), np.pi)
        d_lo = np.floor((self.lo - alpha) / w).astype(np.int64)
        d_hi = np.ceil((self.hi + alpha) / w).astype(np.int64)
        out = np.zeros_like(raw)
        full_rows = (d_hi - d_lo + 1) >= self.bins
        out[full_rows] = raw[full_rows].any(axis=2, keepdims=True)
        K = self.bins
        kk = np.arange(K)
        for i in np.flatnonzero(~full_rows & raw.any(axis=(1, 2))):
            row = raw[i].astype(np.int32)
            cs = np.concatenate(
                [np.zeros((row.shape[0], 1), np.int32), np.cumsum(np.tile(row, (1, 5)), axis=1)],
                axis=1,
            )
            # output bin k is hit by source bins k - d_hi .. k - d_lo (circular)
            out[i] = (cs[:, kk - d_lo[i] + 2 * K + 1] - cs[:, kk - d_hi[i] + 2 * K]) > 0
        return out

    def boundary(self) -> np.ndarray:
        """(m, 3) int indices of marked cells with a face neighbour that is not marked.

        Row rho = 0 counts as bordering an unmarked cell (safe side: the axis is emitted)."""
        m = self.mask
        inner = m.copy()
        inner[0] = False
        inner[1:] &= m[:-1]
        inner[:-1] &= m[1:]
        inner[-1] = False
        inner[:, 1:] &= m[:, :-1]
        inner[:, :-1] &= m[:, 1:]
        inner[:, 0] = inner[:, -1] = False
        if not self.full:
            inner &= np.roll(m, 1, axis=2) & np.roll(m, -1, axis=2)
        return np.argwhere(m & ~inner)

    def emit(self, eps: float) -> tuple[np.ndarray, float]:
        """Points (n, 3) in the child frame covering the swept cells' boundary.

        Every point of the revolved boundary cells lies within ``cell/sqrt(2) + eps`` (the
        returned radius) of a returned point: cell centre to cell corner in (rho, h), plus
        at most ``eps`` of arc between neighbouring emitted angles."""
        idx = self.boundary()
        if len(idx) == 0:
            return np.zeros((0, 3)), 0.0
        rc = (idx[:, 0] + 0.5) * self.cell
        hc = self.h0 + (idx[:, 1] + 0.5) * self.cell
        w = _TWO_PI / self.bins
        n = np.maximum(1, np.ceil(rc * w / (2 * eps))).astype(np.int64)
        rep = np.repeat(np.arange(len(idx)), n)
        start = np.repeat(np.cumsum(n) - n, n)
        m = np.arange(len(rep)) - start
        ang = idx[rep, 2] * w + (m + 0.5) * w / n[rep]
        r = rc[rep]
        pts = (
            hc[rep, None] * self.u
            + r[:, None] * np.cos(ang)[:, None] * self.e1
            + r[:, None] * np.sin(ang)[:, None] * self.e2
        )
        return pts, self.cell / np.sqrt(2.0) + eps
