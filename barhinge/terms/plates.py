"""Panel bending on node positions: a rotation-free Morley-type plate triangle.

Curvature of a triangle.  Each triangle M of a panel has one constant
curvature k, taken, as in Morley's triangle, from the slopes at its edge
midpoints by the divergence theorem (the boundary integral of the Basic Plate
Triangle of Onate & Zarate, IJNME 47 (2000) 557-603, eq. 14):

    k = (1 / A) sum_edges l_e sym(g_e (x) n_e),   g_e = theta_e n_e + tau_e t_e,   (6)

with ``n_e``, ``t_e`` the edge's outward normal and tangent in M's rest frame
(`barhinge.terms.membranes.rest_shape`), ``tau_e = (w_k - w_j) / l_e`` the
tangential slope (exact for a quadratic w: its midpoint value is the chord's)
and ``theta_e`` the normal slope at the midpoint.  Where Morley carries
theta_e as an unknown, this term has none: theta_e is the mean, over the two
triangles of the edge, of the normal slope of the quadratic interpolating w on
each triangle's six-node patch (the triangle and the far vertices of its three
edge neighbours; the patch quadratic of Phaal & Calladine, IJNME 35 (1992)
955-977, and of the EBST of Flores & Onate, CMAME 194 (2005) 907-932).  In
rest coordinates ``y`` and the basis ``(1, y1, y2, y1^2/2, y1 y2, y2^2/2)``
the 6 x 6 interpolation matrix V is invertible unless the six points lie on
one conic (refused, naming the face).  Every ingredient is exact for a
quadratic w, so (6) reproduces a constant curvature exactly on any
triangulation (the patch test; tests/test_plates.py).  Why the mean and not
one patch: the six-node curvature alone (``V^-1``'s second-derivative rows)
is blind, on a union-jack mesh, to the checkerboard field of its degree-4
nodes, which it reads as a uniform mean curvature -2 / h^2; the plate then
converges 70 % too soft (measured).  The mean of the two patches' slopes
sends that field to a twist of alternating sign and zero mean curvature, and
the plate converges to Kirchhoff at O(h^2) (benchmarks/panel_bending.py).

As linear forms in the nodal values, (6) is ``k_j = sum_s c_js w_s`` on a
stencil of 12 nodes inside a panel (the triangle, its neighbours' far vertices
and theirs), more near its edges (eq. 7).

Large rotations.  The curvature is the second derivative of the position
field along the normal of M (Onate & Flores' Basic Shell Triangle, CMAME 194
(2005) 2406-2443): with ``X_j = sum_s c_js x_s + const_j`` (3-vectors)

    k_j = w . X_j / (2 A0),   w = (x_b - x_a) x (x_c - x_a),             (1)

the normal scaled by the area stretch ``|w| / (2 A0)`` instead of
normalised.  For bending without stretch (the plate's regime, and the
panels' in folding) this is the BST curvature; under a membrane strain eps
it differs by O(eps k).  In return (1) is a polynomial in x (cubic), so the
gradient and Hessian are exact and short, and a rigid motion leaves k
unchanged (the forms annihilate constants: ``sum_s c_js = 0``).  The energy is
Kirchhoff's (Timoshenko & Woinowsky-Krieger, ch. 4, eq. 114)

    W_M = A0 / 2 (k - k0)^T C (k - k0),
    C = D [[1, nu, 0], [nu, 1, 0], [0, 0, 2 (1 - nu)]],                  (2)

for ``k = (k_11, k_22, k_12)``, k0 the rest curvature (zero on a flat panel).

Edges where the patch stops.  A panel bends as a plate; a crease folds as the
fold hinge, so a patch never crosses a crease, a cut or the sheet's border
(`edge_neighbours`).  On such an edge of M:

* free rotation (`FREE`: free and simply supported edges, creases, cuts):
  theta_e is an unknown of M alone.  It enters k only along the column
  ``d = (l/A) (n1^2, n2^2, n1 n2)``, so minimising (2) over it condenses C to
  ``C' = C - C d (d^T C d)^-1 d^T C`` (several such edges: the matrix
  ``[d ...]`` in place of d) with ``C' d = 0``: the natural condition
  M_nn = 0 of the edge, Morley's free slope.  A simply supported edge is
  this plus w = 0 on its nodes (the scene's supports); a free edge leaves
  them free.
* clamped (`CLAMPED`): theta_e is held at its rest value; in (1) the slope
  vector ``dx/dn`` is the rest in-plane normal, a constant in ``const``.

The slope theta_e of an interior edge uses the patch quadratics that exist
(a patch that stops at an edge has none; one is enough, it is exact).  Where
neither triangle of the edge has a complete patch (along a border, next to a
crease) both take the least-squares quadratic on the nodes within two edge
steps of the pair (eq. 7, `_pair_quadratic`): exact for a quadratic, and the
same slope seen from both sides, which keeps the sum of the element curvatures
a boundary integral (the discrete equilibrium of a constant moment: the
anticlastic field of a free plate is in equilibrium to round-off,
tests/test_plates.py).  Completing each triangle's patch by its own ghosts
there instead left a residual of D (1 - nu^2) kappa on the free edge nodes of
a union-jack sheet (measured).  Only a panel too small for any quadratic
(fewer than six nodes, e.g. a quad split in two) falls back to M's patch
completed by ghosts at ``Y_j + Y_k - Y_i`` across each edge (j, k) where it
stops, opposite corner i: ``x_g = x_j + x_k - x_i`` (odd about the edge
midpoint) for free rotation, ``x_g = x_i + Y_g - Y_i`` (even) for a clamped
edge (eq. 8, `_ghost_quadratic`).

Limits (measured, benchmarks/hinged_strip_panels.py, cross_check_panels.py).
At a crease the fold hinge measures the rotation between the two edge
triangles' planes while the plate's own edge slope is free (condensed): the
two differ by O(h kappa), so a strip hinged across a crease converges only at
O(h) (compliance -8.9 %, -4.7 %, -2.5 % on 16x4, 32x8, 64x16 cells, where the
Filipov panels reach +0.4 %).  A panel of fewer than six nodes (a quad in two
triangles) has only the ghost patch (eq. 8), a single-triangle panel no
bending at all (all three slopes free, C' = 0): such panels need meshing
finer before this term is a plate.

Derivatives.  With ``p = x_b - x_a``, ``q = x_c - x_a``, ``f_j = w . X_j =
p . (q x X_j)``:

    df_j = dp . (q x X_j) + dq . (X_j x p) + w . dX_j,                   (3)
    d2f_j: H_pq = -[X_j]x, H_pX = [q]x, H_qX = -[p]x (and transposes),   (4)

(``[v]x`` the cross-product matrix), mapped to the stencil by
``dp = dx_b - dx_a``, ``dq = dx_c - dx_a``, ``dX_j = sum_s c_js dx_s``.  With
``m = A0 C' (k - k0)`` and ``G_j = grad k_j``:

    grad W = sum_j m_j G_j,   Hess W = A0 G^T C' G + sum_j m_j Hess k_j.   (5)

Array layout: ``stencil`` (nt, ns) int (slots 0, 1, 2 the triangle's corners
a, b, c; a slot without a node holds node a with coefficient 0); ``coef``
(nt, 3, ns); ``const`` (nt, 3, 3) the constant part of X_j; ``moduli``
(nt, 3, 3) C' (force x length); ``area`` (nt,) A0; ``k0`` (nt, 3) (1 / length).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import SceneError, where
from .assembly import stencil_pattern
from .membranes import rest_shape

#: Edge codes of ``across``: the patch stops with free rotation / with a clamped slope.
FREE = -1
CLAMPED = -2


def plate_moduli(D: float, nu: float) -> np.ndarray:
    """The bending moduli C of (2), (3, 3), force x length."""
    return D * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 2.0 * (1.0 - nu)]])


def _rest_frame(x0, tri):
    """Origin, in-plane axes (e1, e2) and unit normal of triangle ``tri`` at rest."""
    a, b, c = x0[tri[0]], x0[tri[1]], x0[tri[2]]
    e1 = (b - a) / np.linalg.norm(b - a)
    nrm = np.cross(b - a, c - a)
    nrm /= np.linalg.norm(nrm)
    return a, e1, np.cross(nrm, e1), nrm


def _far_vertex(faces, nb, j, k) -> int:
    """The vertex of triangle ``nb`` not on its edge (j, k)."""
    return int(np.setdiff1d(faces[nb], (j, k))[0])


def _patch_quadratic(x0, faces, across, t, origin, e1, e2, source):
    """The six-node patch of triangle t and the gradient of its quadratic interpolant.

    Returns ``(nodes, grad)`` with ``grad(y)`` (2, 6) the gradient at the point y
    (M's rest frame) as linear forms in the six nodal values, or None where the
    patch is incomplete (an edge of t where the patch stops).
    """
    if (across[t] < 0).any():
        return None
    nodes = list(faces[t])
    for i in range(3):
        nodes.append(_far_vertex(faces, across[t, i], faces[t, (i + 1) % 3], faces[t, (i + 2) % 3]))
    d = x0[nodes] - origin
    y = np.stack([d @ e1, d @ e2], axis=1)
    h = max(np.abs(y - y[:3].mean(axis=0)).max(), 1e-300)
    v = np.stack([np.ones(6), y[:, 0], y[:, 1], 0.5 * y[:, 0] ** 2, y[:, 0] * y[:, 1],
                  0.5 * y[:, 1] ** 2], axis=1)
    if np.linalg.cond(v / np.array([1, h, h, h * h, h * h, h * h])) > 1e10:
        raise SceneError(
            f"{where(source, f'face {t}')}the six nodes of its bending patch (the triangle and its "
            "edge neighbours) lie on one conic, so no curvature can be fitted; re-mesh the panel")
    vi = np.linalg.inv(v)

    def grad(p):
        return np.stack([vi[1] + vi[3] * p[0] + vi[4] * p[1], vi[2] + vi[4] * p[0] + vi[5] * p[1]])

    return nodes, grad


def _pair_quadratic(x0, faces, across, t, nb, origin, e1, e2):
    """The least-squares quadratic on the nodes of the triangles within two edge steps (inside
    the panel) of the pair t, nb, when they fix a quadratic.

    Returns ``(nodes, grad)`` as `_patch_quadratic`, or None.  Exact for a quadratic
    field (least squares reproduces what it can fit), so it keeps the patch test;
    the same for t and nb, so both see the same slope on their edge (eq. 7).
    """
    tris = {t, nb}
    for _ in range(2):
        tris |= {int(a) for tri in list(tris) for a in across[tri] if a >= 0}
    nodes = sorted({int(v) for tri in tris for v in faces[tri]})
    if len(nodes) < 6:
        return None
    d = x0[nodes] - origin
    y = np.stack([d @ e1, d @ e2], axis=1)
    h = max(np.abs(y - y.mean(axis=0)).max(), 1e-300)
    v = np.stack([np.ones(len(y)), y[:, 0], y[:, 1], 0.5 * y[:, 0] ** 2, y[:, 0] * y[:, 1],
                  0.5 * y[:, 1] ** 2], axis=1)
    if np.linalg.cond(v / np.array([1, h, h, h * h, h * h, h * h])) > 1e8:
        return None
    vi = np.linalg.pinv(v)

    def grad(p):
        return np.stack([vi[1] + vi[3] * p[0] + vi[4] * p[1], vi[2] + vi[4] * p[0] + vi[5] * p[1]])

    return nodes, grad


def _ghost_quadratic(x0, faces, across, t, origin, e1, e2, source):
    """The patch quadratic of triangle t with a ghost for each edge where the patch stops.

    The ghost of the edge (j, k) opposite corner i sits at ``Y_j + Y_k - Y_i``
    (rest) with ``x_g = x_j + x_k - x_i`` (free rotation: odd about the edge's
    midpoint, the simply supported plate's symmetry) or ``x_g = x_i + Y_g -
    Y_i`` (clamped: even).  Returns ``(nodes, m, grad, ghost_const)``:
    ``grad(y)`` (2, 6) the gradient forms on the six values, ``m`` (6,
    len(nodes)) the six values as forms on ``nodes``, and ``ghost_const`` (6, 3)
    their constant vectors (nonzero for clamped ghosts only).
    """
    nodes, pts, cst = list(faces[t]), list(x0[faces[t]]), [np.zeros(3)] * 3
    rows = []
    for i in range(3):
        vi, vj, vk = faces[t, i], faces[t, (i + 1) % 3], faces[t, (i + 2) % 3]
        nb = across[t, i]
        if nb >= 0:
            g = _far_vertex(faces, nb, vj, vk)
            rows.append({g: 1.0})
            pts.append(x0[g])
            cst.append(np.zeros(3))
            continue
        yg = x0[vj] + x0[vk] - x0[vi]
        pts.append(yg)
        if nb == CLAMPED:
            rows.append({vi: 1.0})
            cst.append(yg - x0[vi])
        else:
            rows.append({vj: 1.0, vk: 1.0, vi: -1.0})
            cst.append(np.zeros(3))
    d = np.asarray(pts) - origin
    y = np.stack([d @ e1, d @ e2], axis=1)
    h = max(np.abs(y - y[:3].mean(axis=0)).max(), 1e-300)
    v = np.stack([np.ones(6), y[:, 0], y[:, 1], 0.5 * y[:, 0] ** 2, y[:, 0] * y[:, 1],
                  0.5 * y[:, 1] ** 2], axis=1)
    if np.linalg.cond(v / np.array([1, h, h, h * h, h * h, h * h])) > 1e10:
        raise SceneError(f"{where(source, f'face {t}')}its bending patch with ghosts lies on one "
                         "conic, so no curvature can be fitted; re-mesh the panel")
    vi_ = np.linalg.inv(v)
    # the six values as forms on the nodes: corners, then each ghost's combination
    combo = [{n: 1.0} for n in nodes] + rows
    out_nodes = sorted({n for c in combo for n in c})
    m = np.zeros((6, len(out_nodes)))
    for r, c in enumerate(combo):
        for n, w in c.items():
            m[r, out_nodes.index(n)] += w

    def grad(p):
        return np.stack([vi_[1] + vi_[3] * p[0] + vi_[4] * p[1],
                         vi_[2] + vi_[4] * p[0] + vi_[5] * p[1]])

    return out_nodes, m, grad, np.asarray(cst)


def condensed_moduli(cm: np.ndarray, free: list) -> np.ndarray:
    """C' = C - C Dg (Dg^T C Dg)^-1 Dg^T C of the free-rotation columns ``free`` (module doc);
    C itself without any."""
    if not free:
        return cm
    dg = np.stack(free, axis=1)
    cd = cm @ dg
    cm = cm - cd @ np.linalg.pinv(dg.T @ cd) @ cd.T
    return 0.5 * (cm + cm.T)


def _element_forms(x0, faces, across, t, area, source):
    """The curvature forms (6) of triangle t: ``(forms, const, free)`` with ``forms`` node ->
    (3,) coefficients of (k_11, k_22, k_12) (the corners first, in order: slots 0-2),
    ``const`` (3, 3) and ``free`` the condensation columns of its free-rotation edges."""
    origin, e1, e2, _ = _rest_frame(x0, faces[t])
    frame = (origin, e1, e2)
    y = np.stack([(x0[faces[t]] - origin) @ e1, (x0[faces[t]] - origin) @ e2], axis=1)
    own = _patch_quadratic(x0, faces, across, t, *frame, source)
    forms = {int(v): np.zeros(3) for v in faces[t]}
    const = np.zeros((3, 3))
    free = []

    def add(nodes, slope, vec):
        for node, cf in zip(nodes, slope):
            forms[int(node)] = forms.get(int(node), 0.0) + cf * vec

    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        tv = y[k] - y[j]
        ln = np.linalg.norm(tv)
        tv /= ln
        nv = np.array([tv[1], -tv[0]])
        mid = 0.5 * (y[j] + y[k])
        if np.dot(nv, mid - y.mean(axis=0)) < 0:
            nv = -nv
        w = ln / area
        # (eq. 6) k += (l / A) sym(g (x) n), g = theta n + tau t, tau = (x_k - x_j) / l
        nn = w * np.array([nv[0] ** 2, nv[1] ** 2, nv[0] * nv[1]])
        tn = w * np.array([tv[0] * nv[0], tv[1] * nv[1], 0.5 * (tv[0] * nv[1] + tv[1] * nv[0])])
        add((faces[t, k], faces[t, j]), (1.0 / ln, -1.0 / ln), tn)
        nb = across[t, i]
        if nb == FREE:
            free.append(nn)
        elif nb == CLAMPED:
            # the slope across the edge held at rest: d x / d n = the rest in-plane normal
            const += np.outer(nn, nv[0] * e1 + nv[1] * e2)
        elif quads := [q for q in (own, _patch_quadratic(x0, faces, across, nb, *frame, source)) if q]:
            for nodes, grad in quads:
                add(nodes, nv @ grad(mid) / len(quads), nn)
        elif (pair := _pair_quadratic(x0, faces, across, t, nb, *frame)) is not None:
            # both patches stop at an edge: the quadratic of the pair's nodes (eq. 7)
            add(pair[0], nv @ pair[1](mid), nn)
        else:
            # too few nodes for that: the patch of t completed by ghosts (eq. 8)
            nodes, m, grad, ghost_const = _ghost_quadratic(x0, faces, across, t, *frame, source)
            slope = nv @ grad(mid)
            add(nodes, slope @ m, nn)
            const += np.outer(nn, slope @ ghost_const)
    return forms, const, free


def build_patches(x0: np.ndarray, faces: np.ndarray, across: np.ndarray, D, nu, source=None):
    """The arrays of the plate term (module doc) for triangles ``faces`` (nt, 3) at rest ``x0``.

    Parameters
    ----------
    x0 : ndarray (n, 3)
        Rest positions (length).
    faces : ndarray of int (nt, 3)
    across : ndarray of int (nt, 3)
        The triangle across the edge opposite corner i of each triangle (the
        patch continues there), or `FREE` / `CLAMPED` where it stops.
    D, nu : float or ndarray (nt,)
        Bending rigidity (force x length) and Poisson ratio of each triangle.
    source : str, optional
        The pattern file, for messages.

    Returns
    -------
    dict
        ``stencil`` (nt, ns), ``coef`` (nt, 3, ns) with ns the widest element's
        node count, ``const``,
        ``moduli``, ``area`` (module doc) and ``k0`` at ``x0``.

    Raises
    ------
    SceneError
        If a patch's six nodes lie on one conic (V singular), naming the triangle.
    """
    x0 = np.asarray(x0, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    across = np.asarray(across, dtype=np.int64)
    nt = len(faces)
    D = np.broadcast_to(np.asarray(D, dtype=np.float64), (nt,))
    nu = np.broadcast_to(np.asarray(nu, dtype=np.float64), (nt,))
    area, _ = rest_shape(x0, faces)
    element_forms = []
    const = np.zeros((nt, 3, 3))
    moduli = np.zeros((nt, 3, 3))
    for t in range(nt):
        forms, const[t], free = _element_forms(x0, faces, across, t, area[t], source)
        element_forms.append(forms)
        moduli[t] = condensed_moduli(plate_moduli(D[t], nu[t]), free)
    ns = max((len(f) for f in element_forms), default=3)
    stencil = np.repeat(faces[:, :1], ns, axis=1)
    coef = np.zeros((nt, 3, ns))
    for t, forms in enumerate(element_forms):
        for slot, (node, vec) in enumerate(forms.items()):
            stencil[t, slot] = node
            coef[t, :, slot] = vec
    k0 = np.zeros((nt, 3))
    curvatures(x0, stencil, coef, const, area, k0)
    return {"stencil": stencil, "coef": coef, "const": const, "moduli": moduli, "area": area, "k0": k0}


@njit(cache=True, inline="always")
def _frame(x, stencil, coef, const, t):
    """p, q, w and X_j (3, 3) of element t (module eq. (1))."""
    a, b, c = stencil[t, 0], stencil[t, 1], stencil[t, 2]
    p = np.empty(3)
    q = np.empty(3)
    for k in range(3):
        p[k] = x[b, k] - x[a, k]
        q[k] = x[c, k] - x[a, k]
    w = np.empty(3)
    w[0] = p[1] * q[2] - p[2] * q[1]
    w[1] = p[2] * q[0] - p[0] * q[2]
    w[2] = p[0] * q[1] - p[1] * q[0]
    xs = np.empty((3, 3))
    for j in range(3):
        for k in range(3):
            v = const[t, j, k]
            for s in range(stencil.shape[1]):
                v += coef[t, j, s] * x[stencil[t, s], k]
            xs[j, k] = v
    return p, q, w, xs


@njit(cache=True)
def curvatures(x, stencil, coef, const, area, out):
    """k (1) of every element; writes ``out`` (nt, 3) (1 / length)."""
    for t in range(stencil.shape[0]):
        _, _, w, xs = _frame(x, stencil, coef, const, t)
        for j in range(3):
            out[t, j] = (w[0] * xs[j, 0] + w[1] * xs[j, 1] + w[2] * xs[j, 2]) / (2.0 * area[t])


@njit(cache=True, inline="always")
def _moments(x, stencil, coef, const, moduli, area, k0, t):
    """p, q, w, X_j and m = A0 C' (k - k0) of element t (eq. (5))."""
    p, q, w, xs = _frame(x, stencil, coef, const, t)
    dk = np.empty(3)
    for j in range(3):
        dk[j] = (w[0] * xs[j, 0] + w[1] * xs[j, 1] + w[2] * xs[j, 2]) / (2.0 * area[t]) - k0[t, j]
    m = np.zeros(3)
    for j in range(3):
        for l in range(3):
            m[j] += area[t] * moduli[t, j, l] * dk[l]
    return p, q, w, xs, dk, m


@njit(cache=True)
def energy(x, stencil, coef, const, moduli, area, k0, out):
    """Per-element energy (2); writes ``out`` (nt,), returns the sum."""
    total = 0.0
    for t in range(stencil.shape[0]):
        _, _, _, _, dk, m = _moments(x, stencil, coef, const, moduli, area, k0, t)
        out[t] = 0.5 * (m[0] * dk[0] + m[1] * dk[1] + m[2] * dk[2])
        total += out[t]
    return total


@njit(cache=True, inline="always")
def _curvature_gradients(p, q, w, xs, coef, area, t):
    """G (3, 3 ns): the gradient of k_j on the stencil's 3 ns dofs (eq. (3))."""
    ns = coef.shape[2]
    g = np.zeros((3, 3 * ns))
    inv = 1.0 / (2.0 * area[t])
    for j in range(3):
        X = xs[j]
        qx = (q[1] * X[2] - q[2] * X[1], q[2] * X[0] - q[0] * X[2], q[0] * X[1] - q[1] * X[0])
        xp = (X[1] * p[2] - X[2] * p[1], X[2] * p[0] - X[0] * p[2], X[0] * p[1] - X[1] * p[0])
        for k in range(3):
            g[j, k] -= (qx[k] + xp[k]) * inv      # node a: dp = dq = -dx_a
            g[j, 3 + k] += qx[k] * inv            # node b: dp = dx_b
            g[j, 6 + k] += xp[k] * inv            # node c: dq = dx_c
            for s in range(ns):
                g[j, 3 * s + k] += coef[t, j, s] * w[k] * inv
    return g


@njit(cache=True)
def gradient(x, stencil, coef, const, moduli, area, k0, grad):
    """Add dW/dx (5) of every element into ``grad`` (n, 3)."""
    for t in range(stencil.shape[0]):
        p, q, w, xs, _, m = _moments(x, stencil, coef, const, moduli, area, k0, t)
        g = _curvature_gradients(p, q, w, xs, coef, area, t)
        for s in range(stencil.shape[1]):
            v = stencil[t, s]
            for k in range(3):
                grad[v, k] += m[0] * g[0, 3 * s + k] + m[1] * g[1, 3 * s + k] + m[2] * g[2, 3 * s + k]


@njit(cache=True)
def directional(x, stencil, coef, const, area, lam, out):
    """``dk_j/dx . lam`` (eq. (3) contracted, ``G lam``) of every element (what a parameter
    derivative needs, `barhinge.sensitivities`): with ``m = A0 C' (k - k0)`` linear in C',
    ``lam . grad W = A0 (G lam)^T C' (k - k0)`` (eq. (5)).

    Parameters
    ----------
    x : ndarray (n, 3)
        Positions (length).
    stencil, coef, const, area
        The plate arrays (module doc).
    lam : ndarray (n, 3)
        The direction.
    out : ndarray (nt, 3)
        Written: the derivative of ``(k_11, k_22, k_12)`` along ``lam`` (1 / length^2
        times the unit of ``lam``).
    """
    for t in range(stencil.shape[0]):
        p, q, w, xs = _frame(x, stencil, coef, const, t)
        g = _curvature_gradients(p, q, w, xs, coef, area, t)
        for j in range(3):
            v = 0.0
            for s in range(stencil.shape[1]):
                node = stencil[t, s]
                for k in range(3):
                    v += g[j, 3 * s + k] * lam[node, k]
            out[t, j] = v


@njit(cache=True, inline="always")
def _cross_matrix(v, sign, out):
    """``out = sign [v]x`` (3, 3)."""
    out[0, 0] = out[1, 1] = out[2, 2] = 0.0
    out[0, 1] = -sign * v[2]
    out[0, 2] = sign * v[1]
    out[1, 0] = sign * v[2]
    out[1, 2] = -sign * v[0]
    out[2, 0] = -sign * v[1]
    out[2, 1] = sign * v[0]


@njit(cache=True)
def hessian_values(x, stencil, coef, const, moduli, area, k0, vals):
    """Values of the Hessian (5), (3 ns)^2 per element in the layout of
    `barhinge.terms.assembly.stencil_pattern` (ns-node stencil, block rows ``3 s + k``)."""
    ns = stencil.shape[1]
    m3 = 3 * ns
    blk = np.empty((m3, m3))
    hpq = np.empty((3, 3))
    hpx = np.empty((3, 3))
    hqx = np.empty((3, 3))
    # dp, dq coefficients of the slots (a: -1, -1; b: 1, 0; c: 0, 1)
    al = np.zeros(ns)
    be = np.zeros(ns)
    al[0], al[1], be[0], be[2] = -1.0, 1.0, -1.0, 1.0
    for t in range(stencil.shape[0]):
        p, q, w, xs, _, m = _moments(x, stencil, coef, const, moduli, area, k0, t)
        g = _curvature_gradients(p, q, w, xs, coef, area, t)
        inv = 1.0 / (2.0 * area[t])
        for r in range(m3):
            for c in range(m3):
                v = 0.0
                for j in range(3):
                    for l in range(3):
                        v += g[j, r] * moduli[t, j, l] * g[l, c]
                blk[r, c] = area[t] * v
        _cross_matrix(p, -1.0, hqx)
        _cross_matrix(q, 1.0, hpx)
        for j in range(3):
            _cross_matrix(xs[j], -1.0, hpq)
            mj = m[j] * inv
            for s in range(ns):
                gs = coef[t, j, s]
                for u in range(ns):
                    gu = coef[t, j, u]
                    a1 = al[s] * be[u]   # p_s q_u
                    a2 = be[s] * al[u]   # q_s p_u
                    a3 = al[s] * gu      # p_s X_u
                    a4 = gs * al[u]      # X_s p_u
                    a5 = be[s] * gu      # q_s X_u
                    a6 = gs * be[u]      # X_s q_u
                    if a1 == 0.0 and a2 == 0.0 and a3 == 0.0 and a4 == 0.0 and a5 == 0.0 and a6 == 0.0:
                        continue
                    for k in range(3):
                        for l in range(3):
                            blk[3 * s + k, 3 * u + l] += mj * (
                                a1 * hpq[k, l] + a2 * hpq[l, k] + a3 * hpx[k, l] + a4 * hpx[l, k]
                                + a5 * hqx[k, l] + a6 * hqx[l, k])
        o = m3 * m3 * t
        for r in range(m3):
            vals[o + (m3 + 1) * r] = blk[r, r]
            for c in range(r + 1, m3):
                v = 0.5 * (blk[r, c] + blk[c, r])
                vals[o + m3 * r + c] = v
                vals[o + m3 * c + r] = v


@njit(cache=True)
def hessian(x, stencil, coef, const, moduli, area, k0, rows, cols, vals):
    """COO triplets of the plate Hessian, (3 ns)^2 per element, written from offset 0."""
    stencil_pattern(stencil, rows, cols)
    hessian_values(x, stencil, coef, const, moduli, area, k0, vals)


def edge_neighbours(faces: np.ndarray, continues) -> np.ndarray:
    """``across`` (nt, 3) of `build_patches` for a triangle mesh: the triangle across the edge
    opposite each corner where ``continues(u, v)`` says the patch goes on, else `FREE`.

    ``continues(u, v)`` gets an interior edge's two nodes (u < v); an edge of
    one triangle (the border) is always `FREE`.
    """
    faces = np.asarray(faces, dtype=np.int64)
    owner = {}
    for t, tri in enumerate(faces.tolist()):
        for i in range(3):
            key = tuple(sorted((tri[(i + 1) % 3], tri[(i + 2) % 3])))
            owner.setdefault(key, []).append((t, i))
    across = np.full((len(faces), 3), FREE, dtype=np.int64)
    for key, sides in owner.items():
        if len(sides) == 2 and continues(*key):
            (t0, i0), (t1, i1) = sides
            across[t0, i0] = t1
            across[t1, i1] = t0
    return across
