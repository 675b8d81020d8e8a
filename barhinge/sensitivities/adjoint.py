"""Total derivatives of a quantity at a certified equilibrium, by the adjoint method.

At an equilibrium the gradient of the total potential vanishes on the free components,
``g_f(x(p), p) = 0``, the fixed ones held (the scene's supports at their prescribed
values, and the automatic supports that remove the rigid motions, chosen at the state as
the certificate chooses them: `barhinge.linalg.rigid.minimal_supports`).  Differentiating
it, ``K_ff dx_f/dp = -dg_f/dp`` with ``K_ff`` the free block of the Hessian, so for a
quantity ``q(x, p)`` (the adjoint method of design sensitivity analysis: Tortorelli &
Michaleris, "Design sensitivity analysis: overview and review", Inverse Problems in
Engineering 1 (1994) 71-105):

    K_ff lam = dq/dx_f,        dq/dp = dq/dp|_x - lam . dg/dp

one sparse solve with the free Hessian (`barhinge.linalg.factorization.Cholesky`) for
every parameter at once, then one O(elements) pass per parameter kind
(`barhinge.sensitivities.elements.contract`, `.parameters.chain`).

The free block is gathered and factorised as Newton does it (the gather of
`barhinge.linalg.linear.StaticProblem.reduced_hessian`, the symbolic analysis of the
Cholesky factor kept per sparsity pattern), and both are kept per `barhinge.Model` for
as long as the model lives (`_FreeBlock`): a designer's loop that refolds one model and
asks for its sensitivity at every step pays the ordering and symbolic analysis once
(``benchmarks/sensitivity_cost.py`` measures both calls).
"""

from __future__ import annotations

import weakref

import numpy as np
import scipy.sparse as sp

from ..errors import SensitivityError
from ..linalg.factorization import Cholesky
from ..linalg.rigid import components_of, minimal_supports
from ..stiffness import laws as _laws
from .elements import ELEMENT_PARAMETERS, contract
from .parameters import chain
from .quantities import resolve

#: The terms whose mixed derivatives `barhinge.sensitivities.elements` writes out; a scene
#: naming another (a term added later) is refused rather than differentiated without it.
TERMS = ("bars", "fold_hinges", "facet_hinges", "faces", "contact", "membranes", "panel_bending")
#: A state whose residual on its free components exceeds this many times its certificate's
#: tolerance is not the result's equilibrium in the scene given (a different scene).
RESIDUAL_SLACK = 100.0


def _model_of(result, scene):
    """The `barhinge.Model` of ``scene`` (or ``result.scene``) on ``result``'s hinge branches,
    and the state in model units; refuses what the adjoint cannot serve."""
    from ..model.bar_hinge import Model
    from ..scene import Scene

    scene = result.scene if scene is None else scene
    if scene is None:
        raise SensitivityError(
            f"sensitivity: this {result.solver} result does not know the scene it was folded from "
            "(a MerlinModel result, or one read from a file); pass scene=the Scene you folded")
    if isinstance(scene, Model):
        model = scene
    elif isinstance(scene, Scene):
        model = Model(scene)
    else:
        raise SensitivityError(f"sensitivity: scene must be a barhinge.Scene or Model, got "
                               f"{type(scene).__name__}")
    src = model.source
    if model.scene.schedule is not None or model.hinge_drive is not None:
        raise SensitivityError(f"{src}: sensitivity of a scene with a fold schedule (or a model "
                               "driven by per-hinge percents, Model.set_targets) is not "
                               "supported; fold the final stage's targets as a plain scene")
    unknown = [t for t in model.terms if t not in TERMS]
    if unknown:
        raise SensitivityError(
            f"{src}: the scene's term {unknown[0]!r} has no mixed derivatives written out "
            f"(barhinge.sensitivities.elements covers {', '.join(TERMS)})")
    if np.shape(result.positions) != (model.n_nodes, 3):
        raise SensitivityError(f"{src}: the result has {np.shape(result.positions)[0]} nodes, the "
                               f"scene {model.n_nodes}: pass the scene the result was folded from")
    model.hinge_state = np.asarray(result.fold_angles, dtype=np.float64)[model.hinge_edges]
    x = model.from_pattern_units(result.positions)
    _floored(model, x)
    return model, x


def _floored(model, x):
    """Refuse a state where a super-linear hinge's tangent is its floor.

    `barhinge.stiffness.laws.hinge_super_linear`'s tangent is ``k max(4/3 |d|^(1/3), floor)``:
    within ``|d| < (3 floor / 4)^3`` of its rest angle the model's Hessian is the floor, not
    the law's exact stiffness (which vanishes at ``d = 0``), so the adjoint's solve would not
    be that of the equilibrium's derivative."""
    sl = np.flatnonzero(model.hinge_law == _laws.HINGE_SUPER_LINEAR)
    if sl.size == 0:
        return
    d = np.abs(model.fold_angles(x)[sl] - model.hinge_target[sl])
    low = d < (0.75 * model.hinge_law_p[sl, 0]) ** 3
    if low.any():
        first = int(np.flatnonzero(low)[0])
        raise SensitivityError(
            f"{model.source}: {int(low.sum())} super-linear hinge(s) sit closer to their rest angle "
            f"than (3 floor / 4)^3 = {(0.75 * model.hinge_law_p[sl[first], 0]) ** 3:.3g} rad (the first, "
            f"on edge {int(model.hinge_edges[sl[first]])}, {d[first]:.3g} rad from it), where the law's "
            "tangent is its floor, not its exact stiffness 4/3 k |d|^(1/3) (zero at the rest angle): "
            "the Hessian is not that of the equilibrium, so no derivative is given; give those "
            "hinges another law (laws={'fold_hinges': ..., 'facet_hinges': ...})")


