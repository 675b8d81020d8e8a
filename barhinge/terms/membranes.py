"""Constant-strain-triangle membranes: plane stress, St Venant-Kirchhoff, on node positions.

Each triangle t of rest area A0 and thickness h is one constant-strain
element (the CST of Turner et al. 1956, written for large deformation as in
Bonet & Wood, *Nonlinear Continuum Mechanics for Finite Element Analysis*,
2nd ed. 2008, sections 6.3 and 9.4).  In a rest frame of the triangle's own
plane, with the linear shape functions' gradients ``N_i`` (2-vectors, i =
a, b, c, ``sum_i N_i = 0``) the deformation gradient of the triangle is the
(3 x 2) matrix

    F = sum_i x_i N_i^T,

its Green-Lagrange strain ``E = (F^T F - I) / 2`` (2 x 2), and the energy
(St Venant-Kirchhoff, plane stress: Bonet & Wood eq. 6.29 with the
plane-stress Lame constant ``lambda' = 2 lambda mu / (lambda + 2 mu)
= E nu / (1 - nu^2)``, ``mu = E / (2 (1 + nu))``)

    W_t = A0 h [lambda' / 2 (tr E)^2 + mu E : E].                       (1)

For small strain (1) is the plane-stress energy of linear elasticity, exact
for every homogeneous in-plane deformation on any triangulation (the patch
test) and for any nu, which a bar lattice is not (docs/derivations.md
§lattice-moduli: its Poisson ratio is 1/3 on triangles).

With the second Piola-Kirchhoff stress ``S = lambda' tr(E) I + 2 mu E`` the
gradient is (Bonet & Wood eq. 9.9)

    dW/dx_i = A0 h F S N_i,                                              (2)

and with ``F_k`` the k-th row of F (2-vector) and ``dE/dx_ik =
sym(N_i F_k^T)``, the Hessian (material plus initial-stress part, Bonet &
Wood eqs. 9.13-9.15) is

    d2W/dx_ik dx_jl = A0 h [lambda' (N_i . F_k)(N_j . F_l)
                      + mu ((N_i . N_j)(F_k . F_l) + (N_i . F_l)(N_j . F_k))
                      + delta_kl N_i . S N_j],                           (3)

symmetric in (ik) <-> (jl) term by term.  Rigid motions leave ``F^T F`` and
so W unchanged.

Array layout: ``faces`` (nt, 3) int; ``shape`` (nt, 3, 2) the rest gradients
``N_i`` in the triangle's rest frame (1 / length, `rest_shape`); ``ah`` (nt,)
``A0 h`` (volume); ``lam``, ``mu`` (nt,) plane-stress Lame constants
(force / length^2).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .assembly import stencil_pattern


def rest_shape(x0: np.ndarray, faces: np.ndarray):
    """Rest areas and shape-function gradients of triangles ``faces`` (nt, 3) at ``x0`` (n, 3).

    The rest frame of a triangle (a, b, c) is ``e1 = (X_b - X_a) / |X_b - X_a|``,
    ``e2 = n x e1`` with its unit normal n; in it the corners have 2D
    coordinates ``y_i``; ``N_b``, ``N_c`` are the rows of ``Dm^-1`` with
    ``Dm = [y_b - y_a, y_c - y_a]`` (columns), and ``N_a = -N_b - N_c``, so that
    ``sum_i y_i N_i^T = I`` (F is the identity at rest).

    Returns
    -------
    area : ndarray (nt,)
        Rest areas (length^2).
    shape : ndarray (nt, 3, 2)
        ``N_i`` (1 / length).
    """
    x0 = np.asarray(x0, dtype=np.float64)
    a, b, c = (x0[faces[:, i]] for i in range(3))
    w = np.cross(b - a, c - a)
    s = np.linalg.norm(w, axis=1)
    n = w / s[:, None]
    e1 = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    e2 = np.cross(n, e1)
    y = np.stack([np.stack([np.einsum("ij,ij->i", p - a, e1), np.einsum("ij,ij->i", p - a, e2)], axis=1)
                  for p in (a, b, c)], axis=1)  # (nt, 3, 2)
    # the rest map from (y_b - y_a, y_c - y_a) to the edge vectors: F = [d1 d2] Dm^-1
    dm = np.stack([y[:, 1] - y[:, 0], y[:, 2] - y[:, 0]], axis=2)  # (nt, 2, 2), columns the edges
    inv = np.linalg.inv(dm)  # rows: the gradients of the barycentric coordinates of b and c
    shape = np.empty((len(faces), 3, 2))
    shape[:, 1] = inv[:, 0]
    shape[:, 2] = inv[:, 1]
    shape[:, 0] = -inv[:, 0] - inv[:, 1]
    return 0.5 * s, shape


@njit(cache=True, inline="always")
def _surface_gradient(field, faces, shape, t):
    """``sum_i field_i N_i^T`` (3 x 2) over triangle t's nodes: F of the positions, dF of a direction."""
    f = np.zeros((3, 2))
    for i in range(3):
        v = faces[t, i]
        for k in range(3):
            f[k, 0] += field[v, k] * shape[t, i, 0]
            f[k, 1] += field[v, k] * shape[t, i, 1]
    return f


