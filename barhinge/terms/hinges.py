"""Torsional hinge springs (fold creases and facet/triangulation creases).

Energy of hinge h (Ghassaei et al. 2018, eq. for the crease constraint):

    E_h = 1/2 k_h (theta_h - target_h)^2

with ``theta_h`` the FOLD fold angle of `dihedral` (valley positive, tracked
continuously against ``theta_ref``), ``k_h`` in energy per radian^2 (Origami
Simulator: 0.7 x rest length).  Fold hinges and facet hinges share these
kernels; only their stiffness and target differ.

Hinges under a constitutive law (`barhinge.stiffness.laws`: enhanced-linear,
super-linear, ...) are the same term evaluated through the law (`law_terms`,
`law_moment`): the law takes the dihedral ``theta = pi - rho`` (``pi`` flat,
MERLIN's measure) of the fold angle ``rho`` and returns ``(E, M, K)`` with
``M = dE/dtheta``, ``K = d2E/dtheta2``, so that

    dE_h/dx = -M drho/dx,   d2E_h/dx2 = K (drho/dx)(drho/dx)^T - M d2rho/dx2.

The bar-and-hinge `Model` and the MERLIN model (`barhinge.merlin`) both
evaluate their hinges here.

Array layout: ``hinges`` (nh, 4) int, node order ``(u, v, wl, wr)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..stiffness.laws import HINGE_LINEAR, hinge_law, hinge_law_partials
from .assembly import stencil_pattern
from .dihedral import add_gradient, fold_angle_gradient, fold_angle_hessian, fold_angle_raw, frame, unwrap


@njit(cache=True)
def angles(x, hinges, theta_ref, out):
    """Fold angle of every hinge, continuous against ``theta_ref``; writes ``out`` (nh,)."""
    for h in range(hinges.shape[0]):
        raw = fold_angle_raw(x, hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3])
        out[h] = unwrap(raw, theta_ref[h])


@njit(cache=True)
def energy(x, hinges, k, target, theta_ref, out):
    """Per-hinge energy 1/2 k (theta - target)^2; writes ``out`` (nh,), returns the sum."""
    total = 0.0
    for h in range(hinges.shape[0]):
        raw = fold_angle_raw(x, hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3])
        d = unwrap(raw, theta_ref[h]) - target[h]
        out[h] = 0.5 * k[h] * d * d
        total += out[h]
    return total


@njit(cache=True)
def gradient(x, hinges, k, target, theta_ref, theta_out, grad):
    """Add dE/dx of every hinge into ``grad`` (n, 3); write the tracked angles to ``theta_out``.

    `dihedral.frame` and `dihedral.add_gradient`, the hinge mathematics the
    fused explicit step inlines too (`barhinge.solvers.explicit`).
    ``theta_out`` may be ``theta_ref`` itself (the explicit solver's running
    state, as the peer's u_lastTheta).  A hinge whose wing is collinear with
    its axis contributes nothing and keeps its reference angle.
    """
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fr = frame(x, u, v, wl, wr)
        if not fr[0]:
            theta_out[h] = theta_ref[h]
            continue
        theta = unwrap(fr[1], theta_ref[h])
        theta_out[h] = theta
        add_gradient(grad, u, v, wl, wr, k[h] * (theta - target[h]), fr)


@njit(cache=True)
def hessian_values(x, hinges, k, target, theta_ref, vals):
    """Values of the hinge Hessian, 144 per hinge in the layout of `barhinge.terms.assembly.stencil_pattern`.

    d^2 E / dx^2 = k (g g^T + (theta - target) d^2 theta / dx^2)  (exact), hinge
    h's 12 x 12 block (node order u, v, wl, wr) row-major from ``144 h``; its
    upper triangle is computed and mirrored (symmetric to the bit).  A
    degenerate hinge writes zeros.  Scratch for g and d^2 theta is allocated
    once per call, not per hinge.
    """
    g = np.empty((4, 3))
    hh = np.empty((12, 12))
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        o = 144 * h
        if not fold_angle_hessian(x, u, v, wl, wr, g, hh):
            vals[o:o + 144] = 0.0
            continue
        raw = fold_angle_raw(x, u, v, wl, wr)
        kh = k[h]
        moment = kh * (unwrap(raw, theta_ref[h]) - target[h])
        for r in range(12):
            kg = kh * g[r // 3, r % 3]
            for s in range(r, 12):
                val = kg * g[s // 3, s % 3] + moment * hh[r, s]
                vals[o + 12 * r + s] = val
                vals[o + 12 * s + r] = val


@njit(cache=True)
def hessian(x, hinges, k, target, theta_ref, rows, cols, vals):
    """COO triplets of the hinge Hessian, 144 per hinge, written from offset 0.

    `barhinge.terms.assembly.stencil_pattern` plus `hessian_values`.  ``rows``, ``cols``, ``vals`` have
    length 144 nh.
    """
    stencil_pattern(hinges, rows, cols)
    hessian_values(x, hinges, k, target, theta_ref, vals)


@njit(cache=True)
def law_terms(x, hinges, theta_ref, rest_angle, k, length, code, p1, p2, current_length,
              want_grad, want_hess, eout, theta_out, grad, vals):
    """Hinges under per-hinge laws of `barhinge.stiffness.laws.hinge_law`: energy, gradient, Hessian.

    Hinge h's law sees ``theta = pi - rho`` (``rho`` the fold angle of
    `dihedral` on the branch nearest ``theta_ref[h]``), its rest angle
    ``rest_angle[h]`` and its length ``L = length[h]``; then ``E_h = E_law``,
    ``dE_h/dx = -M drho/dx`` and ``d2E_h/dx2 = K g g^T - M d2rho/dx2`` with
    ``g = drho/dx`` (exact; module docstring).

    With ``current_length`` the law takes the current axis length
    ``L(x) = |x_v - x_u|`` (AFEM's ``OriHinge``): the force
    ``-M(theta, L(x)) g`` is then not the gradient of an energy, and its
    tangent gains the non-symmetric ``-dM/dL g (dL/dx)^T`` (every law is
    affine in the length, so ``dM/dL = M(theta, 1) - M(theta, 0)``).

    Parameters
    ----------
    x : ndarray, shape (n, 3)
    hinges : ndarray of int, shape (nh, 4)
        ``(u, v, wl, wr)``.
    theta_ref : ndarray, shape (nh,)
        Branch reference of the fold angle (rad); zeros give ``theta`` in
        ``[0, 2 pi)``, MERLIN's range.
    rest_angle, k, length : ndarray, shape (nh,)
        The law's ``theta0`` (rad, dihedral measure), stiffness per unit
        length (moment / rad / length) and length.
    code : ndarray of int, shape (nh,)
        Law codes (``barhinge.stiffness.laws.HINGE_*``).
    p1, p2 : ndarray, shape (nh,)
        Law parameters (`barhinge.stiffness.laws.hinge_law`).
    current_length, want_grad, want_hess : bool
    eout : ndarray, shape (nh,)
        Per-hinge energy (written).
    theta_out : ndarray, shape (nh,)
        The law's ``theta`` of every hinge (written); NaN where a wing is
        collinear with the axis (that hinge then adds no force or stiffness).
    grad : ndarray, shape (n, 3)
        The gradient is *added* into it (when ``want_grad``).
    vals : ndarray, shape (144 nh,)
        Hessian values in the layout of `barhinge.terms.assembly.stencil_pattern`
        (written when ``want_hess``).

    Returns
    -------
    float
        Total hinge energy (``inf`` where a stiffening law is at or beyond
        its lock).
    """
    g = np.zeros((4, 3))
    hh = np.zeros((12, 12))
    total = 0.0
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fr = frame(x, u, v, wl, wr)
        theta = math.pi - unwrap(fr[1], theta_ref[h])
        axis = 0.0
        if current_length:
            axis = math.sqrt((x[v, 0] - x[u, 0]) ** 2 + (x[v, 1] - x[u, 1]) ** 2 + (x[v, 2] - x[u, 2]) ** 2)
        L = axis if current_length else length[h]
        e, M, K = hinge_law(code[h], theta, rest_angle[h], k[h], L, p1[h], p2[h])
        eout[h] = e
        total += e
        ok = fr[0]
        theta_out[h] = theta if ok else np.nan
        if not (want_grad or want_hess):
            continue
        if want_hess:
            fold_angle_hessian(x, u, v, wl, wr, g, hh)
        else:
            fold_angle_gradient(x, u, v, wl, wr, g)
        if want_grad and ok:
            for a in range(4):
                for c in range(3):
                    grad[hinges[h, a], c] -= M * g[a, c]
        if want_hess:
            o = 144 * h
            for r in range(12):
                gr = g[r // 3, r % 3]
                for s in range(12):
                    vals[o + 12 * r + s] = K * gr * g[s // 3, s % 3] - M * hh[r, s] if ok else 0.0
            if current_length and ok:
                _, M1, _ = hinge_law(code[h], theta, rest_angle[h], k[h], 1.0, p1[h], p2[h])
                _, M0, _ = hinge_law(code[h], theta, rest_angle[h], k[h], 0.0, p1[h], p2[h])
                for c in range(3):
                    a = (M1 - M0) * (x[v, c] - x[u, c]) / axis  # dM/dL dL/dx_v[c]; dL/dx_u = -dL/dx_v
                    for r in range(12):
                        gr = g[r // 3, r % 3]
                        vals[o + 12 * r + 3 + c] -= gr * a
                        vals[o + 12 * r + c] += gr * a
    return total


@njit(cache=True)
def law_partials(x, hinges, theta_ref, rest_angle, k, length, code, p1, p2, lam, de_k, de_rest,
                 dg_k, dg_rest):
    """Partials of the law hinges of `law_terms` in their stiffness and rest angle, and the
    mixed derivatives of their gradient along ``lam`` (what `barhinge.sensitivities` needs).

    With ``E_h = E_law(theta; theta0, k, L)``, ``theta = pi - rho`` and ``dE_h/dx = -M drho/dx``
    (module docstring), for every hinge h (fixed length ``L = length[h]``):

        lam . d(dE_h/dx)/dk      = -dM/dk      (drho/dx . lam)
        lam . d(dE_h/dx)/dtheta0 = -dM/dtheta0 (drho/dx . lam)

    with the law's partials of `barhinge.stiffness.laws.hinge_law_partials`.

    Parameters
    ----------
    x, hinges, theta_ref, rest_angle, k, length, code, p1, p2
        As `law_terms` (its ``current_length`` mode is not covered: the length is fixed).
    lam : ndarray, shape (n, 3)
        Direction of the contraction (the adjoint vector).
    de_k, de_rest : ndarray, shape (nh,)
        ``dE_h/dk``, ``dE_h/dtheta0`` at fixed ``x`` (written).
    dg_k, dg_rest : ndarray, shape (nh,)
        The two mixed derivatives above (written); 0 for a degenerate hinge (a wing
        collinear with its axis), which `law_terms` gives no force.
    """
    loc = np.zeros((4, 3))
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fr = frame(x, u, v, wl, wr)
        theta = math.pi - unwrap(fr[1], theta_ref[h])
        ek, mk, er, mr = hinge_law_partials(code[h], theta, rest_angle[h], k[h], length[h], p1[h], p2[h])
        de_k[h] = ek
        de_rest[h] = er
        dg_k[h] = 0.0
        dg_rest[h] = 0.0
        if not fr[0]:
            continue
        loc[:, :] = 0.0
        add_gradient(loc, 0, 1, 2, 3, 1.0, fr)  # drho/dx on the local nodes (u, v, wl, wr)
        s = 0.0
        for c in range(3):
            s += loc[0, c] * lam[u, c] + loc[1, c] * lam[v, c] + loc[2, c] * lam[wl, c] \
                + loc[3, c] * lam[wr, c]
        dg_k[h] = -mk * s
        dg_rest[h] = -mr * s


@njit(cache=True, inline="always")
def law_moment(code, rho, target, k, p1, p2):
    """``dE/drho`` of a `Model` hinge (total stiffness ``k``, length 1) under law ``code``.

    The linear law returns ``k (rho - target)`` exactly (Origami Simulator's
    crease force, bit for bit); the others ``-M(pi - rho)`` of
    `barhinge.stiffness.laws.hinge_law` with rest angle ``pi - target``.
    """
    if code == HINGE_LINEAR:
        return k * (rho - target)
    _, M, _ = hinge_law(code, math.pi - rho, math.pi - target, k, 1.0, p1, p2)
    return -M


@njit(cache=True)
def directional(x, hinges, lam, out):
    """``dtheta_h/dx . lam`` of every hinge (what a parameter derivative needs,
    `barhinge.sensitivities`); writes ``out`` (nh,); 0 for a degenerate hinge
    (a wing collinear with its axis, which the gradient kernel skips too)."""
    loc = np.zeros((4, 3))
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fr = frame(x, u, v, wl, wr)
        out[h] = 0.0
        if not fr[0]:
            continue
        loc[:, :] = 0.0
        # the hinge's gradient on local nodes 0..3 (u, v, wl, wr) with unit moment
        add_gradient(loc, 0, 1, 2, 3, 1.0, fr)
        s = 0.0
        for c in range(3):
            s += loc[0, c] * lam[u, c] + loc[1, c] * lam[v, c] + loc[2, c] * lam[wl, c] \
                + loc[3, c] * lam[wr, c]
        out[h] = s
