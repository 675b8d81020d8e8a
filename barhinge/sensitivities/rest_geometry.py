"""The element parameters as functions of the flat sheet's node coordinates (``"vertices"``).

Moving a rest node ``X_i`` moves every element parameter of the elements around it
(`barhinge.sensitivities.elements`), and the rest positions themselves:

* rest lengths ``L_b = |X_j - X_i|``: ``dL_b/dX_j = -dL_b/dX_i = (X_j - X_i) / L_b``;
* rest corner angles ``A_tc`` of the face springs: the corner-angle gradient of
  `barhinge.terms.faces.add_gradient` evaluated at the rest state;
* rest angles of facet hinges (their targets): the fold-angle gradient of
  `barhinge.terms.dihedral.add_gradient` at the rest state (on a flat sheet it is normal
  to the sheet, so it vanishes in the plane);
* stiffnesses (`barhinge.stiffness.rules`): Origami Simulator's ``k_b = axial / L_b``,
  ``k_h = crease L_h`` or ``facet L_h``; `barhinge.PhysicalStiffness`'s ``k_b = E A_b / L_b``
  with ``A_b = sum_t c S_t / P_t`` over the triangles on bar b (Filipov et al.'s
  ``c = 2 t / (1 - nu)``, the equilateral rule's ``c = 3 t``; ``S_t`` area, ``P_t``
  perimeter), fold hinges ``k = L D / L*`` and facet hinges ``k = 6 c_B f D L^2 / A_e``
  (``A_e`` the two triangles' area, ``f`` the facet factor).  A triangle's area gradient
  is ``dS/dX_a = n x (X_c - X_b) / 2`` (and cyclically), ``n`` its unit normal;
* the rest positions ``x0`` (the quantities' and the energy's explicit dependence) and the
  positions the scene's supports prescribe, ``x0 + u`` (their effect through ``K_fc``
  is added by `barhinge.sensitivities.adjoint`).

The face springs' constant, the fold hinges' full targets and the loads do not depend on
the rest geometry.  Origami Simulator's normalised frame (centre and radius of the bounding
sphere, set by the extreme nodes) and the contact barrier's stiffness (the median bar
stiffness) are not differentiated: such scenes raise `barhinge.errors.SensitivityError`,
as do panel meshes (N5B8 areas and spokes) and the continuum membranes (the rest shapes of
their elements, `barhinge.terms.membranes.rest_shape`).  The plate elements' rest shapes
(`barhinge.terms.plates.build_patches`: curvature forms, rest areas and curvatures,
condensed moduli) are differentiated in `barhinge.sensitivities.rest_geometry_plates`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import SensitivityError
from ..terms import dihedral as _dihedral
from ..terms import faces as _faces
from . import rest_geometry_plates as _plate_rest


@njit(cache=True)
def face_angle_pullback(x, faces, w, out):
    """Add ``sum_tc w_tc dalpha_tc/dx`` into ``out`` (n, 3); ``w`` (nf, 3) per corner."""
    for t in range(faces.shape[0]):
        a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
        fr = _faces.frame(x, a, b, c)
        if fr[0]:
            _faces.add_gradient(out, a, b, c, w[t, 0], w[t, 1], w[t, 2], fr)


@njit(cache=True)
def hinge_angle_pullback(x, hinges, w, out):
    """Add ``sum_h w_h dtheta_h/dx`` into ``out`` (n, 3); ``w`` (nh,)."""
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fr = _dihedral.frame(x, u, v, wl, wr)
        if fr[0] and w[h] != 0.0:
            _dihedral.add_gradient(out, u, v, wl, wr, w[h], fr)


def _length_pullback(x, pairs, w, out):
    """Add ``sum_b w_b d|x_j - x_i|/dx`` into ``out`` (n, 3) for node pairs (m, 2)."""
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    u = w[:, None] * d / np.linalg.norm(d, axis=1)[:, None]
    np.add.at(out, pairs[:, 1], u)
    np.add.at(out, pairs[:, 0], -u)


def _triangle_area(x, tri):
    """Areas (m,) and their gradients (m, 3, 3) (corner, component) of triangles (m, 3)."""
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    normal = np.cross(b - a, c - a)
    area2 = np.linalg.norm(normal, axis=1)
    n = normal / area2[:, None]
    grad = 0.5 * np.stack([np.cross(n, c - b), np.cross(n, a - c), np.cross(n, b - a)], axis=1)
    return 0.5 * area2, grad


def _scatter(out, tri, weights, grad):
    """Add ``weights (m,) x grad (m, k, 3)`` onto the nodes ``tri`` (m, k) of ``out``."""
    for corner in range(tri.shape[1]):
        np.add.at(out, tri[:, corner], weights[:, None] * grad[:, corner])


def _edge_index(edges, tri, n):
    """Index into ``edges`` (m, 2) of the sides (a, b), (b, c), (c, a) of every triangle (nt, 3)."""
    key = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
    order = np.argsort(key)
    sides = np.stack([tri, np.roll(tri, -1, axis=1)], axis=2)  # (nt, 3, 2)
    want = sides.min(axis=2) * n + sides.max(axis=2)
    return order[np.searchsorted(key[order], want)]


def _physical_bars(model, x, w, out, s):
    """``k_b = E A_b / L_b`` of `barhinge.PhysicalStiffness` (module doc), weights ``w`` (nb,)."""
    tri = np.asarray(model.mesh.faces, dtype=np.int64).reshape(-1, 3)
    edges = model.bars
    t_edges = _edge_index(edges, tri, model.n_nodes)
    rest = model.bar_rest
    c = 2.0 * s.t / (1.0 - s.nu) if s.bar_area_rule == "filipov" else 3.0 * s.t
    area, g_area = _triangle_area(x, tri)
    perim = rest[t_edges].sum(axis=1)
    # dk_b = E dA_b / L_b - k_b dL_b / L_b, dA_b = sum_t c (dS_t / P_t - S_t dP_t / P_t^2)
    w_t = (w[t_edges] * s.E / rest[t_edges]).sum(axis=1)
    _scatter(out, tri, c * w_t / perim, g_area)
    w_p = -c * w_t * area / perim ** 2
    _length_pullback(x, np.concatenate([edges[t_edges[:, k]] for k in range(3)]),
                     np.tile(w_p, 3), out)
    _length_pullback(x, edges, -w * model.bar_k / rest, out)


def _physical_facets(model, x, w, out):
    """Facet hinges ``k = C L^2 / (A_l + A_r)`` (module doc), weights ``w`` (nh,) on them."""
    h = model.hinges
    k = model.hinge_k
    length = np.linalg.norm(x[h[:, 1]] - x[h[:, 0]], axis=1)
    _length_pullback(x, h[:, :2], 2.0 * w * k / length, out)
    a_l, g_l = _triangle_area(x, h[:, [0, 1, 2]])
    a_r, g_r = _triangle_area(x, h[:, [0, 1, 3]])
    coef = -w * k / (a_l + a_r)
    _scatter(out, h[:, [0, 1, 2]], coef, g_l)
    _scatter(out, h[:, [0, 1, 3]], coef, g_r)


def has_panels(model) -> bool:
    """Whether the model's mesh has multi-triangle panels (`barhinge.meshing.panels`)."""
    panel = model.mesh.metadata.get("barhinge:face_panel")
    return panel is not None and len(panel) > 0 and int(np.bincount(np.asarray(panel)).max()) > 1


