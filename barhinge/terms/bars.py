"""Axial bars: Hooke springs on every mesh edge.

Energy of bar b between nodes (a, c) with rest length L_b and stiffness k_b
(Origami Simulator: k = EA / L, EA = 20):

    E_b = 1/2 k_b (l_b - L_b)^2,   l_b = |x_c - x_a|

Gradient on node c: k (l - L) u with u = (x_c - x_a) / l (minus that on a).
Hessian block (material plus geometric stiffness):

    K = k [u u^T + (1 - L / l) (I - u u^T)]

placed +K on (a, a), (c, c) and -K on (a, c), (c, a).

Bars under a constitutive law (`barhinge.stiffness.laws.bar_law`: St-Venant,
Ogden) are the same term evaluated through the law (`law_terms`,
`law_force_over_length`): with ``U(l)`` the law's energy, the gradient on node
c is ``U'(l) u`` and the Hessian block

    K = U''(l) u u^T + U'(l) / l (I - u u^T).

The bar-and-hinge `Model` and the MERLIN model (`barhinge.merlin`) both
evaluate their bars here.

Array layout: ``bars`` (nb, 2) int.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..stiffness.laws import BAR_LINEAR, bar_law, bar_law_partials
from .assembly import stencil_pattern


@njit(cache=True, inline="always")
def vector(x, i, j):
    """``(d0, d1, d2, l)``: the bar vector ``x_j - x_i`` and its length."""
    d0 = x[j, 0] - x[i, 0]
    d1 = x[j, 1] - x[i, 1]
    d2 = x[j, 2] - x[i, 2]
    return d0, d1, d2, np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, inline="always")
def hooke_over_length(ln, k, rest):
    """``U'(l) / l = k (l - L) / l`` of the linear bar (the gradient on node j is this times d)."""
    return k * (ln - rest) / ln


@njit(cache=True, inline="always")
def add_pair(g, i, j, g0, g1, g2):
    """Add ``(g0, g1, g2)`` to node j's row of ``g`` (n, 3) and subtract it from node i's."""
    g[j, 0] += g0
    g[j, 1] += g1
    g[j, 2] += g2
    g[i, 0] -= g0
    g[i, 1] -= g1
    g[i, 2] -= g2


@njit(cache=True, inline="always")
def add_damped(vel, i, j, f, d0, d1, d2, c, g):
    """Add bar (i, j)'s ``f d + c (v_j - v_i)`` into ``g``: spring and damper.

    ``f = U'(l) / l`` and ``d = x_j - x_i`` (`vector`); ``c`` the damping coefficient.

    The viscous force on node i of bar (i, j) is ``c (v_j - v_i)``: Origami
    Simulator's damping on the full relative velocity of the bar's two nodes,
    so ``g`` holds minus the total force.  The fused explicit step inlines this.
    """
    add_pair(g, i, j, f * d0 + c * (vel[j, 0] - vel[i, 0]), f * d1 + c * (vel[j, 1] - vel[i, 1]),
             f * d2 + c * (vel[j, 2] - vel[i, 2]))


@njit(cache=True)
def lengths(x, bars, out):
    """Current length of every bar; writes ``out`` (nb,)."""
    for b in range(bars.shape[0]):
        out[b] = vector(x, bars[b, 0], bars[b, 1])[3]


@njit(cache=True)
def energy(x, bars, k, rest, out):
    """Per-bar energy; writes ``out`` (nb,), returns the sum."""
    total = 0.0
    for b in range(bars.shape[0]):
        s = vector(x, bars[b, 0], bars[b, 1])[3] - rest[b]
        out[b] = 0.5 * k[b] * s * s
        total += out[b]
    return total


@njit(cache=True)
def gradient(x, bars, k, rest, grad):
    """Add dE/dx of every bar into ``grad`` (n, 3)."""
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0, d1, d2, ln = vector(x, i, j)
        f = hooke_over_length(ln, k[b], rest[b])
        add_pair(grad, i, j, f * d0, f * d1, f * d2)


@njit(cache=True)
def gradient_damped(x, vel, bars, k, rest, damping, grad):
    """Add dE/dx of every bar minus its viscous force (`add_damped`) into ``grad`` (n, 3)."""
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0, d1, d2, ln = vector(x, i, j)
        add_damped(vel, i, j, hooke_over_length(ln, k[b], rest[b]), d0, d1, d2, damping[b], grad)


@njit(cache=True)
def hessian_values(x, bars, k, rest, vals):
    """Values of the bar Hessian, 36 per bar in the layout of `barhinge.terms.assembly.stencil_pattern`.

    Bar b's 6 x 6 block ``[[K, -K], [-K, K]]`` (dofs of node ``bars[b, 0]``
    then ``bars[b, 1]``) row-major from ``36 b``
    (`barhinge.terms.assembly.stencil_pattern`).  K is computed on its upper
    triangle and mirrored (symmetric to the bit); no allocation.
    """
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0 = x[j, 0] - x[i, 0]
        d1 = x[j, 1] - x[i, 1]
        d2 = x[j, 2] - x[i, 2]
        ln = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        u = (d0 / ln, d1 / ln, d2 / ln)
        geo = 1.0 - rest[b] / ln
        mat = k[b] * (1.0 - geo)
        o = 36 * b
        for r in range(3):
            for s in range(r, 3):
                v = mat * u[r] * u[s] + (k[b] * geo if r == s else 0.0)
                for a in range(2):
                    for c in range(2):
                        sign = 1.0 if a == c else -1.0
                        vals[o + 6 * (3 * a + r) + 3 * c + s] = sign * v
                        vals[o + 6 * (3 * a + s) + 3 * c + r] = sign * v


