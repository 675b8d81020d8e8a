"""Signed dihedral (fold) angle of a hinge, its gradient and its Hessian.

A hinge is four nodes ``(u, v, wl, wr)``: the axis runs ``u -> v``, ``wl`` is
the wing of the face on the left of the axis (the face whose loop runs
``u -> v``, column 0 of `CreasePattern.edge_faces`) and ``wr`` the wing of the
face on the right.

The angle returned is the FOLD fold angle (valley positive, 0 flat), the
supplement of the dihedral ``dihedral = pi - fold``; nothing here uses the
dihedral, so no conversion is needed anywhere else.

Notation of Liu & Paulino (Proc. R. Soc. A 473 (2017) 20170348; the steps are in
docs/derivations.md §dihedral-gradient): ``j = u``, ``k = v``,
``i = wr``, ``l = wl``; ``r_ij = x_i - x_j``, ``r_kj = x_k - x_j``,
``r_kl = x_k - x_l``, ``m = r_ij x r_kj`` (parallel to the right face's normal),
``n = r_kj x r_kl`` (anti-parallel to the left face's normal).  Then

* ``theta = atan2((n x m) . e_hat, -(n . m))``, valid over the whole turn,
  equal to `CreasePattern.measured_fold_angles` (FOLD sign);
* ``d theta / d x_i = |r_kj| m / |m|^2`` and ``d theta / d x_l = -|r_kj| n / |n|^2``
  (each wing's unit face normal over its height: Ghassaei's n/h form);
* ``d theta / d x_j = (T1 - 1) g_i - T2 g_l``, ``d theta / d x_k = (T2 - 1) g_l - T1 g_i``,
  ``T1 = r_ij . r_kj / |r_kj|^2``, ``T2 = r_kl . r_kj / |r_kj|^2``;
* the Hessian is the exact derivative of these four closed forms (product rule
  on ``m``, ``n``, ``T1``, ``T2``; the same construction as Liu & Paulino's
  closed form), returned as a symmetric 12 x 12 matrix in node order
  ``(u, v, wl, wr)``.

Angles past +-pi are tracked continuously by `unwrap`: the raw angle in
(-pi, pi] is moved by a multiple of 2 pi to the branch nearest a reference
angle (the previous step's angle), as Origami Simulator's thetaCalc shader does.
"""

from __future__ import annotations

import numpy as np
from numba import njit

TWO_PI = 2.0 * np.pi


@njit(cache=True, inline="always")
def unwrap(raw, ref):
    """Move ``raw`` (radians) by a multiple of 2 pi to the branch nearest ``ref``."""
    d = raw - ref
    d -= TWO_PI * np.floor((d + np.pi) / TWO_PI)
    return ref + d


# Cephes atan (S. L. Moshier): atan(t) = t + t z P(z) / Q(z), z = t^2, |t| <= 0.66,
# relative error below 2e-16; MOREBITS = pi/4 - fl(pi/4) restores the rounding of pi/4.
_AP0, _AP1, _AP2, _AP3, _AP4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1,
                                -7.500855792314704667340e1, -1.228866684490136173410e2,
                                -6.485021904942025371773e1)
_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = (2.485846490142306297962e1, 1.650270098316988542046e2,
                                4.328810604912902668951e2, 4.853903996359136964868e2,
                                1.945506571482613964425e2)
_MOREBITS = 6.123233995736765886130e-17
_PI = np.pi
_PIO2 = 0.5 * np.pi
_PIO4 = 0.25 * np.pi


@njit(cache=True, inline="always")
def atan2(y, x):
    """``atan2(y, x)`` in (-pi, pi], within 2 ulp of libm's, branch-free.

    Reduction: t = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; above 0.66 the
    identity atan t = pi/4 + atan((t - 1) / (t + 1)) (computed in one division
    from |x|, |y|); then pi/2 - . when |y| > |x|, pi - . when x < 0, the sign of
    y.  Returns 0 for y = x = 0.  Every case is a select, not a branch: the
    reduction's cases follow the element geometry, which a branch predictor
    cannot guess, and the explicit step evaluates about seven of these per
    node (one per hinge, two per face).
    """
    ax = abs(x)
    ay = abs(y)
    swap = ay > ax
    lo = ax if swap else ay
    hi = ay if swap else ax
    zero = hi == 0.0
    big = lo > 0.66 * hi
    num = lo - hi if big else lo
    den = lo + hi if big else hi
    t = num / (1.0 if zero else den)
    z = t * t
    p = (((_AP0 * z + _AP1) * z + _AP2) * z + _AP3) * z + _AP4
    q = ((((z + _AQ0) * z + _AQ1) * z + _AQ2) * z + _AQ3) * z + _AQ4
    r = t + t * (z * p / q)
    r = _PIO4 + (r + 0.5 * _MOREBITS) if big else r
    r = _PIO2 - r + _MOREBITS if swap else r
    r = _PI - r + 2.0 * _MOREBITS if x < 0.0 else r
    r = -r if y < 0.0 else r
    return 0.0 if zero else r


