"""Node-to-triangle penalty: distance, energy, gradient and exact Hessian kernels.

Pair (p, a, b, c): node p against triangle (a, b, c), which does not contain p.
With ``d`` the Euclidean distance from x_p to the closest point q of the
triangle and ``delta`` the contact distance (the sheet thickness),

    E = 1/2 k (delta - d)^2   for d < delta,   0 otherwise,

a C1 penalty whose force is ``k (delta - d)`` along ``x_p - q``.  At an
equilibrium in contact the gap is therefore ``d = delta - F / k`` for a contact
force F: the penalty's accuracy is ``F / k`` (Zhu & Filipov 2019, Proc. R. Soc.
A 475, 20190366, use the same penalty idea for origami panels; Wriggers,
"Computational Contact Mechanics", 2006, ch. 6, for penalty node-to-surface
contact).

Closest point
-------------
By Ericson, "Real-Time Collision Detection" (2005), sec. 5.1.5: the region of
the triangle (face, one of three edges, one of three vertices) whose closest
point it is.  In each region the closest point is ``q = x_o + sum_m w_m
(x_(j_m) - x_o)`` with an origin vertex o and 0, 1 or 2 direction vertices j_m
(face: o = a, j = (b, c); edge ab: o = a, j = b; ...; vertex: no w), w
minimising ``D(x, w) = |x_p - q|^2`` without constraint inside the region.

Derivatives (envelope theorem and implicit differentiation): with the pair's
nodes numbered k = 0..3 (p, a, b, c), ``r = x_p - q = sum_k beta_k x_k`` with
beta_p = 1, beta_o = -(1 - sum w), beta_(j_m) = -w_m, and ``e_m = x_(j_m) - x_o``,

    dD/dx_k = 2 beta_k r,
    d2D/dx_k dx_l = 2 beta_k beta_l I - sum_(m,n) B_km (G^-1)_mn B_ln^T / 2,
    B_km = -2 (beta_k e_m + s_mk r),   G_mn = e_m . e_n,

where ``s_mk`` is -1 at o, +1 at j_m, 0 elsewhere (``B`` is d2D/dx_k dw_m and
``2 G`` is d2D/dw^2).  Then, with E = f(D), f' = -k (delta - d) / (2 d) and
f'' = k delta / (4 d^3),

    grad E = f' grad D,      hess E = f' hess D + f'' grad D grad D^T.

The squared distance to a triangle is C1 across region boundaries; the
Hessian is exact inside each region (it jumps across a boundary, where the
distance is not twice differentiable).

Array layout: ``pairs`` (np, 4) int, node order (p, a, b, c); the Hessian is
written as 144 COO values per pair, 16 node blocks (k, l) row-major, in the
layout of `hessian_pattern` (that of `barhinge.terms.hinges`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Closest-point regions (Ericson 2005): origin vertex and direction vertices (pair
#: node numbers 1..3 = a, b, c; -1 for none) of each region code 0..6.
FACE, EDGE_AB, EDGE_AC, EDGE_BC, VERTEX_A, VERTEX_B, VERTEX_C = range(7)
_ORIGIN = np.array([1, 1, 1, 2, 1, 2, 3], dtype=np.int64)
_DIR0 = np.array([2, 2, 3, 3, -1, -1, -1], dtype=np.int64)
_DIR1 = np.array([3, -1, -1, -1, -1, -1, -1], dtype=np.int64)


@njit(cache=True, inline="always")
def store_blocks(vals, o144, hd):
    """Write a pair's dense (12, 12) Hessian ``hd`` into ``vals[o144:o144 + 144]`` as 4 x 4 node blocks.

    The layout of every four-node contact term's Hessian values (node-triangle
    here, edge-edge in `barhinge.contact.edges`): block (qa, qb) of the pair's
    nodes at ``o144 + 9 (4 qa + qb)``, its 3 x 3 entries row by row.
    """
    for qa in range(4):
        for qb in range(4):
            base = o144 + 9 * (4 * qa + qb)
            for sa in range(3):
                for sb in range(3):
                    vals[base + 3 * sa + sb] = hd[3 * qa + sa, 3 * qb + sb]


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def closest(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """Closest point of triangle (a, b, c) to p (Ericson 2005, sec. 5.1.5).

    Returns ``(region, w0, w1)``: the region code (module constants) and its
    parameters, so that q = x_o + w0 (x_j0 - x_o) + w1 (x_j1 - x_o) with the
    region's origin and directions.
    """
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return VERTEX_A, 0.0, 0.0
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return VERTEX_B, 0.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return EDGE_AB, d1 / (d1 - d3), 0.0
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return VERTEX_C, 0.0, 0.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return EDGE_AC, d2 / (d2 - d6), 0.0
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        return EDGE_BC, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0
    den = 1.0 / (va + vb + vc)
    return FACE, vb * den, vc * den


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _setup(x, pairs, i, beta, e, r, nw):
    """Region, distance^2 and the arrays beta (4,), e (2, 3), r (3,) of pair i; nw[0] = #w."""
    p, a, b, c = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    reg, w0, w1 = closest(x[p, 0], x[p, 1], x[p, 2], x[a, 0], x[a, 1], x[a, 2],
                          x[b, 0], x[b, 1], x[b, 2], x[c, 0], x[c, 1], x[c, 2])
    o, j0, j1 = _ORIGIN[reg], _DIR0[reg], _DIR1[reg]
    for k in range(4):
        beta[k] = 0.0
    beta[0] = 1.0
    beta[o] = -(1.0 - w0 - w1)
    n = 0
    if j0 >= 0:
        beta[j0] = -w0
        n = 1
    if j1 >= 0:
        beta[j1] = -w1
        n = 2
    nw[0] = n
    nodes = (p, a, b, c)
    for s in range(3):
        acc = 0.0
        for k in range(4):
            acc += beta[k] * x[nodes[k], s]
        r[s] = acc
        if j0 >= 0:
            e[0, s] = x[nodes[j0], s] - x[nodes[o], s]
        if j1 >= 0:
            e[1, s] = x[nodes[j1], s] - x[nodes[o], s]
    return reg, o, j0, j1, r[0] * r[0] + r[1] * r[1] + r[2] * r[2]


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _weights(x, p, a, b, c):
    """Barycentric weights (la, lb, lc) of the closest point of triangle (a, b, c) to node p.

    `closest` written to return the weights directly (the explicit pass's hot loop).
    """
    ax, ay, az = x[a, 0], x[a, 1], x[a, 2]
    abx, aby, abz = x[b, 0] - ax, x[b, 1] - ay, x[b, 2] - az
    acx, acy, acz = x[c, 0] - ax, x[c, 1] - ay, x[c, 2] - az
    apx, apy, apz = x[p, 0] - ax, x[p, 1] - ay, x[p, 2] - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return 1.0, 0.0, 0.0
    ab2 = abx * abx + aby * aby + abz * abz
    abac = abx * acx + aby * acy + abz * acz
    ac2 = acx * acx + acy * acy + acz * acz
    # d3, d4 = ab . bp, ac . bp and d5, d6 = ab . cp, ac . cp from d1, d2 and the Gram entries
    d3 = d1 - ab2
    d4 = d2 - abac
    if d3 >= 0.0 and d4 <= d3:
        return 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        return 1.0 - t, t, 0.0
    d5 = d1 - abac
    d6 = d2 - ac2
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return 1.0 - t, 0.0, t
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - t, t
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    return 1.0 - v - w, v, w


