"""Revolution profiles: the set swept by a revolute joint, stored in cylindrical cells.

A point ``x`` in the joint's child frame has cylindrical coordinates about the joint axis
``u`` (through the frame origin): height ``h = x.u``, radius ``rho = |x - h u|`` and angle
``psi`` about ``u`` (from a fixed reference direction ``e1``). Rotating the joint by ``q`` only
adds ``q`` to ``psi``. A :class:`Profile` marks cells ``(rho cell, h cell, psi bin)`` (cell edge
``cell`` metres on the lattice ``cell * Z``, ``bins`` angle bins of ``2 pi / bins`` over a full
turn, bin ``k`` covering ``[k w, (k + 1) w]``) so that every point within the given radius of an
added point, rotated by any ``q`` in ``[lo, hi]``, lies in a marked cell.

Storage: the angle bins of one ``(rho, h)`` cell are a bit set of ``bins`` bits in
``bins / 64`` uint64 words (bin ``k`` is bit ``k % 64`` of word ``k // 64``).

Why marking is conservative: the map ``x -> (rho, h)`` is 1-Lipschitz, so a point within ``r``
of ``x`` has ``(rho, h)`` within ``r`` of ``x``'s; every cell whose square meets that disc is
marked (tested per point, exactly). Its angle is within ``asin(r / rho)`` of ``x``'s (a full
turn when ``r >= rho``); the rotation range shifts the angle interval by ``[lo, hi]``, and the
interval is rounded outward to whole bins.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = ["Profile", "perpendicular_basis", "rotate_bits", "interval_bits"]

_TWO_PI = 2.0 * np.pi
_ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
_GUARD = 1e-9  # metres added to every marking radius against floating-point rounding


def perpendicular_basis(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``e1, e2`` (3,) with ``(e1, e2, u)`` right-handed orthonormal."""
    u = np.asarray(u, dtype=float)
    t = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = t - (t @ u) * u
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def rotate_bits(x: np.ndarray, d: int, bins: int) -> np.ndarray:
    """Bit sets ``x`` (..., bins/64) uint64 rotated so that bin ``k`` of the result is bin
    ``(k - d) mod bins`` of ``x``."""
    d = int(d) % bins
    a, b = divmod(d, 64)
    y = np.roll(x, a, axis=-1) if a else x
    if b:
        y = (y << np.uint64(b)) | (np.roll(y, 1, axis=-1) >> np.uint64(64 - b))
    return y


def interval_bits(bins: int) -> np.ndarray:
    """Table (bins, bins + 1, bins/64) uint64: entry ``[s, n]`` has bins ``s .. s + n - 1``
    (mod ``bins``) set."""
    k = np.arange(bins)
    rel = np.mod(k[None, None, :] - k[:, None, None], bins)  # (s, 1, bin)
    on = rel < np.arange(bins + 1)[None, :, None]  # (s, n, bin)
    return np.packbits(on, axis=-1, bitorder="little").view(np.uint64)


