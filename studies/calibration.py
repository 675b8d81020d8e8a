r"""Calibration against the continuum: the crease length scale L* fitted so that the
bar-and-hinge compliance of a cross-check load case matches the facet shell's.

`barhinge.PhysicalStiffness` gives a fold hinge of length ``L`` the stiffness
``k = L D / L*`` (Filipov, Liu, Tachi, Schenk & Paulino, Int. J. Solids Struct. 124
(2017) 26-45, eq. for the fold stiffness).  On a coarse mesh the bar-and-hinge facets are
stiffer in bending than a Kirchhoff plate (`studies.crosscheck`: the hinged strip's
stiffness ratio is above 1), so the L* of the paper's crease does not give the
continuum's compliance.  :func:`fit_crease_length_scale` finds the L* that does, for one
load case:

* the continuum's compliance ``c_shell = f . u`` is computed once by
  `studies.crosscheck.cross_check` (the facet shell on refined meshes, Richardson
  extrapolated), with the crease hinged at the scene's own L* (``k_shell = D / L*_0``:
  the paper's crease) and held fixed while L* of the bar-and-hinge model moves;
* the bar-and-hinge compliance ``c(L*) = f . (x - x0)`` is the work of the loads at the
  loaded equilibrium (`barhinge.sensitivity`'s ``"compliance"``), and its derivative
  ``dc/dL*`` comes from the adjoint, one linear solve per fold;
* SciPy's ``least_squares`` solves ``ln(c(L*) / c_shell) = 0`` in ``s = ln L*`` (L* stays
  positive; the Jacobian is ``dc/dL* L* / c``).

The load case must start from the flat sheet (fold percent 0), because the
``"compliance"`` quantity is the work on the displacement from the flat sheet.  Only
this load case is matched: another load case (stretch, another bending direction) weighs
the crease and facet parts differently and asks for another L*.

Nothing in ``barhinge`` imports this module.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

#: Largest ``|ln(c(L*) / c_shell)|`` a fit may leave (the least-squares residual): a fit that
#: stops above it (the shell stiffer than rigid creases allow, L* driven to 0) is refused.
MATCH_TOL = 1e-6


@dataclass
class Calibration:
    """The fitted crease length scale of one load case (:func:`fit_crease_length_scale`).

    Attributes
    ----------
    crease_length_scale : float
        The fitted L* (pattern length unit).
    start : float
        The scene's L*, the paper's crease (pattern length unit).
    compliance_shell : float
        The facet shell's compliance ``f . u``, Richardson extrapolated (force x length).
    shell_error : float
        The shell's estimated relative discretisation error of ``compliance_shell``.
    compliance_start, compliance_fitted : float
        The bar-and-hinge compliance at ``start`` and at the fit (force x length).
    solves : int
        Equilibrium solves (folds) of the fit, each followed by one adjoint solve.
    result : barhinge.Result
        The loaded equilibrium at the fitted L*.
    wall_time : float
        Seconds for the shell and the fit.
    """

    crease_length_scale: float
    start: float
    compliance_shell: float
    shell_error: float
    compliance_start: float
    compliance_fitted: float
    solves: int
    result: object = field(repr=False)
    wall_time: float

    @property
    def error_start(self) -> float:
        """Relative compliance error ``c(L*_0) / c_shell - 1`` before the fit."""
        return self.compliance_start / self.compliance_shell - 1.0

    @property
    def error_fitted(self) -> float:
        """Relative compliance error ``c(L*) / c_shell - 1`` after the fit."""
        return self.compliance_fitted / self.compliance_shell - 1.0


def fit_crease_length_scale(scene, loads, *, levels=(1, 2, 4), tol: float = 1e-8,
                            xtol: float = 1e-12) -> Calibration:
    """Fit L* so that the bar-and-hinge compliance of ``loads`` equals the facet shell's.

    Parameters
    ----------
    scene : barhinge.Scene
        At fold percent 0, stiffness a `barhinge.PhysicalStiffness` (its L* is the start
        and the shell's crease), without loads of its own; supports as the load case
        needs them.
    loads : ndarray, shape (n, 3)
        Nodal forces of the load case (the preset's force unit), small enough for a
        linear response (the shell is linear; the bar-and-hinge fold is not).
    levels : sequence of int
        The shell's subdivisions per edge (`studies.crosscheck.cross_check`).
    tol : float
        Relative residual of every bar-and-hinge fold (Newton).
    xtol : float
        ``least_squares``' tolerance on the step in ``ln L*``.

    Returns
    -------
    Calibration

    Raises
    ------
    barhinge.SceneError
        Not a PhysicalStiffness, a fold percent other than 0, loads on the scene, or no
        L* that matches (the shell is stiffer than the bar-and-hinge model with rigid
        creases, or a fit that did not converge).
    barhinge.SensitivityError
        A fold that is not a certified stable equilibrium.
    barhinge.SolverDidNotConvergeError
        Newton did not reach ``tol`` (the hinged strip stagnates at 1.6e-9: its stiffness contrast).
    """
    import scipy.optimize

    import barhinge as bh
    from barhinge.errors import SceneError
    from studies.crosscheck import cross_check

    t0 = time.perf_counter()
    paper = scene.stiffness
    if not isinstance(paper, bh.PhysicalStiffness):
        raise SceneError(f"fit_crease_length_scale: the scene's stiffness is {type(paper).__name__}; "
                         "L* belongs to barhinge.PhysicalStiffness(E, nu, t, crease_length_scale)")
    if scene.percent != 0.0:
        raise SceneError(f"fit_crease_length_scale: the scene is at fold percent {scene.percent}; the "
                         "compliance is the work from the flat sheet, so the load case must start "
                         "there: pass percent=0")
    if scene.loads is not None:
        raise SceneError("fit_crease_length_scale: the scene has loads of its own; pass the load "
                         "case as loads= and a scene without them")
    loads = np.asarray(loads, dtype=float)
    check = cross_check(scene, {"case": loads}, levels=levels)
    case = check.cases["case"]
    c_shell = case.compliance_shell_extrapolated
    folds = {}

    def fold(s):
        """(compliance, d compliance / d L*) at L* = exp(s), one fold and one adjoint solve."""
        key = float(s[0])
        if key not in folds:
            stiffness = dataclasses.replace(paper, crease_length_scale=float(np.exp(key)))
            res = bh.fold(dataclasses.replace(scene, stiffness=stiffness, loads=loads),
                          solver="newton", tol=tol)
            d = bh.sensitivity(res, "compliance", "crease_length_scale")["crease_length_scale"]
            # minus the loads' potential, in model units like its derivative; PhysicalStiffness's
            # model frame is the pattern's (identity), so this is force x length like c_shell
            folds[key] = (-float(res.energies["external"]), d, res)
        return folds[key]

    def residual(s):
        return [np.log(fold(s)[0] / c_shell)]

    def jacobian(s):
        c, d, _ = fold(s)
        return [[d * np.exp(s[0]) / c]]

    s0 = np.log(paper.crease_length_scale)
    fit = scipy.optimize.least_squares(residual, [s0], jac=jacobian, method="lm", xtol=xtol)
    if not fit.success or abs(fit.fun[0]) > MATCH_TOL:
        raise SceneError(f"fit_crease_length_scale: least_squares found no L* that matches ({fit.message}; "
                         f"residual {fit.fun[0]:.3g}); a shell stiffer than rigid creases has none: "
                         f"c_shell = {c_shell:.6g}, c(L*_0) = {fold([s0])[0]:.6g}")
    c_fit, _, res = fold(fit.x)
    return Calibration(crease_length_scale=float(np.exp(fit.x[0])), start=paper.crease_length_scale,
                       compliance_shell=c_shell, shell_error=case.shell_error,
                       compliance_start=fold([s0])[0], compliance_fitted=c_fit, solves=len(folds),
                       result=res, wall_time=time.perf_counter() - t0)
