"""The plate elements' arrays as functions of the rest node coordinates (``"vertices"``).

`barhinge.terms.plates.build_patches` derives from the rest positions ``X`` of each
triangle's stencil its element parameters: the curvature forms ``coef`` (3, ns) and
``const`` (3, 3) of eq. (6)-(8), the rest area ``A0``, the condensed moduli
``C' = C - C Dg (Dg^T C Dg)^-1 Dg^T C`` (its free-rotation columns ``d = (l / A0)
(n1^2, n2^2, n1 n2)`` move with X) and the rest curvature ``k0 = k(X)`` (eq. (1) at rest,
through X itself and through the forms).  A quantity's derivative wrt X is then the chain

    dq/dX = sum_M sum_P (dq/dP_M) dP_M/dX,      P in (coef, const, C', A0, k0),      (R1)

with ``dq/dP = dq/dP|_x - lam . dg/dP`` (`barhinge.sensitivities.adjoint`); the partials
are :func:`mixed_partials` and :func:`energy_partials` below.

The partials.  With ``p = x_b - x_a``, ``q = x_c - x_a``, ``w = p x q``, ``X_j = sum_s
c_js x_s + const_j`` and ``k_j = w . X_j / (2 A0)`` (plates eq. (1)), the derivative of
k along lam is ``r_j = (omega . X_j + w . Lam_j) / (2 A0)`` with ``omega = lam_p x q + p x
lam_q`` (``lam_p = lam_b - lam_a``, ``lam_q = lam_c - lam_a``) and ``Lam_j = sum_s c_js
lam_s`` (plates eq. (3)).  The plate's share of ``lam . g`` is ``phi = A0 r^T C' (k - k0)``
(plates eq. (5)) and its energy ``W = A0 / 2 (k - k0)^T C' (k - k0)`` (eq. (2)); with
``m = C' (k - k0)`` and ``c = C' r``:

    dphi/dc_js    = ((x_s . omega + w . lam_s) m_j + c_j w . x_s) / 2                   (R2)
    dphi/dconst_jk = (omega_k m_j + c_j w_k) / 2
    dphi/dA0      = -r^T C' k      (A0 r and A0 k are free of A0)
    dphi/dk0      = -A0 C' r
    dW/dc_js      = m_j w . x_s / 2,   dW/dconst_jk = m_j w_k / 2                       (R3)
    dW/dA0        = (k - k0)^T C' (k - k0) / 2 - (k - k0)^T C' k,   dW/dk0 = -A0 m

(the moduli's own, ``A0 sym(r (k - k0)^T)`` and ``A0 (k - k0)(k - k0)^T / 2``, are
`barhinge.sensitivities.elements`').

The Jacobian dP/dX.  Which patch gives each edge slope (the own and neighbour six-node
patches, the pair's least-squares quadratic, the ghost patch, a free or clamped edge),
the outward sign of each edge normal and the stencil's node order depend on the mesh and
on strict inequalities of the rest geometry only, so they are constant near X and P is
a smooth function of it there, built from: the rest frame ``e1 = (X_b - X_a) / |X_b -
X_a|``, ``n = (X_b - X_a) x (X_c - X_a) / |.|``, ``e2 = n x e1``; the rest coordinates
``y = ((X - X_a) . e1, (X - X_a) . e2)``; the edges' unit tangents and normals; the
inverse of the 6 x 6 interpolation matrix V, ``d(V^-1) = -V^-1 dV V^-1``; the
least-squares pseudo-inverse of the tall V of full column rank (the pair quadratic's),
``V+ = (V^T V)^-1 V^T``,

    d(V+) = -V+ dV V+ + (V^T V)^-1 dV^T (I - V V+)                                    (R4)

(Golub & Pereyra, SIAM J. Numer. Anal. 10 (1973) 413-432, eq. 4.12, full column rank);
and the condensation, whose ``Dg^T C Dg`` (at most 3 x 3, the normals of distinct edges of a
triangle, so of full rank) is inverted as above.  :func:`element_jet` evaluates these
exactly in forward mode: every array carries its derivatives along the 3 ns coordinates of
the element's stencil (:class:`Jet`, the product and quotient rules and the identities
above, no differencing), repeating `barhinge.terms.plates._element_forms` step by step;
its values are `build_patches`' to round-off (tests/test_sensitivity_vertices_plates.py).
:func:`pullback` contracts them with (R1).

Where P is not differentiable.  One choice of `build_patches` is not locally constant:
`barhinge.terms.plates._pair_quadratic` returns None when the pair's least-squares matrix is
ill-conditioned (``cond > 1e8``), and `_element_forms` then takes the ghost patch (eq. 8).
Nodes that lie exactly on one conic (a panel one cell wide: its nodes on two lines) give a
singular V, so the ghost patch is taken at X, while almost any move of a node off the conic
makes V regular enough (cond ~ 1 / |dX|) that the pair quadratic comes back: the arrays jump,
and the plate's energy with them (measured on the union-jack 3 x 3 strip of
tests/test_sensitivity_continuum.py, crease at x = 2/3, at a perturbed state: the energy is
5.87e-5 at X and 4.57e-5 with one node of the narrow panel moved by +-1e-7, and the ghost
branch's derivative is 37 % off the differences of rebuilt patches).  :func:`element_jet`
raises `barhinge.errors.SensitivityError` wherever that test decides (naming the face) rather
than give the derivative of a branch the neighbourhood does not keep.  The six-node patches'
and the ghost patches' conditioning tests raise in the forward build itself
(`barhinge.errors.SceneError`), so they choose nothing.
"""