@njit(cache=True, inline="always")
def frame(x, u, v, wl, wr):
    """The quantities of hinge ``(u, v, wl, wr)`` that its angle and gradient need.

    The one implementation of the hinge's geometry: `fold_angle_raw`,
    `barhinge.terms.hinges` and the fused explicit step
    (`barhinge.solvers.explicit`) all read it.

    Returns
    -------
    tuple
        ``(ok, raw, le, ee, mm, nn, ae, be, m0, m1, m2, n0, n1, n2)``: ``ok``
        False when a wing is collinear with the axis (|m| or |n| zero) or the
        axis has zero length (then ``raw`` is 0 and nothing else is meaningful);
        ``raw`` the FOLD fold angle in (-pi, pi], ``atan2((n x m) . e, -(n . m)
        |e|)`` (the module's form with ``atan2(y / |e|, x)`` written
        ``atan2(y, x |e|)``, `atan2`); ``le = |e|``, ``ee = |e|^2``,
        ``mm = |m|^2``, ``nn = |n|^2``; ``ae = r_ij . e``, ``be = r_kl . e``;
        ``m = r_ij x e`` and ``n = e x r_kl``.
    """
    e0 = x[v, 0] - x[u, 0]
    e1 = x[v, 1] - x[u, 1]
    e2 = x[v, 2] - x[u, 2]
    a0 = x[wr, 0] - x[u, 0]
    a1 = x[wr, 1] - x[u, 1]
    a2 = x[wr, 2] - x[u, 2]
    b0 = x[v, 0] - x[wl, 0]
    b1 = x[v, 1] - x[wl, 1]
    b2 = x[v, 2] - x[wl, 2]
    # m = r_ij x e (right face), n = e x r_kl (left face)
    m0 = a1 * e2 - a2 * e1
    m1 = a2 * e0 - a0 * e2
    m2 = a0 * e1 - a1 * e0
    n0 = e1 * b2 - e2 * b1
    n1 = e2 * b0 - e0 * b2
    n2 = e0 * b1 - e1 * b0
    ee = e0 * e0 + e1 * e1 + e2 * e2
    mm = m0 * m0 + m1 * m1 + m2 * m2
    nn = n0 * n0 + n1 * n1 + n2 * n2
    ok = ee > 0.0 and mm > 0.0 and nn > 0.0
    le = np.sqrt(ee)
    raw = 0.0
    if ok:
        # theta = atan2((n x m) . e_hat, -(n . m))
        c0 = n1 * m2 - n2 * m1
        c1 = n2 * m0 - n0 * m2
        c2 = n0 * m1 - n1 * m0
        raw = atan2(c0 * e0 + c1 * e1 + c2 * e2, -(n0 * m0 + n1 * m1 + n2 * m2) * le)
    ae = a0 * e0 + a1 * e1 + a2 * e2
    be = b0 * e0 + b1 * e1 + b2 * e2
    return ok, raw, le, ee, mm, nn, ae, be, m0, m1, m2, n0, n1, n2


@njit(cache=True, inline="always")
def add_gradient(g, u, v, wl, wr, moment, fr):
    """Add ``moment`` x d theta / dx of hinge ``(u, v, wl, wr)`` into ``g`` (n, 3).

    ``fr`` is the hinge's `frame` (with ``ok`` True).  The closed forms of the
    module docstring (Ghassaei's n/h form), with one reciprocal for 1/|m|^2,
    1/|n|^2 and 1/|e|^2 (model units keep the product in range).
    """
    le, ee, mm, nn, ae, be = fr[2], fr[3], fr[4], fr[5], fr[6], fr[7]
    m0, m1, m2, n0, n1, n2 = fr[8], fr[9], fr[10], fr[11], fr[12], fr[13]
    r = 1.0 / (mm * nn * ee)
    si = moment * le * (nn * ee * r)
    sl = -moment * le * (mm * ee * r)
    inv_ee = mm * nn * r
    t1 = ae * inv_ee
    t2 = be * inv_ee
    gi0 = si * m0
    gi1 = si * m1
    gi2 = si * m2
    gl0 = sl * n0
    gl1 = sl * n1
    gl2 = sl * n2
    g[u, 0] += (t1 - 1.0) * gi0 - t2 * gl0
    g[u, 1] += (t1 - 1.0) * gi1 - t2 * gl1
    g[u, 2] += (t1 - 1.0) * gi2 - t2 * gl2
    g[v, 0] += (t2 - 1.0) * gl0 - t1 * gi0
    g[v, 1] += (t2 - 1.0) * gl1 - t1 * gi1
    g[v, 2] += (t2 - 1.0) * gl2 - t1 * gi2
    g[wl, 0] += gl0
    g[wl, 1] += gl1
    g[wl, 2] += gl2
    g[wr, 0] += gi0
    g[wr, 1] += gi1
    g[wr, 2] += gi2