@njit(cache=True, inline="always")
def _strain(x, faces, shape, t):
    """F (3 x 2) and E (2 x 2) of triangle t (module eq. before (1))."""
    f = _surface_gradient(x, faces, shape, t)
    e = np.empty((2, 2))
    for al in range(2):
        for be in range(2):
            e[al, be] = 0.5 * (f[0, al] * f[0, be] + f[1, al] * f[1, be] + f[2, al] * f[2, be]
                               - (1.0 if al == be else 0.0))
    return f, e


@njit(cache=True)
def energy(x, faces, shape, ah, lam, mu, out):
    """Per-triangle energy (1); writes ``out`` (nt,), returns the sum."""
    total = 0.0
    for t in range(faces.shape[0]):
        _, e = _strain(x, faces, shape, t)
        tr = e[0, 0] + e[1, 1]
        ee = e[0, 0] ** 2 + e[1, 1] ** 2 + 2.0 * e[0, 1] ** 2
        out[t] = ah[t] * (0.5 * lam[t] * tr * tr + mu[t] * ee)
        total += out[t]
    return total


@njit(cache=True, inline="always")
def _stress(e, lam, mu):
    """S = lambda' tr(E) I + 2 mu E (2 x 2)."""
    tr = e[0, 0] + e[1, 1]
    s = np.empty((2, 2))
    s[0, 0] = lam * tr + 2.0 * mu * e[0, 0]
    s[1, 1] = lam * tr + 2.0 * mu * e[1, 1]
    s[0, 1] = s[1, 0] = 2.0 * mu * e[0, 1]
    return s


@njit(cache=True)
def gradient(x, faces, shape, ah, lam, mu, grad):
    """Add dW/dx (2) of every triangle into ``grad`` (n, 3)."""
    for t in range(faces.shape[0]):
        f, e = _strain(x, faces, shape, t)
        s = _stress(e, lam[t], mu[t])
        for i in range(3):
            sn0 = s[0, 0] * shape[t, i, 0] + s[0, 1] * shape[t, i, 1]
            sn1 = s[1, 0] * shape[t, i, 0] + s[1, 1] * shape[t, i, 1]
            v = faces[t, i]
            for k in range(3):
                grad[v, k] += ah[t] * (f[k, 0] * sn0 + f[k, 1] * sn1)


@njit(cache=True)
def hessian_values(x, faces, shape, ah, lam, mu, vals):
    """Values of the Hessian (3), 81 per triangle in the layout of
    `barhinge.terms.assembly.stencil_pattern`; block rows ``3 i + k``.

    The upper triangle of each block is computed and mirrored, so every block
    (and the assembled matrix) is symmetric to the bit.
    """
    for t in range(faces.shape[0]):
        f, e = _strain(x, faces, shape, t)
        s = _stress(e, lam[t], mu[t])
        lt, mt = lam[t], mu[t]
        o = 81 * t
        for r in range(9):
            i, k = r // 3, r % 3
            ni0, ni1 = shape[t, i, 0], shape[t, i, 1]
            nfik = ni0 * f[k, 0] + ni1 * f[k, 1]
            for c in range(r, 9):
                j, l = c // 3, c % 3
                nj0, nj1 = shape[t, j, 0], shape[t, j, 1]
                nn = ni0 * nj0 + ni1 * nj1
                nfjl = nj0 * f[l, 0] + nj1 * f[l, 1]
                fkl = f[k, 0] * f[l, 0] + f[k, 1] * f[l, 1]
                nfil = ni0 * f[l, 0] + ni1 * f[l, 1]
                nfjk = nj0 * f[k, 0] + nj1 * f[k, 1]
                h = lt * nfik * nfjl + mt * (nn * fkl + nfil * nfjk)
                if k == l:
                    h += ni0 * (s[0, 0] * nj0 + s[0, 1] * nj1) + ni1 * (s[1, 0] * nj0 + s[1, 1] * nj1)
                vals[o + 9 * r + c] = ah[t] * h
                vals[o + 9 * c + r] = ah[t] * h