from __future__ import annotations

import numpy as np

from ..errors import SensitivityError, where
from ..terms import plates as _plates


class Jet:
    """An array ``val`` (shape S) with its derivatives ``der`` (m,) + S along m directions.

    Arithmetic with Jets and plain arrays follows the product and quotient rules; numpy
    defers to these methods (``__array_ufunc__ = None``).
    """

    __slots__ = ("val", "der")
    __array_ufunc__ = None

    def __init__(self, val, der):
        self.val = np.asarray(val, dtype=np.float64)
        self.der = np.asarray(der, dtype=np.float64)

    def _full(self, shape):
        """``der`` reshaped to broadcast against (m,) + ``shape``."""
        s = self.val.shape
        return self.der.reshape((self.der.shape[0],) + (1,) * (len(shape) - len(s)) + s)

    def __add__(self, o):
        if not isinstance(o, Jet):
            v = self.val + o
            return Jet(v, np.broadcast_to(self._full(v.shape), (self.der.shape[0],) + v.shape))
        v = self.val + o.val
        return Jet(v, self._full(v.shape) + o._full(v.shape))

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.val, -self.der)

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, Jet):
            v = self.val * o
            return Jet(v, self._full(v.shape) * o)
        v = self.val * o.val
        return Jet(v, self._full(v.shape) * o.val + self.val * o._full(v.shape))

    __rmul__ = __mul__

    def reciprocal(self):
        """``1 / self``: ``d(1/a) = -da / a^2``."""
        return Jet(1.0 / self.val, -self.der / self.val**2)

    def __truediv__(self, o):
        return self * (o.reciprocal() if isinstance(o, Jet) else 1.0 / o)

    def __rtruediv__(self, o):
        return self.reciprocal() * o

    def __matmul__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.val @ o, self.der @ o)
        return Jet(self.val @ o.val, self.der @ o.val + _left(self.val, o))

    def __rmatmul__(self, o):
        return Jet(o @ self.val, _left(o, self))

    def __getitem__(self, idx):
        idx = idx if isinstance(idx, tuple) else (idx,)
        return Jet(self.val[idx], self.der[(slice(None),) + idx])

    @property
    def T(self):
        """The transpose of a matrix."""
        return Jet(self.val.T, self.der.transpose(0, 2, 1))


def _left(a, b: Jet):
    """``a @ db`` (m,) + shape for a plain array ``a`` and a Jet ``b`` (vector or matrix)."""
    if b.val.ndim == 1:
        return b.der @ (a.T if np.ndim(a) == 2 else a)
    return a @ b.der


def constant(a, m: int) -> Jet:
    """A Jet of ``a`` with zero derivatives along m directions."""
    a = np.asarray(a, dtype=np.float64)
    return Jet(a, np.zeros((m,) + a.shape))


def stack(items, axis: int = 0) -> Jet:
    """`numpy.stack` of Jets (same shapes); ``axis >= 0``."""
    return Jet(np.stack([i.val for i in items], axis=axis),
               np.stack([i.der for i in items], axis=axis + 1))