def _certified(result, src: str):
    """The result's certificate, if it certifies a stable equilibrium (else refuses)."""
    cert = result.certificate
    if cert is None or not cert.equilibrium:
        status = "no certificate" if cert is None else f"{cert.status} ({cert.reason})"
        raise SensitivityError(
            f"{src}: sensitivity needs a certified equilibrium, but the result is {status}; fold "
            "it to convergence first (e.g. solver='newton', tol=1e-10)")
    if cert.stability in ("unstable", "mechanism"):
        raise SensitivityError(
            f"{src}: the equilibrium is {cert.stability} ({cert.n_negative} negative, "
            f"{cert.n_zero} zero modes of the free Hessian, threshold {cert.zero_tol:.3g}): along a "
            "negative or zero mode the equilibrium does not follow the parameters smoothly (a "
            "saddle, or a mechanism that leaves it undetermined), so there is no derivative to "
            "give; add supports or stiffness that remove those modes")
    return cert


def _gauge(model, x):
    """Fixed components (n, 3) bool: the user's supports and the automatic supports at ``x``
    (`barhinge.linalg.rigid.minimal_supports`, as the certificate and Newton choose them)."""
    user = np.asarray(model.fixed_dofs, bool).reshape(-1, 3)
    comps = components_of(model.n_nodes, model.bars) if len(model.bars) else None
    return user | minimal_supports(x, user, comps)


class _FreeBlock:
    """The free block of a model's Hessian and its Cholesky factor, the gather and the
    symbolic analysis kept while the sparsity pattern and the free set stay the same.

    The block is gathered as `barhinge.linalg.linear.StaticProblem.reduced_hessian` does it:
    which entries of the full CSR data make it up is found once (the positions of the
    entries, sliced), and each call copies them; the model's Hessian is symmetric, so the
    block's CSR arrays are its CSC arrays.  Holds no reference to the model, so that it can
    be kept in a `weakref.WeakKeyDictionary` keyed by it.
    """

    def __init__(self):
        self.chol = Cholesky()
        self._key = None

    def factor(self, k: sp.csr_matrix, free: np.ndarray) -> bool:
        """Factor the block ``k[free][:, free]``; whether it is positive definite."""
        key = self._key
        if key is None or not (np.array_equal(key[0], free) and np.array_equal(key[1], k.indptr)
                               and np.array_equal(key[2], k.indices)):
            pos = sp.csr_matrix((np.arange(1, k.nnz + 1, dtype=np.int64), k.indices, k.indptr),
                                shape=k.shape)
            block = pos[free][:, free].tocsr()
            block.sort_indices()
            self._key = key = (free.copy(), k.indptr.copy(), k.indices.copy(), block.data - 1,
                               block.indices.astype(np.int32), block.indptr.astype(np.int32))
        m = free.size
        kr = sp.csc_matrix((k.data[key[3]], key[4], key[5]), shape=(m, m))
        kr.has_sorted_indices = True
        return self.chol.factor(kr)


#: model -> its `_FreeBlock` (module doc); entries go with their models
_BLOCKS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


#: ``frame=`` of `sensitivity`: how Origami Simulator's normalised frame takes a move of the
#: flat sheet (`barhinge.sensitivities.rest_geometry`).
FRAMES = ("follow", "held")


