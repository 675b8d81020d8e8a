"""barhinge.sensitivity wrt "vertices" of scenes with the continuum membranes.

The kernel `barhinge.terms.membranes.rest_partials` is checked against central differences of
the membranes' own energy and contracted gradient in the rest nodes at fixed positions (the
rest shapes rebuilt by `rest_shape` at every step).  The whole chain is checked against
refolded equilibria: every flat-sheet coordinate is moved by +-h and +-h/2, the scene is
re-folded by Newton from the base state (`barhinge.sensitivities.refold.refold`, the reference
of `refold.difference`) and the quantities measured on the same refolds; the central
differences are Richardson-combined as in `refold.difference`.  The error is the 2-norm over
the whole (n, 2) derivative, relative; RTOL is the sensitivity goal.
"""

from __future__ import annotations

import numpy as np
import pytest

import barhinge as bh
from _creased_sheets import creased_union_jack
from barhinge.errors import SensitivityError
from barhinge.sensitivities import refold
from barhinge.sensitivities.quantities import resolve
from barhinge.terms import membranes

#: Relative error of the adjoint against the extrapolated refolds (the sensitivity goal).
RTOL = 1e-5
MATERIAL = bh.PhysicalStiffness(E=10.0, nu=0.3, t=0.05, crease_length_scale=1.0, panels="continuum")


def _strip(terms, tol):
    """The clamped union-jack 3 x 3 sheet of tests/test_sensitivity_continuum.py (mountain
    crease at x = 2/3 folded to 40 % of -90 deg, the two left columns held), with ``terms`` in
    place of the plates and the right edge loaded in and out of plane; folded to ``tol``."""
    sheet, on = creased_union_jack(3, 2.0 / 3.0)
    v = sheet.vertices
    right = np.flatnonzero(np.isclose(v[:, 0], 1.0))
    held = [int(i) for i in np.flatnonzero(v[:, 0] < 0.5)]
    scene = bh.Scene(sheet, stiffness=MATERIAL, percent=0.4, supports=held, terms=terms,
                     loads={int(i): (1e-4, 3e-5, 2e-5) for i in right})
    res = bh.fold(scene, solver="newton", tol=tol)
    assert res.converged and res.certificate.stability == "stable"
    assert res.certificate.n_auto_supports == 0
    return scene, res, int(right[1])


def _refold_gradients(scene, res, quantities, h, tol):
    """Richardson-extrapolated differences (n, dim) of every quantity wrt every flat-sheet
    coordinate, from the same refolds (module doc)."""
    v = scene.mesh.vertices
    out = np.zeros((len(quantities),) + v.shape)
    for node in range(v.shape[0]):
        for c in range(v.shape[1]):
            unit = np.zeros(v.shape)
            unit[node, c] = 1.0
            central = []
            for step in (h, h / 2):
                values = [[resolve(*refold.refold(scene, res, "vertices", s * unit, tol), q).value
                           for q in quantities] for s in (step, -step)]
                central.append((np.array(values[0]) - np.array(values[1])) / (2 * step))
            out[:, node, c] = (4.0 * central[1] - central[0]) / 3.0
    return out


def _error(adjoint, reference):
    return float(np.linalg.norm(adjoint - reference) / np.linalg.norm(reference))


def test_rest_partials_match_differences_in_the_rest_nodes():
    """dW/dX and d(lam . g)/dX at fixed x against central differences (h = 1e-5) of
    `membranes.energy` and `membranes.gradient` with the rest shapes of `rest_shape` at the
    moved rest nodes, out of plane too.  Measured: 9e-10 and 5e-10 (1e-3: 9e-6, 5e-6, O(h^2))."""
    rng = np.random.default_rng(1)
    rest = np.array([[0, 0, 0], [1, 0, 0], [0.2, 0.9, 0], [1.1, 1.0, 0.1], [0.5, -0.8, 0.05]], float)
    faces = np.array([[0, 1, 2], [1, 3, 2], [0, 4, 1]])
    x = rest + 0.15 * rng.standard_normal(rest.shape)
    lam = rng.standard_normal(rest.shape)
    lame, mu = (np.full(len(faces), c) for c in membranes.plane_stress_lame(10.0, 0.3))
    t = 0.05

    def forward(rest):
        area, shape = membranes.rest_shape(rest, faces)
        ah = area * t
        g = np.zeros_like(x)
        membranes.gradient(x, faces, shape, ah, lame, mu, g)
        return membranes.energy(x, faces, shape, ah, lame, mu, np.zeros(len(faces))), float(np.sum(lam * g))

    area, _ = membranes.rest_shape(rest, faces)
    per_corner = membranes.rest_partials(x, rest, faces, area * t, lame, mu, lam)
    h = 1e-5
    for k, corners in enumerate(per_corner):
        kernel = np.zeros_like(rest)
        for i in range(3):
            np.add.at(kernel, faces[:, i], corners[:, i])
        fd = np.zeros_like(rest)
        for node in range(len(rest)):
            for c in range(3):
                step = np.zeros_like(rest)
                step[node, c] = h
                fd[node, c] = (forward(rest + step)[k] - forward(rest - step)[k]) / (2 * h)
        assert _error(kernel, fd) <= 1e-7, ("energy", "lam . g")[k]