def cross(a: Jet, b: Jet) -> Jet:
    """``a x b`` of 3-vectors: ``da x b + a x db``."""
    return Jet(np.cross(a.val, b.val), np.cross(a.der, b.val) + np.cross(a.val, b.der))


def norm(a: Jet) -> Jet:
    """``|a|`` of a vector: ``d|a| = a . da / |a|``."""
    n = np.linalg.norm(a.val)
    return Jet(n, a.der @ a.val / n)


def outer(a: Jet, b: Jet) -> Jet:
    """``a b^T`` of vectors."""
    return Jet(np.outer(a.val, b.val),
               a.der[:, :, None] * b.val[None, None, :] + a.val[None, :, None] * b.der[:, None, :])


def inv(a: Jet) -> Jet:
    """``A^-1``: ``d(A^-1) = -A^-1 dA A^-1``."""
    v = np.linalg.inv(a.val)
    return Jet(v, -(v @ a.der @ v))


def lstsq_pinv(a: Jet) -> Jet:
    """``A+ = (A^T A)^-1 A^T`` of a tall A of full column rank and its derivative (R4)."""
    v = np.linalg.pinv(a.val)
    g = np.linalg.inv(a.val.T @ a.val)
    resid = np.eye(a.val.shape[0]) - a.val @ v
    return Jet(v, -(v @ a.der @ v) + g @ a.der.transpose(0, 2, 1) @ resid)


class _Rest:
    """The rest positions of an element's stencil nodes as Jets, one direction per coordinate."""

    def __init__(self, x0, nodes):
        self.x0 = x0
        self.nodes = [int(v) for v in nodes]
        self.slot = {v: i for i, v in enumerate(self.nodes)}
        self.m = 3 * len(self.nodes)
        der = np.zeros((self.m, len(self.nodes), 3))
        for i in range(len(self.nodes)):
            der[3 * i:3 * i + 3, i, :] = np.eye(3)
        self.x = Jet(x0[self.nodes], der)

    def __call__(self, v) -> Jet:
        return self.x[self.slot[int(v)]]

    def rows(self, vs) -> Jet:
        return self.x[np.array([self.slot[int(v)] for v in vs])]


def _quadratic_matrix(y: Jet, n: int) -> Jet:
    """V = (1, y1, y2, y1^2/2, y1 y2, y2^2/2) of n points y (n, 2)."""
    y1, y2 = y[:, 0], y[:, 1]
    return stack([constant(np.ones(n), y.der.shape[0]), y1, y2, 0.5 * y1 * y1, y1 * y2,
                  0.5 * y2 * y2], axis=1)


def _in_frame(pts: Jet, frame):
    """Rest coordinates (n, 2) of points in the frame (origin, e1, e2)."""
    origin, e1, e2 = frame
    d = pts - origin
    return stack([d @ e1, d @ e2], axis=1)


def _gradient_form(vi: Jet, p: Jet) -> Jet:
    """(2, 6) the gradient at p of the quadratic with inverse V ``vi`` (plates._patch_quadratic)."""
    return stack([vi[1] + vi[3] * p[0] + vi[4] * p[1], vi[2] + vi[4] * p[0] + vi[5] * p[1]])


def _patch(rest, faces, across, t, frame):
    """`plates._patch_quadratic` on Jets: (nodes, V^-1) or None."""
    if (across[t] < 0).any():
        return None
    nodes = list(faces[t]) + [_plates._far_vertex(faces, across[t, i], faces[t, (i + 1) % 3],
                                                  faces[t, (i + 2) % 3]) for i in range(3)]
    return nodes, inv(_quadratic_matrix(_in_frame(rest.rows(nodes), frame), 6))


