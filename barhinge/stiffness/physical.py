"""`PhysicalStiffness`: a bar-and-hinge sheet from E, nu, t and a crease length scale.

Origami Simulator's stiffnesses are dimensionless knobs, two of them mesh
dependent (docs/derivations.md §origami-simulator).  This preset derives every constant from the
sheet's material so that the answer does not depend on how finely it is meshed:

* bars: ``k = E A / L`` with areas from `physical_rules` (Filipov et al.'s
  triangle-area rule by default, the equilateral-exact rule as an option, and
  the N5B8 rectangle areas for panels meshed with `barhinge.meshing.panels.n5b8`);
* facet hinges between triangles: the discrete-shell weight,
  ``k = 6 c_B D |e|^2 / A_e`` with ``c_B = 1/6`` (docs/derivations.md §hinge-energy-density), times
  ``facet_factor``; N5B8 spokes: MERLIN2's ``L0 D (d/t)^(1/3) / d`` (linear law);
* fold hinges: ``k = L D / L*`` for a crease of length L;
* face-angle springs: none by default (``face = 0``): in-plane stiffness comes
  from the bars, so a scene with this preset should not name ``"faces"``;
* masses: ``density t area / 3`` lumped to each triangle's corners;
* damping ``c = 2 zeta sqrt(k m_min)`` per bar, as the peer, and a time step
  from Gershgorin bounds on the assembled stiffness and damping at rest (the
  stability limit of semi-implicit Euler with explicit damping).

With ``panels="continuum"`` the panels are the continuum's instead of the bars
and facet hinges (the preset's ``default_terms``, which a `barhinge.Scene`
builds unless it names its own):

* membranes: one constant-strain triangle per face (`barhinge.terms.membranes`,
  plane stress, St Venant-Kirchhoff), exact for any homogeneous strain on any
  mesh and any nu, where bars fix the lattice's Poisson ratio at 1/3;
* panel bending: the six-node patch plate triangle (`barhinge.terms.plates`),
  exact for any constant curvature on any mesh (Kirchhoff's D and nu), where
  facet hinges converge to the mesh's own anisotropic plate;
* fold hinges ``k = L D / L*`` as with the bars (the crease model is the same
  in both); no bars, facet hinges or face springs.  The masses and the time
  step are computed as for the bars, but the explicit solver refuses these
  terms (its fused kernels do not have them): solve with Newton, relaxation or
  arc length.

Units: any consistent system (e.g. N, mm, MPa, t/mm^3); the model works in the
pattern's own units (no normalisation), so results need no conversion.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from .. import options
from ..errors import SceneError
from .rules import (
    bending_rigidity,
    equilateral_exact_rule,
    fold_hinge_stiffness,
    n5b8_bend_stiffness,
    n5b8_rectangle_areas,
    triangle_area_rule,
)
from .presets import ElementParameters, Topology
from ..terms.dihedral import fold_angle_gradient

BAR_AREA_RULES = ("filipov", "equilateral")
#: Panel models: Filipov et al.'s bars and facet hinges, or the continuum's membranes and plates.
PANEL_MODELS = ("filipov", "continuum")
#: The terms a scene builds by default for ``panels="continuum"``.
CONTINUUM_TERMS = ("fold_hinges", "membranes", "panel_bending")


@dataclass(frozen=True)
class PhysicalStiffness:
    """Stiffness of a sheet of a real material (docs/derivations.md §lattice-moduli, §hinge-energy-density).

    Parameters
    ----------
    E : float
        Young's modulus (force / length^2).
    nu : float
        Poisson ratio, in [0, 0.5).
    t : float
        Sheet thickness (length).
    crease_length_scale : float
        L* (length): a crease of length L gets hinge stiffness ``L D / L*``;
        smaller is stiffer.
    density : float
        Mass per volume (mass / length^3), for the lumped masses.
    bar_area_rule : {"filipov", "equilateral"}
        ``"filipov"``: A = 2 t S / ((1 - nu) P) per triangle (Filipov et al. 2017);
        ``"equilateral"``: A = 3 t S / P (exact E on equilateral meshes).
    facet_coefficient : float
        c_B of the discrete-shell facet hinges (1/6 matches clamped Kirchhoff
        bending on equilateral meshes).
    facet_factor : float
        Multiplies every facet-hinge stiffness (e.g. 1e6 for rigid panels).
    face : float
        Face-angle stiffness (energy / rad^2) if a scene names ``"faces"``.
    damping : float
        Damping ratio zeta of the bars for the explicit solver.
    dt_factor : float
        Fraction of the Gershgorin-bounded critical time step.
    integration : {"euler", "verlet"}
    panels : {"filipov", "continuum"}
        ``"filipov"`` (default): bars and facet hinges (module doc);
        ``"continuum"``: membranes and panel bending from E, nu, t
        (`CONTINUUM_TERMS`, module doc).
    """

    E: float
    nu: float
    t: float
    crease_length_scale: float
    density: float = 1.0
    bar_area_rule: str = "filipov"
    facet_coefficient: float = 1.0 / 6.0
    facet_factor: float = 1.0
    face: float = 0.0
    damping: float = 0.45
    dt_factor: float = 0.9
    integration: str = "euler"
    panels: str = "filipov"

    #: The explicit solver tracks hinge angles by the nearest branch, not Origami Simulator's rule
    peer_branch_rule: ClassVar[bool] = False

    def __post_init__(self):
        for name in ("E", "t", "crease_length_scale", "density", "dt_factor", "facet_coefficient"):
            options.real("PhysicalStiffness", name, getattr(self, name), 0.0, open_low=True,
                         error=SceneError)
        for name in ("face", "damping", "facet_factor"):
            options.real("PhysicalStiffness", name, getattr(self, name), 0.0, error=SceneError)
        options.real("PhysicalStiffness", "nu", self.nu, 0.0, 0.5, open_high=True, error=SceneError)
        if self.bar_area_rule not in BAR_AREA_RULES:
            raise SceneError(
                f"PhysicalStiffness: bar_area_rule {self.bar_area_rule!r} unknown; use one of {BAR_AREA_RULES}"
            )
        if self.panels not in PANEL_MODELS:
            raise SceneError(f"PhysicalStiffness: panels {self.panels!r} unknown; use one of {PANEL_MODELS}")
        if self.integration not in ("euler", "verlet"):
            raise SceneError(f"PhysicalStiffness: integration {self.integration!r} unknown; use 'euler' or 'verlet'")

    @property
    def D(self) -> float:
        """Bending rigidity E t^3 / (12 (1 - nu^2)) (force x length)."""
        return bending_rigidity(self.E, self.nu, self.t)

    @property
    def material(self) -> tuple[float, float, float]:
        """``(E, nu, t)``: what the continuum panel terms are built from."""
        return float(self.E), float(self.nu), float(self.t)

    @property
    def default_terms(self) -> tuple | None:
        """The terms a `barhinge.Scene` with this preset builds unless it names its own:
        None (the scene's usual ones) for ``panels="filipov"``, `CONTINUUM_TERMS` for
        ``"continuum"``."""
        return None if self.panels == "filipov" else CONTINUUM_TERMS

    # ----------------------------------------------------------------- preset
    def frame(self, vertices: np.ndarray) -> tuple[np.ndarray, float]:
        """The model works in the pattern's own units: identity frame."""
        return np.zeros(3), 1.0

    def triangle_bar_area(self, area: np.ndarray, perimeter: np.ndarray) -> np.ndarray:
        """Bar area each triangle gives to each of its bars (length^2)."""
        if self.bar_area_rule == "filipov":
            return triangle_area_rule(area, perimeter, self.t, self.nu)
        return equilateral_exact_rule(area, perimeter, self.t)

    def parameters(self, topology: Topology) -> ElementParameters:
        """Per-element stiffness, masses, damping and a stable time step."""
        x0 = topology.x0
        bar_index = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(topology.bars.tolist())}
        area = self._bar_areas(topology, bar_index)
        bar_k = self.E * area / topology.bar_lengths
        facet_k = self._facet_stiffness(topology)
        fold_k = fold_hinge_stiffness(self.D, topology.fold_lengths, self.crease_length_scale)
        masses = np.zeros(x0.shape[0])
        np.add.at(masses, topology.faces.reshape(-1), np.repeat(self.density * self.t * topology.face_areas / 3.0, 3))
        if np.any(masses <= 0):
            node = int(np.flatnonzero(masses <= 0)[0])
            raise SceneError(f"PhysicalStiffness: node {node} belongs to no triangle, so it has no mass")
        m_min = np.minimum(masses[topology.bars[:, 0]], masses[topology.bars[:, 1]])
        bar_damping = 2.0 * self.damping * np.sqrt(bar_k * m_min)
        omega = self._omega_bound(topology, bar_k, fold_k, facet_k, masses)
        gamma = self._damping_bound(topology, bar_damping, masses)
        # semi-implicit Euler with explicit damping, v+ = v - dt M^-1 (K x + C v):
        # a mode (omega^2, gamma) is stable iff dt^2 omega^2 + 2 dt gamma < 4,
        # i.e. dt < 4 / (gamma + sqrt(gamma^2 + 4 omega^2)); with the Gershgorin
        # bounds of M^-1 K and M^-1 C.  (For modal damping gamma = 2 zeta omega
        # this is the familiar 2 (sqrt(1 + zeta^2) - zeta) / omega.)
        dt = self.dt_factor * 4.0 / (gamma + np.sqrt(gamma**2 + 4.0 * omega**2))
        return ElementParameters(
            bar_k=bar_k,
            bar_damping=bar_damping,
            fold_k=fold_k,
            facet_k=facet_k,
            face_k=np.full(topology.faces.shape[0], float(self.face)),
            masses=masses,
            dt=float(dt),
            integration=self.integration,
        )

    def _bar_areas(self, topology: Topology, bar_index: dict) -> np.ndarray:
        lengths = topology.bar_lengths
        area = np.zeros(len(lengths))
        faces = topology.faces
        panel = topology.face_panel
        if panel is None:
            panel = np.arange(len(faces))
        order = np.argsort(panel, kind="stable")
        bounds = np.flatnonzero(np.diff(np.concatenate([[-1], panel[order], [-2]])))
        single = order[bounds[:-1][np.diff(bounds) == 1]]
        if len(single):
            # a one-triangle panel gives each of its three bars the triangle's rule (a bar lies
            # on at most two triangles, so the order of the additions does not change a bit)
            ids = _side_bars(topology.bars, faces[single], len(topology.x0))
            perimeter = (lengths[ids[:, 0]] + lengths[ids[:, 1]]) + lengths[ids[:, 2]]
            np.add.at(area, ids, self.triangle_bar_area(topology.face_areas[single], perimeter)[:, None])
        for start, stop in zip(bounds[:-1], bounds[1:]):
            if stop - start > 1:
                self._panel_areas(faces[order[start:stop]], topology, bar_index, area)
        return area

    def _panel_areas(self, tris: np.ndarray, topology: Topology, bar_index: dict, area: np.ndarray) -> None:
        """Bar areas of a panel with a centre node (MERLIN2's N5B8 rules)."""
        centre = _common_vertex(tris)
        # corners in order: triangle (a, b, centre) runs a -> b counterclockwise
        nxt = {}
        for tri in tris.tolist():
            k = tri.index(centre)
            nxt[tri[(k + 1) % 3]] = tri[(k + 2) % 3]
        corners = [next(iter(nxt))]
        while len(corners) < len(nxt):
            corners.append(nxt[corners[-1]])
        edges = [bar_index[_key(a, nxt[a])] for a in corners]
        spokes = [bar_index[_key(a, centre)] for a in corners]
        lengths = topology.bar_lengths
        if len(corners) == 4:
            w = 0.5 * (lengths[edges[0]] + lengths[edges[2]])
            h = 0.5 * (lengths[edges[1]] + lengths[edges[3]])
            a_w, a_h, a_s = n5b8_rectangle_areas(w, h, self.t, self.nu)
            area[[edges[0], edges[2]]] += a_w
            area[[edges[1], edges[3]]] += a_h
            area[spokes] += a_s
        else:
            x = topology.x0
            s = 0.5 * sum(np.linalg.norm(np.cross(x[b] - x[a], x[centre] - x[a])) for a, b in nxt.items())
            a = 2.0 * self.t * s / ((lengths[edges].sum() + lengths[spokes].sum()) * (1.0 - self.nu))
            area[edges] += a
            area[spokes] += a

    def _facet_stiffness(self, topology: Topology) -> np.ndarray:
        x = topology.x0
        h = topology.facet_hinges
        L = topology.facet_lengths
        if len(h) == 0:
            return np.zeros(0)
        u, v, wl, wr = (x[h[:, i]] for i in range(4))
        e = v - u
        a_left = 0.5 * np.linalg.norm(np.cross(e, wl - u), axis=1)
        a_right = 0.5 * np.linalg.norm(np.cross(e, wr - u), axis=1)
        # discrete-shell weight 3 |e|^2 / A_e (Grinspun et al. 2003), energy k theta^2 / 2
        # (docs/derivations.md §hinge-energy-density)
        k = 6.0 * self.facet_coefficient * self.D * L**2 / (a_left + a_right)
        if topology.face_panel is not None:
            spoke = self._spoke_hinges(topology)
            if spoke.any():
                d = self._spoke_diagonals(topology, np.flatnonzero(spoke))
                k[spoke] = n5b8_bend_stiffness(self.D, d, self.t, L[spoke])
        return self.facet_factor * k

    def _spoke_hinges(self, topology: Topology) -> np.ndarray:
        """True for facet hinges whose two triangles belong to the same multi-triangle panel."""
        tri_of = {}
        for i, tri in enumerate(topology.faces.tolist()):
            tri_of[frozenset(tri)] = i
        panel = topology.face_panel
        counts = np.bincount(panel)
        out = np.zeros(len(topology.facet_hinges), dtype=bool)
        for r, (u, v, wl, wr) in enumerate(topology.facet_hinges.tolist()):
            p0 = panel[tri_of[frozenset((u, v, wl))]]
            p1 = panel[tri_of[frozenset((u, v, wr))]]
            out[r] = p0 == p1 and counts[p0] > 2
        return out

    def _spoke_diagonals(self, topology: Topology, rows: np.ndarray) -> np.ndarray:
        """Diagonal through each spoke: the spoke plus its panel's most nearly opposite spoke."""
        x = topology.x0
        tri_panel = {frozenset(t): p for t, p in zip(topology.faces.tolist(), topology.face_panel.tolist())}
        panel_tris = {}
        for t, p in zip(topology.faces.tolist(), topology.face_panel.tolist()):
            panel_tris.setdefault(p, []).append(t)
        out = np.zeros(len(rows))
        for j, r in enumerate(rows):
            u, v, wl, _ = topology.facet_hinges[r].tolist()
            tris = np.array(panel_tris[tri_panel[frozenset((u, v, wl))]])
            c = _common_vertex(tris)
            corner = v if u == c else u
            s = x[corner] - x[c]
            others = [a for a in np.unique(tris) if a != c and a != corner]
            # lowest cosine, not lowest dot product: a long neighbouring spoke at a
            # little over 90 deg must not beat the short spoke on the same diagonal
            cosines = [np.dot(s, x[a] - x[c]) / np.linalg.norm(x[a] - x[c]) for a in others]
            opposite = others[int(np.argmin(cosines))]
            out[j] = np.linalg.norm(s) + np.linalg.norm(x[opposite] - x[c])
        return out

    def _omega_bound(self, topology, bar_k, fold_k, facet_k, masses) -> float:
        """Gershgorin bound on the highest angular frequency of M^-1 K at rest.

        K = sum_e k_e g_e g_e^T with g_e the gradient of a bar's length or a
        hinge's angle; each row sum of |K| is at most sum_e k_e |g_e,d| |g_e|_1.
        """
        x = topology.x0
        n = x.shape[0]
        rows = np.zeros((n, 3))
        b = topology.bars
        t = (x[b[:, 1]] - x[b[:, 0]]) / topology.bar_lengths[:, None]
        contrib = bar_k[:, None] * np.abs(t) * (2.0 * np.abs(t).sum(axis=1))[:, None]
        np.add.at(rows, b[:, 0], contrib)
        np.add.at(rows, b[:, 1], contrib)
        for hinges, ks in ((topology.fold_hinges, fold_k), (topology.facet_hinges, facet_k)):
            if len(hinges):
                _add_hinge_rows(x, np.ascontiguousarray(hinges, dtype=np.int64),
                                np.ascontiguousarray(ks, dtype=np.float64), rows)
        return float(np.sqrt((rows / masses[:, None]).max()))

    @staticmethod
    def _damping_bound(topology, bar_damping, masses) -> float:
        """Gershgorin bound on the largest eigenvalue of M^-1 C (1 / time).

        Each bar damps the full relative velocity of its ends (as the peer), so
        it adds ``c`` to two diagonal and two off-diagonal entries per
        direction: a node's row sum of |C| is twice the sum of its bars' ``c``.
        """
        rows = np.zeros(masses.shape[0])
        np.add.at(rows, topology.bars[:, 0], 2.0 * bar_damping)
        np.add.at(rows, topology.bars[:, 1], 2.0 * bar_damping)
        return float((rows / masses).max())

    # ---------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        """JSON-ready parameters, with the preset's name under ``"preset"``."""
        return {"preset": "PhysicalStiffness", **dataclasses.asdict(self)}

    @classmethod
    def from_dict(cls, data: dict) -> "PhysicalStiffness":
        return cls(**{k: v for k, v in data.items() if k != "preset"})


