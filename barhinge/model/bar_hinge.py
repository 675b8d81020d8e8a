"""The bar-and-hinge model of a scene: flat arrays per term, energy, gradient, Hessian.

Total potential (model units):

    Pi(x) = sum_bars E_b + sum_fold_hinges E_h + sum_facet_hinges E_h
            + sum_faces E_t + sum_triangles (W_membrane + W_bending) - f_ext . (x - x0)

with the terms of `barhinge.terms.bars`, `.hinges` and `.faces`, the continuum
panels of `barhinge.terms.membranes` and `barhinge.terms.plates` when the scene
names ``"membranes"`` / ``"panel_bending"``, plus the
self-contact barrier of `barhinge.contact.barrier` when the scene names ``"contact"``
(``Model.contact``; None otherwise, and then nothing of it is built or run).
Hinge angles
are tracked continuously against ``Model.hinge_state`` (the angles of the last
accepted state, initially the rest angles); a solver calls `Model.track` after
every accepted step so that a crease folded past +-180 deg stays on its branch.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..stiffness import laws as _laws
from ..errors import SceneError, where
from ..result.frames import vertex_mean
from ..schedule import hinge_percents
from ..stiffness.presets import Topology
from ..terms import assembly as _assembly
from ..terms import bars as _bars
from ..terms import faces as _faces
from ..terms import hinges as _hinges
from ..terms import membranes as _membranes
from ..terms import plates as _plates

#: Assignments whose interior edges get a driven fold hinge / a facet hinge.
FOLD_ASSIGNMENTS = frozenset("MV")
FACET_ASSIGNMENTS = frozenset("FJ")


def _face_panel(mesh) -> np.ndarray | None:
    """Panel of every triangle from a panel-model mesh's metadata, else None."""
    panel = mesh.metadata.get("barhinge:face_panel")
    return None if panel is None else np.asarray(panel, dtype=np.int64)


def _topology(mesh, x0):
    """The `barhinge.stiffness.presets.Topology` of a triangulated mesh at rest positions
    ``x0`` (n, 3, model units), and the pattern edges of its fold and facet hinges.

    Refuses (`SceneError`) a zero-area face or a zero-length edge, naming it.
    """
    src = mesh.source
    edges = mesh.edges
    tri = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    ef = mesh.edge_faces()
    elen = np.linalg.norm(x0[edges[:, 1]] - x0[edges[:, 0]], axis=1)

    interior = (ef[:, 0] >= 0) & (ef[:, 1] >= 0)
    assign = np.asarray(mesh.assignments)
    fold = np.flatnonzero(interior & np.isin(assign, list(FOLD_ASSIGNMENTS)))
    facet = np.flatnonzero(interior & np.isin(assign, list(FACET_ASSIGNMENTS)))

    def hinge_rows(ids):
        # (u, v, wl, wr): the wing of a triangle is its vertex sum less the axis ends
        u, v = edges[ids, 0], edges[ids, 1]
        tsum = tri.sum(axis=1)
        wl = tsum[ef[ids, 0]] - u - v
        wr = tsum[ef[ids, 1]] - u - v
        return np.ascontiguousarray(np.stack([u, v, wl, wr], axis=1), dtype=np.int64)

    fold_h, facet_h = hinge_rows(fold), hinge_rows(facet)
    area = 0.5 * np.linalg.norm(
        np.cross(x0[tri[:, 1]] - x0[tri[:, 0]], x0[tri[:, 2]] - x0[tri[:, 0]]), axis=1
    )
    bad = np.flatnonzero(area <= 1e-14 * max(1.0, float(elen.max()) ** 2))
    if bad.size:
        raise SceneError(
            f"{where(src, f'face {int(bad[0])}')}has zero area; remove degenerate "
            "triangles (re-triangulate the pattern)"
        )
    bad = np.flatnonzero(elen <= 0)
    if bad.size:
        raise SceneError(f"{where(src, f'edge {int(bad[0])}')}has zero length; merge its vertices")
    topo = Topology(
        x0=x0, bars=edges.copy(), bar_lengths=elen,
        fold_hinges=fold_h, fold_lengths=elen[fold],
        facet_hinges=facet_h, facet_lengths=elen[facet],
        faces=tri, face_areas=area,
        face_panel=_face_panel(mesh),
    )
    return topo, fold, facet