def _pair(rest, faces, across, t, nb, frame, source):
    """`plates._pair_quadratic` on Jets: (nodes, V+) or None, the same branch as the forward
    code (its node count and conditioning test on the values)."""
    tris = {t, nb}
    for _ in range(2):
        tris |= {int(a) for tri in list(tris) for a in across[tri] if a >= 0}
    nodes = sorted({int(v) for tri in tris for v in faces[tri]})
    if len(nodes) < 6:
        return None
    # the forward code's test, on the values (nodes it refuses need not be in the stencil)
    origin, e1, e2 = (f.val for f in frame)
    d = rest.x0[nodes] - origin
    y = np.stack([d @ e1, d @ e2], axis=1)
    h = max(np.abs(y - y.mean(axis=0)).max(), 1e-300)
    v = np.stack([np.ones(len(y)), y[:, 0], y[:, 1], 0.5 * y[:, 0] ** 2, y[:, 0] * y[:, 1],
                  0.5 * y[:, 1] ** 2], axis=1)
    if np.linalg.cond(v / np.array([1, h, h, h * h, h * h, h * h])) > 1e8:
        # the branch a move of X can undo (module doc, "Where P is not differentiable")
        raise SensitivityError(
            f"{where(source, f'face {t}')}wrt 'vertices': the plate's quadratic of the pair of "
            f"faces {t}, {nb} is refused as ill-conditioned (its nodes lie on or near one conic, "
            "e.g. a panel one cell wide), so build_patches takes the ghost patch there, a choice "
            "that a move of the rest nodes can undo: no derivative exists; re-mesh the panel with "
            "at least two rows of cells across, or ask for E, t, nu, fold_targets, percent or loads")
    return nodes, lstsq_pinv(_quadratic_matrix(_in_frame(rest.rows(nodes), frame), len(nodes)))


def _ghost(rest, faces, across, t, frame):
    """`plates._ghost_quadratic` on Jets: (nodes, m, V^-1, ghost_const (6, 3))."""
    nodes = [int(v) for v in faces[t]]
    pts = [rest(v) for v in nodes]
    zero = constant(np.zeros(3), rest.m)
    cst = [zero] * 3
    rows = []
    for i in range(3):
        vi, vj, vk = faces[t, i], faces[t, (i + 1) % 3], faces[t, (i + 2) % 3]
        nb = across[t, i]
        if nb >= 0:
            g = _plates._far_vertex(faces, nb, vj, vk)
            rows.append({g: 1.0})
            pts.append(rest(g))
            cst.append(zero)
            continue
        yg = rest(vj) + rest(vk) - rest(vi)
        pts.append(yg)
        if nb == _plates.CLAMPED:
            rows.append({vi: 1.0})
            cst.append(yg - rest(vi))
        else:
            rows.append({vj: 1.0, vk: 1.0, vi: -1.0})
            cst.append(zero)
    vi_ = inv(_quadratic_matrix(_in_frame(stack(pts), frame), 6))
    combo = [{n: 1.0} for n in nodes] + rows
    out_nodes = sorted({n for c in combo for n in c})
    m = np.zeros((6, len(out_nodes)))
    for r, c in enumerate(combo):
        for n, w in c.items():
            m[r, out_nodes.index(n)] += w
    return out_nodes, m, vi_, stack(cst)


def _forms(rest, faces, across, t, area: Jet, source):
    """`plates._element_forms` on Jets: ``(forms, const, free)`` (node -> (3,) Jet, (3, 3) Jet,
    list of (3,) Jets), each step that of the forward code (module doc)."""
    a, b, c = (rest(v) for v in faces[t])
    e1 = (b - a) / norm(b - a)
    nrm = cross(b - a, c - a)
    nrm = nrm / norm(nrm)
    e2 = cross(nrm, e1)
    frame = (a, e1, e2)
    y = _in_frame(rest.rows(faces[t]), frame)
    own = _patch(rest, faces, across, t, frame)
    forms = {int(v): constant(np.zeros(3), rest.m) for v in faces[t]}
    const = constant(np.zeros((3, 3)), rest.m)
    free = []

    def add(nodes, slope, vec):
        for s, node in enumerate(nodes):
            forms[int(node)] = forms.get(int(node), 0.0) + slope[s] * vec

    centre = y.val.mean(axis=0)
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        tv = y[k] - y[j]
        ln = norm(tv)
        tv = tv / ln
        nv = stack([tv[1], -tv[0]])
        mid = 0.5 * (y[j] + y[k])
        if np.dot(nv.val, mid.val - centre) < 0:
            nv = -nv
        w = ln / area
        # (plates eq. 6) the columns of theta n and tau t
        nn = w * stack([nv[0] * nv[0], nv[1] * nv[1], nv[0] * nv[1]])
        tn = w * stack([tv[0] * nv[0], tv[1] * nv[1], 0.5 * (tv[0] * nv[1] + tv[1] * nv[0])])
        inv_ln = ln.reciprocal()
        add((faces[t, k], faces[t, j]), (inv_ln, -inv_ln), tn)
        nb = across[t, i]
        if nb == _plates.FREE:
            free.append(nn)
        elif nb == _plates.CLAMPED:
            const = const + outer(nn, nv[0] * e1 + nv[1] * e2)
        elif quads := [q for q in (own, _patch(rest, faces, across, nb, frame)) if q]:
            for nodes, vi in quads:
                add(nodes, nv @ _gradient_form(vi, mid) / float(len(quads)), nn)
        elif (pair := _pair(rest, faces, across, t, nb, frame, source)) is not None:
            add(pair[0], nv @ _gradient_form(pair[1], mid), nn)
        else:
            nodes, m, vi, ghost_const = _ghost(rest, faces, across, t, frame)
            slope = nv @ _gradient_form(vi, mid)
            add(nodes, slope @ m, nn)
            const = const + outer(nn, slope @ ghost_const)
    return forms, const, free