def pullback(model, d: dict) -> np.ndarray:
    """``dq/dX`` (n, 3, model units) from the element derivatives ``d`` (module doc), the
    supports' prescribed positions ``d["prescribed"]`` included."""
    preset = model.scene.stiffness
    kind = type(preset).__name__
    if kind == "OrigamiSimulator" and preset.normalise:
        raise SensitivityError(
            f"{model.source}: wrt 'vertices' under OrigamiSimulator's normalised frame (its "
            "centre and radius follow the extreme nodes) is not written out; use "
            "OrigamiSimulator(normalise=False) or PhysicalStiffness")
    if kind not in ("OrigamiSimulator", "PhysicalStiffness"):
        raise SensitivityError(f"{model.source}: wrt 'vertices' of a {kind} preset is not written out")
    if model.contact is not None:
        raise SensitivityError(f"{model.source}: wrt 'vertices' with the contact term (its stiffness "
                               "follows the median bar) is not written out; drop 'contact'")
    if "membranes" in model.continuum_terms:
        raise SensitivityError(
            f"{model.source}: wrt 'vertices' with the continuum panel term 'membranes' is not "
            "written out: the rest shapes of the membrane elements (shape-function gradients, "
            "rest areas) are not differentiated; ask for E, t, nu, crease_length_scale, "
            "fold_targets, percent or loads, or fold the scene with panels='filipov'")
    if has_panels(model):
        raise SensitivityError(f"{model.source}: wrt 'vertices' on a panel mesh (N5B8 areas and "
                               "spokes) is not written out; triangulate without panels")
    x = np.ascontiguousarray(model.x0)
    out = np.asarray(d["x0"], dtype=np.float64) + np.asarray(d["prescribed"], dtype=np.float64)
    out = np.array(out, dtype=np.float64).reshape(-1, 3)
    _length_pullback(x, model.bars, d["bar_rest"], out)
    face_angle_pullback(x, model.faces, np.ascontiguousarray(d["face_rest"]), out)
    fold = model.hinge_is_fold
    hinge_angle_pullback(x, model.hinges, np.where(fold, 0.0, d["hinge_target"]), out)
    if "panel_bending" in model.terms:
        faces, across, D, nu = model.plate_inputs
        _plate_rest.pullback(x, faces, across, D, nu, model.plate["stencil"], d, out, model.source)
    wk = d["hinge_k"]
    if kind == "OrigamiSimulator":
        _length_pullback(x, model.bars, -d["bar_k"] * model.bar_k / model.bar_rest, out)
        length = np.linalg.norm(x[model.hinges[:, 1]] - x[model.hinges[:, 0]], axis=1)
        _length_pullback(x, model.hinges[:, :2], wk * model.hinge_k / length, out)
        return out
    if len(model.bars):
        _physical_bars(model, x, d["bar_k"], out, preset)
    length = np.linalg.norm(x[model.hinges[:, 1]] - x[model.hinges[:, 0]], axis=1)
    _length_pullback(x, model.hinges[:, :2], np.where(fold, wk * model.hinge_k / length, 0.0), out)
    _physical_facets(model, x, np.where(fold, 0.0, wk), out)
    return out
