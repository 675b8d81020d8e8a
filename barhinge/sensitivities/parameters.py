"""The scene's parameters as functions of the model's element parameters (the chain rule).

`barhinge.sensitivities.elements` gives the total derivative of a quantity with respect to
every element parameter ``e`` (bar stiffness and rest length, hinge stiffness and target,
face stiffness and rest angles, loads, contact stiffness); a scene parameter ``p`` reaches
the quantity only through them, so ``dq/dp = sum_e dq/de de/dp``, with ``de/dp`` written
out here for every ``wrt`` name:

``"fold_targets"`` (n_edges,), radians
    The full target angle ``phi_e`` of every crease (``mesh.fold_angles``): a fold hinge's
    target is ``T_h = percent phi_h`` (`barhinge.Model.set_percent`), so
    ``dT_h/dphi_h = percent``; 0 on edges that carry no fold hinge.
``"percent"`` float
    ``dT_h/dpercent = phi_h`` on fold hinges (facet hinges keep their rest angle).
``"crease_stiffness"`` (n_edges,), model energy per rad^2
    The torsional stiffness ``k_h`` of every fold hinge as the model holds it
    (`barhinge.Model.hinge_k`), whatever the preset; 0 on other edges.
``"loads"`` (n, 3), the preset's force unit
    The scene's nodal loads (`barhinge.Model.loads`).
``"E"``, ``"t"``, ``"nu"``, ``"crease_length_scale"`` float (`barhinge.PhysicalStiffness`)
    From `barhinge.stiffness.rules`: bars ``k = E A / L`` with ``A`` proportional to ``t``
    and, by Filipov et al.'s rule, to ``1 / (1 - nu)`` (the equilateral rule: no ``nu``);
    facet hinges ``k = 6 c_B D |e|^2 / A_e`` and fold hinges ``k = L D / L*``, with
    ``D = E t^3 / (12 (1 - nu^2))``; the face springs' constant ``face`` depends on none.
    So ``dk/dE = k / E`` for bars and hinges, ``dk/dt = k / t`` (bars) and ``3 k / t``
    (hinges), ``dk/dnu = k / (1 - nu)`` (Filipov bars) and ``2 nu k / (1 - nu^2)``
    (hinges), ``dk/dL* = -k / L*`` (fold hinges only).  The contact barrier's
    ``kappa = c k_med dhat^2 / (2 dmin dhat + dhat^2)^2`` (`barhinge.contact.barrier.kappa_for`)
    is proportional to the median bar stiffness, which each of these scales uniformly,
    so ``dkappa/dp = kappa dln(k_bar)/dp``.

    With ``panels="continuum"`` (`barhinge.Model`'s membranes and plates): the membranes'
    ``A0 h lambda'``, ``A0 h mu`` with ``lambda' = E nu / (1 - nu^2)``, ``mu = E / (2 (1 +
    nu))`` (`barhinge.terms.membranes.plane_stress_lame`, ``mem_ah = A0 t``), and the
    plates' condensed moduli ``C' = C - C P C``, ``P = Dg (Dg^T C Dg)^+ Dg^T``, of ``C = D
    [[1, nu, 0], [nu, 1, 0], [0, 0, 2 (1 - nu)]]`` (`barhinge.terms.plates.plate_moduli`,
    `.condensed_moduli`).  The energy is linear in (lambda', mu) and in C', and both are
    proportional to E, the membranes' to t and C' to t^3, so ``E dq/dE`` and ``t dq/dt``
    take ``sum_m (lambda'_m dq/dlambda'_m + mu_m dq/dmu_m)`` and ``sum_M C'_M : dq/dC'_M``
    once and three times (t).  In nu: ``dlambda'/dnu = E (1 + nu^2) / (1 - nu^2)^2``,
    ``dmu/dnu = -E / (2 (1 + nu)^2)`` and, differentiating the condensation (the envelope
    of the minimum over the free slopes, valid with the pseudo-inverse), ``dC'/dnu =
    (I - C P) dC/dnu (I - P C) = C' C^-1 dC/dnu C^-1 C'`` (``C' = C (I - P C)``), with
    ``dC/dnu = 2 nu / (1 - nu^2) C + D [[0, 1, 0], [1, 0, 0], [0, 0, -2]]``.  L* does not
    enter the panels.
``"axial"``, ``"crease"``, ``"facet"``, ``"face"`` float (`barhinge.OrigamiSimulator`)
    ``k_b = axial / L_b``, ``k_h = crease L_h`` (fold) and ``facet L_h`` (facet), ``k_t = face``
    (model units, docs/derivations.md §origami-simulator); kappa proportional to ``axial``.

``"vertices"`` shaped like ``mesh.vertices``, the pattern's length unit
    The flat sheet's node coordinates: every rest length, rest angle and
    length-dependent stiffness moves (`barhinge.sensitivities.rest_geometry`), and the
    continuum panels' rest shapes (the membranes', `barhinge.sensitivities.rest_geometry_panels`;
    the plates', `barhinge.sensitivities.rest_geometry_plates`).

A parameter the scene's preset does not have, or one whose dependence is not written out
(``"t"`` and ``"nu"`` on panel meshes with bars or facet hinges, whose N5B8 bar areas and
spoke hinges follow other powers; ``"vertices"`` where a plate element's patch sits on the
conditioning switch of `barhinge.terms.plates.build_patches`, where it has no derivative),
raises `barhinge.errors.SensitivityError` naming what to use instead.
"""