def _condensed(cm: np.ndarray, free, m: int) -> Jet:
    """`plates.condensed_moduli` on Jets (``Dg^T C Dg`` of full rank, module doc)."""
    if not free:
        return constant(cm, m)
    dg = stack(free, axis=1)
    cd = cm @ dg
    out = constant(cm, m) - cd @ inv(dg.T @ cd) @ cd.T
    return 0.5 * (out + out.T)


def element_nodes(stencil_row: np.ndarray) -> np.ndarray:
    """The distinct nodes of an element's stencil, in slot order (the slots after them repeat
    node a with coefficient 0, `barhinge.terms.plates`)."""
    pad = np.flatnonzero(stencil_row[1:] == stencil_row[0])
    return stencil_row[:1 + pad[0]] if len(pad) else stencil_row


def element_jet(x0, faces, across, D, nu, stencil_row, t, source=None):
    """The arrays of plate element t (`build_patches`) with their derivatives wrt the rest
    coordinates of its stencil nodes (module doc).

    Parameters
    ----------
    x0 : ndarray (n, 3)
        Rest positions (length).
    faces, across : ndarray of int (nt, 3)
        As `barhinge.terms.plates.build_patches`.
    D, nu : float
        Bending rigidity and Poisson ratio of triangle t.
    stencil_row : ndarray of int (ns,)
        ``build_patches(...)["stencil"][t]``.
    t : int

    Returns
    -------
    nodes : ndarray of int (nl,)
        The element's distinct stencil nodes; direction ``3 i + k`` of every Jet is the
        rest coordinate k of ``nodes[i]``.
    jets : dict
        ``"coef"`` (3, nl), ``"const"`` (3, 3), ``"moduli"`` (3, 3), ``"area"`` () and
        ``"k0"`` (3,), Jets with ``der`` of leading size 3 nl.
    """
    nodes = element_nodes(stencil_row)
    rest = _Rest(np.asarray(x0, dtype=np.float64), nodes)
    a, b, c = (rest(v) for v in faces[t])
    area = 0.5 * norm(cross(b - a, c - a))
    forms, const, free = _forms(rest, faces, across, t, area, source)
    if [int(v) for v in forms] != [int(v) for v in nodes]:
        raise AssertionError(f"plate element {t}: stencil order differs from the forward build")
    coef = stack([forms[int(v)] for v in nodes], axis=1)
    moduli = _condensed(_plates.plate_moduli(D, nu), free, rest.m)
    # k0 = k(X) (plates eq. (1)): w = (X_b - X_a) x (X_c - X_a), X_j = sum_s c_js X_s + const_j
    w = cross(b - a, c - a)
    xs = coef @ rest.x + const
    k0 = (xs @ w) / (2.0 * area)
    return nodes, {"coef": coef, "const": const, "moduli": moduli, "area": area, "k0": k0}