@njit(cache=True, inline="always", error_model="numpy", fastmath={"contract"})
def _offset(x, pairs, i):
    """``r = x_p - q`` (q the closest point) and the weights of pair i."""
    p, a, b, c = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    la, lb, lc = _weights(x, p, a, b, c)
    r0 = x[p, 0] - (la * x[a, 0] + lb * x[b, 0] + lc * x[c, 0])
    r1 = x[p, 1] - (la * x[a, 1] + lb * x[b, 1] + lc * x[c, 1])
    r2 = x[p, 2] - (la * x[a, 2] + lb * x[b, 2] + lc * x[c, 2])
    return r0, r1, r2, la, lb, lc


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def distances(x, pairs, out):
    """Distance of every pair's node to its triangle; writes ``out`` (np,)."""
    for i in range(pairs.shape[0]):
        r0, r1, r2, _, _, _ = _offset(x, pairs, i)
        out[i] = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def energy(x, pairs, k, delta):
    """Total penalty energy of the pairs (module doc), stiffness k, contact distance delta."""
    total = 0.0
    d2max = delta * delta
    for i in range(pairs.shape[0]):
        r0, r1, r2, _, _, _ = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        if dd < d2max:
            g = delta - np.sqrt(dd)
            total += 0.5 * k * g * g
    return total


