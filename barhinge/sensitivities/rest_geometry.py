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
the rest geometry.

Contact (`barhinge.contact.barrier`): its pairs are locally constant and its energy depends
on the positions, not on the rest nodes, except through the stiffness
``kappa = kappa_for(k_med, dmin, dhat)``, proportional to the median bar stiffness ``k_med``
(`numpy.median`: the middle one of an odd count, the mean of the two middle ones of an even
count), so ``dkappa/dX = kappa / k_med dk_med/dX`` with ``dk_med/dX`` that of the middle
bar(s): a weight ``dq/dkappa kappa / k_med`` (halved for an even count) on their stiffness.
Where another bar's stiffness ties with a middle one (to `TIE` relative; equal bars of a
regular pattern), the median has only one-sided derivatives, and so has the equilibrium:
refused.  So is a state with a mollified edge-edge pair (two nearly parallel edges, IPC
eq. 17: its threshold follows the rest edges, not differentiated here), and contact on a
scene without the ``"bars"`` term (whose median is of bars the model does not hold).

Origami Simulator's normalised frame (`barhinge.OrigamiSimulator.frame`): model positions
``X = (P - c) s`` of the pattern's ``P``, with ``c`` the bounding box's centre,
``c_k = (max_i P_ik + min_i P_ik) / 2``, and ``s = 1 / R``, ``R = max_i |P_i - c|`` the bounding
sphere's radius.  With ``frame="follow"`` (`barhinge.sensitivity`) the derivative goes
through the frame, as a refold of the moved pattern does: at fixed ``X`` the quantity still
depends on ``c`` and ``s`` through

* the automatic supports, held at the result's positions in pattern units, so at
  ``x_h = (p_h - c) s`` in the model: ``dx_h = -s dc + x_h ds / s``;
* the supports' prescribed displacements, ``u s``, and the contact distance,
  ``dmin = thickness s`` (``dkappa/ddmin = -2 kappa / dmin``, and the barrier's own
  ``dq/ddmin`` of `barhinge.sensitivities.elements`);
* a quantity in pattern units (`barhinge.sensitivities.quantities`), ``x / s + c``.

So ``dq = sum_i dq/dX_i . dX_i + A . dc + B ds`` with ``dX_i = s dP_i - s dc + X_i ds / s``,
and ``dc_k = (dP_(max_k),k + dP_(min_k),k) / 2``, ``ds = -s^2 u . (dP_m - dc)`` with ``m``
the farthest node, ``u = (P_m - c) / R``: the derivative flows to the extreme nodes.  Where
two nodes tie for a bounding-box extreme or for the farthest (to `TIE` of the radius; any
rectangular sheet) the frame, hence the equilibrium in pattern units, has only one-sided
derivatives there: refused, naming the nodes; ``frame="held"`` gives the derivative with
``c`` and ``s`` held at the result's (the model of the result's frame with its rest nodes
moved: what a refold of ``(P - c) s`` with ``normalise=False`` differentiates).

Panel meshes with bars or facet hinges (N5B8 areas and spokes) raise
`barhinge.errors.SensitivityError`; on a panel mesh without bars and facet hinges nothing
depends on the panels.  The continuum panels' rest shapes are differentiated beside: the
membranes' in `barhinge.sensitivities.rest_geometry_panels`, the plate elements'
(`barhinge.terms.plates.build_patches`: curvature forms, rest areas and curvatures,
condensed moduli) in `barhinge.sensitivities.rest_geometry_plates`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import SensitivityError
from ..terms import dihedral as _dihedral
from ..terms import faces as _faces
from . import rest_geometry_panels
from . import rest_geometry_plates as _plate_rest

#: Relative gap below which two bar stiffnesses (the median) or two extreme coordinates or
#: radii (the normalised frame) are taken to tie (module doc): rounding of equal lengths.
TIE = 1e-9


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


