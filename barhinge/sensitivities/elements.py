"""Mixed derivatives of the bar-and-hinge energy with respect to its element parameters.

Plain arrays in and out.  The gradient of the total potential (`barhinge.Model.gradient`,
model units) is

    g(x; e) = sum_b k_b (l_b - L_b) dl_b/dx + sum_h k_h (theta_h - T_h) dtheta_h/dx
              + sum_t k_t sum_c (alpha_tc - A_tc) dalpha_tc/dx + kappa dB/dx - f
              + sum_m A0_m h [lambda'_m tr(E_m) dtr(E_m)/dx + 2 mu_m E_m : dE_m/dx]
              + sum_M A0_M (dk_M/dx)^T C'_M (k_M - k0_M)

(the bar, hinge and face terms of `barhinge.terms.bars`, `.hinges`, `.faces`; the contact
barrier of `barhinge.contact.barrier`, linear in its stiffness kappa: E_c = kappa B(x);
the continuum panels' membranes, `barhinge.terms.membranes` eqs. (1)-(2), and plate
elements, `barhinge.terms.plates` eqs. (2), (5)), with the element parameters ``e``: bar
stiffness ``k_b`` and rest length ``L_b``, hinge stiffness ``k_h`` and target ``T_h``,
face stiffness ``k_t`` and rest corner angles ``A_tc``, the contact stiffness ``kappa``,
the nodal loads ``f``, the membranes' plane-stress Lame constants ``lambda'_m``, ``mu_m``
(`barhinge.Model.mem_lam`, ``mem_mu``) and the plates' condensed moduli ``C'_M`` (3 x 3,
``Model.plate["moduli"]``).  Each is linear in the gradient or enters it through one
element, so its mixed derivative is written out:

    dg/dk_b = (l_b - L_b) dl_b/dx          dg/dL_b = -k_b dl_b/dx
    dg/dk_h = (theta_h - T_h) dtheta_h/dx  dg/dT_h = -k_h dtheta_h/dx
    dg/dk_t = sum_c (alpha - A) dalpha/dx  dg/dA_tc = -k_t dalpha_tc/dx
    dg/dkappa = g_contact / kappa          dg/df = -I
    dg/dlambda'_m = A0 h tr(E) dtr(E)/dx   dg/dmu_m = 2 A0 h E : dE/dx
    dg/dC'_jl = A0 sym(dk_j/dx (k - k0)_l)

(C' symmetric: its nine entries are taken as independent and the derivative symmetrised,
so that contracting it with a symmetric ``dC'`` gives the change of the gradient.)
The plates' other element parameters, their curvature forms ``coef``, ``const``, rest
areas ``A0`` and rest curvatures ``k0`` (what ``"vertices"`` moves), have theirs in
`barhinge.sensitivities.rest_geometry_plates` (eqs. (R2), (R3)).

The adjoint method (`barhinge.sensitivities.adjoint`) needs these only contracted with the
adjoint vector ``lam`` (n, 3): :func:`contract` returns ``lam . dg/de`` for every element
parameter at once, an O(elements) pass, never the (3n x n_e) matrix.  :func:`energy_partials`
returns ``dPi/de`` at fixed x (what the energy and compliance quantities need).
The directional derivatives of every element's measure (bar length, fold angle, corner
angles, membrane strain, plate curvature) along ``lam`` are the terms' own
(`barhinge.terms.bars.directional`, `barhinge.terms.hinges.directional`,
`barhinge.terms.faces.directional`, `barhinge.terms.membranes.directional`,
`barhinge.terms.plates.directional`), so the geometry has one implementation.
"""

from __future__ import annotations

import numpy as np

from ..terms import bars as _bars
from ..terms import faces as _faces
from ..terms import hinges as _hinges
from ..terms import membranes as _membranes
from ..terms import plates as _plates
from . import rest_geometry_plates as _plate_rest


def _state(model, x):
    """Bar lengths (nb,) and hinge angles (nh, tracked on the model's branches) at ``x``."""
    lengths = np.zeros(len(model.bars))
    _bars.lengths(x, model.bars, lengths)
    return lengths, model.fold_angles(x)


def _membrane_strain(model, x, lam):
    """Green-Lagrange strains ``(E_11, E_22, E_12)`` of the membranes (nm, 3) at ``x`` and their
    derivatives along ``lam`` (nm, 3) (`barhinge.terms.membranes.directional`)."""
    strain = np.zeros((len(model.mem_faces), 3))
    dstrain = np.zeros_like(strain)
    _membranes.directional(x, model.mem_faces, model.mem_shape, lam, strain, dstrain)
    return strain, dstrain


def _plate_curvature(model, x):
    """``k - k0`` (np, 3) of the plate elements at ``x`` (`barhinge.terms.plates` eq. (1))."""
    p = model.plate
    k = np.zeros((len(p["area"]), 3))
    _plates.curvatures(x, p["stencil"], p["coef"], p["const"], p["area"], k)
    return k - p["k0"]