@njit(cache=True, inline="always")
def _scatter(out, pairs, i, la, lb, lc, g0, g1, g2):
    """``out[p] += g`` and ``out[v] -= l_v g`` for the vertices v = a, b, c of pair ``i`` (weights
    ``la, lb, lc`` of the closest point): the node-to-triangle force pattern of one pair."""
    p, a, b, c = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    out[p, 0] += g0
    out[p, 1] += g1
    out[p, 2] += g2
    out[a, 0] -= la * g0
    out[a, 1] -= la * g1
    out[a, 2] -= la * g2
    out[b, 0] -= lb * g0
    out[b, 1] -= lb * g1
    out[b, 2] -= lb * g2
    out[c, 0] -= lc * g0
    out[c, 1] -= lc * g1
    out[c, 2] -= lc * g2


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def gradient(x, pairs, k, delta, grad):
    """Add dE/dx of every pair into ``grad`` (n, 3); return the largest force k (delta - d).

    dE/dx_k = f' dD/dx_k = -k (delta - d) / d beta_k r with beta = (1, -la, -lb, -lc).
    """
    d2max = delta * delta
    fmax = 0.0
    for i in range(pairs.shape[0]):
        r0, r1, r2, la, lb, lc = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        if dd >= d2max or dd <= 0.0:
            continue
        d = np.sqrt(dd)
        f = k * (delta - d)
        if f > fmax:
            fmax = f
        s = -f / d
        g0, g1, g2 = s * r0, s * r1, s * r2
        _scatter(grad, pairs, i, la, lb, lc, g0, g1, g2)
    return fmax


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def forces_with(x, pairs, k, delta, loads, fext):
    """``fext = loads - dE/dx`` (n, 3): the loads plus the penalty force (the explicit pass)."""
    fext[:] = loads
    for i in range(pairs.shape[0]):
        r0, r1, r2, la, lb, lc = _offset(x, pairs, i)
        dd = r0 * r0 + r1 * r1 + r2 * r2
        if dd >= delta * delta or dd <= 0.0:
            continue
        d = np.sqrt(dd)
        s = k * (delta - d) / d
        g0, g1, g2 = s * r0, s * r1, s * r2
        _scatter(fext, pairs, i, la, lb, lc, g0, g1, g2)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def hessian_values(x, pairs, k, delta, vals):
    """144 COO values per pair (layout of `hessian_pattern`); zero for pairs out of contact.

    Each 12 x 12 block is computed on its upper triangle and mirrored, so it is
    symmetric to the bit.
    """
    beta = np.empty(4)
    e = np.empty((2, 3))
    r = np.empty(3)
    nw = np.empty(1, dtype=np.int64)
    bmat = np.empty((4, 2, 3))
    ginv = np.empty((2, 2))
    gd = np.empty(12)
    hd = np.empty((12, 12))
    d2max = delta * delta
    for i in range(pairs.shape[0]):
        o144 = 144 * i
        _, o, j0, j1, dd = _setup(x, pairs, i, beta, e, r, nw)
        if dd >= d2max or dd <= 0.0:
            for q in range(144):
                vals[o144 + q] = 0.0
            continue
        n = nw[0]
        d = np.sqrt(dd)
        fp = -k * (delta - d) / (2.0 * d)
        fpp = k * delta / (4.0 * d * dd)
        # B_km = -2 (beta_k e_m + s_mk r)
        for m in range(n):
            jm = j0 if m == 0 else j1
            for q in range(4):
                sm = 0.0
                if q == o:
                    sm = -1.0
                elif q == jm:
                    sm = 1.0
                for s in range(3):
                    bmat[q, m, s] = -2.0 * (beta[q] * e[m, s] + sm * r[s])
        if n == 2:
            g00 = e[0, 0] * e[0, 0] + e[0, 1] * e[0, 1] + e[0, 2] * e[0, 2]
            g01 = e[0, 0] * e[1, 0] + e[0, 1] * e[1, 1] + e[0, 2] * e[1, 2]
            g11 = e[1, 0] * e[1, 0] + e[1, 1] * e[1, 1] + e[1, 2] * e[1, 2]
            det = g00 * g11 - g01 * g01
            ginv[0, 0] = g11 / det
            ginv[0, 1] = -g01 / det
            ginv[1, 0] = -g01 / det
            ginv[1, 1] = g00 / det
        elif n == 1:
            ginv[0, 0] = 1.0 / (e[0, 0] * e[0, 0] + e[0, 1] * e[0, 1] + e[0, 2] * e[0, 2])
        for q in range(4):
            for s in range(3):
                gd[3 * q + s] = 2.0 * beta[q] * r[s]
        for a_ in range(12):
            qa, sa = a_ // 3, a_ % 3
            for b_ in range(a_, 12):
                qb, sb = b_ // 3, b_ % 3
                h = 2.0 * beta[qa] * beta[qb] if sa == sb else 0.0
                for m in range(n):
                    for mm in range(n):
                        h -= 0.5 * bmat[qa, m, sa] * ginv[m, mm] * bmat[qb, mm, sb]
                v = fp * h + fpp * gd[a_] * gd[b_]
                hd[a_, b_] = v
                hd[b_, a_] = v
        store_blocks(vals, o144, hd)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def hessian_pattern(pairs, rows, cols):
    """Row and column dofs of the 144 COO entries per pair written by `hessian_values`."""
    p = 0
    for i in range(pairs.shape[0]):
        for qa in range(4):
            na = pairs[i, qa]
            for qb in range(4):
                nb = pairs[i, qb]
                for sa in range(3):
                    for sb in range(3):
                        rows[p] = 3 * na + sa
                        cols[p] = 3 * nb + sb
                        p += 1