from __future__ import annotations

import numpy as np

from ..errors import SensitivityError
from ..terms.plates import plate_moduli
from . import rest_geometry

#: Every ``wrt`` name, in the order of the module doc.
NAMES = ("fold_targets", "percent", "crease_stiffness", "loads", "E", "t", "nu",
         "crease_length_scale", "axial", "crease", "facet", "face", "vertices")
#: Names of `barhinge.PhysicalStiffness` / `barhinge.OrigamiSimulator` parameters.
PHYSICAL = ("E", "t", "nu", "crease_length_scale")
ORIGAMI_SIMULATOR = ("axial", "crease", "facet", "face")


def _per_edge(model, values: np.ndarray) -> np.ndarray:
    """Fold-hinge values (nh,) scattered onto the mesh's edges (n_edges,), 0 elsewhere."""
    out = np.zeros(model.mesh.n_edges)
    fold = model.hinge_is_fold
    out[model.hinge_edges[fold]] = values[fold]
    return out


def _hinge_lengths(model) -> np.ndarray:
    """Rest length of every hinge axis (nh,), model units."""
    h = model.hinges
    return np.linalg.norm(model.x0[h[:, 1]] - model.x0[h[:, 0]], axis=1)


def _preset(model, name: str, kind: str):
    """The scene's preset if it is of ``kind`` (a class name), else a `SensitivityError`."""
    preset = model.scene.stiffness
    if type(preset).__name__ != kind:
        other = "barhinge.PhysicalStiffness" if kind == "PhysicalStiffness" else "barhinge.OrigamiSimulator"
        raise SensitivityError(
            f"{model.source}: wrt {name!r} is a parameter of {other}, but the scene's stiffness is "
            f"{type(preset).__name__}; ask for 'crease_stiffness' (per crease, any preset) or fold "
            f"the scene with {other}")
    return preset


def _scaled(model, d: dict, bars, hinges, kappa) -> float:
    """``sum_b dq/dk_b bars_b + sum_h dq/dk_h hinges_h + dq/dkappa kappa``: a scalar parameter
    whose element stiffnesses move by ``bars`` (nb,), ``hinges`` (nh,) and ``kappa`` per unit."""
    out = float(np.dot(d["bar_k"], bars)) + float(np.dot(d["hinge_k"], hinges))
    if model.contact is not None and len(model.bars):
        out += d["contact_kappa"] * kappa
    return out


def _continuum(model, name: str, d: dict, s) -> float:
    """dq/dp of `barhinge.PhysicalStiffness`'s ``"E"``, ``"t"`` or ``"nu"`` through the
    membranes' Lame constants and the plates' condensed moduli (module doc); 0 without
    those terms."""
    cm = model.plate["moduli"]
    dcm = d["plate_moduli"]
    if name in ("E", "t"):
        # sum_e e dq/de: the energy is homogeneous of degree 1 in these coefficients
        membrane = float(np.dot(d["mem_lam"], model.mem_lam) + np.dot(d["mem_mu"], model.mem_mu))
        plate = float(np.sum(dcm * cm))
        # lambda', mu, D proportional to E; mem_ah = A0 t, D = E t^3 / (12 (1 - nu^2))
        return (membrane + plate) / s.E if name == "E" else (membrane + 3.0 * plate) / s.t
    nu = s.nu
    # d/dnu of lambda' = E nu / (1 - nu^2) and of mu = E / (2 (1 + nu)), the same on every face
    membrane = (s.E * (1.0 + nu ** 2) / (1.0 - nu ** 2) ** 2 * float(np.sum(d["mem_lam"]))
                - s.E / (2.0 * (1.0 + nu) ** 2) * float(np.sum(d["mem_mu"])))
    c = plate_moduli(s.D, nu)
    dc = 2.0 * nu / (1.0 - nu ** 2) * c + s.D * np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0],
                                                         [0.0, 0.0, -2.0]])
    ci = np.linalg.inv(c)
    # dC'/dnu = C' C^-1 dC/dnu C^-1 C' per element (module doc)
    dcm_dnu = np.einsum("tij,jk,tkl->til", cm, ci @ dc @ ci, cm)
    return membrane + float(np.sum(dcm * dcm_dnu))