@njit(cache=True)
def fold_angle_raw(x, u, v, wl, wr):
    """FOLD fold angle of hinge ``(u, v, wl, wr)`` at positions ``x`` (n, 3), in (-pi, pi].

    The angle of `frame`; 0 for a degenerate hinge (a wing collinear with its axis).
    """
    return frame(x, u, v, wl, wr)[1]


@njit(cache=True)
def fold_angle_gradient(x, u, v, wl, wr, g):
    """Gradient of the fold angle; writes ``g`` (4, 3) in node order (u, v, wl, wr).

    Returns ``False`` (and leaves ``g`` zero) when a wing is collinear with the axis.
    """
    e = x[v] - x[u]
    rij = x[wr] - x[u]
    rkl = x[v] - x[wl]
    m = np.cross(rij, e)
    n = np.cross(e, rkl)
    mm = m @ m
    nn = n @ n
    ee = e @ e
    g[:, :] = 0.0
    if mm <= 0.0 or nn <= 0.0 or ee <= 0.0:
        return False
    le = np.sqrt(ee)
    gi = (le / mm) * m
    gl = (-le / nn) * n
    t1 = (rij @ e) / ee
    t2 = (rkl @ e) / ee
    g[0] = (t1 - 1.0) * gi - t2 * gl
    g[1] = (t2 - 1.0) * gl - t1 * gi
    g[2] = gl
    g[3] = gi
    return True


@njit(cache=True, inline="always")
def _skew(a, r, c):
    """Entry (r, c) of the cross-product matrix [a]x (``[a]x b == a x b``), ``a`` a 3-tuple."""
    if c == (r + 1) % 3:
        return -a[(r + 2) % 3]
    if c == (r + 2) % 3:
        return a[(r + 1) % 3]
    return 0.0


