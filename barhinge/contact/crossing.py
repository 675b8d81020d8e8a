"""Did a step carry a node through a triangle?  (The static solvers' tunnelling guard.)

Between an accepted state x_a and a trial state x_t, node p has crossed
triangle T (not containing p) when

* the segment x_a[p] -> x_t[p] crosses T at x_a or at x_t (the node moved
  through a layer), or
* the signed distance of p to T's plane changes sign between x_a and x_t
  while p projects into T at both states (the layer moved through the node).

This is a discrete approximation of continuous collision detection (exact
CCD solves a cubic in time per pair: Provot, "Collision and self-collision
handling in cloth model dedicated to design garments", 1997), exact for a
step in which the triangle or the node stands still.  `ContactTerm` makes the
energy of a crossed trial state infinite, so a line search on the energy
(Newton's, the relaxation's restarts) cuts the step instead of jumping through
a layer.  Broad phase: triangle boxes over both states in the hash of
`barhinge.contact.grid`, queried with each node's segment box.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import grid


@njit(cache=True, inline="always")
def _side(xp, x, a, b, c):
    """Signed distance (unnormalised) of point xp to the plane of (a, b, c) and whether its
    projection lies in the closed triangle; normal (b - a) x (c - a)."""
    ux, uy, uz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    vx, vy, vz = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    s = nx * (xp[0] - x[a, 0]) + ny * (xp[1] - x[a, 1]) + nz * (xp[2] - x[a, 2])
    inside = True
    tri = (a, b, c)
    for e in range(3):
        i, j = tri[e], tri[(e + 1) % 3]
        ex, ey, ez = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
        wx, wy, wz = xp[0] - x[i, 0], xp[1] - x[i, 1], xp[2] - x[i, 2]
        cx, cy, cz = ey * wz - ez * wy, ez * wx - ex * wz, ex * wy - ey * wx
        if cx * nx + cy * ny + cz * nz < 0.0:
            inside = False
    return s, inside


@njit(cache=True, inline="always")
def _segment_crosses(p0, p1, x, a, b, c):
    s0, _ = _side(p0, x, a, b, c)
    s1, _ = _side(p1, x, a, b, c)
    if not ((s0 > 0.0 and s1 < 0.0) or (s0 < 0.0 and s1 > 0.0)):
        return False
    t = s0 / (s0 - s1)
    y = np.empty(3)
    for k in range(3):
        y[k] = p0[k] + t * (p1[k] - p0[k])
    return _side(y, x, a, b, c)[1]


@njit(cache=True)
def _first_crossing(xa, xt, tri, lo, hi, h, start, items, mask):
    n = xa.shape[0]
    inv_h = 1.0 / h
    mark = np.full(tri.shape[0], -1, dtype=np.int64)
    for p in range(n):
        plo = np.minimum(xa[p], xt[p])
        phi = np.maximum(xa[p], xt[p])
        i0 = np.int64(np.floor(plo[0] * inv_h))
        j0 = np.int64(np.floor(plo[1] * inv_h))
        k0 = np.int64(np.floor(plo[2] * inv_h))
        i1 = np.int64(np.floor(phi[0] * inv_h))
        j1 = np.int64(np.floor(phi[1] * inv_h))
        k1 = np.int64(np.floor(phi[2] * inv_h))
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    q = ((i * grid._P1) ^ (j * grid._P2) ^ (k * grid._P3)) & mask
                    for m in range(start[q], start[q + 1]):
                        t = items[m]
                        if mark[t] == p:
                            continue
                        mark[t] = p
                        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
                        if a == p or b == p or c == p:
                            continue
                        if (phi[0] < lo[t, 0] or plo[0] > hi[t, 0] or phi[1] < lo[t, 1]
                                or plo[1] > hi[t, 1] or phi[2] < lo[t, 2] or plo[2] > hi[t, 2]):
                            continue
                        if _segment_crosses(xa[p], xt[p], xt, a, b, c) or \
                                _segment_crosses(xa[p], xt[p], xa, a, b, c):
                            return p, t
                        sa, ina = _side(xa[p], xa, a, b, c)
                        st, int_ = _side(xt[p], xt, a, b, c)
                        if ina and int_ and ((sa > 0.0 and st < 0.0) or (sa < 0.0 and st > 0.0)):
                            return p, t
    return -1, -1


def first_crossing(xa: np.ndarray, xt: np.ndarray, faces: np.ndarray) -> tuple[int, int]:
    """``(node, triangle)`` of a crossing between states ``xa`` and ``xt`` (n, 3), or (-1, -1)."""
    nt = len(faces)
    lo, hi = np.empty((nt, 3)), np.empty((nt, 3))
    lo2, hi2 = np.empty((nt, 3)), np.empty((nt, 3))
    grid.triangle_boxes(xa, faces, 0.0, lo, hi)
    grid.triangle_boxes(xt, faces, 0.0, lo2, hi2)
    np.minimum(lo, lo2, out=lo)
    np.maximum(hi, hi2, out=hi)
    h = grid.cell_size(lo, hi)
    start, items, mask = grid.build(lo, hi, h)
    p, t = _first_crossing(xa, xt, faces, lo, hi, h, start, items, mask)
    return int(p), int(t)
