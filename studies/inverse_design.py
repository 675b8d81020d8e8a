r"""Inverse design: three fits by adjoint gradients, their optima and their cost.

Three fits, each driven by `barhinge.sensitivity` (the adjoint: one linear solve per fold
for every parameter at once):

* **Miura design** (`studies.miura_design`): the sector angle
  ``alpha``, the panel ratio ``a/b`` and the fold percent ``p`` of a 2 x 2 Miura-ori
  (Origami Simulator's preset, unnormalised) fitted by SciPy's ``least_squares`` to three
  targets: the secant in-plane Poisson ratio ``nu = -(ln L2 - ln L1) / (ln S2 - ln S1)``
  between ``p`` and ``p + 0.02``, the aspect ratio ``ln(L/S)`` and the folded size
  ``ln S`` (``S``, ``L``: the spans across the zig-zags and along the straight creases).
  The targets are those of the design ``(65 deg, 1.5, 50 %)``; the fit starts at
  ``(60 deg, 1, 40 %)``.  The sector angle and the ratio move the flat sheet's nodes, so
  their derivatives are the chain rule ``dq/dz = sum(dq/dvertices * dvertices/dz)``
  through the generator (`barhinge.patterns.miura`; ``dvertices/dz`` by a central
  difference of its closed-form coordinates, no equilibrium in it).  With the first two
  targets alone the fit is underdetermined (a curve of exact solutions,
  docs/sensitivity.md): measured as a limitation.  docs/sensitivity.md runs these
  functions as its worked example.
* **Saddle** (:class:`FoldTargetFit`, :func:`fit_fold_targets`): the 60 fold targets of a
  3 x 3 Miura-ori at 50 % fitted by L-BFGS-B so that the folded sheet lies on the saddle
  z = c (x^2 - y^2), c = `SADDLE_C`, with the mismatch minimised over the sheet's rigid
  motions (:meth:`FoldTargetFit.rigid_mismatch`), once with the adjoint gradient and once
  with L-BFGS-B's own forward differences, same options: the issue's goal (>= 20x fewer
  equilibrium solves, >= 50 targets, the same optimum).  `benchmarks/inverse_design.py`
  prints the same two runs.
* **Calibration** (`studies.calibration.fit_crease_length_scale`): the crease length
  scale L* fitted so that the bar-and-hinge compliance of the cross-check's hinged strip
  (`studies.crosscheck.hinged_strip`, three-point bending across its crease) equals the
  facet shell's (`fem_reference`, Richardson extrapolated).

Classification of the claims.  A fit reaching its target and its optimiser's own status
are checks of the method on the model (verification).  The gradient each fit used is
checked at its optimum against central differences of *refolded* equilibria
(`barhinge.sensitivities.refold`: Newton from the base state to a relative residual of
1e-12 for the Miura design, 1e-11 at the saddle and 1e-8 for the strip, where 1e-12
stagnates; Richardson extrapolation of ``h`` and ``h/2``, their difference as the step study),
which share the model's energy but not its derivative code: verification.  The saddle's
solve counts against finite differences are performance (counts, not wall times, so the
points may run in parallel; the CPU seconds are reported, not claimed).  The calibrated
compliance against the facet shell is validation: the shell is `fem_reference`, which
shares no code with the bar-and-hinge model.  The compliance error before the fit is the
gap the calibration closes: a limitation.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from studies.miura_design import fit_miura_design, miura_design, miura_jacobian_check
from studies.report import Claim, disclosure, fmt, new_figure, save_figure, write_report_md

NAME = "inverse_design"
TITLE = "Inverse design: a Miura design, a saddle and L* fitted by adjoint gradients"

#: The study imports the calibration, the cross-check's strip and the Miura design map: they
#: version its cache.
CACHE_DEPENDS = ("barhinge", "fem_reference", "studies.calibration", "studies.crosscheck",
                 "studies.miura_design")

SADDLE_C = 0.05  # saddle z = c (x^2 - y^2); the 3 x 3 sheet at 50 % fits c = 0.031


CONFIG = {
    "miura": {"goal": [65.0, 1.5, 0.5], "start": [60.0, 1.0, 0.4],
              "bounds": [[45.0, 0.5, 0.2], [80.0, 2.0, 0.75]], "tol": 1e-12, "fit_tol": 1e-12,
              "jacobian_steps": [2e-3, 1e-2, 2e-3], "miss_tol": 1e-9, "design_rtol": 1e-8},
    "saddle": {"cells": 3, "maxiter": 1000, "ftol": 1e-10, "gtol": 1e-6},
    "saddle_check": {"directions": 3, "seed": 7, "h": 1e-2, "tol": 1e-11},
    "calibration": {"cells": [8, 2], "levels": [1, 2, 4]},
    "ratio_goal": 20.0,
    "min_targets": 50,
    "mismatch_rtol": 1e-2,
    "gradient_rtol": 1e-5,
}
#: Quick: the saddle on a 1 x 1 sheet (4 fold targets, fewer than the goal's 50) to convergence,
#: one random direction in its gradient check (the Miura design and the calibration as in full).
QUICK_CONFIG = {**CONFIG, "saddle": {**CONFIG["saddle"], "cells": 1},
                "saddle_check": {**CONFIG["saddle_check"], "directions": 1}}

QUICK_UNDECIDABLE = {
    "saddle_solve_ratio": "the quick sheet has 1 x 1 cells and 4 fold targets, fewer than the "
                          "goal's 50 (the ratio of the two counts grows with the number of targets)",
}

#: Settings chosen after a run had shown its outcome (`studies.report.disclosure`).
DISCLOSURES = (
    disclosure(
        "the saddle's target surface", f"z = c (x^2 - y^2), c = {SADDLE_C}",
        "benchmarks/inverse_design.py at 5ff3c39 also offered a dome (a spherical cap); both of its "
        "L-BFGS-B runs ended ABNORMAL (line search failed), and 2558185 dropped it; the saddle was "
        "the one surface kept",
        "saddle_fits_converge, saddle_solve_ratio and saddle_same_mismatch are measured on the "
        "surface that converged"),
    disclosure(
        "L-BFGS-B options of the saddle (maxiter, ftol, gtol)", "1000, 1e-10, 1e-6",
        "f5616f1 chose them so that both runs stop on convergence, not on the iteration limit "
        "(the original benchmark's 100 iterations, ftol 1e-15, gtol 1e-10 stopped both runs at "
        "the limit)",
        "saddle_fits_converge depends on them; the solve ratio is counted to convergence"),
    disclosure(
        "mismatch_rtol (same optimum of the two saddle fits)", "1e-2",
        "fixed for this study after benchmarks/inverse_design.py had measured 3.836e-2 for both "
        "runs (equal to 4 digits; the fitted targets differ by up to 1.3 rad, a flat valley)",
        "saddle_same_mismatch; the report gives the measured relative difference"),
    disclosure(
        "saddle_check tol (the refolds' Newton tolerance at the saddle optimum)", "1e-11",
        "1e-12, the refolds' usual tolerance, stagnated at a relative residual of 2.2e-12 on the "
        "1 x 1 sheet in the study's first trial run (Newton raised); 1e-11 is the fits' own fold tolerance",
        "saddle_gradient_vs_refold: the refolds' round-off is larger, the claim's 1e-5 was not changed"),
)


# ------------------------------------------------------------------ fold targets to a shape
class FoldTargetFit:
    """Fold targets of a Miura-ori fitted to a folded shape; counts the equilibrium solves.

    The sheet: a triangulated Miura-ori of ``cells`` x ``cells`` unit cells (3: 49 nodes,
    60 creases) with Origami Simulator's preset at 50 %, every evaluation folded from flat
    by Newton to 1e-11.  ``target``:

    * ``"perturbed"``: the same sheet folded with every crease's full target moved by a
      seeded uniform +-0.3 rad; the mismatch (:meth:`mismatch`) is the sum of squared
      errors of every node-to-node distance;
    * ``"saddle"``: the surface z = `SADDLE_C` (x^2 - y^2), the mismatch
      :meth:`rigid_mismatch` (the vertical distances to the surface, minimised over the
      sheet's height and rotation).

    Parameters
    ----------
    cells : int
        Unit cells per side.
    seed : int
        Seed of the perturbed targets.
    target : {"perturbed", "saddle"}

    Raises
    ------
    barhinge.errors.OptionError
        Another target.
    """

    def __init__(self, cells: int, seed: int = 0, target: str = "perturbed"):
        import barhinge as bh
        from barhinge.errors import OptionError

        if target not in ("perturbed", "saddle"):
            raise OptionError(f"FoldTargetFit: target {target!r} is not supported; use 'perturbed' "
                              "or 'saddle' (a dome was tried: both fits ended ABNORMAL)")
        self.target = target
        self.mesh = bh.triangulate(bh.patterns.miura(cells, cells, 1.0, 1.0, 1.1))
        self.creases = np.flatnonzero(np.isin(np.asarray(self.mesh.assignments), ["M", "V"]))
        self.phi0 = np.asarray(self.mesh.fold_angles, dtype=float)
        self.i, self.j = np.triu_indices(self.mesh.n_vertices, 1)
        rng = np.random.default_rng(seed)
        self.phi_goal = self.phi0[self.creases] + 0.3 * rng.uniform(-1, 1, self.creases.size)
        goal = self.fold(self.phi_goal).positions
        self.d_goal = np.linalg.norm(goal[self.i] - goal[self.j], axis=1)
        self.solves = 0
        if target != "perturbed":
            self.mismatch = self.rigid_mismatch

    def fold(self, phi):
        """The sheet folded with crease targets ``phi`` (creases,), rad: a `barhinge.Result`.

        Raises
        ------
        barhinge.SolverDidNotConvergeError
            The fold is not converged.
        """
        import barhinge as bh
        from barhinge.errors import SolverDidNotConvergeError

        angles = self.phi0.copy()
        angles[self.creases] = phi
        res = bh.fold(bh.Scene(self.mesh.copy(fold_angles=angles), percent=0.5), solver="newton",
                      tol=1e-11)
        if not res.converged:
            raise SolverDidNotConvergeError(f"FoldTargetFit: the fold with these targets did not "
                                            f"converge ({res.certificate.reason}); bound the targets "
                                            "within their assignment's range")
        return res

    def mismatch(self, pos):
        """Sum of squared distance errors (pattern units^2) and its gradient (n, 3)."""
        diff = pos[self.i] - pos[self.j]
        dist = np.linalg.norm(diff, axis=1)
        w = (2 * (dist - self.d_goal) / dist)[:, None] * diff
        grad = np.zeros_like(pos)
        np.add.at(grad, self.i, w)
        np.add.at(grad, self.j, -w)
        return float(((dist - self.d_goal) ** 2).sum()), grad

    def surface(self, x, y):
        """Target height q(x, y) and its partial derivatives, pattern units, centred sheet."""
        return SADDLE_C * (x**2 - y**2), 2 * SADDLE_C * x, -2 * SADDLE_C * y

    def surface_mismatch(self, pos):
        """min over h of sum_k (z_k - q(x_k - xbar, y_k - ybar) - h)^2 and its gradient (n, 3).

        Vertical distance to the surface z = q + h; the free height h is eliminated in
        closed form (h = mean residual), so the value does not change when the sheet is
        translated in any direction.  Gradient by the envelope theorem (d/dh = 0)."""
        c = pos - pos.mean(axis=0)
        q, qx, qy = self.surface(c[:, 0], c[:, 1])
        e = c[:, 2] - q
        e -= e.mean()
        grad = np.empty_like(pos)
        grad[:, 2] = 2 * e
        grad[:, 0] = -2 * (e * qx - (e * qx).mean())
        grad[:, 1] = -2 * (e * qy - (e * qy).mean())
        return float(e @ e), grad

    def rigid_mismatch(self, pos):
        """`surface_mismatch` minimised also over the sheet's rotation about its node mean.

        Invariant to every rigid motion of the sheet, which `barhinge.sensitivity` needs:
        it holds the rigid modes by supports chosen at the folded state, the fold from
        flat by others, so a quantity that sees rotations gets the gradient of another
        function (with the sheet only centred, opposite sign to central differences on 4
        of 4 creases checked).  Inner fit: rotation vector w by
        `scipy.optimize.least_squares` from w = 0 to xtol 1e-14; gradient by the envelope
        theorem: grad(R c) R."""
        import scipy.optimize
        from scipy.spatial.transform import Rotation

        c = pos - pos.mean(axis=0)

        def residual(w):
            p = c @ Rotation.from_rotvec(w).as_matrix().T
            q = self.surface(p[:, 0], p[:, 1])[0]
            e = p[:, 2] - q
            return e - e.mean()

        w = scipy.optimize.least_squares(residual, np.zeros(3), method="lm", xtol=1e-14,
                                         ftol=1e-15, gtol=1e-15).x
        R = Rotation.from_rotvec(w).as_matrix()
        value, grad = self.surface_mismatch(c @ R.T)
        return value, grad @ R

    def with_adjoint(self, phi):
        """Mismatch and its gradient (creases,) by one fold and one adjoint solve."""
        import barhinge as bh

        self.solves += 1
        res = self.fold(phi)
        d = bh.sensitivity(res, self.mismatch, "fold_targets")["fold_targets"]
        return self.mismatch(res.positions)[0], d[self.creases]

    def without(self, phi):
        """Mismatch alone, one fold (for L-BFGS-B's own finite differences)."""
        self.solves += 1
        return self.mismatch(self.fold(phi).positions)[0]


def fit_fold_targets(cells: int, target: str, gradient: str, *, maxiter: int, ftol: float,
                     gtol: float) -> dict:
    """One L-BFGS-B fit of :class:`FoldTargetFit` from the pattern's own targets.

    Parameters
    ----------
    cells : int
        Unit cells per side of the Miura-ori.
    target : {"perturbed", "saddle"}
    gradient : {"adjoint", "differences"}
        `barhinge.sensitivity`'s gradient, or L-BFGS-B's forward differences (one fold per
        crease per evaluation).
    maxiter, ftol, gtol
        L-BFGS-B's options.

    Returns
    -------
    dict
        ``cpu`` (s), ``solves``, ``nit``, ``fun`` (the mismatch reached), ``start`` (at the
        pattern's targets), ``message``, ``success``, ``x`` (creases,) rad, ``n`` (fold
        targets), ``at_bounds`` (targets at a bound), ``goal_error`` (max |x - phi_goal|,
        meaningful for ``"perturbed"`` only).

    Raises
    ------
    barhinge.errors.OptionError
        Another gradient or target.
    """
    import scipy.optimize

    from barhinge.errors import OptionError

    if gradient not in ("adjoint", "differences"):
        raise OptionError(f"fit_fold_targets: gradient {gradient!r} is not supported; use 'adjoint' "
                          "(barhinge.sensitivity) or 'differences' (L-BFGS-B's own)")
    fit = FoldTargetFit(cells, target=target)
    x0 = fit.phi0[fit.creases]
    start = fit.mismatch(fit.fold(x0).positions)[0]
    # surfaces: each target kept within its assignment's range (0..pi valley, -pi..0
    # mountain); unbounded, the first line search folds creases past 180 deg.
    bounds = None if target == "perturbed" else [(0, np.pi) if v > 0 else (-np.pi, 0) for v in x0]
    t = time.process_time()
    r = scipy.optimize.minimize(fit.with_adjoint if gradient == "adjoint" else fit.without, x0,
                                jac=True if gradient == "adjoint" else None, method="L-BFGS-B",
                                bounds=bounds, options=dict(maxiter=maxiter, ftol=ftol, gtol=gtol))
    at_bounds = 0 if bounds is None else int(np.sum(np.isclose(np.abs(r.x), np.pi) | (np.abs(r.x) < 1e-9)))
    return dict(cpu=time.process_time() - t, solves=fit.solves, nit=int(r.nit), fun=float(r.fun),
                start=start, message=str(r.message), success=bool(r.success), x=r.x.tolist(),
                n=int(fit.creases.size), at_bounds=at_bounds,
                goal_error=float(np.abs(r.x - fit.phi_goal).max()))


# ------------------------------------------------------------------ point functions
def miura_point(point: dict) -> dict:
    """The Miura design fitted with two and with three targets; the Jacobian at the fit."""
    t0 = time.process_time()
    goal_z = np.array([math.radians(point["goal"][0]), *point["goal"][1:]])
    z0 = np.array([math.radians(point["start"][0]), *point["start"][1:]])
    lo, hi = point["bounds"]
    bounds = ([math.radians(lo[0]), *lo[1:]], [math.radians(hi[0]), *hi[1:]])
    goal = miura_design(goal_z, point["tol"])[0]
    fits = {str(len(rows)): fit_miura_design(goal, z0, rows, bounds, tol=point["tol"],
                                             fit_tol=point["fit_tol"])
            for rows in ([0, 1], [0, 1, 2])}
    check = miura_jacobian_check(fits["3"]["z"], point["jacobian_steps"], point["tol"])
    return {"goal": goal.tolist(), "goal_z": goal_z.tolist(), "fits": fits, "jacobian": check,
            "cpu_s": time.process_time() - t0}


def saddle_point(point: dict) -> dict:
    """One L-BFGS-B fit of the fold targets to the saddle (adjoint or differences)."""
    return {**point, **fit_fold_targets(point["cells"], "saddle", point["gradient"],
                                        maxiter=point["maxiter"], ftol=point["ftol"], gtol=point["gtol"])}


def saddle_gradient_point(point: dict) -> dict:
    """The adjoint gradient of the saddle mismatch at the fitted targets against refolds.

    Directions (unit vectors over the creases): the gradient's own and ``directions``
    seeded random ones; the error of each is ``|a . v - R| / ||a||`` (``R``:
    `barhinge.sensitivities.refold.difference`, Richardson of h and h/2)."""
    import barhinge as bh
    from barhinge.sensitivities import refold

    fit = FoldTargetFit(point["cells"], target="saddle")
    res = fit.fold(np.asarray(point["x"]))
    grad = np.asarray(bh.sensitivity(res, fit.mismatch, "fold_targets")["fold_targets"])
    rng = np.random.default_rng(point["seed"])
    dirs = [grad[fit.creases]] + [rng.standard_normal(fit.creases.size) for _ in range(point["directions"])]
    rows = []
    for d in dirs:
        v = np.zeros(fit.mesh.n_edges)
        v[fit.creases] = d / np.linalg.norm(d)
        fd, step = refold.difference(res, fit.mismatch, "fold_targets", point["h"], v, tol=point["tol"])
        a = float(grad @ v)
        rows.append({"adjoint": a, "richardson": float(fd), "step": float(step)})
    norm = float(np.linalg.norm(grad))
    return {"norm": norm, "rows": rows,
            "error": max(abs(r["adjoint"] - r["richardson"]) for r in rows) / norm}


def calibration_point(point: dict) -> dict:
    """L* of the hinged strip fitted to the shell; dc/dL* at the fit against refolds."""
    import barhinge as bh
    from barhinge.sensitivities import refold
    from studies.calibration import MATCH_TOL, fit_crease_length_scale
    from studies.crosscheck import hinged_strip

    scene, f, paper = hinged_strip(1.0, 0.25, tuple(point["cells"]), E=1e3, t=0.01,
                                   crease_length_scale=0.25, force=1e-6)
    # the closed form of the shell's strip: a beam of rigidity D W with a crease spring
    # (D / L*) W at midspan, P L^3 / (48 D W) + P L^2 / (16 k W) (studies.crosscheck.hinged_strip)
    exact = 1e-6 * (1e-6 / (48 * paper.D * 0.25) + 1e-6 / (16 * (paper.D / 0.25) * 0.25))
    cal = fit_crease_length_scale(scene, f, levels=tuple(point["levels"]))
    adjoint = bh.sensitivity(cal.result, "compliance", "crease_length_scale")["crease_length_scale"]
    fd, step = refold.difference(cal.result, "compliance", "crease_length_scale",
                                 0.1 * cal.crease_length_scale, tol=1e-8)
    return {"crease_length_scale": cal.crease_length_scale, "start": cal.start,
            "compliance_shell": cal.compliance_shell, "shell_error": cal.shell_error,
            "closed_form": exact, "error_start": cal.error_start, "error_fitted": cal.error_fitted,
            "solves": cal.solves, "match_tol": MATCH_TOL, "adjoint": float(adjoint),
            "richardson": float(fd), "step": float(step), "wall_s": cal.wall_time}


def points(config: dict) -> list[dict]:
    """The main sweep: the two saddle fits (the expensive points, independent)."""
    return [{"gradient": g, **config["saddle"]} for g in ("adjoint", "differences")]


# ------------------------------------------------------------------ analysis
def run(config: dict, map_points) -> dict:
    """The three fits, the gradient checks at their optima, and the claims."""
    miura = map_points(miura_point, [config["miura"]])[0]
    calib = map_points(calibration_point, [config["calibration"]])[0]
    adj, dif = map_points(saddle_point, points(config))
    grad = map_points(saddle_gradient_point, [{"cells": adj["cells"], "x": adj["x"],
                                               **config["saddle_check"]}])[0]
    return {
        "miura": miura, "saddle": {"adjoint": adj, "differences": dif}, "saddle_gradient": grad,
        "calibration": calib, "solve_ratio": dif["solves"] / adj["solves"],
        "mismatch_relative_difference": abs(dif["fun"] - adj["fun"]) / adj["fun"],
        "disclosures": list(DISCLOSURES),
        "claims": (_miura_claims(miura, config) + _saddle_claims(adj, dif, grad, config)
                   + _calibration_claims(calib, config)),
    }


def _miura_claims(miura: dict, config: dict) -> list:
    """The Poisson-ratio Miura fit's claims (module doc)."""
    m3, m2 = miura["fits"]["3"], miura["fits"]["2"]
    z_off = np.abs(np.array(m3["z"]) - np.array(miura["goal_z"])) / np.abs(miura["goal_z"])
    mt = config["miura"]
    return [
        Claim.at_most(
            "miura_design_recovered", float(z_off.max()) if m3["success"] else math.nan,
            mt["design_rtol"], kind="verification",
            text="least_squares (its own status: converged) fits the sector angle, panel ratio and "
                 "fold percent of a 2 x 2 Miura-ori to the Poisson ratio, aspect ratio and folded size "
                 f"of the design {mt['goal'][0]:g} deg, {mt['goal'][1]:g}, {100 * mt['goal'][2]:g} % "
                 f"from the start {mt['start'][0]:g} deg, {mt['start'][1]:g}, {100 * mt['start'][2]:g} %, "
                 "and recovers that design to this largest relative error per unknown"),
        Claim.at_most(
            "miura_targets_met", float(np.abs(m3["miss"]).max()), mt["miss_tol"], kind="verification",
            text="at the three-target fit, nu, ln(L/S) and ln S meet their targets to this largest "
                 "absolute miss"),
        Claim.limitation(
            "miura_two_targets_underdetermined", abs(m2["miss"][2]), relative=False,
            text="with the Poisson ratio and the aspect ratio alone (two targets, three unknowns) "
                 "the fit stops on the curve of exact solutions, not at the design: the |ln S| it "
                 "misses by (the folded size it was not asked for)"),
        Claim.at_most(
            "miura_jacobian_vs_refold", miura["jacobian"]["error"], config["gradient_rtol"],
            kind="verification",
            text="at the fitted design, the adjoint Jacobian of (nu, ln(L/S), ln S) in (alpha, ratio, "
                 "p) matches Richardson-extrapolated central differences of Newton refolds (1e-12, "
                 "from the fit's two folds) to this relative Frobenius error"),
    ]


def _saddle_claims(adj: dict, dif: dict, grad: dict, config: dict) -> list:
    """The saddle fits' claims: convergence, the solve ratio, the optimum, the gradient."""
    ratio_claim = Claim.at_least(
        "saddle_solve_ratio", dif["solves"] / adj["solves"], config["ratio_goal"], kind="performance",
        text=f"fitting the {adj['n']} fold targets of a {adj['cells']} x {adj['cells']} Miura-ori to the "
             "saddle, L-BFGS-B with the adjoint gradient takes this many times fewer equilibrium solves "
             "than with its own forward differences, same options, both to convergence (the sensitivity "
             f"goal: >= {config['ratio_goal']:g}x on >= {config['min_targets']} targets)")
    if adj["n"] < config["min_targets"]:
        ratio_claim = ratio_claim.not_checked(f"{adj['n']} fold targets, fewer than the goal's "
                                              f"{config['min_targets']}")
    unconverged = sum(not r["success"] for r in (adj, dif))
    return [
        Claim.at_most(
            "saddle_fits_converge", float(unconverged), 0.0, kind="verification",
            text="both saddle fits (adjoint and finite-difference gradients) stop on L-BFGS-B's own "
                 "convergence test, not on the iteration limit or a failed line search: the number "
                 "that did not"),
        ratio_claim,
        Claim.within(
            "saddle_same_mismatch", dif["fun"], adj["fun"], rtol=config["mismatch_rtol"],
            kind="performance",
            text="the finite-difference fit reaches the adjoint fit's mismatch to this relative "
                 "tolerance: the fewer solves buy the same optimum in value (the fitted targets "
                 "need not agree: a flat valley)"),
        Claim.at_most(
            "saddle_gradient_vs_refold", grad["error"], config["gradient_rtol"], kind="verification",
            text="at the adjoint fit's optimum, the adjoint gradient of the saddle mismatch matches "
                 "Richardson-extrapolated central differences of Newton refolds "
                 f"({config['saddle_check']['tol']:g}) along the gradient and "
                 f"{config['saddle_check']['directions']} random directions: max |a.v - R| / ||a||"),
    ]


def _calibration_claims(calib: dict, config: dict) -> list:
    """The L* calibration's claims against the shell."""
    return [
        Claim.at_most(
            "calibration_matches_shell", abs(calib["error_fitted"]), calib["match_tol"],
            kind="validation",
            text="with the fitted L*, the bar-and-hinge compliance of the hinged strip's three-point "
                 "bending equals the facet shell's (fem_reference, Richardson extrapolated; no code "
                 "shared with the bar-and-hinge model) to this relative error; least_squares "
                 "converged (fit_crease_length_scale refuses otherwise)"),
        Claim.within(
            "calibration_shell_vs_closed_form", calib["compliance_shell"], calib["closed_form"],
            rtol=1e-6, kind="verification",
            text="the shell's compliance, the calibration's target, matches the strip's closed form "
                 "(beam plus crease spring at the paper's L*) to this relative tolerance"),
        Claim.limitation(
            "calibration_gap_before_fit", calib["error_start"], reference=calib["compliance_shell"],
            text="at the paper's L* the bar-and-hinge strip is stiffer than the shell: relative "
                 "compliance error c(L*_0) / c_shell - 1, the gap the calibration closes"),
        Claim.at_most(
            "calibration_derivative_vs_refold",
            abs(calib["adjoint"] - calib["richardson"]) / abs(calib["richardson"]),
            config["gradient_rtol"], kind="verification",
            text="at the fitted L*, the adjoint dc/dL* matches Richardson-extrapolated central "
                 "differences of Newton refolds (1e-8: the strip stagnates at 1.6e-9) to this "
                 "relative error"),
    ]


# ------------------------------------------------------------------ report
def report(doc: dict, out_dir: Path) -> None:
    """The three fits' tables and the saddle's convergence-cost figure."""
    r = doc["result"]
    m, s, c, g = r["miura"], r["saddle"], r["calibration"], r["saddle_gradient"]
    lines = ["| targets | alpha (deg) | ratio | percent | miss nu | miss ln(L/S) | miss ln S | solves | status |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for k in ("2", "3"):
        f = m["fits"][k]
        lines.append(f"| {k} | {fmt(math.degrees(f['z'][0]), 8)} | {fmt(f['z'][1], 8)} | {fmt(f['z'][2], 8)} | "
                     + " | ".join(fmt(x, 2) for x in f["miss"]) + f" | {f['solves']} | {f['message']} |")
    miura_table = "\n".join(lines)
    lines = ["| gradient | targets | solves | CPU s | iterations | mismatch | at a bound | stopped |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, x in s.items():
        lines.append(f"| {label} | {x['n']} | {x['solves']} | {fmt(x['cpu'], 3)} | {x['nit']} | "
                     f"{fmt(x['fun'], 4)} | {x['at_bounds']} | {x['message']} |")
    saddle_table = "\n".join(lines)
    diff = np.abs(np.array(s["adjoint"]["x"]) - np.array(s["differences"]["x"])).max()
    lines = ["| direction | adjoint a.v | refolds R | |D(h) - D(h/2)| |", "| --- | --- | --- | --- |"]
    for k, row in enumerate(g["rows"]):
        lines.append(f"| {'gradient' if k == 0 else f'random {k}'} | {fmt(row['adjoint'], 8)} | "
                     f"{fmt(row['richardson'], 8)} | {fmt(row['step'], 2)} |")
    grad_table = "\n".join(lines)
    body = (
        "Three fits by adjoint gradients (`barhinge.sensitivity`), each checked at its optimum against "
        "central differences of Newton refolds (`barhinge.sensitivities.refold`, Richardson of h and "
        "h/2).  The code lives in `studies/inverse_design.py` and `studies/calibration.py`; "
        "docs/sensitivity.md runs the Miura design fit and the calibration as worked examples, "
        "`benchmarks/inverse_design.py` prints the saddle fit's two runs.\n\n"
        "## Miura design: sector angle, panel ratio and fold percent\n\n"
        f"Targets (nu, ln(L/S), ln S) = ({', '.join(fmt(x, 7) for x in m['goal'])}) of the design "
        f"{doc['config']['miura']['goal']}; start {doc['config']['miura']['start']} (deg, ratio, percent).\n\n"
        + miura_table + "\n\n"
        f"Jacobian at the three-target fit against refolds: relative error {fmt(m['jacobian']['error'], 3)} "
        f"(steps {doc['config']['miura']['jacobian_steps']}).\n\n"
        "## Fold targets fitted to a saddle\n\n"
        f"Surface z = {SADDLE_C} (x^2 - y^2), mismatch at the pattern's own targets "
        f"{fmt(s['adjoint']['start'], 4)}; L-BFGS-B with the same options "
        f"({doc['config']['saddle']}).\n\n" + saddle_table + "\n\n"
        f"Solve ratio {fmt(r['solve_ratio'], 4)}x; the two mismatches differ by "
        f"{fmt(r['mismatch_relative_difference'], 2)} relative; the two fitted target vectors by up to "
        f"{fmt(float(diff), 3)} rad.  The CPU seconds are the machine's and are not claimed (the points "
        "may run in parallel).\n\n"
        f"Gradient at the adjoint fit's optimum (||a|| = {fmt(g['norm'], 4)}; targets at a bound keep "
        f"a nonzero gradient), h = {doc['config']['saddle_check']['h']} rad:\n\n" + grad_table + "\n\n"
        "## Calibration: the crease length scale against the shell\n\n"
        f"Hinged strip 1 x 0.25, {doc['config']['calibration']['cells']} cells, shell levels "
        f"{doc['config']['calibration']['levels']}: L* {fmt(c['start'])} -> {fmt(c['crease_length_scale'], 6)}; "
        f"compliance error {fmt(c['error_start'], 4)} -> {fmt(c['error_fitted'], 2)} in {c['solves']} "
        f"equilibrium solves; the shell's own error estimate {fmt(c['shell_error'], 2)}, its compliance "
        f"against the closed form {fmt(c['compliance_shell'] / c['closed_form'] - 1, 2)}; dc/dL* adjoint "
        f"{fmt(c['adjoint'], 8)} against refolds {fmt(c['richardson'], 8)}.\n"
    )
    write_report_md(out_dir, doc, body, [_figure(s, out_dir)])


def _figure(s: dict, out_dir: Path) -> tuple[str, str]:
    fig, ax = new_figure()
    labels = list(s)
    ax.bar(labels, [s[k]["solves"] for k in labels], color=["C0", "C1"])
    ax.set_yscale("log")
    ax.set_ylabel("equilibrium solves to convergence")
    for k, label in enumerate(labels):
        ax.text(k, s[label]["solves"], f"{s[label]['solves']}\nmismatch {s[label]['fun']:.4g}",
                ha="center", va="bottom", fontsize=6)
    return (save_figure(fig, out_dir, "saddle_solves.png"),
            "Equilibrium solves of the saddle fit to convergence, adjoint against finite-difference "
            "gradients, and the mismatch each reached")