def pullback(x0, faces, across, D, nu, stencil, d: dict, out: np.ndarray, source=None) -> None:
    """Add (R1), ``sum_M sum_P d[P]_M : dP_M/dX``, into ``out`` (n, 3).

    Parameters
    ----------
    x0, faces, across, D, nu
        The inputs of `barhinge.terms.plates.build_patches` (D, nu per triangle, (nt,)).
    stencil : ndarray of int (nt, ns)
        Its ``"stencil"``.
    d : dict
        ``"plate_coef"`` (nt, 3, ns), ``"plate_const"`` (nt, 3, 3), ``"plate_moduli"``
        (nt, 3, 3), ``"plate_area"`` (nt,), ``"plate_k0"`` (nt, 3): dq/dP of every element.
    out : ndarray (n, 3)
        Accumulated into.
    """
    D = np.broadcast_to(np.asarray(D, dtype=np.float64), (len(faces),))
    nu = np.broadcast_to(np.asarray(nu, dtype=np.float64), (len(faces),))
    for t in range(len(faces)):
        nodes, jets = element_jet(x0, faces, across, D[t], nu[t], stencil[t], t, source)
        nl = len(nodes)
        total = np.tensordot(jets["coef"].der, d["plate_coef"][t][:, :nl], axes=([1, 2], [0, 1]))
        for key in ("const", "moduli"):
            total += np.tensordot(jets[key].der, d["plate_" + key][t], axes=([1, 2], [0, 1]))
        total += jets["area"].der * d["plate_area"][t] + jets["k0"].der @ d["plate_k0"][t]
        np.add.at(out, nodes, total.reshape(nl, 3))


def _geometry(x, plate):
    """Per element: w (nt, 3), X_j (nt, 3, 3), the stencil's positions (nt, ns, 3), k (nt, 3)."""
    st = plate["stencil"]
    xs = x[st]
    w = np.cross(xs[:, 1] - xs[:, 0], xs[:, 2] - xs[:, 0])
    big = np.einsum("tjs,tsk->tjk", plate["coef"], xs) + plate["const"]
    k = np.einsum("tk,tjk->tj", w, big) / (2.0 * plate["area"][:, None])
    return w, big, xs, k


def mixed_partials(x: np.ndarray, plate: dict, lam: np.ndarray) -> dict:
    """``lam . dg/dP`` (R2) of the plate elements at ``x`` (n, 3), for P = coef, const, A0, k0.

    Returns ``"plate_coef"`` (nt, 3, ns), ``"plate_const"`` (nt, 3, 3), ``"plate_area"``
    (nt,), ``"plate_k0"`` (nt, 3).
    """
    st, area, cm = plate["stencil"], plate["area"], plate["moduli"]
    w, big, xs, k = _geometry(x, plate)
    ls = lam[st]
    lp, lq = ls[:, 1] - ls[:, 0], ls[:, 2] - ls[:, 0]
    omega = np.cross(lp, xs[:, 2] - xs[:, 0]) + np.cross(xs[:, 1] - xs[:, 0], lq)
    lam_j = np.einsum("tjs,tsk->tjk", plate["coef"], ls)
    r = (np.einsum("tk,tjk->tj", omega, big) + np.einsum("tk,tjk->tj", w, lam_j)) / (2.0 * area[:, None])
    mom = np.einsum("tjl,tl->tj", cm, k - plate["k0"])
    cr = np.einsum("tjl,tl->tj", cm, r)
    xo = np.einsum("tsk,tk->ts", xs, omega) + np.einsum("tsk,tk->ts", ls, w)
    xw = np.einsum("tsk,tk->ts", xs, w)
    return {
        "plate_coef": 0.5 * (mom[:, :, None] * xo[:, None, :] + cr[:, :, None] * xw[:, None, :]),
        "plate_const": 0.5 * (mom[:, :, None] * omega[:, None, :] + cr[:, :, None] * w[:, None, :]),
        "plate_area": -np.einsum("tj,tj->t", cr, k),
        "plate_k0": -area[:, None] * cr,
    }


def energy_partials(x: np.ndarray, plate: dict) -> dict:
    """``dW/dP`` (R3) of the plate energy at ``x`` (n, 3), keys of :func:`mixed_partials`."""
    area, cm = plate["area"], plate["moduli"]
    w, _, xs, k = _geometry(x, plate)
    dk = k - plate["k0"]
    mom = np.einsum("tjl,tl->tj", cm, dk)
    xw = np.einsum("tsk,tk->ts", xs, w)
    return {
        "plate_coef": 0.5 * mom[:, :, None] * xw[:, None, :],
        "plate_const": 0.5 * mom[:, :, None] * w[:, None, :],
        "plate_area": 0.5 * np.einsum("tj,tj->t", mom, dk) - np.einsum("tj,tj->t", mom, k),
        "plate_k0": -area[:, None] * mom,
    }
