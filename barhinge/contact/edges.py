"""Edge-to-edge penalty: segment distance, energy, gradient and exact Hessian kernels.

Why: the node-to-triangle penalty (`barhinge.contact.penalty`) keeps every
node ``delta`` from every triangle, but two edges can still pass through each
other while all their nodes stay clear of the other layer's triangles (two
crossing creases of stacked flaps).  On the open sink base at 100 % Newton's
iterates did exactly that.  This term acts between the two edges themselves.

Pair (a0, a1, b0, b1): edge (a0, a1) against edge (b0, b1), sharing no node.
With ``u = x_a1 - x_a0``, ``v = x_b1 - x_b0`` and the closest points
``x_a0 + s u`` and ``x_b0 + t v`` (s, t in [0, 1]), ``d`` their distance,

    E = m(c) psi_a(s) psi_b(t) 1/2 k (delta - d)^2   for d < delta,   0 otherwise,

the penalty of the node-to-triangle term times two weights:

* the mollifier of Li et al., "Incremental Potential Contact", ACM Trans.
  Graph. 39(4), 2020, sec. 4 (the mollified edge-edge barrier): with
  ``c = |u x v|^2`` and ``eps_x = 1e-3 |u_0|^2 |v_0|^2`` (rest lengths), ``m(c) = c / eps_x (2 - c / eps_x)`` for
  c < eps_x, 1 otherwise; C1 in c and zero with its gradient for parallel
  edges, whose closest points are not unique (the distance's Hessian grows as
  1 / c there).  Two parallel edges are held apart through their end nodes by
  the node-to-triangle term.
* end fades: ``psi(s) = 0`` for s <= sigma / 2 (the dead zone), ``psi(s) =
  q^2 (3 - 2 q)`` with ``q = (s - sigma / 2) / (sigma / 2)`` up to s = sigma, 1
  between, and the same in ``1 - s`` at the other end; width ``sigma = min(1/2,
  delta / |u_0|)``, one contact distance along the rest edge.  Where a closest
  point is an end node of an edge, the distance is one from that node to the
  other edge, which the node-to-triangle term already counts against both
  triangles of that edge; without the fade that contact would be counted twice
  more (the diagonal crease at 100 %, whose wing nodes face each other, would
  stop at another gap).  The fades are C1 (psi and psi' vanish at the dead
  zone's edge), so E is C1 across the region where a parameter nears an end.

The energy thus acts only where the closest points lie farther than sigma / 2
inside both edges.  Why the dead zone: the edges of two layers of a flat fold
that meet end node to end node have their closest points at the ends, and the
smallest motion moves them inside (by the nodes' relative lateral motion over
sin theta); with a fade that rose from the end itself, every such pair then
went through the whole gradient (its weights' Jacobian) for a weight of 1e-16:
on the aligned stack of benchmarks/contact.py, one explicit step after the
flat state, 14,668 pairs acted, of which 7,300 have both closest points more
than sigma / 2 inside their edges.  With the dead zone the first test of every
pair (`_interior`, on the parameters' numerators) drops the others at the cost
of four comparisons, and exactly: the energy, its gradient and its Hessian are
zero there.  What the dead zone leaves out is the node-to-triangle term's: a
closest point within sigma / 2 (half a contact distance along the edge) of an
end node puts that node within ``sqrt(d^2 + delta^2 / 4)`` of the other edge,
below delta once ``d < 0.87 delta``.  The same pairs cannot be left out of the
neighbour list instead: within the list's skin every node moves by up to
skin / 2, which moves a closest point along an edge at angle theta to the other
by up to ``skin / sin theta`` (delta / 2 at the default skin and theta = 90
degrees), as far as the dead zone is wide.

Closest points: Ericson, "Real-Time Collision Detection" (2005), sec. 5.1.9
(the minimum of the convex quadratic ``D(s, t) = |r|^2``, ``r = x_a0 + s u -
x_b0 - t v``, over the unit square).  A parameter strictly inside (0, 1) is
free, one on 0 or 1 is held; ``r = sum_k beta_k x_k`` with the pair's nodes
numbered k = 0..3 and beta = (1 - s, s, -(1 - t), -t).  The free parameters
w_m have directions ``e_m = dr/dw_m = sum_k sigma_mk x_k`` (s: sigma = (-1, 1,
0, 0), t: sigma = (0, 0, 1, -1)), so that, as for the node-to-triangle term
(envelope theorem and implicit differentiation),

    dD/dx_k = 2 beta_k r,
    d2D/dx_k dx_l = 2 beta_k beta_l I - sum_(m,n) B_km (2 G)^-1_mn B_ln^T,
    B_km = 2 (beta_k e_m + sigma_mk r),   G_mn = e_m . e_n.

With Phi = m f(D), f' = -k (delta - d) / (2 d), f'' = k delta / (4 d^3):

    grad Phi = m f' grad D + f m' grad c,
    hess Phi = m (f' hess D + f'' gD gD^T) + f (m' hess c + m'' gc gc^T)
               + m' f' (gc gD^T + gD gc^T),

and with b = u . v, ``dc/du = 2 |v|^2 u - 2 b v``, ``dc/dv = 2 |u|^2 v - 2 b u``,
``d2c/du2 = 2 |v|^2 I - 2 v v^T``, ``d2c/dv2 = 2 |u|^2 I - 2 u u^T``,
``(d2c/du dv)_ij = 4 u_i v_j - 2 v_i u_j - 2 b delta_ij``.  With both
parameters free (where the fades are not zero) ``w = (s, t)`` solves
``F = dD/dw = 0`` (F_m = 2 e_m . r, linear in w), so ``J = dw/dx = -(2 G)^-1 B^T``
and, differentiating once more, ``2 G d2w/dx_i dx_j = -(F_xx,ij + F_xw,i J_j
+ F_xw,j J_i)`` with ``F_xx = 2 (sigma_mk beta_l + sigma_ml beta_k) I`` and
``dF_m/dw_n dx_k = 2 (sigma_mk e_n + sigma_nk e_m)``.  With Psi = psi_a(s) psi_b(t),
E = Psi Phi, ``grad E = Psi grad Phi + Phi grad Psi`` and ``hess E = Psi hess Phi
+ Phi hess Psi + grad Phi grad Psi^T + grad Psi grad Phi^T``.  The Hessian is
exact inside each region (it jumps across c = eps_x and the fades' ends).

Array layout: ``pairs`` (np, 4) int (a0, a1, b0, b1), ``prm`` (np, 3) the
mollifier threshold and the two fade widths of each pair (`rest_params`);
the Hessian is written as 144 COO values per pair in the layout of
`barhinge.contact.penalty.hessian_pattern`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .penalty import store_blocks

#: Mollifier threshold relative to |u_0|^2 |v_0|^2 (Li et al. 2020, mollified edge-edge barrier).
MOLLIFIER = 1e-3


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _gram(x, a0, a1, b0, b1):
    """Gram entries of edges (a0, a1) and (b0, b1): with ``u = x_a1 - x_a0``, ``v = x_b1 - x_b0``,
    ``w = x_a0 - x_b0``, the tuple ``(a, e, b, c, f, den, sn, tn)`` of ``a = u . u``, ``e = v . v``,
    ``b = u . v``, ``c = u . w``, ``f = v . w``, ``den = a e - b^2`` (= |u x v|^2) and the
    numerators ``sn = b f - c e``, ``tn = a f - b c`` of the unclamped closest-point parameters
    ``s = sn / den``, ``t = tn / den``.

    The first test of a pair (`_interior`) computes them once for both of its parts; `closest`
    computes them again for the pairs that pass it.  Passing the test's entries on instead
    changed the last bit of 126 of the energies of 3,000 random pairs: the compiler fuses the
    products into FMAs (``fastmath={"contract"}``) differently in the two places.
    """
    ux, uy, uz = x[a1, 0] - x[a0, 0], x[a1, 1] - x[a0, 1], x[a1, 2] - x[a0, 2]
    vx, vy, vz = x[b1, 0] - x[b0, 0], x[b1, 1] - x[b0, 1], x[b1, 2] - x[b0, 2]
    wx, wy, wz = x[a0, 0] - x[b0, 0], x[a0, 1] - x[b0, 1], x[a0, 2] - x[b0, 2]
    aa = ux * ux + uy * uy + uz * uz
    ee = vx * vx + vy * vy + vz * vz
    bb = ux * vx + uy * vy + uz * vz
    cc = ux * wx + uy * wy + uz * wz
    ff = vx * wx + vy * wy + vz * wz
    return aa, ee, bb, cc, ff, aa * ee - bb * bb, bb * ff - cc * ee, aa * ff - bb * cc


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def closest(x, a0, a1, b0, b1):
    """Closest-point parameters (s, t) of edges (a0, a1) and (b0, b1) (Ericson 2005, 5.1.9).

    Also returns u . u, v . v, u . v and c = |u x v|^2 (the Gram determinant).
    """
    aa, ee, bb, cc, ff, den, sn, _ = _gram(x, a0, a1, b0, b1)
    s = 0.0
    if den > 1e-14 * aa * ee:
        s = min(1.0, max(0.0, sn / den))
    t = (bb * s + ff) / ee
    if t < 0.0:
        t = 0.0
        s = min(1.0, max(0.0, -cc / aa))
    elif t > 1.0:
        t = 1.0
        s = min(1.0, max(0.0, (bb - cc) / aa))
    return s, t, aa, ee, bb, max(den, 0.0)


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _offset(x, pairs, i):
    """``r`` between the closest points of pair i, its parameters and the Gram entries."""
    a0, a1, b0, b1 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    s, t, aa, ee, bb, den = closest(x, a0, a1, b0, b1)
    r0 = (1.0 - s) * x[a0, 0] + s * x[a1, 0] - (1.0 - t) * x[b0, 0] - t * x[b1, 0]
    r1 = (1.0 - s) * x[a0, 1] + s * x[a1, 1] - (1.0 - t) * x[b0, 1] - t * x[b1, 1]
    r2 = (1.0 - s) * x[a0, 2] + s * x[a1, 2] - (1.0 - t) * x[b0, 2] - t * x[b1, 2]
    return r0, r1, r2, s, t, aa, ee, bb, den


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _crossing(g):
    """Whether the closest points of a pair lie strictly inside both edges, tested on the
    parameters' numerators of its Gram entries ``g`` (`_gram`; no division, no square root: most
    candidate pairs of a flat stack meet end node to end node and stop here)."""
    aa, ee, _, _, _, den, sn, tn = g
    return den > 1e-14 * aa * ee and 0.0 < sn < den and 0.0 < tn < den


@njit(cache=True, inline="never", error_model="numpy", fastmath={"contract"})
def _out_of_dead_zones(prm, i, g):
    """For a pair that passed `_crossing`: whether its parameters s and t lie in (sigma_a / 2,
    1 - sigma_a / 2) and (sigma_b / 2, 1 - sigma_b / 2), out of the fades' dead zones.  Out of
    line: inlined into the test of every pair, it made that test 2.5 times slower."""
    den, sn, tn = g[5], g[6], g[7]
    ha = 0.5 * prm[i, 1] * den
    hb = 0.5 * prm[i, 2] * den
    return ha < sn < den - ha and hb < tn < den - hb


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _interior(x, pairs, prm, i):
    """Whether the energy acts on pair i at all: its closest points inside both edges and out of
    the fades' dead zones (module doc)."""
    g = _gram(x, pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3])
    return _crossing(g) and _out_of_dead_zones(prm, i, g)


