"""MERLIN-style bar-and-hinge models built from explicit nodes, bars and hinges.

A :class:`MerlinModel` is the discretised model of MERLIN / python-merlin2 /
AFEM / Sim-FAST written out: nodes, bars (rest length, area, modulus, bar law)
and rotational springs ``(j, k, i, l)`` (axis ``j-k``, wing ``i`` on the first
panel, ``l`` on the second) with rest angle, stiffness per unit length, hinge
length ``L0`` and hinge law, plus supports and a reference load.  It implements
the static side of the Model contract (``energy``, ``gradient``, ``hessian``,
``fixed_dofs``, ``prescribed``, ``x0``, ``loads``), so the static solvers
(``newton``, ``relax``) and path following (``arclength``) run it through
``barhinge.fold``; explicit dynamics needs Origami Simulator's elements of a
`Scene` (build one with :func:`scene_from_panels`).  It exposes the internal
force and the reference load separately for the path-following solver
(:mod:`barhinge.solvers.arclength`).

Angles follow MERLIN (data/implicit-reference/CONVENTIONS.md): the
*dihedral* ``theta in [0, 2 pi)``, ``pi`` flat; ``fold_angles`` converts to
the FOLD sign (``pi - theta``).

:func:`kresling` reproduces MERLIN's ``GetDiSym`` (Kresling_Folding.m) and
:meth:`MerlinModel.from_reference_json` rebuilds the reference models of
data/implicit-reference exactly (their own bar and hinge laws).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SceneError, where
from ..result.frames import vertex_mean
from ..stiffness import laws
from .builders import kresling, n5b8_arguments, panel_elements
from ..terms import bars as _bars
from ..terms import hinges as _hinges
from ..terms.assembly import StencilPattern
from .dihedral import dihedral_angle
from .reference import reference_arguments

# ----------------------------------------------------------------------------
# the model


def _bar_lengths(x, bars):
    """Length of every bar (nb,), as the bar term measures it (`barhinge.terms.bars.lengths`)."""
    out = np.empty(len(bars))
    _bars.lengths(x, bars, out)
    return out


def _per_item(value, n, name, dtype=float):
    """Broadcast a scalar or check a per-item sequence of length ``n``."""
    arr = np.asarray(value, dtype=dtype)
    if arr.ndim == 0:
        return np.full(n, arr, dtype=dtype)
    if arr.shape != (n,):
        raise SceneError(f"{name}: expected a scalar or {n} values, got shape {arr.shape}")
    return arr.copy()


def _law_codes(value, n, table, name):
    if isinstance(value, str):
        value = [value] * n
    value = list(value)
    if len(value) != n:
        raise SceneError(f"{name}: expected one law name or {n} names, got {len(value)}")
    codes = np.empty(n, dtype=np.int64)
    for e, v in enumerate(value):
        if v not in table:
            raise SceneError(f"{name}[{e}]: unknown law {v!r}; choose one of {sorted(table)}")
        codes[e] = table[v]
    return codes


def _boundary(n, supports, displacements, pre):
    """The fixed components (n, 3) bool and their prescribed displacements (n, 3) of MERLIN's
    ``Supp`` rows ``(node, fx, fy, fz)`` and displacement rows ``(node, dx, dy, dz)`` (every
    non-zero component of a displacement row is fixed and moved by that amount)."""
    fixed = np.zeros((n, 3), dtype=bool)
    if supports is not None:
        for r, row in enumerate(np.asarray(supports, dtype=np.int64).reshape(-1, 4)):
            if not 0 <= row[0] < n:
                raise SceneError(f"{pre}supports[{r}] names node {row[0]}, outside 0..{n - 1}")
            fixed[row[0]] |= row[1:].astype(bool)
    prescribed = np.zeros((n, 3))
    if displacements is not None:
        for r, row in enumerate(np.asarray(displacements, dtype=float).reshape(-1, 4)):
            node = int(row[0])
            if not (row[0] == node and 0 <= node < n) or not np.isfinite(row[1:]).all():
                raise SceneError(f"{pre}displacements[{r}] = {row.tolist()} needs a node in "
                                 f"0..{n - 1} and three finite components")
            moved = row[1:] != 0.0
            fixed[node] |= moved
            prescribed[node, moved] = row[1:][moved]
    return fixed, prescribed


def _reference_load(n, loads, pre):
    """The reference load (n, 3) of MERLIN's ``Load`` rows ``(node, Fx, Fy, Fz)`` (summed per
    node) or of a full (n, 3) array."""
    load = np.zeros((n, 3))
    if loads is not None:
        arr = np.asarray(loads, dtype=float)
        if arr.shape == (n, 3):
            return arr.copy()
        for r, row in enumerate(arr.reshape(-1, 4)):
            node = int(row[0])
            if not 0 <= node < n:
                raise SceneError(f"{pre}loads[{r}] names node {node}, outside 0..{n - 1}")
            load[node] += row[1:]
    return load


class MerlinModel:
    """A bar-and-hinge model given element by element, as MERLIN describes it.

    Parameters
    ----------
    nodes : array_like, shape (n, 3)
        Reference (stress-free) node positions.
    bars : array_like of int, shape (n_bars, 2)
        Node pairs.
    bar_area : float or array_like, shape (n_bars,)
        Cross-section areas ``A`` (length^2).
    bar_modulus : float or array_like, shape (n_bars,)
        ``E`` (St-Venant, linear) or ``C0`` (Ogden), force / length^2.
    bar_law : str or sequence of str
        ``"ogden"`` (MERLIN, default), ``"stvenant"`` (AFEM) or ``"linear"``.
    hinges : array_like of int, shape (n_hinges, 4)
        ``(j, k, i, l)``: axis ``j-k``, wing ``i`` of the first panel, ``l`` of the second.
    hinge_k : float or array_like, shape (n_hinges,)
        Stiffness per unit hinge length (moment / rad / length).
    hinge_law : str or sequence of str
        ``"enhanced_linear"`` (MERLIN, default), ``"linear"``,
        ``"enhanced_linear_afem"`` or ``"super_linear"``.
    bar_rest_length : array_like, optional
        Rest lengths ``L``; default: lengths in ``nodes``.
    hinge_rest_angle : array_like, optional
        Rest dihedrals ``theta0`` (rad, ``pi`` flat); default: angles in ``nodes`` ("as is").
    hinge_length : array_like, optional
        ``L0`` multiplying every hinge law; default: axis lengths in ``nodes``.
    theta1, theta2 : float or array_like
        Linear range of the enhanced-linear laws (rad); MERLIN's 45 and 315 degrees by default.
    ogden_alpha : (float, float)
        Ogden exponents ``(alpha1, alpha2)``, default ``(5, 1)``.
    super_linear_floor : float
        Tangent floor of the super-linear law (python-merlin2: ``1e-3``).
    hinge_length_mode : {"rest", "current"}
        ``"rest"`` (default): every hinge law is multiplied by the fixed
        ``hinge_length``, the model is conservative and the Hessian symmetric.
        ``"current"``: AFEM's ``OriHinge``, which multiplies by the current
        axis length; its force is not the gradient of an energy, so
        :meth:`energy` raises and :meth:`hessian` is the (non-symmetric)
        consistent tangent.  Use it only to reproduce AFEM with the path solver.
    supports : array_like of int, shape (n_supports, 4), optional
        Rows ``(node, fx, fy, fz)`` with 1 for a fixed component (MERLIN's ``Supp``).
    loads : array_like, shape (n_loads, 4) or (n, 3), optional
        Reference load: rows ``(node, Fx, Fy, Fz)`` (MERLIN's ``Load``) or a full (n, 3) array.
    load_factor : float
        Factor on the reference load in :meth:`energy` / :meth:`gradient` (default 1).
    displacements : array_like, shape (n_rows, 4), optional
        Prescribed displacements, rows ``(node, dx, dy, dz)`` (MERLIN's ``Load``
        rows under ``load_type = 'displacement'``): every non-zero component is
        supported and moved by that amount (``fixed_dofs``, ``prescribed``);
        the static solvers apply them with their continuation factor.
    source : str, optional
        Where the model came from, for error messages.

    Notes
    -----
    Total potential ``Pi(x) = U_bars + U_hinges - load_factor * F . (x - x0)``.
    """

    def __init__(self, nodes, bars, bar_area, bar_modulus, hinges, hinge_k, *,
                 bar_law="ogden", hinge_law="enhanced_linear", bar_rest_length=None,
                 hinge_rest_angle=None, hinge_length=None, theta1=math.radians(45.0),
                 theta2=math.radians(315.0), ogden_alpha=(5.0, 1.0), super_linear_floor=1e-3,
                 hinge_length_mode="rest", supports=None, loads=None, load_factor=1.0,
                 displacements=None, source=None):
        self.source = source
        pre = where(source)
        x0 = np.array(nodes, dtype=float)
        if x0.ndim != 2 or x0.shape[1] != 3:
            raise SceneError(f"{pre}nodes must have shape (n, 3), got {x0.shape}")
        n = x0.shape[0]
        self.x0 = x0
        self.n_nodes = n
        bars = np.array(bars, dtype=np.int64).reshape(-1, 2)
        hinges = np.array(hinges, dtype=np.int64).reshape(-1, 4)
        for name, arr in (("bars", bars), ("hinges", hinges)):
            bad = np.flatnonzero(((arr < 0) | (arr >= n)).any(axis=1))
            if bad.size:
                raise SceneError(
                    f"{pre}{name}[{bad[0]}] = {arr[bad[0]].tolist()} names a node outside 0..{n - 1}; "
                    "node indices are 0-based"
                )
        self.bars = bars
        self.hinges = hinges
        nb, nh = len(bars), len(hinges)
        lengths = _bar_lengths(x0, bars)
        self.bar_rest_length = (lengths if bar_rest_length is None
                                else _per_item(bar_rest_length, nb, "bar_rest_length"))
        if nb and np.min(self.bar_rest_length) <= 0:
            b = int(np.argmin(self.bar_rest_length))
            raise SceneError(f"{pre}bar {b} {bars[b].tolist()} has zero rest length; merge its nodes")
        self.bar_area = _per_item(bar_area, nb, "bar_area")
        self.bar_modulus = _per_item(bar_modulus, nb, "bar_modulus")
        self.bar_law = _law_codes(bar_law, nb, laws.BAR_LAWS, "bar_law")
        self.bar_p1 = np.full(nb, float(ogden_alpha[0]))
        self.bar_p2 = np.full(nb, float(ogden_alpha[1]))
        self.hinge_k = _per_item(hinge_k, nh, "hinge_k")
        self.hinge_law = _law_codes(hinge_law, nh, laws.HINGE_LAWS, "hinge_law")
        axis = x0[hinges[:, 1]] - x0[hinges[:, 0]]
        self.hinge_length = (np.sqrt((axis * axis).sum(axis=1)) if hinge_length is None
                             else _per_item(hinge_length, nh, "hinge_length"))
        t1 = _per_item(theta1, nh, "theta1")
        t2 = _per_item(theta2, nh, "theta2")
        if nh and not np.all((0 < t1) & (t1 < t2) & (t2 < 2 * np.pi)):
            raise SceneError(f"{pre}need 0 < theta1 < theta2 < 2 pi for every hinge (radians)")
        sl = self.hinge_law == laws.HINGE_SUPER_LINEAR
        self.hinge_p1 = np.where(sl, float(super_linear_floor), t1)
        self.hinge_p2 = np.where(sl, 0.0, t2)
        self.theta1, self.theta2 = t1, t2
        if hinge_length_mode not in ("rest", "current"):
            raise SceneError(f"{pre}hinge_length_mode must be 'rest' or 'current', got {hinge_length_mode!r}")
        self.hinge_length_mode = hinge_length_mode
        as_is = self.dihedral_angles(x0) if nh else np.zeros(0)
        self.hinge_rest_angle = (as_is if hinge_rest_angle is None
                                 else _per_item(hinge_rest_angle, nh, "hinge_rest_angle"))
        self.fixed_dofs, self.prescribed = _boundary(n, supports, displacements, pre)
        self.load = _reference_load(n, loads, pre)
        self.load_factor = float(load_factor)
        self.masses = np.ones(n)  # unit nodal masses, for explicit dynamics only
        self._pattern = StencilPattern(n, (bars, hinges))
        self._hvals = np.zeros(len(self._pattern.slot))
        # scratch of every evaluation (`_run`): per-element energies and hinge angles, and the
        # constant zero branch reference that keeps MERLIN's dihedral in [0, 2 pi)
        self._e_bars, self._e_hinges = np.empty(nb), np.empty(nh)
        self._theta, self._branch = np.empty(nh), np.zeros(nh)

    # -- evaluation -------------------------------------------------------

    def _run(self, x, want_grad, want_hess, grad=None):
        """Bars and hinges on the shared terms (`barhinge.terms.bars.law_terms`,
        `barhinge.terms.hinges.law_terms`), values into ``self._hvals``.

        The hinge ``(j, k, i, l)`` is the shared element's ``(u, v, wl, wr)``, whose law
        angle ``pi - rho`` is MERLIN's dihedral (`barhinge.merlin.dihedral`); a zero
        branch reference keeps it in ``[0, 2 pi)``.  Returns ``(bar, hinge) energy`` and
        the gradient.
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(self.n_nodes, 3)
        if grad is None:
            grad = np.zeros((self.n_nodes, 3))
        o = self._pattern.offsets
        eb = _bars.law_terms(x, self.bars, self.bar_rest_length, self.bar_area, self.bar_modulus,
                             self.bar_law, self.bar_p1, self.bar_p2, want_grad, want_hess, self._e_bars, grad,
                             self._hvals[o[0]:o[1]])
        theta = self._theta
        eh = _hinges.law_terms(x, self.hinges, self._branch, self.hinge_rest_angle, self.hinge_k,
                               self.hinge_length, self.hinge_law, self.hinge_p1, self.hinge_p2,
                               self.hinge_length_mode == "current", want_grad, want_hess, self._e_hinges,
                               theta, grad, self._hvals[o[1]:o[2]])
        if np.isnan(theta).any():
            h = int(np.flatnonzero(np.isnan(theta))[0])
            raise SceneError(f"{where(self.source)}hinge {h} {self.hinges[h].tolist()}: a wing is collinear "
                             "with its axis (a face of zero area) at this state; it has no dihedral")
        return np.array([eb, eh]), grad

    def internal_energy_terms(self, x):
        """Stored energy per term, ``{"bars": U_b, "hinges": U_h}``."""
        if self.hinge_length_mode == "current":
            raise SceneError(
                f"{where(self.source)}hinge_length_mode='current' (AFEM) has no energy: its hinge "
                "force is not a gradient; build the model with hinge_length_mode='rest'"
            )
        e, _ = self._run(x, False, False)
        return {"bars": float(e[0]), "hinges": float(e[1])}

    def internal_energy(self, x):
        """Stored (strain) energy of bars and hinges at positions ``x`` (n, 3)."""
        e, _ = self._run(x, False, False)
        return float(e[0] + e[1])

    def energy_terms(self, x):
        """Energy per term including ``"external" = -load_factor F.(x - x0)``."""
        t = self.internal_energy_terms(x)
        t["external"] = -self.load_factor * float(np.sum(self.load * (np.asarray(x) - self.x0)))
        return t

    def energy(self, x):
        """Total potential ``U(x) - load_factor F.(x - x0)``."""
        return sum(self.energy_terms(x).values())

    def internal_gradient(self, x, out=None):
        """Internal force ``dU/dx``, shape (n, 3)."""
        _, g = self._run(x, True, False, out)
        return g

    def gradient(self, x, out=None):
        """Gradient of the total potential, ``dU/dx - load_factor F``, shape (n, 3)."""
        g = self.internal_gradient(x, out)
        g -= self.load_factor * self.load
        return g

    def hessian(self, x):
        """Exact Hessian of the total potential, ``scipy.sparse.csr_matrix`` (3n, 3n)."""
        self._run(x, True, True)
        return self._pattern.matrix(self._hvals)

    def internal_gradient_hessian(self, x):
        """Internal force (n, 3) and Hessian (csr, 3n x 3n) in one assembly pass."""
        _, g = self._run(x, True, True)
        return g, self._pattern.matrix(self._hvals)

    def dihedral_angles(self, x):
        """Dihedral angle of every hinge, MERLIN convention, ``[0, 2 pi)``, shape (n_hinges,)."""
        x = np.asarray(x, dtype=float).reshape(self.n_nodes, 3)
        h = self.hinges
        return np.array([dihedral_angle(x, a, b, c, d) for a, b, c, d in h])

    def fold_angles(self, x):
        """Fold angle of every hinge, FOLD sign: ``pi - theta`` (0 flat)."""
        return np.pi - self.dihedral_angles(x)

    def to_pattern_units(self, x):
        """Positions in the input's units (the model is built in them)."""
        return np.asarray(x, dtype=float).copy()

    def from_pattern_units(self, x):
        """Positions in model units: the input's own (a copy)."""
        return np.asarray(x, dtype=float).copy()

    # -- the rest of the model contract (`barhinge.model.StructuralModel`) --------

    #: hinge angles are measured, not tracked against a branch reference
    hinge_state = None
    #: no self-contact term
    contact = None
    #: no crease-pattern mesh (elements are given one by one)
    mesh = None
    #: no scene (a sensitivity of a MERLIN result needs one given)
    scene = None

    @property
    def bar_rest(self) -> np.ndarray:
        """Rest lengths of the bars (n_bars,), `bar_rest_length`."""
        return self.bar_rest_length

    @property
    def reference_load(self) -> np.ndarray:
        """The reference load ``F`` (n, 3) that `load_factor` scales (MERLIN's ``Load``)."""
        return self.load

    def track(self, x) -> None:
        """No-op: no branch reference and no contact guard to update."""

    def force_scale(self) -> float:
        """The static solvers' force scale, `barhinge.linalg.linear.drive_force_scale`: the
        largest nodal load, or force of the prescribed displacements (no fold targets to drive).

        Its certificate measures the residual on the median scale of
        `barhinge.result.certificate.force_scale`.
        """
        from ..linalg.linear import drive_force_scale

        return drive_force_scale(self)

    def collision_free_fraction(self, x, x_next) -> float:
        """1.0: without a contact term every step is free."""
        return 1.0

    # -- the static solvers' side of the Model contract ----------------------

    @property
    def percent(self) -> float:
        """Always 1: a MerlinModel has no fold targets to scale (its rest angles are fixed).

        The static solvers (`barhinge.solvers.newton`, ``relax``) continue in
        the load instead: their factor ``t`` scales :attr:`loads`.
        """
        return 1.0

    def set_percent(self, percent: float) -> None:
        """No-op (see :attr:`percent`); the continuation factor scales the load."""

    @property
    def loads(self) -> np.ndarray:
        """Applied nodal load ``load_factor * F`` (n, 3), what :meth:`gradient` subtracts."""
        return self.load_factor * self.load

    def bar_strain(self, x) -> np.ndarray:
        """Engineering strain ``l / L - 1`` of every bar (n_bars,)."""
        return _bar_lengths(np.ascontiguousarray(x, dtype=float).reshape(self.n_nodes, 3),
                            self.bars) / self.bar_rest_length - 1.0

    def vertex_strain(self, x) -> np.ndarray:
        """Mean absolute bar strain over the bars at each node (n,), as Origami Simulator reports."""
        return vertex_mean(self.n_nodes, self.bars, np.abs(self.bar_strain(x)))

    def result(self, x, *, history, steps, wall_time, converged, solver, info=None,
               load_factor=None, load=None, certificate=None, **certify_options):
        """A `barhinge.Result` of the state ``x`` (n, 3) (what every solver returns).

        ``fold_angles`` are per hinge (FOLD sign, :meth:`fold_angles`), there is
        no crease-pattern mesh (``mesh=None``), and the energies are the
        internal terms plus ``"external" = -load_factor load . (x - x0)``
        (defaults: the model's ``load_factor`` and reference ``load``, (n, 3));
        no energies for AFEM's current-length hinges, which have none.
        ``certificate`` (a `barhinge.result.certificate.Certificate`) defaults to the
        certificate of ``x`` against this model's own gradient at tolerance
        ``info["tol"]`` (1e-8 if absent).
        """
        from ..result.certificate import certify
        from ..result.result import Result

        x = np.asarray(x, dtype=float).reshape(self.n_nodes, 3)
        vs = self.vertex_strain(x)
        energies = {}
        if self.hinge_length_mode == "rest":
            energies = self.internal_energy_terms(x)
            lf = self.load_factor if load_factor is None else float(load_factor)
            f = self.load if load is None else np.asarray(load, dtype=float)
            energies["external"] = -lf * float(np.sum(f * (x - self.x0)))
        return Result(positions=self.to_pattern_units(x), fold_angles=self.fold_angles(x),
                      bar_strain=self.bar_strain(x), vertex_strain=vs,
                      average_vertex_error=float(vs.mean()) if vs.size else 0.0,
                      energies=energies, history=history, steps=int(steps),
                      wall_time=float(wall_time), converged=bool(converged), solver=solver,
                      info=info or {},
                      certificate=certificate if certificate is not None else certify(
                          self, x, **{"tol": (info or {}).get("tol", 1e-8),
                                      "reason": "" if converged else "the solver stopped short",
                                      **certify_options}))

    # -- builders ----------------------------------------------------------

    @classmethod
    def from_panels(cls, nodes, panels, *, bar_area, bar_modulus, hinge_k, **kwargs):
        """Build an N4B5-type model from triangular panels, as python-merlin2 does.

        Bars are every panel edge: interior edges (shared by two panels)
        sorted, then boundary edges sorted.  Every interior edge is a hinge
        ``(j, k, i, l)`` with ``(j, k)`` the sorted axis pair, ``i`` the third
        node of the panel that lists ``j -> k`` consecutively and ``l`` that of
        the other panel; rest angles are the angles of ``nodes``.

        Parameters
        ----------
        nodes : array_like, shape (n, 3)
        panels : sequence of triples of int
            Triangles; their vertex order sets the hinge orientation.
        bar_area, bar_modulus, hinge_k
            As in :class:`MerlinModel`.
        **kwargs
            Passed on to :class:`MerlinModel` (laws, supports, loads, limits).
        """
        bars, hinges = panel_elements(panels)
        return cls(nodes, bars, bar_area, bar_modulus, hinges, hinge_k, **kwargs)

    @classmethod
    def n5b8(cls, nodes, panels, *, modulus, poisson, thickness, l_scale_factor=None,
             theta1=math.radians(45.0), theta2=math.radians(315.0), **kwargs):
        """Build MERLIN2's N5B8 model with its ``'auto'`` material calibration.

        Geometry (MERLIN2 / python-merlin2 ``prepare_data``): every panel of
        four or more vertices gets a centre node, appended after ``nodes`` in
        panel order (a quad: the crossing of its diagonals, taken on the shorter
        one when they are skew; larger panels: the vertex mean, which is
        MERLIN2's optimal centre for centrally symmetric panels, not in
        general) and is split into the triangles ``(p_k, p_k+1, c)``.  Bars:
        the spokes ``(c, p_k)`` panel by panel, then the interior panel edges
        (sorted), then the boundary edges (sorted).  Hinges: one bending hinge
        per spoke ``(c, p_k, p_k-1, p_k+1)``, then one folding hinge per
        interior panel edge ``(j, k, i, l)`` (``j < k``, ``i`` on the triangle
        that lists ``j -> k``; where both do, the one whose sorted vertices
        come first, as MERLIN2 does).  Rest angles are the input's.

        Calibration (Filipov, Liu, Tachi, Schenk & Paulino, Int. J. Solids
        Struct. 124 (2017) 26; ``G = E t^3 / (12 (1 - nu^2))``):

        * fold hinges, per unit length ``L_F``:
          ``k_f = 1 / (1/k_l + 1/k_m) / L_F`` with ``k_l = G / L_s`` and
          ``k_m = 0.55 G (L_F / t)^(1/3)``; enhanced-linear law;
        * bend hinges, per unit length: ``k_b = G (D / t)^(1/3) / D`` with ``D``
          the spoke plus its most opposite spoke (a quad: the diagonal);
          super-linear law (python-merlin2 ``super_linear_bend``);
        * bar areas, summed over the panels a bar belongs to: triangle
          ``2 t S / (P (1 - nu))`` (``S`` area, ``P`` perimeter) on its edges;
          quad of mean width ``w`` (edges 0, 2) and height ``h`` (edges 1, 3):
          ``t |h^2 - nu w^2| / (2 h (1 - nu^2))`` on edges 0, 2,
          ``t |w^2 - nu h^2| / (2 w (1 - nu^2))`` on edges 1, 3 and
          ``t nu (h^2 + w^2)^(3/2) / (2 h w (1 - nu^2))`` on the spokes;
          larger panels ``2 t S / ((P + sum of spokes)(1 - nu))`` on edges and spokes;
        * Ogden bars (alpha = 5, 1) of initial modulus ``E``.

        Parameters
        ----------
        nodes : array_like, shape (n, 3)
        panels : sequence of sequences of int
            Panel vertex loops (0-based); their order orients the hinges.
        modulus, poisson, thickness : float
            ``E``, ``nu``, ``t`` of the sheet.
        l_scale_factor : float, optional
            The length scale ``L_s`` of ``k_l`` (python-merlin2's
            ``l_scale_factor``, used as a length); default twice the mean fold length.
        theta1, theta2 : float
            Limits of the fold hinges' enhanced-linear law (rad).
        **kwargs
            ``supports``, ``loads``, ``load_factor``, ``source`` of :class:`MerlinModel`.
        """
        args, keywords = n5b8_arguments(nodes, panels, modulus=modulus, poisson=poisson,
                                        thickness=thickness, l_scale_factor=l_scale_factor,
                                        theta1=theta1, theta2=theta2, source=kwargs.get("source"))
        return cls(*args, **keywords, **kwargs)

    @classmethod
    def kresling(cls, n=8, layers=2, height=1.0, twist=None, *, bar_area=0.1, bar_modulus=5e3,
                 hinge_k=1e-3, **kwargs):
        """MERLIN's Kresling_Folding model: bottom ring fixed, ``-1 z`` on every top node.

        Defaults are those of Kresling_Folding.m (and of the shared reference):
        ``Kf = 1e-3``, Ogden bars ``E0 = 5e3``, ``Abar = 0.1``, enhanced-linear
        hinges with limits 45 / 315 degrees.  See :func:`kresling` for the geometry.
        """
        nodes, panels = kresling(n, layers, height, twist)
        supports = [(i, 1, 1, 1) for i in range(n)]
        loads = [(i, 0.0, 0.0, -1.0) for i in range((layers - 1) * n, layers * n)]
        kwargs.setdefault("supports", supports)
        kwargs.setdefault("loads", loads)
        return cls.from_panels(nodes, panels, bar_area=bar_area, bar_modulus=bar_modulus,
                               hinge_k=hinge_k, **kwargs)

    @classmethod
    def from_reference_json(cls, path, **overrides):
        """Rebuild a shared reference model (data/implicit-reference/*.json) exactly.

        python-merlin2 files: bars, rest lengths, areas, bend and fold hinges
        with rest angles, stiffness per length and hinge lengths as stored;
        Ogden bars; fold hinges enhanced-linear, bend hinges super-linear when
        the file's ``constitutive.bend_hinges`` says so.  AFEM files: St-Venant
        bars, ``hinges(i,j,k,l)`` reordered to ``(j,k,i,l)``, AFEM's hinge law
        with AFEM's current axis length (``hinge_length_mode="current"``).
        Sim-FAST files: St-Venant bars, springs with their (possibly j/k swapped)
        orientation and rest angles, enhanced-linear (``K`` stored as total, so
        ``k = K / L0``).

        Moduli and hinge limits are read from the file (or its ``mirrors``
        text where the file stores them only there); ``overrides`` (any
        :class:`MerlinModel` keyword) replace what the file gives.

        Returns
        -------
        MerlinModel
            With ``.reference`` holding the parsed JSON.
        """
        kw, data = reference_arguments(path)
        kw.update(overrides)
        kw["source"] = str(path)
        model = cls(**kw)
        model.reference = data
        return model
