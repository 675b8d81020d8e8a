"""Did a step carry a node through a triangle?  (The static solvers' tunnelling guard.)

Every node moves on the straight line x(tau) = x_a + tau (x_t - x_a), tau in
[0, 1], from an accepted state x_a to a trial state x_t.  Node p crosses
triangle T (not containing p) when the signed distance s(tau) of p to T's
plane (a cubic in tau) changes sign at some tau where p lies inside T.  The
cubic is sampled at ``SAMPLES + 1`` equally spaced tau; every sign change is
bisected to its root and the inside test made there.  This is continuous
collision detection (Provot, "Collision and self-collision handling in cloth
model dedicated to design garments", Graphics Interface 1997, sec. 4, who
solves the cubic exactly) with the cubic's roots found by sampling: two
roots within one sample interval are missed.  `ContactTerm` makes the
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


#: Samples of the signed-distance cubic per step (module doc).
SAMPLES = 8


@njit(cache=True)
def _at(xa, xt, tau, nodes, buf):
    """Positions of ``nodes`` (4,) at tau into ``buf`` rows 0..3 (buf is (4, 3))."""
    for q in range(4):
        for k in range(3):
            buf[q, k] = xa[nodes[q], k] + tau * (xt[nodes[q], k] - xa[nodes[q], k])


@njit(cache=True)
def _crosses(xa, xt, p, a, b, c, buf):
    """Whether node p passes through triangle (a, b, c) on the straight path (module doc)."""
    nodes = np.array([p, a, b, c])
    _at(xa, xt, 0.0, nodes, buf)
    s_prev = _side(buf[0], buf, 1, 2, 3)[0]
    t_prev = 0.0
    for i in range(1, SAMPLES + 1):
        tau = i / SAMPLES
        _at(xa, xt, tau, nodes, buf)
        s_now = _side(buf[0], buf, 1, 2, 3)[0]
        if (s_prev > 0.0 and s_now < 0.0) or (s_prev < 0.0 and s_now > 0.0):
            lo, hi, s_lo = t_prev, tau, s_prev
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                _at(xa, xt, mid, nodes, buf)
                s_mid = _side(buf[0], buf, 1, 2, 3)[0]
                if (s_mid > 0.0) == (s_lo > 0.0):
                    lo, s_lo = mid, s_mid
                else:
                    hi = mid
            _at(xa, xt, 0.5 * (lo + hi), nodes, buf)
            if _side(buf[0], buf, 1, 2, 3)[1]:
                return True
        s_prev, t_prev = s_now, tau
    return False


@njit(cache=True)
def _first_crossing(xa, xt, tri, lo, hi, h, start, items, mask):
    n = xa.shape[0]
    inv_h = 1.0 / h
    mark = np.full(tri.shape[0], -1, dtype=np.int64)
    buf = np.empty((4, 3))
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
                    q = grid._bucket(i, j, k, mask)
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
                        if _crosses(xa, xt, p, a, b, c, buf):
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