#: Direction coefficients sigma_mk of the parameters s (m = 0) and t (m = 1) (module doc).
_SIGMA = np.array([[-1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]])


@njit(cache=True, inline="always")
def _mollifier(c, eps):
    """m(c), m'(c), m''(c) (module doc)."""
    if c >= eps:
        return 1.0, 0.0, 0.0
    q = c / eps
    return q * (2.0 - q), (2.0 - 2.0 * q) / eps, -2.0 / (eps * eps)


@njit(cache=True, inline="always")
def _fade(s, sig):
    """psi(s), psi'(s), psi''(s): the end fade of one edge (module doc), width ``sig``, zero
    within ``sig / 2`` of either end."""
    h = 0.5 * sig
    if s <= h or s >= 1.0 - h:
        return 0.0, 0.0, 0.0
    if s < sig:
        q = (s - h) / h
        return q * q * (3.0 - 2.0 * q), 6.0 * q * (1.0 - q) / h, (6.0 - 12.0 * q) / (h * h)
    if s > 1.0 - sig:
        q = (1.0 - h - s) / h
        return q * q * (3.0 - 2.0 * q), -6.0 * q * (1.0 - q) / h, (6.0 - 12.0 * q) / (h * h)
    return 1.0, 0.0, 0.0


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def rest_params(x0, pairs, delta, out):
    """Per pair (np, 3): the mollifier threshold ``MOLLIFIER |u_0|^2 |v_0|^2`` and the fade widths
    ``min(1/2, delta / |u_0|)``, ``min(1/2, delta / |v_0|)`` at the rest state ``x0``."""
    for i in range(pairs.shape[0]):
        a0, a1, b0, b1 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
        lu = 0.0
        lv = 0.0
        for s in range(3):
            du = x0[a1, s] - x0[a0, s]
            dv = x0[b1, s] - x0[b0, s]
            lu += du * du
            lv += dv * dv
        out[i, 0] = MOLLIFIER * lu * lv
        out[i, 1] = min(0.5, delta / np.sqrt(lu))
        out[i, 2] = min(0.5, delta / np.sqrt(lv))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def distances(x, pairs, out):
    """Distance between the two edges (segments) of every pair; writes ``out`` (np,)."""
    for i in range(pairs.shape[0]):
        r0, r1, r2, _, _, _, _, _, _ = _offset(x, pairs, i)
        out[i] = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def acting_distances(x, pairs, prm, out):
    """Distance of every pair where the term acts on it (weight m psi psi > 0: closest points
    inside both edges), inf elsewhere; writes ``out`` (np,)."""
    for i in range(pairs.shape[0]):
        r0, r1, r2, s, t, _, _, _, c = _offset(x, pairs, i)
        w = _mollifier(c, prm[i, 0])[0] * _fade(s, prm[i, 1])[0] * _fade(t, prm[i, 2])[0]
        on = w > 0.0 and _interior(x, pairs, prm, i)
        out[i] = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2) if on else np.inf


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def energy(x, pairs, prm, k, delta):
    """Total penalty energy of the edge pairs (module doc)."""
    total = 0.0
    d2max = delta * delta
    for i in range(pairs.shape[0]):
        if not _interior(x, pairs, prm, i):
            continue
        r0, r1, r2, s, t, _, _, _, c = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        if dd < d2max:
            w = _mollifier(c, prm[i, 0])[0] * _fade(s, prm[i, 1])[0] * _fade(t, prm[i, 2])[0]
            g = delta - np.sqrt(dd)
            total += w * 0.5 * k * g * g
    return total


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _jacobian(x, nodes, s, t, r, e, jac):
    """``jac`` (2, 12) = d(s, t)/dx with both parameters free: -(2 G)^-1 B^T (module doc);
    ``e`` (2, 3) receives the directions.  Returns the entries of (2 G)^-1."""
    for q in range(3):
        e[0, q] = x[nodes[1], q] - x[nodes[0], q]
        e[1, q] = -(x[nodes[3], q] - x[nodes[2], q])
    beta = (1.0 - s, s, -(1.0 - t), -t)
    g00 = e[0, 0] * e[0, 0] + e[0, 1] * e[0, 1] + e[0, 2] * e[0, 2]
    g01 = e[0, 0] * e[1, 0] + e[0, 1] * e[1, 1] + e[0, 2] * e[1, 2]
    g11 = e[1, 0] * e[1, 0] + e[1, 1] * e[1, 1] + e[1, 2] * e[1, 2]
    det = 2.0 * (g00 * g11 - g01 * g01)
    i00, i01, i11 = g11 / det, -g01 / det, g00 / det
    for k in range(4):
        for a in range(3):
            b0 = 2.0 * (beta[k] * e[0, a] + _SIGMA[0, k] * r[a])
            b1 = 2.0 * (beta[k] * e[1, a] + _SIGMA[1, k] * r[a])
            jac[0, 3 * k + a] = -(i00 * b0 + i01 * b1)
            jac[1, 3 * k + a] = -(i01 * b0 + i11 * b1)
    return i00, i01, i11


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _pair_gradient(x, pairs, prm, i, k, delta, out, sign, jac, e, r, r0, r1, r2, s, t, aa, ee,
                   bb, c, dd, ps, dps, pt, dpt):
    """``out += sign dE_i/dx`` for pair i in contact with both fades non-zero, from its `_offset`
    values; returns its weighted force.  The caller's loop makes those checks (made in this
    body, they made the pass over the 10k-node stack of benchmarks/contact.py 5 times slower).
    ``jac`` (2, 12), ``e`` (2, 3), ``r`` (3,): scratch for the parameters' Jacobian."""
    fade = ps * pt
    a0, a1, b0, b1 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    d = np.sqrt(dd)
    f = k * (delta - d)
    f0 = 0.5 * k * (delta - d) * (delta - d)
    m, mp, _ = _mollifier(c, prm[i, 0])
    # fade m f' dD/dx_k = fade m (-k (delta - d) / (2 d)) 2 beta_k r
    sc = -sign * fade * m * f / d
    g0, g1, g2 = sc * r0, sc * r1, sc * r2
    w0, w1, w2, w3 = 1.0 - s, s, -(1.0 - t), -t
    out[a0, 0] += w0 * g0
    out[a0, 1] += w0 * g1
    out[a0, 2] += w0 * g2
    out[a1, 0] += w1 * g0
    out[a1, 1] += w1 * g1
    out[a1, 2] += w1 * g2
    out[b0, 0] += w2 * g0
    out[b0, 1] += w2 * g1
    out[b0, 2] += w2 * g2
    out[b1, 0] += w3 * g0
    out[b1, 1] += w3 * g1
    out[b1, 2] += w3 * g2
    if mp != 0.0:
        # fade f m' dc/dx: dc/dx_a1 = -dc/dx_a0 = dc/du, dc/dx_b1 = -dc/dx_b0 = dc/dv
        fm = sign * fade * f0 * mp
        for q in range(3):
            uq = x[a1, q] - x[a0, q]
            vq = x[b1, q] - x[b0, q]
            gu = fm * (2.0 * ee * uq - 2.0 * bb * vq)
            gv = fm * (2.0 * aa * vq - 2.0 * bb * uq)
            out[a0, q] -= gu
            out[a1, q] += gu
            out[b0, q] -= gv
            out[b1, q] += gv
    if fade < 1.0:
        # m f (psi'(s) psi(t) ds/dx + psi(s) psi'(t) dt/dx)
        r[0], r[1], r[2] = r0, r1, r2
        _jacobian(x, (a0, a1, b0, b1), s, t, r, e, jac)
        cs = sign * m * f0 * dps * pt
        ct = sign * m * f0 * ps * dpt
        for q in range(3):
            out[a0, q] += cs * jac[0, q] + ct * jac[1, q]
            out[a1, q] += cs * jac[0, 3 + q] + ct * jac[1, 3 + q]
            out[b0, q] += cs * jac[0, 6 + q] + ct * jac[1, 6 + q]
            out[b1, q] += cs * jac[0, 9 + q] + ct * jac[1, 9 + q]
    return fade * m * f


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _add_gradient(x, pairs, prm, k, delta, out, sign):
    """``out += sign dE/dx`` over the pairs; returns the largest weighted pair force."""
    jac, e, r = np.empty((2, 12)), np.empty((2, 3)), np.empty(3)
    d2max = delta * delta
    fmax = 0.0
    for i in range(pairs.shape[0]):
        if not _interior(x, pairs, prm, i):
            continue
        r0, r1, r2, s, t, aa, ee, bb, c = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        if dd >= d2max or dd <= 0.0:
            continue
        ps, dps, _ = _fade(s, prm[i, 1])
        pt, dpt, _ = _fade(t, prm[i, 2])
        if ps * pt == 0.0:
            continue
        f = _pair_gradient(x, pairs, prm, i, k, delta, out, sign, jac, e, r, r0, r1, r2, s, t,
                           aa, ee, bb, c, dd, ps, dps, pt, dpt)
        fmax = max(fmax, f)
    return fmax