@njit(cache=True)
def hessian(x, faces, shape, ah, lam, mu, rows, cols, vals):
    """COO triplets of the membrane Hessian, 81 per triangle, written from offset 0."""
    stencil_pattern(faces, rows, cols)
    hessian_values(x, faces, shape, ah, lam, mu, vals)


@njit(cache=True)
def directional(x, faces, shape, lam, strain, dstrain):
    """The strain of every triangle and its derivative along ``lam`` (what a parameter
    derivative needs, `barhinge.sensitivities`).

    With ``dF = sum_i lam_i N_i^T`` the derivative of E along ``lam`` is
    ``dE = sym(F^T dF)``, so ``lam . dW/dx = A0 h [lambda' tr(E) tr(dE) + 2 mu E : dE]``
    (the gradient (2) contracted: linear in lambda' and mu).

    Parameters
    ----------
    x : ndarray (n, 3)
        Positions (length).
    faces : ndarray of int (nt, 3)
    shape : ndarray (nt, 3, 2)
        ``N_i`` (1 / length, `rest_shape`).
    lam : ndarray (n, 3)
        The direction (any unit: ``dstrain`` is linear in it).
    strain, dstrain : ndarray (nt, 3)
        Written: ``(E_11, E_22, E_12)`` (dimensionless) and ``(dE_11, dE_22, dE_12)``
        (1 / length times the unit of ``lam``).
    """
    for t in range(faces.shape[0]):
        f, e = _strain(x, faces, shape, t)
        df = _surface_gradient(lam, faces, shape, t)
        strain[t, 0], strain[t, 1], strain[t, 2] = e[0, 0], e[1, 1], e[0, 1]
        # dE_ab = (F_a . dF_b + dF_a . F_b) / 2, F_a the a-th column of F
        d00 = d11 = d01 = 0.0
        for k in range(3):
            d00 += f[k, 0] * df[k, 0]
            d11 += f[k, 1] * df[k, 1]
            d01 += 0.5 * (f[k, 0] * df[k, 1] + df[k, 0] * f[k, 1])
        dstrain[t, 0], dstrain[t, 1], dstrain[t, 2] = d00, d11, d01


def plane_stress_lame(E: float, nu: float) -> tuple[float, float]:
    """``(lambda', mu) = (E nu / (1 - nu^2), E / (2 (1 + nu)))`` (force / length^2), eq. (1)."""
    return E * nu / (1.0 - nu * nu), E / (2.0 * (1.0 + nu))


def _sym_stack(k):
    """``K + K^T`` of a stack of 2 x 2 matrices (nt, 2, 2)."""
    return k + np.swapaxes(k, 1, 2)


def _per(v):
    """A per-triangle scalar (nt,) broadcast over a stack of 2 x 2 matrices."""
    return v[:, None, None]


