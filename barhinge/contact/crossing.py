"""Did a step carry a node through a triangle or an edge through an edge?  (The tunnelling guard.)

Every node moves on the straight line x(tau) = x_a + tau (x_t - x_a), tau in
[0, 1], from an accepted state x_a to a trial state x_t.  Node p crosses
triangle T (not containing p) when the signed distance s(tau) of p to T's
plane (a cubic in tau) changes sign at some tau where p lies inside T.  The
cubic is sampled at ``SAMPLES + 1`` equally spaced tau; every sign change
between two samples off the plane (a sample exactly on it is passed over, so
that a node of a flat sheet leaving the plane of its neighbours does not count
and one that touches the plane at a sample on its way through does) is
bisected to its root and the inside test made there.

This is continuous collision detection (Provot, "Collision and self-collision
handling in cloth model dedicated to design garments", Graphics Interface
1997, sec. 4, who solves the cubic exactly) with the cubic's roots found by sampling: two
roots within one sample interval are missed.  `ContactTerm` makes the
energy of a crossed trial state infinite, so a line search on the energy
(Newton's, the relaxation's restarts) cuts the step instead of jumping through
a layer.  Broad phase: triangle boxes over both states in the hash of
`barhinge.contact.grid`, queried with each node's segment box.

Edge through edge (`first_edge_crossing`): edges (a0, a1) and (b0, b1)
sharing no node pass through each other where the four nodes become coplanar,
a sign change of the triple product ``(u x v) . (x_b0 - x_a0)`` (a cubic in
tau as well; Provot 1997, sec. 4, the edge-edge case), at a tau where the two
lines meet inside both edges.  The same sampling and bisection find the
roots; parallel edges are passed over (their end nodes meet the triangles
first). Broad phase: the edges' boxes over both states, one query per edge.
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
        if s_now == 0.0:
            continue  # on the plane at a sample: the sign after it decides (module doc)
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


def _swept_boxes(boxes, xa, xt, elements):
    """Boxes of ``elements`` (rows of node indices) over both states ``xa`` and ``xt`` (n, 3) and
    their hash: ``(lo, hi, h, start, items, mask)``.

    ``boxes`` is `grid.triangle_boxes` or `grid.edge_boxes`; each box is the smallest holding the
    element's boxes at both states (no pad), so that it holds the element all along the straight
    path from one to the other.
    """
    m = len(elements)
    lo, hi = np.empty((m, 3)), np.empty((m, 3))
    lo2, hi2 = np.empty((m, 3)), np.empty((m, 3))
    boxes(xa, elements, 0.0, lo, hi)
    boxes(xt, elements, 0.0, lo2, hi2)
    np.minimum(lo, lo2, out=lo)
    np.maximum(hi, hi2, out=hi)
    h = grid.cell_size(lo, hi)
    start, items, mask = grid.build(lo, hi, h)
    return lo, hi, h, start, items, mask


@njit(cache=True)
def _first_crossing(xa, xt, tri, lo, hi, h, start, items, mask):
    n = xa.shape[0]
    inv_h = 1.0 / h
    mark = np.full(tri.shape[0], -1, dtype=np.int64)
    found = np.empty(tri.shape[0], dtype=np.int64)
    buf = np.empty((4, 3))
    for p in range(n):
        plo = np.minimum(xa[p], xt[p])
        phi = np.maximum(xa[p], xt[p])
        for r in range(grid._overlapping(plo, phi, lo, hi, inv_h, start, items, mask, mark, p, 0,
                                         found)):
            t = found[r]
            a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
            if a == p or b == p or c == p:
                continue
            if _crosses(xa, xt, p, a, b, c, buf):
                return p, t
    return -1, -1


def first_crossing(xa: np.ndarray, xt: np.ndarray, faces: np.ndarray) -> tuple[int, int]:
    """``(node, triangle)`` of a crossing between states ``xa`` and ``xt`` (n, 3), or (-1, -1)."""
    p, t = _first_crossing(xa, xt, faces, *_swept_boxes(grid.triangle_boxes, xa, xt, faces))
    return int(p), int(t)


@njit(cache=True, inline="always")
def _coplanar(buf):
    """Triple product (u x v) . (x_b0 - x_a0) of the edges in rows 0, 1 and 2, 3 of ``buf``."""
    ux, uy, uz = buf[1, 0] - buf[0, 0], buf[1, 1] - buf[0, 1], buf[1, 2] - buf[0, 2]
    vx, vy, vz = buf[3, 0] - buf[2, 0], buf[3, 1] - buf[2, 1], buf[3, 2] - buf[2, 2]
    wx, wy, wz = buf[2, 0] - buf[0, 0], buf[2, 1] - buf[0, 1], buf[2, 2] - buf[0, 2]
    return (uy * vz - uz * vy) * wx + (uz * vx - ux * vz) * wy + (ux * vy - uy * vx) * wz


@njit(cache=True, inline="always")
def _lines_meet_inside(buf):
    """Whether the closest points of the two (coplanar) lines lie on both edges (closed)."""
    ux, uy, uz = buf[1, 0] - buf[0, 0], buf[1, 1] - buf[0, 1], buf[1, 2] - buf[0, 2]
    vx, vy, vz = buf[3, 0] - buf[2, 0], buf[3, 1] - buf[2, 1], buf[3, 2] - buf[2, 2]
    wx, wy, wz = buf[0, 0] - buf[2, 0], buf[0, 1] - buf[2, 1], buf[0, 2] - buf[2, 2]
    aa = ux * ux + uy * uy + uz * uz
    ee = vx * vx + vy * vy + vz * vz
    bb = ux * vx + uy * vy + uz * vz
    cc = ux * wx + uy * wy + uz * wz
    ff = vx * wx + vy * wy + vz * wz
    den = aa * ee - bb * bb
    if den <= 1e-14 * aa * ee:
        return False  # parallel edges: their end nodes meet the triangles first
    s = (bb * ff - cc * ee) / den
    t = (aa * ff - bb * cc) / den
    return 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0


@njit(cache=True)
def _edges_cross(xa, xt, a0, a1, b0, b1, buf):
    """Whether edge (a0, a1) passes through edge (b0, b1) on the straight path (module doc): the
    triple product of the four nodes (a cubic in tau) changes sign where the edges meet."""
    nodes = np.array([a0, a1, b0, b1])
    _at(xa, xt, 0.0, nodes, buf)
    s_prev = _coplanar(buf)
    t_prev = 0.0
    for i in range(1, SAMPLES + 1):
        tau = i / SAMPLES
        _at(xa, xt, tau, nodes, buf)
        s_now = _coplanar(buf)
        if s_now == 0.0:
            continue  # coplanar at a sample: the sign after it decides
        if (s_prev > 0.0 and s_now < 0.0) or (s_prev < 0.0 and s_now > 0.0):
            lo, hi, s_lo = t_prev, tau, s_prev
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                _at(xa, xt, mid, nodes, buf)
                s_mid = _coplanar(buf)
                if (s_mid > 0.0) == (s_lo > 0.0):
                    lo, s_lo = mid, s_mid
                else:
                    hi = mid
            _at(xa, xt, 0.5 * (lo + hi), nodes, buf)
            if _lines_meet_inside(buf):
                return True
        s_prev, t_prev = s_now, tau
    return False


@njit(cache=True)
def _first_edge_crossing(xa, xt, edges, lo, hi, h, start, items, mask):
    ne = edges.shape[0]
    inv_h = 1.0 / h
    mark = np.full(ne, -1, dtype=np.int64)
    found = np.empty(ne, dtype=np.int64)
    buf = np.empty((4, 3))
    for e in range(ne):
        a0, a1 = edges[e, 0], edges[e, 1]
        for r in range(grid._overlapping(lo[e], hi[e], lo, hi, inv_h, start, items, mask, mark, e,
                                         e + 1, found)):
            f = found[r]
            b0, b1 = edges[f, 0], edges[f, 1]
            if a0 == b0 or a0 == b1 or a1 == b0 or a1 == b1:
                continue
            if _edges_cross(xa, xt, a0, a1, b0, b1, buf):
                return e, f
    return -1, -1


def first_edge_crossing(xa: np.ndarray, xt: np.ndarray, edges: np.ndarray) -> tuple[int, int]:
    """``(edge, edge)`` (rows of ``edges``, (ne, 2)) of an edge passing through another between
    states ``xa`` and ``xt`` (n, 3), or (-1, -1).  Broad phase: the boxes of the edges over both
    states in the hash of `barhinge.contact.grid`."""
    e, f = _first_edge_crossing(xa, xt, edges, *_swept_boxes(grid.edge_boxes, xa, xt, edges))
    return int(e), int(f)


@njit(cache=True)
def listed_crossing(xa, xt, pairs, edge_pairs):
    """Whether a listed node-triangle pair (p, a, b, c) or edge pair (a0, a1, b0, b1) crosses
    between ``xa`` and ``xt`` (the short-step check of `barhinge.contact.term.ContactTerm`)."""
    buf = np.empty((4, 3))
    for i in range(pairs.shape[0]):
        if _crosses(xa, xt, pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3], buf):
            return True
    for i in range(edge_pairs.shape[0]):
        if _edges_cross(xa, xt, edge_pairs[i, 0], edge_pairs[i, 1], edge_pairs[i, 2],
                        edge_pairs[i, 3], buf):
            return True
    return False
