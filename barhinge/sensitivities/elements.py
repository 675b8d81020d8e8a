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
    dg/ddmin = (3 g_contact - H_contact x) / dmin
    dg/dlambda'_m = A0 h tr(E) dtr(E)/dx   dg/dmu_m = 2 A0 h E : dE/dx
    dg/dC'_jl = A0 sym(dk_j/dx (k - k0)_l)

and the membranes' rest corners ``X_i`` (through their rest metric and area: ``lam . dg/dX_i``
and ``dPi/dX_i`` at fixed x, ``"mem_rest"`` (nm, 3, 3), `barhinge.terms.membranes.rest_partials`
eqs. (4)-(7); `barhinge.sensitivities.rest_geometry_panels` gathers them onto the nodes).

The contact distance ``dmin`` (the barrier's range ``dhat = DHAT dmin`` with it) enters the
barrier's pairs only through ``d^2 - dmin^2`` and ``2 dmin dhat + dhat^2``, so at fixed kappa
``E_c(a x; a dmin) = a^4 E_c(x; dmin)`` (IPC's barrier is homogeneous of degree 2 in those
two, `barhinge.contact.barrier` eq. 6) and, by Euler's theorem on homogeneous functions,
``x . g_c + dmin dE_c/ddmin = 4 E_c``; differentiated in x, ``H_c x + dmin dg_c/ddmin = 3 g_c``.
That holds while no edge-edge pair is mollified (IPC eq. 17, whose threshold follows the rest
edges; `barhinge.sensitivities.rest_geometry` refuses such states).

(C' symmetric: its nine entries are taken as independent and the derivative symmetrised,
so that contracting it with a symmetric ``dC'`` gives the change of the gradient.)
The plates' other element parameters, their curvature forms ``coef``, ``const``, rest
areas ``A0`` and rest curvatures ``k0`` (what ``"vertices"`` moves), have theirs in
`barhinge.sensitivities.rest_geometry_plates` (eqs. (R2), (R3)).

Bars and hinges under constitutive laws (`barhinge.Model`'s ``bar_law``, ``hinge_law``,
`barhinge.stiffness.laws`) contribute ``U'_b(l_b) dl_b/dx`` and ``-M_h(pi - theta_h)
dtheta_h/dx`` instead, each law evaluated as the Model does it: a bar with ``A = 1`` and
modulus ``E_b = k_b L_b``, a hinge with length 1, stiffness ``k_h`` and rest dihedral
``pi - T_h``.  With the law's partials (`barhinge.stiffness.laws.hinge_law_partials`,
`.bar_law_partials`) and the chain through ``E_b = k_b L_b``:

    dg/dk_b = L_b dU'/dE dl_b/dx           dg/dL_b = (dU'/dL + k_b dU'/dE) dl_b/dx
    dg/dk_h = -dM/dk dtheta_h/dx           dg/dT_h = dM/dtheta0 dtheta_h/dx

(`barhinge.terms.bars.law_partials`, `barhinge.terms.hinges.law_partials`); on the linear
laws these are the lines above.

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


def _membrane_rest(model, x, lam):
    """``dW_m/dX_i`` and ``lam . dg_m/dX_i`` (nm, 3, 3) of every membrane at fixed ``x``, with
    respect to its rest corners (`barhinge.terms.membranes.rest_partials`)."""
    return _membranes.rest_partials(x, model.x0, model.mem_faces, model.mem_ah, model.mem_lam,
                                    model.mem_mu, lam)


def _plate_curvature(model, x):
    """``k - k0`` (np, 3) of the plate elements at ``x`` (`barhinge.terms.plates` eq. (1))."""
    p = model.plate
    k = np.zeros((len(p["area"]), 3))
    _plates.curvatures(x, p["stencil"], p["coef"], p["const"], p["area"], k)
    return k - p["k0"]


def _laws(model, x, lam, out_energy, out_mixed):
    """Overwrite the bar and hinge entries of ``out_energy`` (``dPi/de``) and ``out_mixed``
    (``lam . dg/de``), either may be None, by those of the model's laws (module doc); a model
    without laws on bars (hinges) keeps the linear entries for them."""
    if model._bar_laws:
        nb = len(model.bars)
        rest, k = model.bar_rest, model.bar_k
        e_rest, e_mod, g_rest, g_mod = (np.zeros(nb) for _ in range(4))
        _bars.law_partials(x, model.bars, rest, np.ones(nb), k * rest, model.bar_law,
                           model.bar_law_p[:, 0].copy(), model.bar_law_p[:, 1].copy(), lam,
                           e_rest, e_mod, g_rest, g_mod)
        # E_b = k_b L_b: d/dk_b = L_b d/dE, d/dL_b|k = d/dL|E + k_b d/dE
        for out, dl, de in ((out_energy, e_rest, e_mod), (out_mixed, g_rest, g_mod)):
            if out is not None:
                out["bar_k"] = rest * de
                out["bar_rest"] = dl + k * de
    if model._hinge_laws:
        nh = len(model.hinges)
        e_k, e_rest, g_k, g_rest = (np.zeros(nh) for _ in range(4))
        _hinges.law_partials(x, model.hinges, model.hinge_state, np.pi - model.hinge_target,
                             model.hinge_k, np.ones(nh), model.hinge_law,
                             model.hinge_law_p[:, 0].copy(), model.hinge_law_p[:, 1].copy(), lam,
                             e_k, e_rest, g_k, g_rest)
        # theta0 = pi - T_h: d/dT_h = -d/dtheta0
        for out, dk, dr in ((out_energy, e_k, e_rest), (out_mixed, g_k, g_rest)):
            if out is not None:
                out["hinge_k"] = dk
                out["hinge_target"] = -dr


def contract(model, x: np.ndarray, lam: np.ndarray) -> dict:
    """``lam . dg/de`` for every element parameter ``e`` of a `barhinge.Model`, its bar and
    hinge laws included.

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
        ``"contact_kappa"``, ``"contact_dmin"`` (floats; 0 without the contact term),
        ``"mem_lam"``, ``"mem_mu"`` (nm,), ``"plate_moduli"`` (np, 3, 3), ``"mem_rest"``
        (nm, 3, 3: per membrane corner and component), ``"plate_coef"`` (np, 3, ns),
        ``"plate_const"`` (np, 3, 3), ``"plate_area"`` (np,) and ``"plate_k0"`` (np, 3)
        (empty without the continuum terms): each ``lam . dg/de`` (module doc), shaped
        like its parameter;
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
    _, mem_rest = _membrane_rest(model, x, lam)
    out = {
        "bar_k": (lengths - model.bar_rest) * db,
        "bar_rest": -model.bar_k * db,
        "hinge_k": (theta - model.hinge_target) * dh,
        "hinge_target": -model.hinge_k * dh,
        "face_k": ((alpha - model.face_rest) * df).sum(axis=1),
        "face_rest": -model.face_k[:, None] * df,
        "loads": -lam,
        "contact_kappa": 0.0,
        "contact_dmin": 0.0,
        "x0": np.zeros_like(x),
        # lam . dg/dlambda' = A0 h tr(E) tr(dE), lam . dg/dmu = 2 A0 h E : dE (module doc)
        "mem_lam": ah * strain[:, :2].sum(axis=1) * dstrain[:, :2].sum(axis=1),
        "mem_mu": 2.0 * ah * (strain[:, 0] * dstrain[:, 0] + strain[:, 1] * dstrain[:, 1]
                              + 2.0 * strain[:, 2] * dstrain[:, 2]),
        # lam . dg/dC'_jl = A0 sym((G lam)_j (k - k0)_l)
        "plate_moduli": 0.5 * (gk_dk + gk_dk.transpose(0, 2, 1)),
        "mem_rest": mem_rest,
        # lam . dg/d(coef, const, A0, k0), the plates' rest shape (rest_geometry_plates (R2))
        **_plate_rest.mixed_partials(x, p, lam),
    }
    if model.contact is not None:
        gc = np.zeros_like(x)
        model.contact.gradient(x, gc)
        out["contact_kappa"] = float(np.sum(gc * lam)) / model.contact.kappa
        # lam . dg/ddmin = lam . (3 g_c - H_c x) / dmin (module doc, Euler)
        hx = (model.contact.hessian(x, model.n_nodes) @ x.reshape(-1)).reshape(-1, 3)
        out["contact_dmin"] = float(np.sum(lam * (3.0 * gc - hx))) / model.contact.dmin
    _laws(model, x, lam, None, out)
    return out


def energy_partials(model, x: np.ndarray) -> dict:
    """``dPi/de`` at fixed positions ``x`` (n, 3, model units), keys and shapes of
    :func:`contract`: ``1/2 (l - L)^2``, ``-k (l - L)``, ``1/2 (theta - T)^2``, ``-k (theta - T)``,
    ``1/2 sum_c (alpha - A)^2``, ``-k_t (alpha - A)``, ``-(x - x0)``, ``B = E_c / kappa``,
    ``(4 E_c - x . g_c) / dmin`` (module doc, Euler),
    ``A0 h tr(E)^2 / 2``, ``A0 h E : E`` (membranes eq. (1)), ``A0 (k - k0) (k - k0)^T / 2``
    (plates eq. (2)), the membranes' ``dW/dX_i`` (membranes eq. (4)) and, for the rest
    positions in the external work ``-f . (x - x0)``, ``f``; the bars' and hinges' under a
    law by `_laws`."""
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
        "contact_dmin": 0.0,
        "x0": np.array(model.loads, dtype=np.float64),
        "mem_lam": 0.5 * ah * strain[:, :2].sum(axis=1) ** 2,
        "mem_mu": ah * (strain[:, 0] ** 2 + strain[:, 1] ** 2 + 2.0 * strain[:, 2] ** 2),
        "plate_moduli": 0.5 * model.plate["area"][:, None, None] * dk[:, :, None] * dk[:, None, :],
        "mem_rest": _membrane_rest(model, x, np.zeros_like(x))[0],
        **_plate_rest.energy_partials(x, model.plate),
    }
    if model.contact is not None:
        energy = float(model.contact.energy(x))
        gc = np.zeros_like(x)
        model.contact.gradient(x, gc)
        out["contact_kappa"] = energy / model.contact.kappa
        out["contact_dmin"] = (4.0 * energy - float(np.sum(x * gc))) / model.contact.dmin
    _laws(model, x, np.zeros_like(x), out, None)
    return out


#: The element parameters of :func:`contract` and :func:`energy_partials`.
ELEMENT_PARAMETERS = ("bar_k", "bar_rest", "hinge_k", "hinge_target", "face_k", "face_rest",
                      "loads", "contact_kappa", "contact_dmin", "x0", "mem_lam", "mem_mu",
                      "plate_moduli", "mem_rest", "plate_coef", "plate_const", "plate_area",
                      "plate_k0")