def _median_weights(model) -> np.ndarray:
    """``dk_med/dk_b`` (nb,) of the median bar stiffness (module doc): 1 on the middle bar of an
    odd count, 1/2 on the two middle ones of an even count; refuses a tie at the median."""
    k = model.bar_k
    n = len(k)
    order = np.argsort(k, kind="stable")
    ks = k[order]
    mid = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    # a neighbour of the middle rank(s) at the same stiffness could take its place
    for lo, hi in ((mid[0] - 1, mid[0]), (mid[-1], mid[-1] + 1)):
        if 0 <= lo and hi < n and ks[hi] - ks[lo] <= TIE * ks[hi]:
            raise SensitivityError(
                f"{model.source}: wrt 'vertices' with the contact term: its stiffness follows the "
                f"median bar stiffness, and bars {int(order[lo])} and {int(order[hi])} tie there "
                f"({ks[lo]:.12g}, {ks[hi]:.12g}), where the median has only one-sided derivatives; "
                "move a vertex off the tie (equal bars of a regular pattern), or drop 'contact'")
    w = np.zeros(n)
    w[order[mid]] = 1.0 / len(mid)
    return w


def _contact_bar_weights(model, d) -> np.ndarray:
    """``dq/dkappa dkappa/dk_b`` (nb,): the contact stiffness's share of the bar weights
    (module doc), after refusing what is not differentiated (module doc)."""
    term = model.contact
    if not len(model.bars):
        raise SensitivityError(f"{model.source}: wrt 'vertices' with the contact term on a scene "
                               "without 'bars' (the barrier's stiffness follows the median bar) is "
                               "not written out; add 'bars' to the terms")
    x = np.ascontiguousarray(d["state"])
    mesh = term.mesh
    for pair in term.collisions(x).ee_collisions:
        a0, a1, b0, b1 = (x[i] for i in pair.vertex_ids(mesh.edges, mesh.faces))
        cross = np.cross(a1 - a0, b1 - b0)
        if float(cross @ cross) < pair.eps_x:
            raise SensitivityError(
                f"{model.source}: wrt 'vertices' with the contact term: edges {pair.edge0_id} and "
                f"{pair.edge1_id} of the contact set are nearly parallel, where IPC's mollifier "
                "(its threshold follows the rest edge lengths) is not differentiated; ask for "
                "another parameter, or fold to a state whose layers' edges cross")
    k_med = float(np.median(model.bar_k))
    return d["contact_kappa"] * term.kappa / k_med * _median_weights(model)


def _unique_extreme(model, values, what: str, scale: float) -> int:
    """The node at the largest of ``values`` (n,), refusing a tie (to `TIE` x ``scale``)."""
    i = int(np.argmax(values))
    ties = np.flatnonzero(values >= values[i] - TIE * scale)
    if ties.size > 1:
        raise SensitivityError(
            f"{model.source}: wrt 'vertices' through OrigamiSimulator's normalised frame: nodes "
            f"{', '.join(map(str, ties[:4].tolist()))}{' ...' if ties.size > 4 else ''} tie for "
            f"{what}, so the frame (its centre and radius) has only one-sided derivatives there; "
            "ask for frame='held' (the centre and radius held), or fold with "
            "OrigamiSimulator(normalise=False)")
    return i


def _frame_pullback(model, d, g) -> np.ndarray:
    """``dq/dP`` (n, 3, pattern units) through the normalised frame, less its ``s dq/dX`` part,
    from ``g`` = dq/dX (n, 3, model units) at the frame held (module doc)."""
    s = model.scale
    X, x, q = model.x0, d["state"], d["quantity"]
    held = d["held"]
    # dq = A . dc + B ds at fixed X (module doc)
    a = -s * g.sum(axis=0) - s * held.sum(axis=0)
    b = (float(np.sum(g * X)) + float(np.sum(held * x))
         + float(np.sum(d["prescribed"] * model.prescribed))) / s
    if q.pattern_units:
        dx0 = np.asarray(q.de.get("x0", 0.0))
        a = a + s * (q.dx + dx0).sum(axis=0)
        b -= (float(np.sum(q.dx * x)) + float(np.sum(dx0 * X))) / s
    if model.contact is not None:
        # dmin = thickness s, kappa proportional to dmin^-2
        b += (model.contact.dmin * d["contact_dmin"] - 2.0 * model.contact.kappa * d["contact_kappa"]) / s
    P = model.to_pattern_units(X)
    c = model.center
    radius = 1.0 / s
    dist = np.linalg.norm(P - c, axis=1)
    m = _unique_extreme(model, dist, "the farthest from the centre (the radius)", radius)
    u = (P[m] - c) / radius
    # ds = -s^2 u . (dP_m - dc): A . dc + B ds = (A + B s^2 u) . dc - B s^2 u . dP_m
    a_eff = a + b * s * s * u
    out = np.zeros_like(g)
    out[m] -= b * s * s * u
    for k in range(model.mesh.vertices.shape[1]):
        for sign, what in ((1.0, "largest"), (-1.0, "smallest")):
            i = _unique_extreme(model, sign * P[:, k], f"the {what} {'xyz'[k]}", radius)
            out[i, k] += 0.5 * a_eff[k]
    return out


