"""A Miura-ori's design map: its Poisson ratio, aspect ratio and folded size as functions of
its sector angle, panel ratio and fold percent, with their adjoint derivatives, and the fit
of the three to targets.

The 2 x 2 Miura-ori (Origami Simulator's preset, unnormalised) is folded by Newton; the
secant in-plane Poisson ratio ``nu = -(ln L2 - ln L1) / (ln S2 - ln S1)`` is taken between
``p`` and ``p + SECANT_DP`` (``S``, ``L``: the spans across the zig-zags and along the
straight creases).  The sector angle and the ratio move the flat sheet's nodes, so their
derivatives are the chain rule ``dq/dz = sum(dq/dvertices * dvertices/dz)`` through the
generator (`barhinge.patterns.miura`; ``dvertices/dz`` by a central difference of its
closed-form coordinates, no equilibrium in it).  The study `studies.inverse_design` and the
worked example of docs/sensitivity.md run these functions.
"""

from __future__ import annotations

import numpy as np

#: Nodes (0, 0), (4, 0), (0, 4) of the 2 x 2 Miura-ori's 5 x 5 grid: the spans' ends.
MIURA_CORNER, MIURA_FAR_X, MIURA_FAR_Y = 0, 20, 4
#: Fold-percent offset of the secant Poisson ratio's second fold.
SECANT_DP = 0.02


def miura_scene(alpha: float, percent: float, ratio: float = 1.0):
    """The 2 x 2 Miura-ori with sector angle ``alpha`` (rad) and panel sides a = ``ratio``,
    b = 1, Origami Simulator's preset unnormalised (its vertex derivative needs that)."""
    import barhinge as bh

    mesh = bh.triangulate(bh.patterns.miura(2, 2, ratio, 1.0, alpha))
    return bh.Scene(mesh, stiffness=bh.OrigamiSimulator(normalise=False), percent=percent)


def log_span(node: int):
    """The quantity ln |p_node - p_corner| (a callable of `barhinge.sensitivity`): value and
    gradient (n, 3) of the (n, 3) positions, pattern length."""

    def q(pos):
        diff = pos[node] - pos[MIURA_CORNER]
        g = np.zeros_like(pos)
        g[node], g[MIURA_CORNER] = diff / (diff @ diff), -diff / (diff @ diff)
        return 0.5 * float(np.log(diff @ diff)), g

    return q


def dvertices(alpha: float, ratio: float, eps: float = 1e-6):
    """d(flat vertices)/d(alpha) and d(flat vertices)/d(ratio), each (n, 3): central
    differences of `barhinge.patterns.miura`'s closed-form coordinates."""
    import barhinge as bh

    def v(d_alpha, d_ratio):
        return bh.patterns.miura(2, 2, ratio + d_ratio, 1.0, alpha + d_alpha).vertices

    return (v(eps, 0) - v(-eps, 0)) / (2 * eps), (v(0, eps) - v(0, -eps)) / (2 * eps)


def log_spans(z, dp: float = 0.0, tol: float = 1e-12):
    """(ln S, ln L) of z = (alpha, ratio, p) folded at p + dp, their gradients in z (2, 3),
    and the fold (`barhinge.Result`)."""
    import barhinge as bh

    alpha, ratio, percent = z
    res = bh.fold(miura_scene(alpha, percent + dp, ratio), solver="newton", tol=tol)
    dv_alpha, dv_ratio = dvertices(alpha, ratio)
    values, grads = [], []
    for node in (MIURA_FAR_X, MIURA_FAR_Y):
        d = bh.sensitivity(res, log_span(node), ["vertices", "percent"])
        values.append(log_span(node)(res.positions)[0])
        grads.append([np.sum(d["vertices"] * dv_alpha), np.sum(d["vertices"] * dv_ratio), d["percent"]])
    return np.array(values), np.array(grads), res


def design_values(s1: float, l1: float, s2: float, l2: float) -> np.ndarray:
    """(nu, ln(L/S), ln S) of the log spans at p (s1, l1) and at p + `SECANT_DP` (s2, l2)."""
    return np.array([-(l2 - l1) / (s2 - s1), l1 - s1, s1])