class Profile:
    """Marked cylindrical cells of a joint's swept set (a builder, then read-only arrays).

    axis : (3,) unit axis in the child frame; lo, hi : joint range (rad); cell : metres;
    bins : angle bins over a full turn (a multiple of 64); rho_max, h_lo, h_hi : metres,
    bounds of everything that will be added (points plus their radius).
    ``bits`` (nr, nh, bins/64) uint64 holds the marks; ``full`` when the range is a full turn.
    """

    def __init__(self, axis, lo: float, hi: float, cell: float, bins: int, rho_max, h_lo, h_hi):
        if bins % 64 or bins <= 0:
            raise ValueError(f"bins must be a positive multiple of 64, got {bins!r}")
        self.u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.e1, self.e2 = perpendicular_basis(self.u)
        self.full = (hi - lo) >= _TWO_PI - 1e-12
        shift = _TWO_PI * np.floor((lo + np.pi) / _TWO_PI)  # lo in [-pi, pi)
        self.lo, self.hi = float(lo - shift), float(hi - shift)
        self.cell = float(cell)
        self.bins = int(bins)
        self.words = self.bins // 64
        # lattice-aligned (cell * Z) so that runs with other limits round the same way
        self.h0 = (np.floor(float(h_lo) / cell) - 2) * cell
        self.nr = int(np.ceil(rho_max / cell)) + 3
        self.nh = int(np.ceil((h_hi - self.h0) / cell)) + 3
        self.bits = np.zeros((self.nr, self.nh, self.words), dtype=np.uint64)

    def frame(self) -> np.ndarray:
        """(3, 3): columns ``e1, e2, u`` (child frame)."""
        return np.column_stack([self.e1, self.e2, self.u])

    def add(
        self,
        x: np.ndarray,
        y: np.ndarray,
        h: np.ndarray,
        radius: float,
        sub: int = 3,
        rho: np.ndarray | None = None,
    ) -> None:
        """Mark the sweep of every point within ``radius`` (m) of the points whose
        coordinates along ``e1, e2, u`` are ``x, y, h`` (each (n,), metres, child frame);
        ``rho``: ``np.hypot(x, y)`` if the caller has it.

        Points are binned into sub-squares of ``cell / sub``; a cell is marked when the disc
        about some point of an occupied sub-square can meet it. The angle interval uses
        ``asin(radius / rho_low)`` with ``rho_low`` the lower edge of the point's own rho cell
        (an upper bound of the point's ``asin(radius / rho)``)."""
        if len(x) == 0:
            return
        rho = np.hypot(x, y) if rho is None else rho
        span = (float(rho.min()), float(rho.max()), float(h.min()), float(h.max()))
        self.add_chunks([(x, y, h, rho)], radius, span, sub)

    def add_chunks(self, chunks, radius: float, span, sub: int = 3) -> None:
        """:meth:`add` of the union of ``chunks``, an iterable of ``(x, y, h, rho)`` arrays
        (``rho`` = ``np.hypot(x, y)``), without holding more than one chunk's temporaries:
        marking is an OR over points, so the marks are the same as one :meth:`add` of all
        of them. ``span`` = ``(rho_min, rho_max, h_min, h_max)`` of all the points (m)."""
        radius = float(radius) + _GUARD
        if self.full:
            self._add_full(chunks, span, radius, 4)
            return
        c, K = self.cell, self.bins
        W = self.words
        q = c / sub
        k = int(np.floor(radius / c)) + 1
        # only the window of the occupied cells grown by k is touched (shifts beyond it fall
        # past the array edges, where they are dropped anyway); the cell index is monotone
        # in rho and h, so the extreme points give its range
        i_lo, i_hi = int(span[0] / c), int(span[1] / c)
        j_lo, j_hi = int((span[2] - self.h0) / c), int((span[3] - self.h0) / c)
        r0, r1 = max(0, i_lo - k), min(self.nr, i_hi + k + 1)
        c0, c1 = max(0, j_lo - k), min(self.nh, j_hi + k + 1)
        nr, nh = r1 - r0, c1 - c0
        # classes with the same stencil (the cells that a disc about a point of the sub-square
        # can meet) are marked together; for radius < cell there is one group
        groups = _stencil_groups(c, sub, k, radius)
        per_class = len(groups) > 2 * k + 1
        gid = np.arange(sub * sub, dtype=np.int64)
        if not per_class:
            for g, (members, _) in enumerate(groups):
                gid[list(members)] = g
        n_raw = sub * sub if per_class else len(groups)
        size = nr * nh * W
        raws = np.zeros(n_raw * size, dtype=np.uint64)
        for x, y, h, rho in chunks:
            # (in-place forms of the same float operations: fewer temporaries of n points)
            t = np.divide(rho, c)
            ir = t.astype(np.int64)  # rho >= 0 and h - h0 >= 2 cell: truncation = floor
            hr = np.subtract(h, self.h0)
            np.divide(hr, c, out=t)
            ih = t.astype(np.int64)
            np.multiply(ir, c, out=t)
            np.subtract(rho, t, out=t)  # position inside the cell, [0, c)
            np.divide(t, q, out=t)
            cls = t.astype(np.int64)
            np.minimum(cls, sub - 1, out=cls)
            cls *= sub
            np.multiply(ih, c, out=t)
            np.subtract(hr, t, out=t)
            np.divide(t, q, out=t)
            fh = t.astype(np.int64)
            np.minimum(fh, sub - 1, out=fh)
            cls += fh
            psi = np.arctan2(y, x, out=hr)
            np.mod(psi, _TWO_PI, out=psi)
            np.divide(psi, _TWO_PI / K, out=psi)
            b = psi.astype(np.int64)
            np.minimum(b, K - 1, out=b)
            del t, hr, psi, fh
            lin = gid[cls]
            lin *= size
            ir -= r0
            ir *= nh
            ih -= c0
            ir += ih
            ir *= W
            lin += ir
            lin += b >> 6
            del cls, ir, ih
            np.bitwise_or.at(raws, lin, np.left_shift(np.uint64(1), (b & 63).astype(np.uint64)))
            del lin, b
        raws = raws.reshape(n_raw, nr, nh, W)
        dst = self.bits[r0:r1, c0:c1]
        # the angle spread depends on the source row only and is linear in the bit sets: it
        # is applied once per group (before its shifts) or once per row offset (after the
        # h shifts of every class, as in the sum over classes), whichever is fewer
        if not per_class:
            for g, (_, rows) in enumerate(groups):
                _or_stencil(dst, self._spread(raws[g], radius, r0), rows)
            return
        for oi in range(-k, k + 1):
            acc = np.zeros((nr, nh, W), dtype=np.uint64)  # source rows, shifted in h only
            hit = False
            for members, rows in groups:
                for o, lo, hi in rows:
                    if o != oi:
                        continue
                    for m in members:
                        _or_shifted_h(acc, raws[m], lo, hi)
                        hit = True
            if hit:
                spread = self._spread(acc, radius, r0)
                a0, a1 = max(0, oi), min(nr, nr + oi)  # rows below rho = 0 do not exist
                dst[a0:a1] |= spread[a0 - oi : a1 - oi]

    def _add_full(self, chunks, span, radius: float, sub: int = 4) -> None:
        """Full-turn marking: points are binned into sub-squares of ``cell / sub``; a cell is
        marked when the disc of ``radius`` about some point of an occupied sub-square can
        meet it (gap between the sub-square and the cell <= radius)."""
        c = self.cell
        q = c / sub
        G = np.zeros((self.nr * sub, self.nh * sub), dtype=bool)
        for _, _, h, rho in chunks:
            fi = np.floor(rho / q).astype(np.int64)
            fj = np.floor((h - self.h0) / q).astype(np.int64)
            G[fi, fj] = True
            del fi, fj
        out = np.zeros((self.nr, self.nh), dtype=bool)
        k = int(np.floor(radius / c)) + 1
        nr, nh = self.nr, self.nh
        for a in range(sub):
            for b in range(sub):
                raw = G[a::sub, b::sub]
                if not raw.any():
                    continue
                for oi in range(-k, k + 1):
                    gi = max(0.0, oi * c - (a + 1) * q, a * q - (oi + 1) * c)
                    for oj in range(-k, k + 1):
                        gj = max(0.0, oj * c - (b + 1) * q, b * q - (oj + 1) * c)
                        if gi * gi + gj * gj > radius * radius:
                            continue
                        # target (i + oi, j + oj); rows below rho = 0 do not exist
                        a0, a1 = max(0, oi), min(nr, nr + oi)
                        b0, b1 = max(0, oj), min(nh, nh + oj)
                        out[a0:a1, b0:b1] |= raw[a0 - oi : a1 - oi, b0 - oj : b1 - oj]
        self.bits[out] = _ONES

    def _spread(self, src: np.ndarray, radius: float, row0: int = 0) -> np.ndarray:
        """Angle bins of ``src`` (n, nh, words), rows ``row0 .. row0 + n - 1`` of the profile,
        widened by the joint range and each row's angular extent of the disc."""
        c, K = self.cell, self.bins
        w = _TWO_PI / K
        rho_low = (row0 + np.arange(len(src))) * c
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha = np.where(radius < rho_low, np.arcsin(np.minimum(radius / rho_low, 1)), np.pi)
        d_lo = np.floor((self.lo - alpha) / w).astype(np.int64)
        n = np.minimum(np.ceil((self.hi + alpha) / w).astype(np.int64) - d_lo + 1, K)
        out = np.zeros_like(src)
        used = np.flatnonzero(np.any(src != 0, axis=(1, 2)))
        if len(used) == 0:
            return out
        keys = np.stack([d_lo[used], n[used]], axis=1)
        for key in np.unique(keys, axis=0):
            rows = used[np.all(keys == key, axis=1)]
            a = src[rows]
            lo_, width = int(key[0]), int(key[1])
            if width >= K:
                out[rows] = np.where(np.any(a != 0, axis=-1, keepdims=True), _ONES, np.uint64(0))
                continue
            cur = 1
            while cur * 2 <= width:
                a = a | rotate_bits(a, cur, K)
                cur *= 2
            if cur < width:
                a = a | rotate_bits(a, width - cur, K)
            out[rows] = rotate_bits(a, lo_, K)
        return out

    def fill(self) -> int:
        """Mark every cell enclosed by fully marked cells (all bins), returning the count.

        A component of the (rho, h) half-plane outside the fully marked cells that does not
        reach the outer grid edge (rho max, h min, h max) revolves into a bounded region whose
        boundary lies in the revolved full cells (crossing the axis stays in the component)."""
        full = np.all(self.bits == _ONES, axis=-1)
        lab, n = ndimage.label(~full)
        if n == 0:
            return 0
        border = np.unique(np.concatenate([lab[-1], lab[:, 0], lab[:, -1]]))
        inside = (lab > 0) & ~np.isin(lab, border)
        self.bits[inside] = _ONES
        return int(inside.sum())

    def faces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Boundary of the marked set as ``(rings, cells, psi_faces)``.

        cells (m, 3) int ``(ir, ih, bin)``: marked cells with an unmarked (rho, h) face
        neighbour in the same bin (row rho = 0 always counts: the axis is emitted);
        rings (q, 2) int ``(ir, ih)``: cells where that holds for every bin (a whole ring),
        not repeated in ``cells``; psi_faces (p, 3) int ``(ir, ih, k)``: the plane at angle
        ``k w`` between bins ``k - 1`` and ``k`` separates a marked from an unmarked cell
        whose (rho, h) faces are all interior."""
        B = self.bits
        nb = B.copy()
        nb[0] = 0
        nb[1:] &= B[:-1]
        nb[:-1] &= B[1:]
        nb[-1] = 0
        nb[:, 1:] &= B[:, :-1]
        nb[:, :-1] &= B[:, 1:]
        nb[:, 0] = 0
        nb[:, -1] = 0
        edge = B & ~nb
        ring = np.all(edge == _ONES, axis=-1)
        rings = np.argwhere(ring)
        edge[ring] = 0
        cells = _unpack(edge, self.bins)
        if self.full:
            return rings, cells, np.zeros((0, 3), dtype=np.int64)
        inner = B & nb  # marked, every (rho, h) neighbour marked in the same bin
        prev = rotate_bits(B, 1, self.bins)  # bin k holds bin k - 1
        nxt = rotate_bits(B, -1, self.bins)  # bin k holds bin k + 1
        lower = _unpack(inner & ~prev, self.bins)  # face at k w
        upper = _unpack(inner & ~nxt, self.bins)  # face at (k + 1) w
        upper[:, 2] = (upper[:, 2] + 1) % self.bins
        return rings, cells, np.concatenate([lower, upper])

    def emit(self, eps: float) -> tuple[np.ndarray, float]:
        """Points (n, 3) covering the boundary of the marked cells, in the profile frame
        (coordinates along ``e1, e2, u`` of the child frame; see :meth:`frame`).

        Boundary cells are emitted along their arc (a whole ring as one circle) at the
        cell-centre (rho, h), at most ``2 eps`` of arc apart measured at the cell's outer
        radius; psi faces by their centre. Every point of the boundary lies within
        ``sqrt(cell^2 / 2 + eps^2)`` (the returned radius) of a returned point
        (docs/reach.md)."""
        rings, cells, faces = self.faces()
        c, K = self.cell, self.bins
        w = _TWO_PI / K
        radius = float(np.sqrt(0.5 * c * c + eps * eps))
        if len(rings) == 0 and len(cells) == 0 and len(faces) == 0:
            return np.zeros((0, 3)), 0.0
        ir = np.concatenate([rings[:, 0], cells[:, 0]])
        ih = np.concatenate([rings[:, 1], cells[:, 1]])
        start = np.concatenate([np.zeros(len(rings)), cells[:, 2] * w])
        span = np.concatenate([np.full(len(rings), _TWO_PI), np.full(len(cells), w)])
        n = np.maximum(1, np.ceil((ir + 1) * c * span / (2 * eps))).astype(np.int64)
        rep = np.repeat(np.arange(len(n)), n)
        m = np.arange(len(rep)) - np.repeat(np.cumsum(n) - n, n)
        # the arcs repeat (every ring of one rho row has the same n): the angles of each
        # distinct (start, span, n) and their cosines and sines are computed once, with the
        # same float operations as per point, and gathered
        keys = np.stack([start, span, n.astype(float)], axis=1)
        uk, first, inv = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        un = n[first]
        off = np.cumsum(un) - un
        urep = np.repeat(np.arange(len(un)), un)
        um = np.arange(len(urep)) - np.repeat(off, un)
        ang = np.concatenate([start[first][urep] + (um + 0.5) * (span[first] / un)[urep], faces[:, 2] * w])
        cos, sin = np.cos(ang), np.sin(ang)
        at = np.concatenate([off[inv.reshape(-1)][rep] + m, len(urep) + np.arange(len(faces))])
        r = (np.concatenate([ir[rep], faces[:, 0]]) + 0.5) * c
        pts = np.empty((len(r), 3))
        pts[:, 0] = r * cos[at]
        pts[:, 1] = r * sin[at]
        pts[:, 2] = self.h0 + (np.concatenate([ih[rep], faces[:, 1]]) + 0.5) * c
        return pts, radius


def _stencil_groups(c: float, sub: int, k: int, radius: float) -> list:
    """Sub-square classes grouped by stencil: ``[(classes, rows), ...]`` where ``rows`` is
    ``((oi, oj_lo, oj_hi), ...)``: the cells at offset ``(oi, oj)``, ``oj_lo <= oj <= oj_hi``,
    are those whose square lies within ``radius`` of the class's sub-square (edge ``c / sub``,
    cell edge ``c``, offsets ``-k .. k``); the allowed ``oj`` of one ``oi`` form an interval
    because the gap grows with ``|oj|`` on either side."""
    q = c / sub
    offs = range(-k, k + 1)
    gap = [[max(0.0, o * c - (a + 1) * q, a * q - (o + 1) * c) for o in offs] for a in range(sub)]
    out: dict = {}
    for ca in range(sub):
        for cb in range(sub):
            rows = []
            for i, oi in enumerate(offs):
                ok = [
                    oj
                    for j, oj in enumerate(offs)
                    if gap[ca][i] * gap[ca][i] + gap[cb][j] * gap[cb][j] <= radius * radius
                ]
                if ok:
                    assert ok == list(range(ok[0], ok[-1] + 1))  # an interval (see above)
                    rows.append((oi, ok[0], ok[-1]))
            out.setdefault(tuple(rows), []).append(ca * sub + cb)
    return [(tuple(m), rows) for rows, m in out.items()]


def _or_stencil(dst: np.ndarray, src: np.ndarray, rows) -> None:
    """``dst[i + oi, j + oj] |= src[i, j]`` for every ``(oi, oj_lo, oj_hi)`` of ``rows`` and
    ``oj_lo <= oj <= oj_hi`` (both (nr, nh, ...); shifts past the array edges are dropped)."""
    nr = src.shape[0]
    runs: dict[tuple[int, int], np.ndarray] = {}
    for oi, lo, hi in rows:
        acc = runs.get((lo, hi))
        if acc is None:
            acc = runs[(lo, hi)] = np.zeros_like(src)
            _or_shifted_h(acc, src, lo, hi)
        a0, a1 = max(0, oi), min(nr, nr + oi)
        dst[a0:a1] |= acc[a0 - oi : a1 - oi]


def _or_shifted_h(acc: np.ndarray, src: np.ndarray, lo: int, hi: int) -> None:
    """``acc[:, j + oj] |= src[:, j]`` for ``lo <= oj <= hi`` (shifts past the edge dropped)."""
    nh = src.shape[1]
    for oj in range(lo, hi + 1):
        b0, b1 = max(0, oj), min(nh, nh + oj)
        acc[:, b0:b1] |= src[:, b0 - oj : b1 - oj]


def _unpack(bits: np.ndarray, bins: int) -> np.ndarray:
    """(m, 3) int ``(ir, ih, bin)`` of every set bit of ``bits`` (nr, nh, bins/64)."""
    any_ = np.any(bits != 0, axis=-1)
    ij = np.argwhere(any_)
    if len(ij) == 0:
        return np.zeros((0, 3), dtype=np.int64)
    sub = np.unpackbits(bits[any_].view(np.uint8), axis=-1, bitorder="little")[:, :bins]
    row, k = np.nonzero(sub)
    return np.column_stack([ij[row], k]).astype(np.int64)