def has_panels(model) -> bool:
    """Whether the model's mesh has multi-triangle panels (`barhinge.meshing.panels`)."""
    panel = model.mesh.metadata.get("barhinge:face_panel")
    return panel is not None and len(panel) > 0 and int(np.bincount(np.asarray(panel)).max()) > 1


def pullback(model, d: dict) -> np.ndarray:
    """``dq/dX`` (n, 3, model units) from the element derivatives ``d`` (module doc), the
    supports' prescribed positions ``d["prescribed"]`` included.

    ``d`` also holds what `barhinge.sensitivities.adjoint.sensitivity` adds for
    ``"vertices"``: ``"held"`` (n, 3) (``dq/dx_c - lam . K_fc`` on the automatic supports),
    ``"state"`` (n, 3, model units), ``"quantity"`` (its
    `barhinge.sensitivities.quantities.Quantity`) and ``"frame"``.  Under the normalised
    frame followed, the frame's part is added as its model-unit equivalent (times
    ``model.scale`` it is ``dq/dP``, module doc)."""
    preset = model.scene.stiffness
    kind = type(preset).__name__
    if kind not in ("OrigamiSimulator", "PhysicalStiffness"):
        raise SensitivityError(f"{model.source}: wrt 'vertices' of a {kind} preset is not written out")
    lattice = len(model.bars) > 0 or not model.hinge_is_fold.all()
    if lattice and has_panels(model):
        raise SensitivityError(f"{model.source}: wrt 'vertices' on a panel mesh (N5B8 areas and "
                               "spokes) is not written out; triangulate without panels")
    x = np.ascontiguousarray(model.x0)
    out = np.asarray(d["x0"], dtype=np.float64) + np.asarray(d["prescribed"], dtype=np.float64)
    out = np.array(out, dtype=np.float64).reshape(-1, 3)
    _length_pullback(x, model.bars, d["bar_rest"], out)
    if "membranes" in model.continuum_terms:
        rest_geometry_panels.membrane_pullback(model, d, out)
    face_angle_pullback(x, model.faces, np.ascontiguousarray(d["face_rest"]), out)
    fold = model.hinge_is_fold
    hinge_angle_pullback(x, model.hinges, np.where(fold, 0.0, d["hinge_target"]), out)
    if "panel_bending" in model.terms:
        faces, across, D, nu = model.plate_inputs
        _plate_rest.pullback(x, faces, across, D, nu, model.plate["stencil"], d, out, model.source)
    wk = d["hinge_k"]
    wb = d["bar_k"] if model.contact is None else d["bar_k"] + _contact_bar_weights(model, d)
    length = np.linalg.norm(x[model.hinges[:, 1]] - x[model.hinges[:, 0]], axis=1)
    if kind == "OrigamiSimulator":
        _length_pullback(x, model.bars, -wb * model.bar_k / model.bar_rest, out)
        _length_pullback(x, model.hinges[:, :2], wk * model.hinge_k / length, out)
        if preset.normalise and d["frame"] == "follow":
            # chain multiplies by the scale: the frame's part in model units (module doc)
            out += _frame_pullback(model, d, out) / model.scale
        return out
    if len(model.bars):
        _physical_bars(model, x, wb, out, preset)
    _length_pullback(x, model.hinges[:, :2], np.where(fold, wk * model.hinge_k / length, 0.0), out)
    _physical_facets(model, x, np.where(fold, 0.0, wk), out)
    return out
