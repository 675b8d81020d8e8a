"""Face-angle springs: every interior angle of every triangle held at its rest value.

Energy of triangle t with corners (a, b, c) (Ghassaei et al. 2018, face
constraint; Origami Simulator's velocityCalc shader applies its gradient):

    E_t = 1/2 k_t sum_corners (alpha - alpha0)^2

The angle at a corner between edge vectors p and q is
``alpha = atan2(|p x q|, p . q)``; with ``w = p x q``, ``s = |w|``, ``c = p . q``
and ``D = |p|^2 |q|^2``:

    d alpha / d p = (c (q x w) / s - s q) / D

(the in-plane perpendicular of p over |p|, the peer's ``n x ab / |ab|``), and
``d alpha / d q`` by symmetry.  With the unit normal ``n = w / s``,
``t = n x p`` and ``r = n x q`` the same gradient reads
``d alpha / d p = -t / |p|^2``, ``d alpha / d q = r / |q|^2``, and since
``d n / d p = r n^T / s`` and ``d n / d q = -t n^T / s`` its exact derivative
(the Hessian of the angle, symmetric term by term) is

    d2 alpha / dp dp = cot(alpha) n n^T / |p|^2 + (t p^T + p t^T) / |p|^4
    d2 alpha / dq dq = cot(alpha) n n^T / |q|^2 - (r q^T + q r^T) / |q|^4
    d2 alpha / dp dq = -n n^T / s

(`hessian_values`; checked against central differences of `gradient` in
tests/test_terms.py and tests/test_hessian_kernels.py).

Array layout: ``faces`` (nf, 3) int, ``rest`` (nf, 3) rest angles in radians of
the corners at ``faces[t, 0]``, ``faces[t, 1]``, ``faces[t, 2]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .assembly import stencil_pattern

from .dihedral import atan2


@njit(cache=True, inline="always")
def frame(x, a, b, c):
    """The corner angles of triangle (a, b, c) and what their gradient needs.

    The one implementation of the face-angle geometry: `rest_angles`,
    `energy`, `gradient` and the fused explicit step
    (`barhinge.solvers.explicit`) all read it.  With the edge vectors
    p_ab = x_b - x_a, p_bc, p_ca and N = p_ca x p_ab (twice the area times the
    unit normal, the same cross product at every corner, s = |N|):
    alpha_a = atan2(s, -p_ab . p_ca), alpha_b = atan2(s, -p_bc . p_ab)
    (`barhinge.terms.dihedral.atan2`), alpha_c = pi - alpha_a - alpha_b (a
    plane triangle).

    Returns
    -------
    tuple
        ``(ok, alpha_a, alpha_b, alpha_c, s, pab0, pab1, pab2, pbc0, pbc1, pbc2,
        pca0, pca1, pca2, w0, w1, w2)``; ``ok`` False for a collapsed face
        (s = 0), whose angles are then those of the degenerate corners.
    """
    pab0 = x[b, 0] - x[a, 0]
    pab1 = x[b, 1] - x[a, 1]
    pab2 = x[b, 2] - x[a, 2]
    pbc0 = x[c, 0] - x[b, 0]
    pbc1 = x[c, 1] - x[b, 1]
    pbc2 = x[c, 2] - x[b, 2]
    pca0 = x[a, 0] - x[c, 0]
    pca1 = x[a, 1] - x[c, 1]
    pca2 = x[a, 2] - x[c, 2]
    w0 = pca1 * pab2 - pca2 * pab1
    w1 = pca2 * pab0 - pca0 * pab2
    w2 = pca0 * pab1 - pca1 * pab0
    s2 = w0 * w0 + w1 * w1 + w2 * w2
    s = np.sqrt(s2)
    ang_a = atan2(s, -(pab0 * pca0 + pab1 * pca1 + pab2 * pca2))
    ang_b = atan2(s, -(pbc0 * pab0 + pbc1 * pab1 + pbc2 * pab2))
    ang_c = np.pi - ang_a - ang_b
    return (s2 > 0.0, ang_a, ang_b, ang_c, s, pab0, pab1, pab2, pbc0, pbc1, pbc2, pca0, pca1, pca2,
            w0, w1, w2)


@njit(cache=True, inline="always")
def add_gradient(g, a, b, c, fa, fb, fc, fr):
    """Add the gradient of the corner springs of face (a, b, c) into ``g`` (n, 3).

    ``fa, fb, fc`` = k (alpha - alpha0) at each corner, ``fr`` the face's
    `frame` (with ``ok`` True).  The in-plane edge normal
    u_e = (N x p_e) / (s |p_e|^2) gives d alpha_a / d x_b = -u_ab,
    d alpha_a / d x_c = -u_ca (and cyclically), so

      dE/dx_a = u_ab (f_a - f_b) + u_ca (f_a - f_c),
      dE/dx_b = u_ab (f_b - f_a) + u_bc (f_b - f_c),
      dE/dx_c = u_ca (f_c - f_a) + u_bc (f_c - f_b),

    with one division for 1 / (s |p_e|^2) of the three edges.
    """
    s = fr[4]
    pab0, pab1, pab2, pbc0, pbc1, pbc2 = fr[5], fr[6], fr[7], fr[8], fr[9], fr[10]
    pca0, pca1, pca2, w0, w1, w2 = fr[11], fr[12], fr[13], fr[14], fr[15], fr[16]
    lab = pab0 * pab0 + pab1 * pab1 + pab2 * pab2
    lbc = pbc0 * pbc0 + pbc1 * pbc1 + pbc2 * pbc2
    lca = pca0 * pca0 + pca1 * pca1 + pca2 * pca2
    r = 1.0 / (s * lab * lbc * lca)
    sab = r * lbc * lca
    sbc = r * lab * lca
    sca = r * lab * lbc
    uab0 = sab * (w1 * pab2 - w2 * pab1)
    uab1 = sab * (w2 * pab0 - w0 * pab2)
    uab2 = sab * (w0 * pab1 - w1 * pab0)
    ubc0 = sbc * (w1 * pbc2 - w2 * pbc1)
    ubc1 = sbc * (w2 * pbc0 - w0 * pbc2)
    ubc2 = sbc * (w0 * pbc1 - w1 * pbc0)
    uca0 = sca * (w1 * pca2 - w2 * pca1)
    uca1 = sca * (w2 * pca0 - w0 * pca2)
    uca2 = sca * (w0 * pca1 - w1 * pca0)
    dab = fa - fb
    dbc = fb - fc
    dca = fc - fa
    g[a, 0] += uab0 * dab - uca0 * dca
    g[a, 1] += uab1 * dab - uca1 * dca
    g[a, 2] += uab2 * dab - uca2 * dca
    g[b, 0] += ubc0 * dbc - uab0 * dab
    g[b, 1] += ubc1 * dbc - uab1 * dab
    g[b, 2] += ubc2 * dbc - uab2 * dab
    g[c, 0] += uca0 * dca - ubc0 * dbc
    g[c, 1] += uca1 * dca - ubc1 * dbc
    g[c, 2] += uca2 * dca - ubc2 * dbc


@njit(cache=True)
def rest_angles(x, faces, out):
    """Interior angles of every triangle at ``x`` (`frame`); writes ``out`` (nf, 3)."""
    for t in range(faces.shape[0]):
        fr = frame(x, faces[t, 0], faces[t, 1], faces[t, 2])
        out[t, 0] = fr[1]
        out[t, 1] = fr[2]
        out[t, 2] = fr[3]


@njit(cache=True)
def energy(x, faces, k, rest, out):
    """Per-face energy; writes ``out`` (nf,), returns the sum."""
    total = 0.0
    for t in range(faces.shape[0]):
        fr = frame(x, faces[t, 0], faces[t, 1], faces[t, 2])
        d0 = fr[1] - rest[t, 0]
        d1 = fr[2] - rest[t, 1]
        d2 = fr[3] - rest[t, 2]
        out[t] = 0.5 * k[t] * (d0 * d0 + d1 * d1 + d2 * d2)
        total += out[t]
    return total


@njit(cache=True)
def gradient(x, faces, k, rest, grad):
    """Add dE/dx of every face into ``grad`` (n, 3) (`frame`, `add_gradient`; a collapsed face adds nothing)."""
    for t in range(faces.shape[0]):
        a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
        fr = frame(x, a, b, c)
        if not fr[0]:
            continue
        kt = k[t]
        add_gradient(grad, a, b, c, kt * (fr[1] - rest[t, 0]), kt * (fr[2] - rest[t, 1]),
                     kt * (fr[3] - rest[t, 2]), fr)


@njit(cache=True, inline="always")
def _corner_hessian(x, kt, rest, a, b, c, la, lb, lc, blk):
    """Add the corner-a Hessian of 1/2 kt (alpha - rest)^2 into the face block ``blk`` (9, 9).

    ``la``, ``lb``, ``lc`` are the local slots (0..2) of nodes a, b, c.  In
    (p, q) = (x_b - x_a, x_c - x_a): E'' = kt (g g^T + (alpha - rest) d2 alpha)
    (module docstring), mapped to nodes by p = x_b - x_a, q = x_c - x_a.  A
    degenerate corner (s = 0) adds nothing, as in `gradient`.
    """
    p0 = x[b, 0] - x[a, 0]
    p1 = x[b, 1] - x[a, 1]
    p2 = x[b, 2] - x[a, 2]
    q0 = x[c, 0] - x[a, 0]
    q1 = x[c, 1] - x[a, 1]
    q2 = x[c, 2] - x[a, 2]
    w0 = p1 * q2 - p2 * q1
    w1 = p2 * q0 - p0 * q2
    w2 = p0 * q1 - p1 * q0
    s = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if s <= 0.0:
        return
    cc = p0 * q0 + p1 * q1 + p2 * q2
    f = kt * (np.arctan2(s, cc) - rest)
    ip = 1.0 / (p0 * p0 + p1 * p1 + p2 * p2)
    iq = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2)
    n = (w0 / s, w1 / s, w2 / s)
    t = (n[1] * p2 - n[2] * p1, n[2] * p0 - n[0] * p2, n[0] * p1 - n[1] * p0)
    r = (n[1] * q2 - n[2] * q1, n[2] * q0 - n[0] * q2, n[0] * q1 - n[1] * q0)
    p = (p0, p1, p2)
    q = (q0, q1, q2)
    gp = (-t[0] * ip, -t[1] * ip, -t[2] * ip)
    gq = (r[0] * iq, r[1] * iq, r[2] * iq)
    cot = cc / s
    fpp = f * cot * ip
    fqq = f * cot * iq
    fpq = -f / s
    fp2 = f * ip * ip
    fq2 = f * iq * iq
    for i in range(3):
        for j in range(3):
            nn = n[i] * n[j]
            epp = kt * gp[i] * gp[j] + fpp * nn + fp2 * (t[i] * p[j] + p[i] * t[j])
            eqq = kt * gq[i] * gq[j] + fqq * nn - fq2 * (r[i] * q[j] + q[i] * r[j])
            epq = kt * gp[i] * gq[j] + fpq * nn
            eqp = kt * gq[i] * gp[j] + fpq * nn
            # node blocks: (b,b)=pp, (c,c)=qq, (b,c)=pq, (c,b)=qp, (a,a)=sum,
            # (a,b)=-(pp+qp), (a,c)=-(pq+qq), (b,a)=-(pp+pq), (c,a)=-(qp+qq)
            bi, bj = 3 * lb + i, 3 * lb + j
            ci, cj = 3 * lc + i, 3 * lc + j
            ai, aj = 3 * la + i, 3 * la + j
            blk[bi, bj] += epp
            blk[ci, cj] += eqq
            blk[bi, cj] += epq
            blk[ci, bj] += eqp
            blk[ai, aj] += epp + epq + eqp + eqq
            blk[ai, bj] -= epp + eqp
            blk[ai, cj] -= epq + eqq
            blk[bi, aj] -= epp + epq
            blk[ci, aj] -= eqp + eqq


@njit(cache=True)
def hessian_values(x, faces, k, rest, vals):
    """Values of the face-angle Hessian, 81 per face in the layout of `barhinge.terms.assembly.stencil_pattern`.

    Face t's 9 x 9 block (dofs ``3 faces[t, i] + c`` in local order) is written
    row-major from ``81 t``; its lower triangle is the mirror of the upper, so
    every block, and any assembly summing blocks in a fixed order, is
    symmetric to the bit.  No allocation per face.
    """
    blk = np.empty((9, 9))
    for t in range(faces.shape[0]):
        blk[:, :] = 0.0
        kt = k[t]
        a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
        _corner_hessian(x, kt, rest[t, 0], a, b, c, 0, 1, 2, blk)
        _corner_hessian(x, kt, rest[t, 1], b, c, a, 1, 2, 0, blk)
        _corner_hessian(x, kt, rest[t, 2], c, a, b, 2, 0, 1, blk)
        o = 81 * t
        for i in range(9):
            vals[o + 10 * i] = blk[i, i]
            for j in range(i + 1, 9):
                v = blk[i, j]
                vals[o + 9 * i + j] = v
                vals[o + 9 * j + i] = v


@njit(cache=True)
def hessian(x, faces, k, rest, rows, cols, vals):
    """COO triplets of the face-angle Hessian, 81 per face, written from offset 0.

    `barhinge.terms.assembly.stencil_pattern` plus `hessian_values`: per corner,
    E = 1/2 k (alpha - alpha0)^2 has E'' = k (g g^T + (alpha - alpha0) d2 alpha).
    """
    stencil_pattern(faces, rows, cols)
    hessian_values(x, faces, k, rest, vals)


@njit(cache=True)
def directional(x, faces, lam, angles, out):
    """``dalpha_tc/dx . lam`` of every corner (what a parameter derivative needs,
    `barhinge.sensitivities`); writes ``out`` (nf, 3) and the corner angles to
    ``angles`` (nf, 3); 0 for a collapsed face."""
    loc = np.zeros((3, 3))
    for t in range(faces.shape[0]):
        a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
        fr = frame(x, a, b, c)
        angles[t, 0], angles[t, 1], angles[t, 2] = fr[1], fr[2], fr[3]
        for corner in range(3):
            out[t, corner] = 0.0
            if not fr[0]:
                continue
            loc[:, :] = 0.0
            # the face's gradient on local nodes 0..2 with a unit spring force at one corner
            add_gradient(loc, 0, 1, 2, 1.0 if corner == 0 else 0.0,
                         1.0 if corner == 1 else 0.0, 1.0 if corner == 2 else 0.0, fr)
            s = 0.0
            for k in range(3):
                s += loc[0, k] * lam[a, k] + loc[1, k] * lam[b, k] + loc[2, k] * lam[c, k]
            out[t, corner] = s