def _side_bars(bars: np.ndarray, tri: np.ndarray, n: int) -> np.ndarray:
    """Index into ``bars`` (nb, 2) of the sides (a, b), (b, c), (c, a) of each triangle (m, 3).

    Raises
    ------
    SceneError
        If a side is not a bar (a mesh whose triangles and bars disagree).
    """
    key = np.minimum(bars[:, 0], bars[:, 1]).astype(np.int64) * n + np.maximum(bars[:, 0], bars[:, 1])
    order = np.argsort(key)
    sides = np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).astype(np.int64)  # (m, 3, 2)
    want = sides.min(axis=2) * n + sides.max(axis=2)
    at = np.minimum(np.searchsorted(key[order], want), len(key) - 1)
    found = order[at]
    if not np.array_equal(key[found], want):
        t, side = np.argwhere(key[found] != want)[0]
        raise SceneError(f"PhysicalStiffness: side {side} of triangle {tri[t].tolist()} is not a bar")
    return found


@njit(cache=True)
def _add_hinge_rows(x, hinges, ks, rows):
    """Add every hinge's ``k |g_d| |g|_1`` (`PhysicalStiffness._omega_bound`) into ``rows`` (n, 3).

    ``|g|_1`` is summed in NumPy's pairwise order for 12 entries (eight partial sums
    combined as a tree, then the last four in turn), so the bound, and the time step set by
    it, are those of ``np.abs(g).sum()`` to the bit.
    """
    g = np.zeros((4, 3))
    flat = np.zeros(12)
    for h in range(hinges.shape[0]):
        u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
        fold_angle_gradient(x, u, v, wl, wr, g)
        for i in range(4):
            for d in range(3):
                flat[3 * i + d] = abs(g[i, d])
        l1 = ((flat[0] + flat[1]) + (flat[2] + flat[3])) + ((flat[4] + flat[5]) + (flat[6] + flat[7]))
        for i in range(8, 12):
            l1 += flat[i]
        k = ks[h]
        for i, node in enumerate((u, v, wl, wr)):
            for d in range(3):
                rows[node, d] += k * flat[3 * i + d] * l1


def _key(a: int, b: int) -> tuple[int, int]:
    return (a, b) if a < b else (b, a)


def _common_vertex(tris: np.ndarray) -> int:
    common = set(tris[0].tolist())
    for tri in tris[1:].tolist():
        common &= set(tri)
    if len(common) != 1:
        raise SceneError("PhysicalStiffness: a multi-triangle panel must share exactly one centre node")
    return int(next(iter(common)))