def rest_partials(x, x0, faces, ah, lam, mu, direction):
    """The derivatives of every triangle's energy (1) and of its gradient (2) contracted with
    ``direction``, with respect to the triangle's rest corners, at fixed positions.

    Written in the rest metric, free of the rest frame that `rest_shape` picks.  With the
    rest and current edge matrices ``D = [X_b - X_a, X_c - X_a]``, ``d = [x_b - x_a, x_c - x_a]``
    (3 x 2) and ``Dm`` the 2 x 2 rest edges in the frame of `rest_shape` (``Dm^T Dm = D^T D``),
    ``F = d Dm^-1`` and the rows of ``Dm^-1`` are ``N_b``, ``N_c``.  With the metrics
    ``G = D^T D`` and ``g = d^T d``, ``E = Dm^-T (g - G) Dm^-1 / 2``, and since
    ``Dm^-1 Dm^-T = G^-1``, the invariants of (1) are those of ``M = G^-1 g - I``:
    ``tr E = tr M / 2``, ``E : E = tr(M M) / 4``.  With ``a = lambda' / 4``, ``b = mu / 2``,
    ``A0 = sqrt(det G) / 2`` and ``ah = A0 h`` (h fixed):

        W = ah [a / 2 (tr M)^2 + b / 2 tr(M M)],                             (4)

    and along ``delta`` (n, 3), with ``dd = [delta_b - delta_a, delta_c - delta_a]``,
    ``dg = d^T dd + dd^T d`` and ``B = G^-1 dg`` (so that ``delta . dW/dx`` is (2) contracted):

        P = delta . dW/dx = ah [a tr M tr B + b tr(M B)].                    (5)

    Both depend on the rest corners through ``G`` and ``A0`` only.  Differentiating
    ``G^-1`` (``d(G^-1) = -G^-1 dG G^-1``): ``dM = -G^-1 dG (M + I)``, ``dB = -G^-1 dG B``,
    ``d ln A0 = tr(G^-1 dG) / 2``, so each trace is ``tr(K dG)`` with

        tr dM -> -(M + I) G^-1,     tr dB -> -B G^-1,
        tr(M dM) -> -(M + I) M G^-1,
        tr(dM B) -> -(M + I) B G^-1,   tr(M dB) -> -B M G^-1,                (6)

    and ``dW = tr(K_W dG)``, ``dP = tr(K_P dG)`` with

        K_W = W G^-1 / 2 - ah [a tr M (M + I) G^-1 + b (M + I) M G^-1],
        K_P = P G^-1 / 2 - ah [a (tr B (M + I) G^-1 + tr M B G^-1)
                               + b ((M + I) B G^-1 + B M G^-1)].              (7)

    ``dG = dD^T D + D^T dD`` turns ``tr(K dG)`` into ``dD : D (K + K^T)``: the derivative
    with respect to ``X_b`` and ``X_c`` is the first and second column of ``D (K + K^T)``,
    and with respect to ``X_a`` minus their sum (translations move nothing).

    Parameters
    ----------
    x, x0 : ndarray (n, 3)
        Positions and rest positions (length).
    faces : ndarray of int (nt, 3)
    ah : ndarray (nt,)
        ``A0 h`` at ``x0`` (volume); h is held, ``ah`` moves with A0.
    lam, mu : ndarray (nt,)
        Plane-stress Lame constants (force / length^2).
    direction : ndarray (n, 3)
        ``delta`` (any unit: the second output is linear in it).

    Returns
    -------
    energy, directional : ndarray (nt, 3, 3)
        ``dW/dX_i`` and ``dP/dX_i`` (corner i = a, b, c of each triangle, component),
        force and force times the unit of ``direction`` per length.
    """
    faces = np.asarray(faces, dtype=np.int64)
    x, x0, direction = (np.asarray(v, dtype=np.float64) for v in (x, x0, direction))
    if len(faces) == 0:
        return np.zeros((0, 3, 3)), np.zeros((0, 3, 3))

    def edges(v):
        return np.stack([v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]]], axis=2)

    D, d, dd = edges(x0), edges(x), edges(direction)  # (nt, 3, 2)
    gi = np.linalg.inv(np.einsum("tki,tkj->tij", D, D))
    g = np.einsum("tki,tkj->tij", d, d)
    dg = _sym_stack(np.einsum("tki,tkj->tij", d, dd))
    eye = np.eye(2)
    m = gi @ g - eye
    bm = gi @ dg  # B
    ca, cb = 0.25 * np.asarray(lam, np.float64), 0.5 * np.asarray(mu, np.float64)  # a, b of (4)
    ah = np.asarray(ah, dtype=np.float64)
    tr_m = np.trace(m, axis1=1, axis2=2)
    tr_b = np.trace(bm, axis1=1, axis2=2)
    w = ah * (0.5 * ca * tr_m ** 2 + 0.5 * cb * np.einsum("tij,tji->t", m, m))  # (4)
    p = ah * (ca * tr_m * tr_b + cb * np.einsum("tij,tji->t", m, bm))  # (5)
    mi_gi = (m + eye) @ gi
    # (7), with the traces of (6)
    k_w = _per(0.5 * w) * gi - _per(ah) * (_per(ca * tr_m) * mi_gi + _per(cb) * ((m + eye) @ m @ gi))
    k_p = _per(0.5 * p) * gi - _per(ah) * (_per(ca) * (_per(tr_b) * mi_gi + _per(tr_m) * (bm @ gi))
                                     + _per(cb) * ((m + eye) @ bm @ gi + bm @ m @ gi))
    out = []
    for k in (k_w, k_p):
        z = D @ _sym_stack(k)  # (nt, 3, 2): d/dX_b, d/dX_c in the columns
        out.append(np.stack([-z[:, :, 0] - z[:, :, 1], z[:, :, 0], z[:, :, 1]], axis=1))
    return out[0], out[1]