def contract(model, x: np.ndarray, lam: np.ndarray) -> dict:
    """``lam . dg/de`` for every element parameter ``e`` of a linear-law `barhinge.Model`.

    Parameters
    ----------
    model : barhinge.Model
        At its state's percent, its hinge branch reference at the state's branches.
    x : ndarray, shape (n, 3)
        Positions, model units.
    lam : ndarray, shape (n, 3)
        The adjoint vector (model units: quantity per model force).

    Returns
    -------
    dict
        ``"bar_k"``, ``"bar_rest"`` (nb,), ``"hinge_k"``, ``"hinge_target"`` (nh,),
        ``"face_k"`` (nf,), ``"face_rest"`` (nf, 3), ``"loads"`` (n, 3),
        ``"contact_kappa"`` (float; 0 without the contact term), ``"mem_lam"``,
        ``"mem_mu"`` (nm,), ``"plate_moduli"`` (np, 3, 3), ``"plate_coef"`` (np, 3,
        ns), ``"plate_const"`` (np, 3, 3), ``"plate_area"`` (np,) and ``"plate_k0"``
        (np, 3) (empty without the continuum terms): each ``lam . dg/de`` (module
        doc), shaped like its parameter;
        and ``"x0"`` (n, 3), zero: the gradient depends on the rest positions only
        through the element parameters.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    lam = np.ascontiguousarray(lam, dtype=np.float64)
    lengths, theta = _state(model, x)
    db = np.zeros(len(model.bars))
    _bars.directional(x, model.bars, lam, db)
    dh = np.zeros(len(model.hinges))
    _hinges.directional(x, model.hinges, lam, dh)
    df = np.zeros((len(model.faces), 3))
    alpha = np.zeros((len(model.faces), 3))
    _faces.directional(x, model.faces, lam, alpha, df)
    strain, dstrain = _membrane_strain(model, x, lam)
    ah = model.mem_ah
    p = model.plate
    dk = _plate_curvature(model, x)
    gk = np.zeros_like(dk)
    _plates.directional(x, p["stencil"], p["coef"], p["const"], p["area"], lam, gk)
    gk_dk = p["area"][:, None, None] * gk[:, :, None] * dk[:, None, :]
    out = {
        "bar_k": (lengths - model.bar_rest) * db,
        "bar_rest": -model.bar_k * db,
        "hinge_k": (theta - model.hinge_target) * dh,
        "hinge_target": -model.hinge_k * dh,
        "face_k": ((alpha - model.face_rest) * df).sum(axis=1),
        "face_rest": -model.face_k[:, None] * df,
        "loads": -lam,
        "contact_kappa": 0.0,
        "x0": np.zeros_like(x),
        # lam . dg/dlambda' = A0 h tr(E) tr(dE), lam . dg/dmu = 2 A0 h E : dE (module doc)
        "mem_lam": ah * strain[:, :2].sum(axis=1) * dstrain[:, :2].sum(axis=1),
        "mem_mu": 2.0 * ah * (strain[:, 0] * dstrain[:, 0] + strain[:, 1] * dstrain[:, 1]
                              + 2.0 * strain[:, 2] * dstrain[:, 2]),
        # lam . dg/dC'_jl = A0 sym((G lam)_j (k - k0)_l)
        "plate_moduli": 0.5 * (gk_dk + gk_dk.transpose(0, 2, 1)),
        # lam . dg/d(coef, const, A0, k0), the plates' rest shape (rest_geometry_plates (R2))
        **_plate_rest.mixed_partials(x, p, lam),
    }
    if model.contact is not None:
        gc = np.zeros_like(x)
        model.contact.gradient(x, gc)
        out["contact_kappa"] = float(np.sum(gc * lam)) / model.contact.kappa
    return out


def energy_partials(model, x: np.ndarray) -> dict:
    """``dPi/de`` at fixed positions ``x`` (n, 3, model units), keys and shapes of
    :func:`contract`: ``1/2 (l - L)^2``, ``-k (l - L)``, ``1/2 (theta - T)^2``, ``-k (theta - T)``,
    ``1/2 sum_c (alpha - A)^2``, ``-k_t (alpha - A)``, ``-(x - x0)``, ``B = E_c / kappa``,
    ``A0 h tr(E)^2 / 2``, ``A0 h E : E`` (membranes eq. (1)), ``A0 (k - k0) (k - k0)^T / 2``
    (plates eq. (2)) and, for the rest positions in the external work ``-f . (x - x0)``,
    ``f``."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    lengths, theta = _state(model, x)
    alpha = np.zeros((len(model.faces), 3))
    if len(model.faces):
        _faces.rest_angles(x, model.faces, alpha)
    sb = lengths - model.bar_rest
    sh = theta - model.hinge_target
    st = alpha - model.face_rest
    strain, _ = _membrane_strain(model, x, np.zeros_like(x))
    ah = model.mem_ah
    dk = _plate_curvature(model, x)
    out = {
        "bar_k": 0.5 * sb * sb,
        "bar_rest": -model.bar_k * sb,
        "hinge_k": 0.5 * sh * sh,
        "hinge_target": -model.hinge_k * sh,
        "face_k": 0.5 * (st * st).sum(axis=1),
        "face_rest": -model.face_k[:, None] * st,
        "loads": -(x - model.x0),
        "contact_kappa": 0.0,
        "x0": np.array(model.loads, dtype=np.float64),
        "mem_lam": 0.5 * ah * strain[:, :2].sum(axis=1) ** 2,
        "mem_mu": ah * (strain[:, 0] ** 2 + strain[:, 1] ** 2 + 2.0 * strain[:, 2] ** 2),
        "plate_moduli": 0.5 * model.plate["area"][:, None, None] * dk[:, :, None] * dk[:, None, :],
        **_plate_rest.energy_partials(x, model.plate),
    }
    if model.contact is not None:
        out["contact_kappa"] = float(model.contact.energy(x)) / model.contact.kappa
    return out


#: The element parameters of :func:`contract` and :func:`energy_partials`.
ELEMENT_PARAMETERS = ("bar_k", "bar_rest", "hinge_k", "hinge_target", "face_k", "face_rest",
                      "loads", "contact_kappa", "x0", "mem_lam", "mem_mu", "plate_moduli",
                      "plate_coef", "plate_const", "plate_area", "plate_k0")
