"""Finite differences of re-folded equilibria: the reference the adjoint is checked against.

A parameter is changed by ``+-h`` along a direction, the changed scene is re-folded by
Newton (`barhinge.solvers.newton.iterate`) from the base state, so that the refold stays
on the base state's branch, to a relative residual of ``tol`` (default 1e-12; Newton
raises `barhinge.errors.SolverDidNotConvergeError` if it cannot), the refolded sheet is
placed back in the base state's gauge (the automatic supports' components where they were,
by a rigid motion: the gauge `barhinge.sensitivity` holds), and the quantity is measured
again.  Central differences at ``h`` and ``h/2`` are combined by Richardson extrapolation
(``(4 D(h/2) - D(h)) / 3``, error O(h^4) for a smooth family of equilibria), and their
difference is returned as the step study: it estimates the O(h^2) error of ``D(h/2)``.

It costs four full Newton solves per direction, where the adjoint costs one linear solve
for every parameter at once; it is what a designer checks their gradients with (as
``scipy.optimize.check_grad``), and what the tests and the benchmark measure the adjoint by.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import SensitivityError
from ..linalg.rigid import components_of, minimal_supports
from .parameters import NAMES, ORIGAMI_SIMULATOR, PHYSICAL
from .quantities import resolve


def _model(scene, result):
    """A fresh `barhinge.Model` of ``scene`` on ``result``'s hinge branches, and the state."""
    from ..model.bar_hinge import Model

    model = Model(scene)
    model.hinge_state = np.asarray(result.fold_angles, dtype=np.float64)[model.hinge_edges]
    return model, model.from_pattern_units(result.positions)


def changed(scene, result, name: str, delta):
    """The model of ``scene`` with parameter ``name`` moved by ``delta`` (shaped like the
    parameter, `barhinge.sensitivities.parameters`), and the base state (model units)."""
    if name in PHYSICAL + ORIGAMI_SIMULATOR:
        st = scene.stiffness
        if not hasattr(st, name):
            raise SensitivityError(f"refold: the scene's stiffness {type(st).__name__} has no {name!r}")
        scene = dataclasses.replace(scene, stiffness=dataclasses.replace(
            st, **{name: getattr(st, name) + float(delta)}))
        return _model(scene, result)
    if name == "vertices":
        mesh = scene.mesh
        moved = mesh.vertices + np.asarray(delta, dtype=np.float64).reshape(mesh.vertices.shape)
        return _model(dataclasses.replace(scene, mesh=mesh.copy(vertices=moved)), result)
    model, x = _model(scene, result)
    fold = model.hinge_is_fold
    if name == "percent":
        model.set_percent(model.percent + float(delta))
    elif name in ("fold_targets", "crease_stiffness"):
        delta = np.asarray(delta, dtype=np.float64).reshape(-1)
        if delta.shape != (model.mesh.n_edges,):
            raise SensitivityError(f"refold: {name} delta must have one entry per edge "
                                   f"({model.mesh.n_edges}), got shape {delta.shape}")
        target = model.hinge_full if name == "fold_targets" else model.hinge_k
        target[fold] += delta[model.hinge_edges[fold]]
        model.set_percent(model.percent)
    elif name == "loads":
        model.loads = model.loads + np.asarray(delta, dtype=np.float64).reshape(model.loads.shape)
    elif name not in NAMES:
        raise SensitivityError(f"refold: wrt {name!r} is not supported; use one of " + ", ".join(NAMES))
    return model, x


def align(x: np.ndarray, x_base: np.ndarray, held: np.ndarray) -> np.ndarray:
    """``x`` (n, 3) moved rigidly so that its components ``held`` (n, 3) bool equal ``x_base``'s.

    Gauss-Newton on a rotation vector and a translation (six unknowns; the held components
    are the automatic supports, which fix the rigid motions exactly).
    """
    if not held.any():
        return x
    c = x_base.mean(axis=0)
    p = np.zeros(6)
    tiny = 1e-15 * max(1.0, float(np.abs(x_base).max()))
    for _ in range(20):
        y = Rotation.from_rotvec(p[:3]).apply(x - c) + c + p[3:]
        r = (y - x_base)[held]
        if np.abs(r).max() <= tiny:
            break
        jac = np.zeros((int(held.sum()), 6))
        for a in range(3):
            e = np.zeros(3)
            e[a] = 1.0
            jac[:, a] = np.cross(e, y - c)[held]
            t = np.zeros_like(x)
            t[:, a] = 1.0
            jac[:, 3 + a] = t[held]
        p -= np.linalg.lstsq(jac, r, rcond=None)[0]
    return Rotation.from_rotvec(p[:3]).apply(x - c) + c + p[3:]


def refold(scene, result, name: str, delta, tol: float = 1e-12):
    """The equilibrium of ``scene`` with ``name`` moved by ``delta``, re-folded by Newton from
    ``result``'s state and placed in its gauge: ``(model, x)``, x (n, 3) model units."""
    from ..solvers import newton

    model, x_base = changed(scene, result, name, delta)
    sol = newton.iterate(model, tol=tol, x_init=x_base)
    model.track(sol.x)
    user = np.asarray(model.fixed_dofs, bool)
    # the components are chosen where the adjoint chooses them, at the state in the base
    # scene's model frame: a frame that moves with the vertices (Origami Simulator's
    # normalised one) must not change the choice between the steps of a difference
    centre, scale = scene.stiffness.frame(scene.mesh.vertices_3d)
    held = minimal_supports((np.asarray(result.positions) - centre) * scale, user,
                            components_of(model.n_nodes, model.bars) if len(model.bars) else None)
    return model, align(sol.x, x_base, held)


def difference(result, quantity, name: str, h: float, direction=1.0, *, scene=None,
               tol: float = 1e-12) -> tuple[float, float]:
    """Richardson-extrapolated central difference of ``quantity`` along ``direction`` of
    parameter ``name`` (module doc).

    Parameters
    ----------
    result : barhinge.Result
        The base equilibrium.
    quantity
        As `barhinge.sensitivity`'s.
    name : str
        A ``wrt`` name.
    h : float
        Step along ``direction`` (in the parameter's unit per unit of direction).
    direction : float or ndarray
        Shaped like the parameter (1 for a scalar).
    scene : barhinge.Scene, optional
        Default ``result.scene``.

    Returns
    -------
    (estimate, step)
        The extrapolated directional derivative ``dq/dp . direction`` and
        ``|D(h) - D(h/2)|`` (the step study).
    """
    scene = result.scene if scene is None else scene
    if scene is None:
        raise SensitivityError("refold: the result does not know its scene; pass scene=")
    direction = np.asarray(direction, dtype=np.float64)

    def central(step):
        vals = [resolve(*refold(scene, result, name, s * direction, tol), quantity).value
                for s in (step, -step)]
        return (vals[0] - vals[1]) / (2.0 * step)

    d1, d2 = central(h), central(h / 2.0)
    return (4.0 * d2 - d1) / 3.0, abs(d1 - d2)