@njit(cache=True)
def hessian(x, bars, k, rest, rows, cols, vals):
    """COO triplets of the bar Hessian, 36 per bar, written from offset 0.

    `barhinge.terms.assembly.stencil_pattern` plus `hessian_values` (K of the module docstring).
    """
    stencil_pattern(bars, rows, cols)
    hessian_values(x, bars, k, rest, vals)


@njit(cache=True)
def law_terms(x, bars, rest, area, modulus, code, p1, p2, want_grad, want_hess, eout, grad, vals):
    """Bars under per-bar laws of `barhinge.stiffness.laws.bar_law`: energy, gradient, Hessian.

    Bar b's energy ``U(l; L, A, E)`` of law ``code[b]`` (module docstring for
    the gradient and the Hessian block K).

    Parameters
    ----------
    x : ndarray, shape (n, 3)
    bars : ndarray of int, shape (nb, 2)
    rest, area, modulus : ndarray, shape (nb,)
        Rest length L, cross-section A and modulus E of every bar (a `Model`
        passes ``A = 1`` and ``E = k L``: the axial stiffness at rest is k).
    code : ndarray of int, shape (nb,)
        Law codes (``barhinge.stiffness.laws.BAR_*``).
    p1, p2 : ndarray, shape (nb,)
        Law parameters (Ogden's ``alpha1, alpha2``).
    want_grad, want_hess : bool
        Whether to add the gradient into ``grad`` (n, 3) and to write the 36
        Hessian values per bar into ``vals`` (36 nb,), in the layout of
        `barhinge.terms.assembly.stencil_pattern`.
    eout, grad, vals : ndarray
        Per-bar energy (nb,) (always written), gradient and Hessian values.

    Returns
    -------
    float
        Total bar energy.
    """
    total = 0.0
    kk = np.zeros((3, 3))
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0, d1, d2, ln = vector(x, i, j)
        U, dU, d2U = bar_law(code[b], ln, rest[b], area[b], modulus[b], p1[b], p2[b])
        eout[b] = U
        total += U
        u = (d0 / ln, d1 / ln, d2 / ln)
        if want_grad:
            add_pair(grad, i, j, dU * u[0], dU * u[1], dU * u[2])
        if want_hess:
            for r in range(3):
                for c in range(3):
                    kk[r, c] = (d2U - dU / ln) * u[r] * u[c] + (dU / ln if r == c else 0.0)
            o = 36 * b
            for a in range(2):
                for r in range(3):
                    for c in range(2):
                        sign = 1.0 if a == c else -1.0
                        for q in range(3):
                            vals[o + 6 * (3 * a + r) + 3 * c + q] = sign * kk[r, q]
    return total


@njit(cache=True)
def law_partials(x, bars, rest, area, modulus, code, p1, p2, lam, de_rest, de_mod, dg_rest, dg_mod):
    """Partials of the law bars of `law_terms` in their rest length and modulus, and the
    mixed derivatives of their gradient along ``lam`` (what `barhinge.sensitivities` needs).

    With ``U_b = U(l; L, A, E)`` and ``dU_b/dx = U'(l) dl/dx`` (module docstring), for every
    bar b (``A`` fixed):

        lam . d(dU_b/dx)/dL = dU'/dL (dl/dx . lam),   lam . d(dU_b/dx)/dE = dU'/dE (dl/dx . lam)

    with the law's partials of `barhinge.stiffness.laws.bar_law_partials`.

    Parameters
    ----------
    x, bars, rest, area, modulus, code, p1, p2
        As `law_terms`.
    lam : ndarray, shape (n, 3)
        Direction of the contraction (the adjoint vector).
    de_rest, de_mod, dg_rest, dg_mod : ndarray, shape (nb,)
        ``dU_b/dL``, ``dU_b/dE`` at fixed ``x`` and the two mixed derivatives above (written).
    """
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0, d1, d2, ln = vector(x, i, j)
        eL, gL, eE, gE = bar_law_partials(code[b], ln, rest[b], area[b], modulus[b], p1[b], p2[b])
        s = (d0 * (lam[j, 0] - lam[i, 0]) + d1 * (lam[j, 1] - lam[i, 1])
             + d2 * (lam[j, 2] - lam[i, 2])) / ln  # dl/dx . lam
        de_rest[b] = eL
        de_mod[b] = eE
        dg_rest[b] = gL * s
        dg_mod[b] = gE * s


@njit(cache=True, inline="always")
def law_force_over_length(code, ln, rest, k, p1, p2):
    """``U'(l) / l`` of a `Model` bar (stiffness ``k``) under law ``code``.

    ``k (l - L) / l`` exactly when linear (`hooke_over_length`); otherwise the
    law of `barhinge.stiffness.laws.bar_law` with ``A = 1``, ``E = k L``.
    """
    if code == BAR_LINEAR:
        return hooke_over_length(ln, k, rest)
    _, dU, _ = bar_law(code, ln, rest, 1.0, k * rest, p1, p2)
    return dU / ln


@njit(cache=True)
def directional(x, bars, lam, out):
    """``dl_b/dx . lam`` of every bar (what a parameter derivative needs, `barhinge.sensitivities`): ``u_b . (lam_j - lam_i)``; writes ``out`` (nb,)."""
    for b in range(bars.shape[0]):
        i, j = bars[b, 0], bars[b, 1]
        d0, d1, d2, ln = vector(x, i, j)
        out[b] = (d0 * (lam[j, 0] - lam[i, 0]) + d1 * (lam[j, 1] - lam[i, 1])
                  + d2 * (lam[j, 2] - lam[i, 2])) / ln
