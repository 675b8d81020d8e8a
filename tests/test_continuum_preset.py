"""PhysicalStiffness(panels=...): the default keeps today's terms, "continuum" builds fold
hinges, membranes and panel bending; the assembled model's gradient and Hessian of the new terms
match finite differences; solvers and presets that cannot run the terms refuse them by name."""

import numpy as np
import pytest

import _finite_differences as finite
import barhinge
from barhinge.errors import SceneError
from barhinge.pattern import generators as patterns
from barhinge.scene import TERMS
from barhinge.solvers import explicit


def physical(**kw):
    return barhinge.PhysicalStiffness(E=10.0, nu=0.3, t=0.05, crease_length_scale=1.0, **kw)


def test_panels_choose_the_default_terms():
    sheet = patterns.single_crease()
    sheet = barhinge.triangulate(sheet) if not sheet.is_triangulated else sheet
    assert barhinge.Scene(sheet, stiffness=physical()).terms == TERMS
    assert barhinge.Scene(sheet, stiffness=physical(panels="continuum")).terms == (
        "fold_hinges", "membranes", "panel_bending")
    with pytest.raises(SceneError, match="panels 'shell' unknown"):
        physical(panels="shell")


def test_continuum_terms_need_a_material():
    sheet = patterns.flat_sheet("right", 2)
    with pytest.raises(SceneError, match="'membranes' needs a material"):
        barhinge.Model(barhinge.Scene(sheet, terms=("membranes",)))


def test_explicit_solver_steps_the_continuum_terms():
    # the explicit kernels of the continuum terms: tests/test_explicit_continuum.py
    sheet = patterns.flat_sheet("right", 2)
    scene = barhinge.Scene(sheet, stiffness=physical(panels="continuum"), loads={4: (0, 0, 1e-3)},
                           supports=[0, 1, 2])
    res = explicit.solve(scene, steps=10)
    assert res.steps == 10 and np.isfinite(res.positions).all()


def test_model_gradient_and_hessian_of_a_folded_continuum_sheet_match_finite_differences():
    sheet = patterns.flat_sheet("union_jack", 3)
    v = sheet.vertices
    on = np.isclose(v[sheet.edges, 0], v[:, 0].min() + (v[:, 0].max() - v[:, 0].min()) / 3).all(axis=1)
    assign = sheet.assignments.copy()
    assign[on] = "M"
    angles = sheet.fold_angles.copy()
    angles[on] = -np.pi / 2
    sheet = sheet.copy(assignments=assign, fold_angles=angles)
    model = barhinge.Model(barhinge.Scene(sheet, stiffness=physical(panels="continuum"), percent=0.4))
    x = model.x0 + np.random.default_rng(5).normal(0.0, 0.02, model.x0.shape)
    g = model.gradient(x)
    fd = finite.gradient(model.energy, x)
    fdh = finite.hessian(model.gradient, x)
    assert np.abs(g - fd).max() < 1e-6 * np.abs(g).max()
    H = model.hessian(x).toarray()
    assert np.abs(H - fdh).max() < 1e-5 * np.abs(H).max()
    assert np.array_equal(H, H.T)


def test_stress_free_hessian_holds_the_continuum_panels_at_rest_in_their_current_shape():
    """At a state that is no equilibrium, the material (stress-free) Hessian of the cross-check
    annihilates every infinitesimal rotation, as a stress-free rotation-invariant energy must;
    the full Hessian does not (its initial-stress part turns with the forces)."""
    from studies.crosscheck.check import stress_free_hessian

    sheet = patterns.flat_sheet("right", 3)
    model = barhinge.Model(barhinge.Scene(sheet, stiffness=physical(panels="continuum")))
    x = model.x0 + np.random.default_rng(6).normal(0.0, 0.05, model.x0.shape)
    before = model.hessian(x).toarray()
    K0 = stress_free_hessian(model, x).toarray()
    np.testing.assert_array_equal(model.hessian(x).toarray(), before)  # the model is left as it was
    for axis in np.eye(3):
        mode = np.cross(axis, x).ravel()
        assert np.abs(K0 @ mode).max() < 1e-9 * np.abs(K0).max() * np.abs(mode).max()
        assert np.abs(before @ mode).max() > 1e-4 * np.abs(before).max() * np.abs(mode).max()
