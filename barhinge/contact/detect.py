"""Self-intersection of a folded sheet: pairs of non-adjacent triangles that cross.

Narrow phase
------------
Two triangles that share no vertex and do not lie in one plane intersect
exactly when an edge of one of them crosses the other (the intersection is a
segment whose end points lie on the boundary of one of the two; Moeller, "A
fast triangle-triangle intersection test", J. Graphics Tools 2(2), 1997,
sec. 2).  An edge crosses a triangle when its end points lie strictly on
opposite sides of the triangle's plane (signed distances beyond ``eps``) and
the crossing point lies in the closed triangle.  Triangles that touch within
``eps`` (coincident layers of a zero-thickness flat fold) do not count.

Penetration depth of an intersecting pair: for triangle T1 with unit normal
n1, the signed distances s_i of the other triangle's vertices to T1's plane
split into a positive and a negative side; ``min(max s_i, max -s_i)`` is how
far T2 must move along n1 to leave the plane of T1.  The depth is the
smaller of that measure over the two roles; a pair counts as an intersection
when its depth exceeds ``eps``.

Broad phase: `barhinge.contact.grid`, one query per triangle, O(n) in all on a
sheet of comparable triangles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from . import grid

#: Default tolerance of touching, relative to the mean edge length of the mesh.  The
#: layers of a zero-thickness flat fold coincide up to the solver's accuracy: Origami
#: Simulator's dynamics at tol 1e-8 left the layers of miura-ori.svg at 100 % crossing
#: each other by 1e-7 of the sheet (1,183 pairs at 1e-6 of the mean edge), touching
#: and not a fold through itself; the bird base's layers pass through by 6 % of it.
EPS_REL = 1e-4


@njit(cache=True, inline="always")
def _plane(x, a, b, c):
    ux, uy, uz = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    vx, vy, vz = x[c, 0] - x[a, 0], x[c, 1] - x[a, 1], x[c, 2] - x[a, 2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    ln = np.sqrt(nx * nx + ny * ny + nz * nz)
    if ln == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    nx, ny, nz = nx / ln, ny / ln, nz / ln
    return nx, ny, nz, -(nx * x[a, 0] + ny * x[a, 1] + nz * x[a, 2])


@njit(cache=True, inline="always")
def _edge_crosses(x, p, q, a, b, c, nx, ny, nz, off, eps):
    """Whether segment (p, q) crosses the closed triangle (a, b, c) of plane (n, off)."""
    sp = nx * x[p, 0] + ny * x[p, 1] + nz * x[p, 2] + off
    sq = nx * x[q, 0] + ny * x[q, 1] + nz * x[q, 2] + off
    if not ((sp > eps and sq < -eps) or (sp < -eps and sq > eps)):
        return False
    t = sp / (sp - sq)
    yx = x[p, 0] + t * (x[q, 0] - x[p, 0])
    yy = x[p, 1] + t * (x[q, 1] - x[p, 1])
    yz = x[p, 2] + t * (x[q, 2] - x[p, 2])
    # inside test: the crossing point is on the inner side of every edge (within round-off)
    tri = (a, b, c)
    for e in range(3):
        i, j = tri[e], tri[(e + 1) % 3]
        ex, ey, ez = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
        wx, wy, wz = yx - x[i, 0], yy - x[i, 1], yz - x[i, 2]
        cx, cy, cz = ey * wz - ez * wy, ez * wx - ex * wz, ex * wy - ey * wx
        if cx * nx + cy * ny + cz * nz < 0.0:
            return False
    return True


@njit(cache=True, inline="always")
def _side_depth(x, nx, ny, nz, off, u, v, w):
    su = nx * x[u, 0] + ny * x[u, 1] + nz * x[u, 2] + off
    sv = nx * x[v, 0] + ny * x[v, 1] + nz * x[v, 2] + off
    sw = nx * x[w, 0] + ny * x[w, 1] + nz * x[w, 2] + off
    pos = max(0.0, max(su, max(sv, sw)))
    neg = max(0.0, max(-su, max(-sv, -sw)))
    return min(pos, neg)


@njit(cache=True)
def pair_depth(x, tri, s, t, eps):
    """Penetration depth of triangles s and t if they intersect (module doc), else -1."""
    a, b, c = tri[s, 0], tri[s, 1], tri[s, 2]
    u, v, w = tri[t, 0], tri[t, 1], tri[t, 2]
    n1x, n1y, n1z, o1 = _plane(x, a, b, c)
    n2x, n2y, n2z, o2 = _plane(x, u, v, w)
    if (n1x == 0.0 and n1y == 0.0 and n1z == 0.0) or (n2x == 0.0 and n2y == 0.0 and n2z == 0.0):
        return -1.0
    hit = (_edge_crosses(x, u, v, a, b, c, n1x, n1y, n1z, o1, eps)
           or _edge_crosses(x, v, w, a, b, c, n1x, n1y, n1z, o1, eps)
           or _edge_crosses(x, w, u, a, b, c, n1x, n1y, n1z, o1, eps)
           or _edge_crosses(x, a, b, u, v, w, n2x, n2y, n2z, o2, eps)
           or _edge_crosses(x, b, c, u, v, w, n2x, n2y, n2z, o2, eps)
           or _edge_crosses(x, c, a, u, v, w, n2x, n2y, n2z, o2, eps))
    if not hit:
        return -1.0
    d = min(_side_depth(x, n1x, n1y, n1z, o1, u, v, w), _side_depth(x, n2x, n2y, n2z, o2, a, b, c))
    return d if d > eps else -1.0


@njit(cache=True)
def _intersecting(x, tri, lo, hi, h, start, items, mask, eps, count_only, out, depth):
    """All intersecting non-adjacent pairs s < t (two passes, as `grid.node_triangle_pairs`)."""
    nt = tri.shape[0]
    inv_h = 1.0 / h
    mark = np.full(nt, -1, dtype=np.int64)
    found = np.empty(nt, dtype=np.int64)
    npairs = 0
    for s in range(nt):
        for r in range(grid._overlapping(lo[s], hi[s], lo, hi, inv_h, start, items, mask, mark, s,
                                         s + 1, found)):
            t = found[r]
            shared = False
            for aa in range(3):
                for bb in range(3):
                    if tri[s, aa] == tri[t, bb]:
                        shared = True
            if shared:
                continue
            d = pair_depth(x, tri, s, t, eps)
            if d < 0.0:
                continue
            if not count_only:
                out[npairs, 0] = s
                out[npairs, 1] = t
                depth[npairs] = d
            npairs += 1
    return npairs


@dataclass(frozen=True)
class Intersections:
    """Self-intersections of a state.

    Attributes
    ----------
    pairs : ndarray of int, shape (k, 2)
        Intersecting triangles (s < t, indices into the mesh's faces) that share
        no vertex.
    depths : ndarray, shape (k,)
        Penetration depth of each pair (module doc), in the length unit of the
        positions given.
    eps : float
        Touching tolerance used (same unit).
    """

    pairs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    depths: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eps: float = 0.0

    @property
    def count(self) -> int:
        """Number of intersecting pairs."""
        return int(self.pairs.shape[0])

    @property
    def max_depth(self) -> float:
        """Largest penetration depth (0 when there is no intersection)."""
        return float(self.depths.max(initial=0.0))

    def __bool__(self) -> bool:
        return self.count > 0

    def __len__(self) -> int:
        return self.count


def find(x, faces, eps: float | None = None) -> Intersections:
    """Intersecting pairs of non-adjacent triangles of a state.

    Parameters
    ----------
    x : ndarray, shape (n, 3)
        Positions (any length unit; must be finite).
    faces : ndarray of int, shape (nt, 3)
    eps : float, optional
        Touching tolerance (same unit as ``x``); default `EPS_REL` times the
        mean edge length of the triangles at ``x``.

    Returns
    -------
    Intersections
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    tri = np.ascontiguousarray(np.asarray(faces, dtype=np.int64).reshape(-1, 3))
    if eps is None:
        el = np.linalg.norm(x[tri] - x[np.roll(tri, 1, axis=1)], axis=2)
        eps = EPS_REL * float(el.mean()) if el.size else 0.0
    lo = np.empty((len(tri), 3))
    hi = np.empty((len(tri), 3))
    grid.triangle_boxes(x, tri, 0.0, lo, hi)
    h = grid.cell_size(lo, hi)
    start, items, mask = grid.build(lo, hi, h)
    none2 = np.zeros((0, 2), dtype=np.int64)
    k = _intersecting(x, tri, lo, hi, h, start, items, mask, eps, True, none2, np.zeros(0))
    pairs = np.zeros((k, 2), dtype=np.int64)
    depths = np.zeros(k)
    if k:
        _intersecting(x, tri, lo, hi, h, start, items, mask, eps, False, pairs, depths)
    return Intersections(pairs, depths, float(eps))


def of_model(model, x) -> Intersections | None:
    """`find` on a model state ``x`` (model units), in the pattern's length units.

    None for a model without a triangulated crease-pattern mesh (a
    `barhinge.MerlinModel`) and for a non-finite state.
    """
    scene = getattr(model, "scene", None)
    mesh = getattr(scene, "mesh", None)
    if mesh is None or not np.all(np.isfinite(x)):
        return None
    return find(model.to_pattern_units(np.asarray(x, dtype=np.float64)), np.asarray(mesh.faces))