def miura_design(z, tol: float = 1e-12):
    """The design map z = (alpha, ratio, p) -> (nu, ln(L/S), ln S) and its Jacobian (3, 3).

    Two folds (at p and p + `SECANT_DP`), each with two adjoint sensitivities; the
    Jacobian of the secant Poisson ratio by the quotient rule."""
    (s1, l1), (gs1, gl1), _ = log_spans(z, tol=tol)
    (s2, l2), (gs2, gl2), _ = log_spans(z, SECANT_DP, tol=tol)
    g_nu = -((gl2 - gl1) * (s2 - s1) - (l2 - l1) * (gs2 - gs1)) / (s2 - s1) ** 2
    return design_values(s1, l1, s2, l2), np.array([g_nu, gl1 - gs1, gs1])


def fit_miura_design(goal, z0, rows, bounds, *, tol: float = 1e-12, fit_tol: float = 1e-12) -> dict:
    """z fitted by ``least_squares`` (trust region, bounds) to ``goal[rows]`` from ``z0``.

    Parameters
    ----------
    goal : array_like, shape (3,)
        Targets (nu, ln(L/S), ln S).
    z0 : array_like, shape (3,)
        Start (alpha rad, ratio, percent).
    rows : sequence of int
        Which targets are fitted.
    bounds : (array_like, array_like)
        Lower and upper bounds of z, shape (3,) each.
    tol : float
        Relative residual of every fold (Newton).
    fit_tol : float
        ``least_squares``' xtol, ftol and gtol.

    Returns
    -------
    dict
        ``z`` (3,), ``miss`` (3,) = design(z) - goal (every target, fitted or not),
        ``solves`` (folds), ``status`` and ``message`` of ``least_squares``, ``success``.
    """
    import scipy.optimize

    goal, rows, seen = np.asarray(goal, float), list(rows), {}

    def evaluate(z):  # least_squares asks for values and Jacobian apart
        if tuple(z) not in seen:
            seen[tuple(z)] = miura_design(z, tol)
        return seen[tuple(z)]

    f = scipy.optimize.least_squares(lambda z: evaluate(z)[0][rows] - goal[rows], np.asarray(z0, float),
                                     jac=lambda z: evaluate(z)[1][rows], bounds=bounds,
                                     xtol=fit_tol, ftol=fit_tol, gtol=fit_tol)
    return {"z": f.x.tolist(), "miss": (evaluate(f.x)[0] - goal).tolist(), "solves": 2 * len(seen),
            "status": int(f.status), "message": str(f.message), "success": bool(f.success)}


def miura_jacobian_check(z, steps, tol: float = 1e-12) -> dict:
    """The adjoint Jacobian of :func:`miura_design` at ``z`` against refolded differences.

    Column k: the two folds at z (p and p + `SECANT_DP`) are refolded by Newton from their
    own states (`barhinge.sensitivities.refold.refold`) with z_k moved by +-h and +-h/2 (the
    flat vertices moved by the generator's exact change for alpha and the ratio, the
    percent for p), the design values recomputed from the refolded spans, and the central
    differences combined by Richardson, ``(4 D(h/2) - D(h)) / 3``.

    Returns
    -------
    dict
        ``adjoint`` and ``richardson`` (3, 3), ``step`` (3, 3) = |D(h) - D(h/2)|, and
        ``error``: the relative Frobenius norm of adjoint - richardson.
    """
    import barhinge as bh
    from barhinge.sensitivities import refold
    from barhinge.sensitivities.quantities import resolve

    z = np.asarray(z, float)
    adjoint = miura_design(z, tol)[1]
    alpha, ratio, percent = z
    bases = [log_spans(z, dp, tol)[2] for dp in (0.0, SECANT_DP)]
    flat = bh.patterns.miura(2, 2, ratio, 1.0, alpha).vertices

    def values(k, s):
        spans = []
        for res in bases:
            if k == 2:
                model, x = refold.refold(res.scene, res, "percent", s, tol)
            else:
                dz = np.zeros(2)
                dz[k] = s
                moved = bh.patterns.miura(2, 2, ratio + dz[1], 1.0, alpha + dz[0]).vertices
                model, x = refold.refold(res.scene, res, "vertices", moved - flat, tol)
            spans += [resolve(model, x, log_span(n)).value for n in (MIURA_FAR_X, MIURA_FAR_Y)]
        return design_values(*spans)

    rich, step = np.zeros((3, 3)), np.zeros((3, 3))
    for k, h in enumerate(steps):
        d1, d2 = ((values(k, s) - values(k, -s)) / (2 * s) for s in (h, h / 2))
        rich[:, k], step[:, k] = (4 * d2 - d1) / 3, np.abs(d1 - d2)
    return {"adjoint": adjoint.tolist(), "richardson": rich.tolist(), "step": step.tolist(),
            "error": float(np.linalg.norm(adjoint - rich) / np.linalg.norm(rich))}