def sensitivity(result, quantity, wrt, *, scene=None, frame: str = "follow") -> dict:
    """Total derivative of a scalar quantity of an equilibrium with respect to scene parameters.

    For a certified, stable equilibrium, the derivative of ``quantity`` along the family of
    equilibria as the parameters change, by the adjoint method (module doc): one sparse
    solve with the free Hessian, whatever the number of parameters.

    Parameters
    ----------
    result : barhinge.Result
        A certified equilibrium (``result.certificate.equilibrium``) that is stable (its free
        Hessian positive definite).
    quantity : str, tuple or callable
        ``"energy"``, ``"compliance"``, ``("fold_angle", edge)``, ``("position", node, c)``,
        ``("displacement", node, c)`` or ``quantity(positions) -> (value, gradient)`` of the
        (n, 3) positions in pattern units (`barhinge.sensitivities.quantities`).
    wrt : str or sequence of str
        Parameter names (`barhinge.sensitivities.parameters`): ``"fold_targets"`` (n_edges,),
        ``"percent"``, ``"crease_stiffness"`` (n_edges,), ``"loads"`` (n, 3), ``"vertices"``
        (the flat sheet's coordinates, shaped like ``mesh.vertices``), and the preset's
        scalars ``"E"``, ``"t"``, ``"nu"``, ``"crease_length_scale"``
        (`barhinge.PhysicalStiffness`) or ``"axial"``, ``"crease"``, ``"facet"``, ``"face"``
        (`barhinge.OrigamiSimulator`).
    scene : barhinge.Scene or barhinge.Model, optional
        The scene the result was folded from; default ``result.scene``.  A `Model` of it
        saves rebuilding one (its hinge branches are set to the result's).
    frame : {"follow", "held"}
        Only for ``"vertices"`` under `barhinge.OrigamiSimulator`'s normalised frame (model
        positions ``(pattern - centre) / radius``, the bounding box's centre and the bounding
        sphere's radius): ``"follow"`` (default) differentiates through the frame, which moves
        with the extreme nodes that set it, as a refold of the moved pattern does (refused
        where two nodes tie for an extreme: there the frame has no derivative); ``"held"``
        holds the centre and radius at the result's (`barhinge.sensitivities.rest_geometry`).
        Other presets have no such frame: both give the same.

    Returns
    -------
    dict
        ``name -> dq/dp``, each shaped like its parameter (a float for a scalar), in the
        quantity's unit per the parameter's unit.

    Notes
    -----
    Gauge: positions depend on where the sheet sits in space.  The derivative is the one
    with every fixed component held as the parameter changes: the scene's supports at
    their prescribed values and, on a sheet with rigid motions left, the automatic
    supports of the certificate (`barhinge.linalg.rigid.minimal_supports` at the state,
    at most six components per body; the supports' positions move with ``"vertices"``,
    the automatic ones do not, except with the normalised frame followed, where they
    stay where the result has them in pattern units).  So a position or displacement derivative is that of
    the refolded sheet placed with those components where they are now; fold angles,
    energy and (for balanced loads) compliance do not depend on the choice.  A load
    derivative along a direction that the automatic supports would have to react (loads
    that do work on a rigid motion) is that of the supported problem.

    Raises
    ------
    SensitivityError
        No scene known; the result is not a certified equilibrium, or is unstable or a
        mechanism (also when the free Hessian turns out not positive definite); a scene
        with a fold schedule, or a super-linear hinge on its tangent's floor; an unknown
        quantity, parameter or ``frame``, or one the scene's preset does not have or whose
        derivative is not written out or does not exist (``"vertices"`` where bars tie at
        the contact's median stiffness, or nodes for an extreme of the followed frame).

    Examples
    --------
    >>> import barhinge as bh
    >>> scene = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)), percent=0.4)
    >>> res = bh.fold(scene, solver="newton", tol=1e-12)
    >>> d = bh.sensitivity(res, "energy", ["percent", "fold_targets"])
    >>> sorted(d)
    ['fold_targets', 'percent']
    """
    names = [wrt] if isinstance(wrt, str) else list(wrt)
    if frame not in FRAMES:
        raise SensitivityError(f"sensitivity: frame {frame!r} unknown; use 'follow' (through Origami "
                               "Simulator's normalised frame) or 'held' (the frame held)")
    model, x = _model_of(result, scene)
    cert = _certified(result, model.source)
    fixed = _gauge(model, x)
    free = np.flatnonzero(~fixed.reshape(-1))
    g = model.gradient(x).reshape(-1)
    scale = cert.force_scale if cert.force_scale > 0 else 1.0
    residual = float(np.abs(g[free]).max(initial=0.0)) / scale
    if not residual <= RESIDUAL_SLACK * max(cert.tol, 1e-10):
        raise SensitivityError(
            f"{model.source}: the result is not an equilibrium of the scene given (relative "
            f"residual {residual:.3g}, certified to {cert.tol:.3g}): pass the scene it was folded from")
    q = resolve(model, x, quantity)
    lam = np.zeros(3 * model.n_nodes)
    b = q.dx.reshape(-1)[free]
    if np.any(b):
        block = _BLOCKS.get(model)
        if block is None:
            block = _BLOCKS[model] = _FreeBlock()
        if not block.factor(sp.csr_matrix(model.hessian(x)), free):
            raise SensitivityError(
                f"{model.source}: the free Hessian at the state is not positive definite (an unstable "
                "state or a mechanism the certificate did not compute): no derivative exists")
        lam[free] = block.chol.solve(b)
    lam = lam.reshape(-1, 3)
    mixed = contract(model, x, lam)
    d = {e: q.de.get(e, 0.0) - mixed[e] for e in ELEMENT_PARAMETERS}
    if "vertices" in names:
        # the fixed components' values move with the rest nodes (the supports' x0 + u) or with
        # the model frame (the automatic ones): dq/dx_c - lam . K_fc
        user = np.asarray(model.fixed_dofs, bool).reshape(-1, 3)
        k_lam = (model.hessian(x) @ lam.reshape(-1)).reshape(-1, 3) if fixed.any() else 0.0
        d["prescribed"] = np.where(user, q.dx - k_lam, 0.0)
        d["held"] = np.where(fixed & ~user, q.dx - k_lam, 0.0)
        d.update(state=x, quantity=q, frame=frame)
    return {name: chain(model, name, d) for name in names}