def _physical(model, name: str, d: dict) -> float:
    """dq/dp of a `barhinge.PhysicalStiffness` parameter (module doc)."""
    s = _preset(model, name, "PhysicalStiffness")
    # the N5B8 areas and spokes are bars and facet hinges; the continuum panels on a panel
    # mesh (membranes and plates in place of both) follow the powers of _continuum
    lattice = len(model.bars) > 0 or not model.hinge_is_fold.all()
    if name in ("t", "nu") and lattice and rest_geometry.has_panels(model):
        raise SensitivityError(
            f"{model.source}: wrt {name!r} on a panel mesh (N5B8 / N5B5 panels): the panel bar areas "
            "and spoke hinges depend on it by other powers, not written out; triangulate the "
            "pattern without panels, or ask for 'E' or 'crease_length_scale'")
    kb, kh = model.bar_k, model.hinge_k
    kappa = model.contact.kappa if model.contact is not None else 0.0
    fold = model.hinge_is_fold
    panels = _continuum(model, name, d, s) if name != "crease_length_scale" else 0.0
    if name == "E":
        return _scaled(model, d, kb / s.E, kh / s.E, kappa / s.E) + panels
    if name == "t":
        return _scaled(model, d, kb / s.t, 3.0 * kh / s.t, kappa / s.t) + panels
    if name == "nu":
        dlog_bar = 1.0 / (1.0 - s.nu) if s.bar_area_rule == "filipov" else 0.0
        dlog_d = 2.0 * s.nu / (1.0 - s.nu ** 2)
        return _scaled(model, d, kb * dlog_bar, kh * dlog_d, kappa * dlog_bar) + panels
    # crease_length_scale: fold hinges only
    return _scaled(model, d, np.zeros_like(kb), np.where(fold, -kh / s.crease_length_scale, 0.0), 0.0)


def _origami_simulator(model, name: str, d: dict) -> float:
    """dq/dp of an `barhinge.OrigamiSimulator` parameter (module doc)."""
    s = _preset(model, name, "OrigamiSimulator")
    fold = model.hinge_is_fold
    zero_b, zero_h = np.zeros(len(model.bars)), np.zeros(len(model.hinges))
    if name == "axial":
        kappa = model.contact.kappa / s.axial if model.contact is not None else 0.0
        return _scaled(model, d, 1.0 / model.bar_rest, zero_h, kappa)
    if name == "face":
        return float(d["face_k"].sum())
    per = _hinge_lengths(model)
    return _scaled(model, d, zero_b, np.where(fold if name == "crease" else ~fold, per, 0.0), 0.0)


def chain(model, name: str, d: dict):
    """``dq/dp`` of scene parameter ``name`` from the element derivatives ``d``
    (`barhinge.sensitivities.elements.ELEMENT_PARAMETERS` -> dq/de), shaped like the
    parameter (module doc)."""
    fold = model.hinge_is_fold
    if name == "fold_targets":
        return _per_edge(model, d["hinge_target"] * model.percent)
    if name == "percent":
        return float(np.dot(d["hinge_target"][fold], model.hinge_full[fold]))
    if name == "crease_stiffness":
        return _per_edge(model, d["hinge_k"])
    if name == "loads":
        return np.array(d["loads"], dtype=np.float64)
    if name in PHYSICAL:
        return _physical(model, name, d)
    if name in ORIGAMI_SIMULATOR:
        return _origami_simulator(model, name, d)
    if name == "vertices":
        dim = model.mesh.vertices.shape[1]
        return rest_geometry.pullback(model, d)[:, :dim] * model.scale
    raise SensitivityError(f"{model.source}: unknown wrt {name!r}; use one of " + ", ".join(NAMES))