class Model:
    """Flat arrays of a `Scene`, built once; implements `barhinge.model.StructuralModel`.

    Attributes
    ----------
    n_nodes : int
    x0 : ndarray (n, 3)
        Rest positions in model units.
    center, scale : ndarray (3,), float
        Model frame: ``model = (pattern - center) * scale``.
    bars : (nb, 2) int; bar_rest, bar_k, bar_damping : (nb,)
    bar_edges : (nb,) int
        Pattern edge of each bar.
    hinges : (nh, 4) int
        Fold hinges first, then facet hinges; node order (u, v, wl, wr).
    hinge_edges : (nh,) int; hinge_is_fold : (nh,) bool
    hinge_k : (nh,) torsional stiffness; hinge_full : (nh,) full target of fold
        hinges / rest angle of facet hinges (radians, FOLD sign).
    hinge_target : (nh,) current targets (see `set_percent`, `set_targets`).
    hinge_state : (nh,) angles of the last accepted state (branch reference).
    faces : (nt, 3) int; face_k : (nt,); face_rest : (nt, 3) rest corner angles.
    mem_faces : (nm, 3) int; mem_shape : (nm, 3, 2); mem_ah, mem_lam, mem_mu : (nm,)
        The constant-strain membranes (`barhinge.terms.membranes`); none unless named.
    plate : dict
        The panel-bending patches (`barhinge.terms.plates`); empty unless named.
    bar_law, hinge_law : (nb,), (nh,) int
        Constitutive law of every bar / hinge (`barhinge.stiffness.laws` codes, from
        ``scene.laws``); ``bar_law_p``, ``hinge_law_p`` (nb, 2), (nh, 2) their
        parameters.  Linear everywhere by default.
    masses : (n,); dt : float; integration : str
    loads : (n, 3) external forces; fixed_dofs : (n, 3) bool;
    prescribed : (n, 3) prescribed displacement of fixed components (model units).
    """

    def __init__(self, scene):
        self.scene = scene
        mesh = scene.mesh
        x_pat = mesh.vertices_3d
        center, scale = scene.stiffness.frame(x_pat)
        self.center = np.asarray(center, dtype=np.float64)
        self.scale = float(scale)
        x0 = (x_pat - self.center) * self.scale
        self.x0 = np.ascontiguousarray(x0)
        self.n_nodes = x0.shape[0]
        self.terms = tuple(scene.terms)

        topo, fold, facet = _topology(mesh, self.x0)
        params = scene.stiffness.parameters(topo)
        self.params = params
        self.masses = np.asarray(params.masses, dtype=np.float64)
        self.dt = float(params.dt)
        self.integration = params.integration

        use = set(self.terms)
        self._build_bars(mesh, topo, params, "bars" in use)
        self._build_hinges(mesh, topo, params, fold if "fold_hinges" in use else None,
                           facet if "facet_hinges" in use else None)
        self._build_faces(topo, params, "faces" in use)
        self._build_membranes(topo, "membranes" in use)
        self._build_plates(mesh, topo, "panel_bending" in use)
        #: the self-contact term (`barhinge.contact.barrier.BarrierTerm`), built only when the scene names it
        self.contact = self._contact_term(topo.faces, params) if "contact" in use else None
        self._build_laws(scene.laws)

        self._hess_cache = None
        self.loads = np.ascontiguousarray(scene.load_array(), dtype=np.float64)
        self.fixed_dofs = scene.fixed_mask()
        self.prescribed = scene.prescribed() * self.scale
        self.percent = float(scene.percent)
        self.hinge_target = np.zeros(len(self.hinges))
        #: per-hinge percents (start, end) of `set_targets`, or None: every fold hinge at `percent`
        self.hinge_drive = None
        self.set_percent(self.percent)
        if scene.schedule is not None:
            self.set_targets(hinge_percents(self, scene.schedule)[0])

    # ------------------------------------------------------------ building
    def _build_bars(self, mesh, topo, params, use: bool) -> None:
        """The bar arrays: one bar per pattern edge when the scene names ``"bars"``, else none."""
        if use:
            self.bars = np.ascontiguousarray(topo.bars, dtype=np.int64)
            self.bar_edges = np.arange(mesh.n_edges)
            self.bar_rest = topo.bar_lengths.copy()
            self.bar_k = np.asarray(params.bar_k, dtype=np.float64)
            self.bar_damping = np.asarray(params.bar_damping, dtype=np.float64)
        else:
            self.bars = np.zeros((0, 2), dtype=np.int64)
            self.bar_edges = np.zeros(0, dtype=np.int64)
            self.bar_rest = self.bar_k = self.bar_damping = np.zeros(0)

    def _build_hinges(self, mesh, topo, params, fold, facet) -> None:
        """The hinge arrays: fold hinges on the pattern edges ``fold`` (None: not named), then
        facet hinges on ``facet``; rest angles, full targets and the branch reference."""
        hs, he, hk, hfull, hfold = [], [], [], [], []
        if fold is not None:
            hs.append(topo.fold_hinges); he.append(fold); hk.append(np.asarray(params.fold_k, float))
            hfull.append(mesh.fold_angles[fold]); hfold.append(np.ones(len(fold), bool))
        if facet is not None:
            hs.append(topo.facet_hinges); he.append(facet); hk.append(np.asarray(params.facet_k, float))
            hfull.append(np.full(len(facet), np.nan)); hfold.append(np.zeros(len(facet), bool))
        self.hinges = np.ascontiguousarray(np.vstack(hs) if hs else np.zeros((0, 4), np.int64))
        self.hinge_edges = np.concatenate(he) if he else np.zeros(0, np.int64)
        self.hinge_k = np.concatenate(hk) if hk else np.zeros(0)
        self.hinge_is_fold = np.concatenate(hfold) if hfold else np.zeros(0, bool)
        rest = np.zeros(len(self.hinges))
        _hinges.angles(self.x0, self.hinges, np.zeros(len(self.hinges)), rest)
        self.hinge_rest = rest
        full = np.concatenate(hfull) if hfull else np.zeros(0)
        self.hinge_full = np.where(self.hinge_is_fold, full, rest)
        self.hinge_state = rest.copy()

    def _build_faces(self, topo, params, use: bool) -> None:
        """The face-angle spring arrays when the scene names ``"faces"``, else none."""
        if use:
            self.faces = np.ascontiguousarray(topo.faces)
            self.face_k = np.asarray(params.face_k, dtype=np.float64)
            self.face_rest = np.zeros((len(topo.faces), 3))
            _faces.rest_angles(self.x0, self.faces, self.face_rest)
        else:
            self.faces = np.zeros((0, 3), dtype=np.int64)
            self.face_k = np.zeros(0)
            self.face_rest = np.zeros((0, 3))
        self.face_areas = topo.face_areas

    def _material(self, term: str):
        """``(E, nu, t)`` of the scene's preset for the continuum term ``term``, or `SceneError`."""
        st = self.scene.stiffness
        if st.material is None:
            raise SceneError(f"{where(self.source)}the term {term!r} needs a material (E, nu, t), which "
                             f"the preset {type(st).__name__} has not: use "
                             "barhinge.PhysicalStiffness(E=..., nu=..., t=..., crease_length_scale=...)")
        return st.material

    def _build_membranes(self, topo, use: bool) -> None:
        """The constant-strain membrane arrays (`barhinge.terms.membranes`) of every triangle
        when the scene names ``"membranes"``, else none: ``mem_shape`` (nt, 3, 2), ``mem_ah``,
        ``mem_lam``, ``mem_mu`` (nt,)."""
        if use:
            E, nu, t = self._material("membranes")
            area, self.mem_shape = _membranes.rest_shape(self.x0, topo.faces)
            lam, mu = _membranes.plane_stress_lame(E, nu)
            self.mem_ah = area * t
            self.mem_lam = np.full(len(area), lam)
            self.mem_mu = np.full(len(area), mu)
            self.mem_faces = np.ascontiguousarray(topo.faces)
        else:
            self.mem_faces = np.zeros((0, 3), dtype=np.int64)
            self.mem_shape = np.zeros((0, 3, 2))
            self.mem_ah = self.mem_lam = self.mem_mu = np.zeros(0)

    def _build_plates(self, mesh, topo, use: bool) -> None:
        """The panel-bending arrays (`barhinge.terms.plates.build_patches`) when the scene names
        ``"panel_bending"``, else none.

        A triangle's patch continues across an interior edge of a panel (assignment
        F or J: the triangulation's own edges) and stops, with free rotation, at
        creases (M, V: the fold hinge's), cuts and the border; ``plate`` holds the
        arrays (``stencil`` (nt, 6), ``coef``, ``const``, ``moduli``, ``area``,
        ``k0``).
        """
        if not use:
            self.plate = {"stencil": np.zeros((0, 6), dtype=np.int64), "coef": np.zeros((0, 3, 6)),
                          "const": np.zeros((0, 3, 3)), "moduli": np.zeros((0, 3, 3)),
                          "area": np.zeros(0), "k0": np.zeros((0, 3))}
            return
        E, nu, t = self._material("panel_bending")
        index = {tuple(sorted(e)): i for i, e in enumerate(mesh.edges.tolist())}
        assign = np.asarray(mesh.assignments)

        def continues(u, v):
            return assign[index[(u, v)]] in FACET_ASSIGNMENTS

        across = _plates.edge_neighbours(topo.faces, continues)
        D = E * t**3 / (12.0 * (1.0 - nu**2))
        self.plate = _plates.build_patches(self.x0, topo.faces, across, D, nu, source=self.source)
        # build_patches' inputs, for the rest-shape derivative (sensitivities.rest_geometry_plates)
        self.plate_inputs = (np.asarray(topo.faces, dtype=np.int64), across, D, nu)

    def _plate_args(self):
        """The plate arrays in the order of the `barhinge.terms.plates` kernels' arguments."""
        p = self.plate
        return p["stencil"], p["coef"], p["const"], p["moduli"], p["area"], p["k0"]

    def plate_curvatures(self, x: np.ndarray) -> np.ndarray:
        """Curvature (k_11, k_22, k_12) of every panel-bending triangle at ``x`` (nt, 3), 1 / length,
        in each triangle's rest frame (`barhinge.terms.plates`, eq. 1)."""
        p = self.plate
        out = np.zeros((len(p["area"]), 3))
        _plates.curvatures(self._x(x), p["stencil"], p["coef"], p["const"], p["area"], out)
        return out

    @property
    def continuum_terms(self) -> tuple:
        """The continuum panel terms this model built (``"membranes"``, ``"panel_bending"``):
        the explicit solver steps them by `barhinge.solvers.explicit.run_steps_continuum`,
        relaxation's fused kernel does not evaluate them."""
        return tuple(t for t in ("membranes", "panel_bending") if t in self.terms)

    def _build_laws(self, laws) -> None:
        """The constitutive law of every bar and hinge (`barhinge.stiffness.laws.scene_laws`);
        linear terms keep the plain kernels, so a scene without laws evaluates exactly as before."""
        spec = _laws.scene_laws(laws)
        law_b = spec["bars"]
        self.bar_law = np.full(len(self.bars), law_b[0], dtype=np.int64)
        self.bar_law_p = np.tile(np.array(law_b[1:], float), (len(self.bars), 1))
        fold_c, facet_c = np.array(spec["fold_hinges"], float), np.array(spec["facet_hinges"], float)
        per_hinge = np.where(self.hinge_is_fold[:, None], fold_c[None, :], facet_c[None, :])
        self.hinge_law = per_hinge[:, 0].astype(np.int64)
        self.hinge_law_p = np.ascontiguousarray(per_hinge[:, 1:3]).reshape(-1, 2)
        self._bar_laws = bool(np.any(self.bar_law != _laws.BAR_LINEAR))
        self._hinge_laws = bool(np.any(self.hinge_law != _laws.HINGE_LINEAR))

    #: the model's loads are applied at factor 1 (`loads` is the `reference_load`)
    load_factor = 1.0

    @property
    def source(self) -> str:
        """The pattern file the scene's mesh came from (``"scene"`` if none), for messages."""
        return self.scene.mesh.source or "scene"

    @property
    def mesh(self):
        """The scene's triangulated `barhinge.CreasePattern`."""
        return self.scene.mesh

    @property
    def reference_load(self) -> np.ndarray:
        """The scene's nodal loads (n, 3), model units: what an arc-length method scales."""
        return self.loads

    # ---------------------------------------------------------------- units
    def to_pattern_units(self, x: np.ndarray) -> np.ndarray:
        """Positions (n, 3) in model units -> the pattern's own length units."""
        return np.asarray(x) / self.scale + self.center

    def from_pattern_units(self, x: np.ndarray) -> np.ndarray:
        """Positions (n, 3) in pattern units -> model units."""
        return (np.asarray(x, dtype=np.float64) - self.center) * self.scale

    @property
    def radius(self) -> float:
        """Largest distance of a rest node from the rest bounding-box centre (model units)."""
        c = 0.5 * (self.x0.min(axis=0) + self.x0.max(axis=0))
        return float(np.sqrt(((self.x0 - c) ** 2).sum(axis=1)).max())

    # --------------------------------------------------------------- driving
    def set_percent(self, p: float) -> None:
        """Drive fold hinges to ``p x`` their full angle (facet hinges keep their rest angle).

        After `set_targets`, ``p`` runs along its per-hinge percents instead:
        fold hinge ``i`` goes to ``(start_i + p (end_i - start_i)) x`` its
        full angle.
        """
        if not np.isfinite(p):
            raise SceneError(f"Model.set_percent: percent must be finite, got {p}")
        self.percent = float(p)
        if self.hinge_drive is not None:
            start, end = self.hinge_drive
            p = start + p * (end - start)
        self.hinge_target[:] = np.where(self.hinge_is_fold, p * self.hinge_full, self.hinge_full)

    def set_targets(self, percent, start=None) -> None:
        """Drive each fold hinge to its own percent of its full angle (a stage of a fold order).

        Sets ``percent`` to 1; `set_percent` then moves every fold hinge
        along the straight line from ``start`` (at 0) to ``percent`` (at 1),
        so that a solver's continuation in the percent folds this stage
        (`barhinge.schedule`).

        Parameters
        ----------
        percent : array_like, shape (nh,)
            Fraction of its full angle per hinge (entries of facet hinges
            are not used: they keep their rest angle).
        start : array_like, shape (nh,), optional
            Per-hinge percents at ``percent = 0``; default 0 (the flat sheet).
        """
        end = np.array(percent, dtype=np.float64).reshape(-1)
        begin = np.zeros_like(end) if start is None else np.array(start, dtype=np.float64).reshape(-1)
        for name, arr in (("percent", end), ("start", begin)):
            if arr.shape != (len(self.hinges),) or not np.isfinite(arr).all():
                raise SceneError(f"Model.set_targets: {name} must be {len(self.hinges)} finite "
                                 f"numbers (one per hinge), got shape {arr.shape}")
        self.hinge_drive = (begin, end)
        self.set_percent(1.0)

    def fold_angles(self, x: np.ndarray, previous: np.ndarray | None = None) -> np.ndarray:
        """Angle of every hinge (nh,), FOLD sign, on the branch nearest ``previous``
        (default `hinge_state`)."""
        ref = self.hinge_state if previous is None else np.asarray(previous, dtype=np.float64)
        out = np.zeros(len(self.hinges))
        _hinges.angles(self._x(x), self.hinges, ref, out)
        return out

    def dihedral_angles(self, x: np.ndarray) -> np.ndarray:
        """Dihedral angle of every hinge (nh,), ``pi - fold angle`` (``pi`` flat)."""
        return np.pi - self.fold_angles(x)

    def track(self, x: np.ndarray) -> None:
        """Accept state ``x``: its hinge angles become the branch reference (and the
        reference of the contact term's crossing guard, `barhinge.contact.barrier`)."""
        self.hinge_state = self.fold_angles(x)
        if self.contact is not None:
            self.contact.accept(x)

    # ------------------------------------------------------------- energies
    def _x(self, x):
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.shape != (self.n_nodes, 3):
            raise SceneError(f"Model: positions have shape {x.shape}, expected ({self.n_nodes}, 3)")
        return x

    def energy_terms(self, x: np.ndarray) -> dict:
        """Energy of each named term plus ``"external"`` (= -f . (x - x0))."""
        x = self._x(x)
        out = {}
        if "bars" in self.terms:
            eb = np.zeros(len(self.bars))
            if self._bar_laws:
                out["bars"] = self._law_bars(x, eb)
            else:
                out["bars"] = _bars.energy(x, self.bars, self.bar_k, self.bar_rest, eb)
        if len(self.hinges) or "fold_hinges" in self.terms or "facet_hinges" in self.terms:
            eh = np.zeros(len(self.hinges))
            if self._hinge_laws:
                self._law_hinges(x, eh)
            else:
                _hinges.energy(x, self.hinges, self.hinge_k, self.hinge_target, self.hinge_state, eh)
            if "fold_hinges" in self.terms:
                out["fold_hinges"] = float(eh[self.hinge_is_fold].sum())
            if "facet_hinges" in self.terms:
                out["facet_hinges"] = float(eh[~self.hinge_is_fold].sum())
        if "faces" in self.terms:
            out["faces"] = _faces.energy(x, self.faces, self.face_k, self.face_rest, np.zeros(len(self.faces)))
        if "membranes" in self.terms:
            out["membranes"] = _membranes.energy(x, self.mem_faces, self.mem_shape, self.mem_ah,
                                                 self.mem_lam, self.mem_mu, np.zeros(len(self.mem_faces)))
        if "panel_bending" in self.terms:
            out["panel_bending"] = _plates.energy(x, *self._plate_args(), np.zeros(len(self.plate["area"])))
        if self.contact is not None:
            out["contact"] = self.contact.energy(x)
        out["external"] = -float(np.sum(self.loads * (x - self.x0)))
        return out

    def energy(self, x: np.ndarray) -> float:
        """Total potential energy (model units)."""
        return float(sum(self.energy_terms(x).values()))

    def gradient(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """dPi/dx, shape (n, 3); the nodal forces are minus this."""
        x = self._x(x)
        if out is None:
            out = np.zeros((self.n_nodes, 3))
        else:
            out[:] = 0.0
        if self._bar_laws:
            self._law_bars(x, np.empty(len(self.bars)), grad=out)
        else:
            _bars.gradient(x, self.bars, self.bar_k, self.bar_rest, out)
        scratch = np.empty(len(self.hinges))
        if self._hinge_laws:
            self._law_hinges(x, scratch, grad=out)
        else:
            _hinges.gradient(x, self.hinges, self.hinge_k, self.hinge_target, self.hinge_state, scratch, out)
        _faces.gradient(x, self.faces, self.face_k, self.face_rest, out)
        if len(self.mem_faces):
            _membranes.gradient(x, self.mem_faces, self.mem_shape, self.mem_ah, self.mem_lam, self.mem_mu, out)
        if len(self.plate["area"]):
            _plates.gradient(x, *self._plate_args(), out)
        if self.contact is not None:
            self.contact.gradient(x, out)
        out -= self.loads
        return out

    def internal_gradient_hessian(self, x: np.ndarray):
        """Internal force ``gradient + loads`` (n, 3) and the Hessian (csr, 3n x 3n)."""
        return self.gradient(x) + self.load_factor * self.loads, self.hessian(x)

    def _hessian_pattern(self) -> _assembly.StencilPattern:
        """The Hessian's `barhinge.terms.assembly.StencilPattern` of the bars, hinges,
        faces, membranes and plate patches (in that COO order), built once.

        It depends only on those stencils and ``n_nodes``; the cache is rebuilt
        if any of those arrays is replaced (not if edited in place).
        """
        stencils = (self.bars, self.hinges, self.faces, self.mem_faces, self.plate["stencil"])
        key = tuple(id(s) for s in stencils) + tuple(len(s) for s in stencils) + (self.n_nodes,)
        cache = self._hess_cache
        if cache is not None and cache[0] == key:
            return cache[1]
        pat = _assembly.StencilPattern(self.n_nodes, stencils)
        self._hess_cache = (key, pat)
        return pat

    def hessian(self, x: np.ndarray) -> sp.csr_matrix:
        """Exact Hessian d^2 Pi / dx^2 as a symmetric csr_matrix (3n, 3n).

        Dof ``3 i + c`` is component c of node i.  The term kernels write
        their element values into a COO buffer whose layout is fixed by the
        topology; they are summed into the cached CSR pattern in element order
        (`barhinge.terms.assembly`), so the matrix is symmetric to the bit.
        """
        x = self._x(x)
        nb, nh = len(self.bars), len(self.hinges)
        pat = self._hessian_pattern()
        o1, o2, o3, o4 = pat.offsets[1], pat.offsets[2], pat.offsets[3], pat.offsets[4]
        vals = np.empty(pat.slot.shape[0])
        if self._bar_laws:
            self._law_bars(x, np.empty(nb), vals=vals[:o1])
        else:
            _bars.hessian_values(x, self.bars, self.bar_k, self.bar_rest, vals[:o1])
        if self._hinge_laws:
            self._law_hinges(x, np.empty(nh), vals=vals[o1:o2])
        else:
            _hinges.hessian_values(x, self.hinges, self.hinge_k, self.hinge_target, self.hinge_state,
                                   vals[o1:o2])
        _faces.hessian_values(x, self.faces, self.face_k, self.face_rest, vals[o2:o3])
        _membranes.hessian_values(x, self.mem_faces, self.mem_shape, self.mem_ah, self.mem_lam,
                                  self.mem_mu, vals[o3:o4])
        _plates.hessian_values(x, *self._plate_args(), vals[o4:])
        h = pat.matrix(vals)
        if self.contact is not None:
            h = (h + self.contact.hessian(x, self.n_nodes)).tocsr()
        return h

    def _contact_term(self, tri, params):
        """The `barhinge.contact.barrier.BarrierTerm` of the scene's thickness, in model units.

        ``dmin`` = ``scene.thickness`` (model units), ``dhat`` =
        `barhinge.contact.barrier.DHAT` times it; barrier stiffness
        `barhinge.contact.barrier.kappa_for` of the median bar stiffness and
        ``scene.contact_stiffness`` (default `barhinge.contact.barrier.STIFFNESS`).
        Refuses (`SceneError`) a rest state whose layers are already closer than
        the thickness (the barrier's energy is infinite there).
        """
        from ..contact import barrier as _barrier

        kb = np.asarray(params.bar_k, dtype=np.float64)
        k_bar = float(np.median(kb)) if kb.size else 1.0
        rel = self.scene.contact_stiffness
        rel = _barrier.STIFFNESS if rel is None else float(rel)
        dmin = float(self.scene.thickness) * self.scale
        dhat = _barrier.DHAT * dmin
        term = _barrier.BarrierTerm(tri, self.x0, dmin, dhat,
                                    _barrier.kappa_for(k_bar, dmin, dhat, rel))
        gap = term.min_distance(self.x0)
        if gap <= dmin:
            raise SceneError(
                f"{where(self.scene.mesh.source)}two triangles or edges that share no vertex are "
                f"{gap / self.scale:.3g} apart at rest, not more than the thickness "
                f"{self.scene.thickness:.3g}: give a thickness below the gaps of the rest state")
        return term

    def collision_free_fraction(self, x: np.ndarray, x_next: np.ndarray) -> float:
        """Largest fraction in [0, 1] of the straight step ``x -> x_next`` (n, 3, model units)
        that brings no two primitives closer than the contact term's thickness
        (`barhinge.contact.barrier.BarrierTerm.max_step`); 1.0 without the contact term."""
        if self.contact is None:
            return 1.0
        return self.contact.max_step(x, x_next)

    def _law_bars(self, x, eout, grad=None, vals=None):
        """`barhinge.terms.bars.law_terms` on this model's bars (``A = 1``, ``E = k L``);
        adds into ``grad`` and writes ``vals`` where given; returns their energy."""
        nb = len(self.bars)
        return _bars.law_terms(x, self.bars, self.bar_rest, np.ones(nb), self.bar_k * self.bar_rest,
                               self.bar_law, self.bar_law_p[:, 0].copy(), self.bar_law_p[:, 1].copy(),
                               grad is not None, vals is not None, eout,
                               np.zeros((1, 3)) if grad is None else grad,
                               np.zeros(0) if vals is None else vals)

    def _law_hinges(self, x, eout, grad=None, vals=None):
        """`barhinge.terms.hinges.law_terms` on this model's hinges (total stiffness, length 1,
        rest dihedral ``pi - target``); adds into ``grad`` and writes ``vals`` where given;
        returns their energy."""
        nh = len(self.hinges)
        return _hinges.law_terms(x, self.hinges, self.hinge_state, np.pi - self.hinge_target, self.hinge_k,
                                 np.ones(nh), self.hinge_law, self.hinge_law_p[:, 0].copy(),
                                 self.hinge_law_p[:, 1].copy(), False, grad is not None, vals is not None,
                                 eout, np.empty(nh), np.zeros((1, 3)) if grad is None else grad,
                                 np.zeros(0) if vals is None else vals)

    # -------------------------------------------------------------- derived
    def bar_strain(self, x: np.ndarray) -> np.ndarray:
        """Engineering strain l / L0 - 1 of every pattern edge (n_edges,)."""
        x = self._x(x)
        edges = self.scene.mesh.edges
        l0 = np.linalg.norm(self.x0[edges[:, 1]] - self.x0[edges[:, 0]], axis=1)
        l = np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1)
        return l / l0 - 1.0

    def vertex_strain(self, x: np.ndarray) -> np.ndarray:
        """Per-vertex mean over its edges of |l / L0 - 1| (Origami Simulator's "strain" view)."""
        return vertex_mean(self.n_nodes, self.scene.mesh.edges, np.abs(self.bar_strain(x)))

    def edge_fold_angles(self, x: np.ndarray) -> np.ndarray:
        """Fold angle of every pattern edge (n_edges,), radians, FOLD sign.

        Hinge edges are tracked continuously (`hinge_state`); other interior
        edges are measured in (-pi, pi]; border edges are 0.
        """
        x = self._x(x)
        out = self.scene.mesh.measured_fold_angles(x)
        out[self.hinge_edges] = self.fold_angles(x)
        return out

    def result(self, x: np.ndarray, **fields):
        """The `barhinge.Result` of state ``x`` (n, 3, model units), certificate included
        (`barhinge.result.result.build_result`, which takes ``fields``)."""
        from ..result.result import build_result

        return build_result(self, x, **fields)

    def force_scale(self) -> float:
        """The scene's force scale F (model force units), used by every stopping test.

        The median of the nonzero per-node force magnitudes at the start state
        (`barhinge.result.certificate.force_scale`, which explains why the median: one
        sliver triangle made the largest nodal force, the scale used before,
        1e6 times the typical one).
        """
        from ..result.certificate import force_scale

        return force_scale(self)