@njit(cache=True, inline="always")
def _cross(a, b):
    """a x b of two 3-tuples, as a 3-tuple."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def fold_angle_hessian(x, u, v, wl, wr, g, h):
    """Gradient ``g`` (4, 3) and Hessian ``h`` (12, 12) of the fold angle.

    Node order (u, v, wl, wr); ``h[3a + p, 3b + q] = d^2 theta / d x_a,p d x_b,q``.
    Returns ``False`` (zeros written) for a degenerate hinge.

    Column block b (node b) is the derivative of the four gradient closed forms
    (module docstring) by the product rule, with, for nodes (u, v, wl, wr),
    ``dm/dx_b = [A_b]x``, ``A = (e - r_ij, r_ij, 0, -e)``; ``dn/dx_b = [B_b]x``,
    ``B = (r_kl, e - r_kl, -e, 0)``; ``de/dx_b = s_b I``, ``s = (-1, 1, 0, 0)``:

        d g_i = |e| ([A]x / |m|^2 - 2 m (m x A)^T / |m|^4) + s_b m e^T / (|e| |m|^2)
        d g_l = -|e| ([B]x / |n|^2 - 2 n (n x B)^T / |n|^4) - s_b n e^T / (|e| |n|^2)
        d g_j = g_i (dT1)^T + (T1 - 1) d g_i - g_l (dT2)^T - T2 d g_l
        d g_k = g_l (dT2)^T + (T2 - 1) d g_l - g_i (dT1)^T - T1 d g_i

    (``g_i d[m]x``-type identities: ``m^T [A]x = (m x A)^T``).  Scalar code, no
    allocation; ``h`` is symmetrised (mean of its two triangles) so assembled
    matrices are symmetric to the bit.
    """
    e = (x[v, 0] - x[u, 0], x[v, 1] - x[u, 1], x[v, 2] - x[u, 2])
    rij = (x[wr, 0] - x[u, 0], x[wr, 1] - x[u, 1], x[wr, 2] - x[u, 2])
    rkl = (x[v, 0] - x[wl, 0], x[v, 1] - x[wl, 1], x[v, 2] - x[wl, 2])
    m = _cross(rij, e)
    n = _cross(e, rkl)
    mm = m[0] * m[0] + m[1] * m[1] + m[2] * m[2]
    nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
    ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    if mm <= 0.0 or nn <= 0.0 or ee <= 0.0:
        g[:, :] = 0.0
        h[:, :] = 0.0
        return False
    le = np.sqrt(ee)
    t1 = (rij[0] * e[0] + rij[1] * e[1] + rij[2] * e[2]) / ee
    t2 = (rkl[0] * e[0] + rkl[1] * e[1] + rkl[2] * e[2]) / ee
    gi = (le / mm * m[0], le / mm * m[1], le / mm * m[2])
    gl = (-le / nn * n[0], -le / nn * n[1], -le / nn * n[2])
    for c in range(3):
        g[0, c] = (t1 - 1.0) * gi[c] - t2 * gl[c]
        g[1, c] = (t2 - 1.0) * gl[c] - t1 * gi[c]
        g[2, c] = gl[c]
        g[3, c] = gi[c]
    ci = le / mm
    cim = 2.0 * le / (mm * mm)
    cie = 1.0 / (le * mm)
    cl = le / nn
    cln = 2.0 * le / (nn * nn)
    cle = 1.0 / (le * nn)
    z = (0.0, 0.0, 0.0)
    for b in range(4):
        if b == 0:
            A = (e[0] - rij[0], e[1] - rij[1], e[2] - rij[2])
            B = rkl
            sb = -1.0
            d1 = ((2.0 * t1 - 1.0) * e[0] - rij[0], (2.0 * t1 - 1.0) * e[1] - rij[1],
                  (2.0 * t1 - 1.0) * e[2] - rij[2])
            d2 = (2.0 * t2 * e[0] - rkl[0], 2.0 * t2 * e[1] - rkl[1], 2.0 * t2 * e[2] - rkl[2])
        elif b == 1:
            A = rij
            B = (e[0] - rkl[0], e[1] - rkl[1], e[2] - rkl[2])
            sb = 1.0
            d1 = (rij[0] - 2.0 * t1 * e[0], rij[1] - 2.0 * t1 * e[1], rij[2] - 2.0 * t1 * e[2])
            d2 = ((1.0 - 2.0 * t2) * e[0] + rkl[0], (1.0 - 2.0 * t2) * e[1] + rkl[1],
                  (1.0 - 2.0 * t2) * e[2] + rkl[2])
        elif b == 2:
            A = z
            B = (-e[0], -e[1], -e[2])
            sb = 0.0
            d1 = z
            d2 = (-e[0], -e[1], -e[2])
        else:
            A = (-e[0], -e[1], -e[2])
            B = z
            sb = 0.0
            d1 = e
            d2 = z
        # dT1/dx_b = d1 / |e|^2, dT2/dx_b = d2 / |e|^2
        mA = _cross(m, A)
        nB = _cross(n, B)
        for r in range(3):
            for c in range(3):
                dgi = ci * _skew(A, r, c) - cim * m[r] * mA[c] + sb * cie * m[r] * e[c]
                dgl = -cl * _skew(B, r, c) + cln * n[r] * nB[c] - sb * cle * n[r] * e[c]
                o1 = gi[r] * d1[c] / ee
                o2 = gl[r] * d2[c] / ee
                col = 3 * b + c
                h[r, col] = o1 + (t1 - 1.0) * dgi - o2 - t2 * dgl
                h[3 + r, col] = o2 + (t2 - 1.0) * dgl - o1 - t1 * dgi
                h[6 + r, col] = dgl
                h[9 + r, col] = dgi
    # exact up to rounding; symmetrise so assembled matrices are symmetric to the bit
    for p in range(12):
        for q in range(p + 1, 12):
            s = 0.5 * (h[p, q] + h[q, p])
            h[p, q] = s
            h[q, p] = s
    return True


@njit(cache=True)
def wing_heights(x, u, v, wl, wr):
    """Distances of the left and right wings from the hinge axis (model length units)."""
    e = x[v] - x[u]
    le = np.sqrt(e @ e)
    ml = np.cross(e, x[wl] - x[u])
    mr = np.cross(e, x[wr] - x[u])
    return np.sqrt(ml @ ml) / le, np.sqrt(mr @ mr) / le