@pytest.mark.parametrize("terms, tol", [(("fold_hinges", "facet_hinges", "membranes"), 1e-11),
                                        (("bars", "fold_hinges", "facet_hinges", "membranes"), 1e-10)])
def test_clamped_loaded_sheet_matches_refolds(terms, tol):
    """A node's displacement, the compliance and the energy wrt all 32 flat-sheet coordinates,
    the membranes with facet hinges for bending (and with bars as well: the Filipov bar areas
    and facet-hinge stiffness rules on the same rest nodes).  The refolds go to the scene's
    Newton floor (1e-11; 1e-10 with bars).  Measured (displacement, compliance, energy),
    without bars: h = 2e-3 6e-9, 1e-8, 3e-9; h = 1e-3 4e-9, 7e-9, 2e-10; h = 1e-4 4e-8, 7e-8,
    6e-11; with bars: 5e-8, 8e-8, 3e-9; 3e-8, 4e-8, 2e-10; 3e-7, 7e-7, 6e-11.  Below 1e-3 the
    refolds' residual (about tol / h) dominates; the test takes 2e-3 and 1e-3."""
    scene, res, node = _strip(terms, tol)
    quantities = (("displacement", node, 2), "compliance", "energy")
    adjoint = [bh.sensitivity(res, q, "vertices")["vertices"] for q in quantities]
    for h in (2e-3, 1e-3):
        reference = _refold_gradients(scene, res, quantities, h, tol)
        for q, a, r in zip(quantities, adjoint, reference):
            assert _error(a, r) <= RTOL, (q, h, _error(a, r))


def test_panel_mesh_without_bars_or_facet_hinges_matches_refolds():
    """On an N5B8 Miura-ori cell the membranes and fold hinges do not depend on the panels,
    so "vertices" is not refused there: the flat sheet held out of plane and along its left
    edge, pulled in plane on its right edge (13 nodes x 2 coordinates).  Measured at
    h = 1e-3: displacement 1.3e-9, compliance 2.1e-9, energy 5e-12 (h = 1e-4: 4e-8, 4e-8, 6e-11)."""
    mesh = bh.triangulate(bh.patterns.miura(1, 1, 1.0, 1.0, 1.0), panels="n5b8")
    v = mesh.vertices
    left = np.flatnonzero(np.isclose(v[:, 0], v[:, 0].min()))
    right = np.flatnonzero(np.isclose(v[:, 0], v[:, 0].max()))
    supports = [(int(i), c) for i in left for c in (0, 1)] + [(i, 2) for i in range(len(v))]
    scene = bh.Scene(mesh, stiffness=MATERIAL, percent=0.0, supports=supports,
                     terms=("fold_hinges", "membranes"), loads={int(i): (2e-2, 1e-2, 0.0) for i in right})
    res = bh.fold(scene, solver="newton", tol=1e-11)
    assert res.converged and res.certificate.stability == "stable"
    quantities = (("displacement", int(right[0]), 0), "compliance", "energy")
    reference = _refold_gradients(scene, res, quantities, 1e-3, 1e-11)
    for q, r in zip(quantities, reference):
        assert _error(bh.sensitivity(res, q, "vertices")["vertices"], r) <= RTOL, q


def test_panel_meshes_with_bars_stay_refused():
    mesh = bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0), panels="n5b8")
    panel = bh.Scene(mesh, stiffness=MATERIAL, percent=0.3,
                     terms=("bars", "fold_hinges", "facet_hinges", "membranes"))
    res = bh.fold(panel, solver="newton", tol=1e-10)
    with pytest.raises(SensitivityError, match="panel mesh .* triangulate without panels"):
        bh.sensitivity(res, "energy", "vertices")