def gradient(x, pairs, prm, k, delta, grad):
    """Add dE/dx of every pair into ``grad`` (n, 3); return the largest weighted pair force."""
    return _add_gradient(x, pairs, prm, k, delta, grad, 1.0)


def subtract_gradient(x, pairs, prm, k, delta, fext):
    """``fext -= dE/dx`` (n, 3): add the edge penalty force to ``fext`` (the explicit pass)."""
    _add_gradient(x, pairs, prm, k, delta, fext, -1.0)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def hessian_values(x, pairs, prm, k, delta, vals):
    """144 COO values per pair (layout of `barhinge.contact.penalty.hessian_pattern`), zero
    where it does not act; each 12 x 12 block computed on its upper triangle and mirrored."""
    beta = np.empty(4)
    e = np.empty((2, 3))
    bmat = np.empty((4, 2, 3))
    gd = np.empty(12)
    gc = np.empty(12)
    gphi = np.empty(12)
    gpsi = np.empty(12)
    hc = np.empty((12, 12))
    hd = np.empty((12, 12))
    hw = np.empty((2, 12, 12))
    jac = np.empty((2, 12))
    fx = np.empty((2, 12, 12))
    r = np.empty(3)
    u = np.empty(3)
    v = np.empty(3)
    d2max = delta * delta
    for i in range(pairs.shape[0]):
        o144 = 144 * i
        inside = _interior(x, pairs, prm, i)
        r0, r1, r2, s, t, aa, ee, bb, c = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        ps, dps, ddps = _fade(s, prm[i, 1])
        pt, dpt, ddpt = _fade(t, prm[i, 2])
        fade = ps * pt
        if not inside or dd >= d2max or dd <= 0.0 or fade == 0.0:
            for q in range(144):
                vals[o144 + q] = 0.0
            continue
        nodes = (pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3])
        r[0], r[1], r[2] = r0, r1, r2
        for q in range(3):
            u[q] = x[nodes[1], q] - x[nodes[0], q]
            v[q] = x[nodes[3], q] - x[nodes[2], q]
            e[0, q] = u[q]
            e[1, q] = -v[q]
        beta[0], beta[1], beta[2], beta[3] = 1.0 - s, s, -(1.0 - t), -t
        # both parameters free (fade > 0): hess D = 2 beta beta I - B (2G)^-1 B^T, and the
        # parameters' Jacobian jac = -(2G)^-1 B^T (module doc)
        for m_ in range(2):
            for q in range(4):
                for sa in range(3):
                    bmat[q, m_, sa] = 2.0 * (beta[q] * e[m_, sa] + _SIGMA[m_, q] * r[sa])
        i00, i01, i11 = _jacobian(x, nodes, s, t, r, e, jac)
        d = np.sqrt(dd)
        gap = delta - d
        f0 = 0.5 * k * gap * gap
        fp = -k * gap / (2.0 * d)
        fpp = k * delta / (4.0 * d * dd)
        m, mp, mpp = _mollifier(c, prm[i, 0])
        for q in range(4):
            for sa in range(3):
                gd[3 * q + sa] = 2.0 * beta[q] * r[sa]
        # c's gradient and Hessian in node blocks: u = x1 - x0, v = x3 - x2
        cu = (-1.0, 1.0, 0.0, 0.0)
        cv = (0.0, 0.0, -1.0, 1.0)
        for q in range(4):
            for sa in range(3):
                gc[3 * q + sa] = (cu[q] * (2.0 * ee * u[sa] - 2.0 * bb * v[sa])
                                  + cv[q] * (2.0 * aa * v[sa] - 2.0 * bb * u[sa]))
        for a_ in range(12):
            gphi[a_] = m * fp * gd[a_] + f0 * mp * gc[a_]
            gpsi[a_] = dps * pt * jac[0, a_] + ps * dpt * jac[1, a_]
        if mp != 0.0 or mpp != 0.0:
            for a_ in range(12):
                qa, sa = a_ // 3, a_ % 3
                for b_ in range(12):
                    qb, sb = b_ // 3, b_ % 3
                    kd = 1.0 if sa == sb else 0.0
                    huu = 2.0 * ee * kd - 2.0 * v[sa] * v[sb]
                    hvv = 2.0 * aa * kd - 2.0 * u[sa] * u[sb]
                    huv = 4.0 * u[sa] * v[sb] - 2.0 * v[sa] * u[sb] - 2.0 * bb * kd
                    hvu = 4.0 * v[sa] * u[sb] - 2.0 * u[sa] * v[sb] - 2.0 * bb * kd
                    hc[a_, b_] = (cu[qa] * cu[qb] * huu + cv[qa] * cv[qb] * hvv
                                  + cu[qa] * cv[qb] * huv + cv[qa] * cu[qb] * hvu)
        if fade < 1.0:
            # second derivatives of (s, t): 2G W_ij = -(Fxx_ij + Fxw_i J_j + Fxw_j J_i) (module doc)
            for p_ in range(2):
                for a_ in range(12):
                    qa, sa = a_ // 3, a_ % 3
                    for b_ in range(12):
                        qb, sb = b_ // 3, b_ % 3
                        h = 0.0
                        if sa == sb:
                            h = 2.0 * (_SIGMA[p_, qa] * beta[qb] + _SIGMA[p_, qb] * beta[qa])
                        for n_ in range(2):
                            h += 2.0 * (_SIGMA[p_, qa] * e[n_, sa] + _SIGMA[n_, qa] * e[p_, sa]) \
                                * jac[n_, b_]
                            h += 2.0 * (_SIGMA[p_, qb] * e[n_, sb] + _SIGMA[n_, qb] * e[p_, sb]) \
                                * jac[n_, a_]
                        fx[p_, a_, b_] = h
            for a_ in range(12):
                for b_ in range(12):
                    hw[0, a_, b_] = -(i00 * fx[0, a_, b_] + i01 * fx[1, a_, b_])
                    hw[1, a_, b_] = -(i01 * fx[0, a_, b_] + i11 * fx[1, a_, b_])
        phi = m * f0
        for a_ in range(12):
            qa, sa = a_ // 3, a_ % 3
            for b_ in range(a_, 12):
                qb, sb = b_ // 3, b_ % 3
                h = 2.0 * beta[qa] * beta[qb] if sa == sb else 0.0
                for m_ in range(2):
                    for mm in range(2):
                        gi = i00 if m_ + mm == 0 else (i11 if m_ + mm == 2 else i01)
                        h -= bmat[qa, m_, sa] * gi * bmat[qb, mm, sb]
                hphi = m * (fp * h + fpp * gd[a_] * gd[b_])
                if mp != 0.0 or mpp != 0.0:
                    hphi += f0 * (mp * hc[a_, b_] + mpp * gc[a_] * gc[b_])
                    hphi += mp * fp * (gc[a_] * gd[b_] + gd[a_] * gc[b_])
                val = fade * hphi
                if fade < 1.0:
                    hpsi = (ddps * pt * jac[0, a_] * jac[0, b_] + ps * ddpt * jac[1, a_] * jac[1, b_]
                            + dps * dpt * (jac[0, a_] * jac[1, b_] + jac[1, a_] * jac[0, b_])
                            + dps * pt * hw[0, a_, b_] + ps * dpt * hw[1, a_, b_])
                    val += phi * hpsi + gphi[a_] * gpsi[b_] + gpsi[a_] * gphi[b_]
                hd[a_, b_] = val
                hd[b_, a_] = val
        store_blocks(vals, o144, hd)
