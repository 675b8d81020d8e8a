"""barhinge.sensitivity on scenes with constitutive laws, against independent references.

The laws' partials (`barhinge.stiffness.laws.hinge_law_partials`, `.bar_law_partials`) are
checked against central differences of the laws themselves; the contracted mixed
derivatives of the Model's law terms (`barhinge.sensitivities.elements.contract`,
``energy_partials``) against central differences of `barhinge.Model.gradient` and
``energy`` in each element parameter array at fixed positions; and `barhinge.sensitivity`
end to end against refolded central differences (`barhinge.sensitivities.refold`: Newton
to 1e-12 from the base state, Richardson-extrapolated, with the step study) on scenes
folded with each law, the enhanced-linear laws with limits that put some creases on their
outer (tan) branches.  Errors are relative 2-norms over each parameter's vector.
"""

from __future__ import annotations

import numpy as np
import pytest

import barhinge as bh
from barhinge.errors import SensitivityError
from barhinge.model.bar_hinge import Model
from barhinge.sensitivities import elements, refold
from barhinge.stiffness import laws

#: Relative 2-norm error of the adjoint against the extrapolated differences (the sensitivity goal).
RTOL = 1e-5
#: Enhanced-linear limits (MERLIN dihedral) that put creases folded past 1.6 rad on the tan branch.
LIMITS = {"theta1": np.pi - 1.6, "theta2": np.pi + 1.6}
PHYSICAL = bh.PhysicalStiffness(E=1.0, nu=0.3, t=0.3, crease_length_scale=0.5)


def _miura():
    return bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0))


def _check(adjoint, reference, what):
    adjoint, reference = np.atleast_1d(adjoint), np.atleast_1d(reference)
    err = np.linalg.norm(adjoint - reference) / np.linalg.norm(reference)
    assert err <= RTOL, f"{what}: relative error {err:.3g} (adjoint {adjoint}, refold {reference})"
    return err


def _model_at(scene, res):
    model = Model(scene)
    model.hinge_state = np.asarray(res.fold_angles)[model.hinge_edges]
    return model, model.from_pattern_units(res.positions)


# ------------------------------------------------------------------ the laws' partials
HINGE_CASES = [  # (code, theta, theta0, p1, p2): each branch of each law
    (laws.HINGE_LINEAR, 2.1, 2.6, 0.0, 0.0),
    (laws.HINGE_ENHANCED_LINEAR, 2.1, 2.6, 1.0, 5.0),      # linear range
    (laws.HINGE_ENHANCED_LINEAR, 0.4, 2.6, 1.0, 5.0),      # below theta1
    (laws.HINGE_ENHANCED_LINEAR, 5.6, 3.9, 1.0, 5.0),      # above theta2
    (laws.HINGE_ENHANCED_LINEAR_AFEM, 0.4, 2.6, 1.0, 5.0),
    (laws.HINGE_ENHANCED_LINEAR_AFEM, 5.6, 3.9, 1.0, 5.0),
    (laws.HINGE_SUPER_LINEAR, 2.1, 2.6, 1e-3, 0.0),
    (laws.HINGE_SUPER_LINEAR, 2.9, 2.6, 1e-3, 0.0),
]


@pytest.mark.parametrize("case", HINGE_CASES)
def test_hinge_law_partials_match_differences_of_the_law(case):
    code, theta, theta0, p1, p2 = case
    k, length, h = 0.7, 1.3, 1e-6
    ek, mk, er, mr = laws.hinge_law_partials(code, theta, theta0, k, length, p1, p2)

    def law(kk, t0):
        return np.array(laws.hinge_law(code, theta, t0, kk, length, p1, p2)[:2])

    fd_k = (law(k + h, theta0) - law(k - h, theta0)) / (2 * h)
    fd_r = (law(k, theta0 + h) - law(k, theta0 - h)) / (2 * h)
    np.testing.assert_allclose([ek, mk], fd_k, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose([er, mr], fd_r, rtol=1e-7, atol=1e-12)
    if code in (laws.HINGE_ENHANCED_LINEAR, laws.HINGE_ENHANCED_LINEAR_AFEM) and not p1 <= theta <= p2:
        # on the outer branches dM/dtheta0 is not -dM/dtheta (the limits are absolute)
        tangent = laws.hinge_law(code, theta, theta0, k, length, p1, p2)[2]
        assert abs(mr + tangent) > 0.1 * abs(mr)


@pytest.mark.parametrize("code, alpha", [(laws.BAR_LINEAR, (0.0, 0.0)), (laws.BAR_STVENANT, (0.0, 0.0)),
                                         (laws.BAR_OGDEN, (5.0, 1.0))])
@pytest.mark.parametrize("stretch", [0.93, 1.0, 1.08])
def test_bar_law_partials_match_differences_of_the_law(code, alpha, stretch):
    rest, area, modulus, h = 1.2, 0.8, 3.0, 1e-6
    ln = stretch * rest
    el, gl, ee, ge = laws.bar_law_partials(code, ln, rest, area, modulus, *alpha)

    def law(L, E):
        return np.array(laws.bar_law(code, ln, L, area, E, *alpha)[:2])

    fd_l = (law(rest + h, modulus) - law(rest - h, modulus)) / (2 * h)
    fd_e = (law(rest, modulus + h) - law(rest, modulus - h)) / (2 * h)
    np.testing.assert_allclose([el, gl], fd_l, rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose([ee, ge], fd_e, rtol=1e-7, atol=1e-10)


# ------------------------------------------------------------------ the Model's law terms
@pytest.fixture(scope="module")
def folded_state():
    """A folded Miura state (linear laws); the law models are evaluated there at fixed x."""
    scene = bh.Scene(_miura(), percent=0.6, stiffness=PHYSICAL)
    return scene, bh.fold(scene, solver="newton", tol=1e-10)


@pytest.mark.parametrize("spec", [
    {"hinges": ("enhanced_linear", LIMITS), "bars": "ogden"},
    {"hinges": ("enhanced_linear_afem", LIMITS), "bars": "stvenant"},
    {"fold_hinges": "super_linear", "facet_hinges": ("enhanced_linear", LIMITS)},
])
def test_contracted_law_derivatives_match_differences_of_the_gradient_and_energy(folded_state, spec):
    """lam . dg/de and dPi/de of the law terms against central differences of Model.gradient and
    Model.energy in each element parameter array (random lam, random direction), at fixed x."""
    import dataclasses

    base_scene, res = folded_state
    model, x = _model_at(dataclasses.replace(base_scene, laws=spec), res)
    model.set_percent(res.percent)
    # the state is not this model's equilibrium; its creases past 1.6 rad are on the tan branch
    assert np.any(np.abs(model.fold_angles(x)[model.hinge_is_fold]) > 1.6)
    rng = np.random.default_rng(7)
    lam = rng.standard_normal(x.shape)
    mixed = elements.contract(model, x, lam)
    partial = elements.energy_partials(model, x)
    for name in ("bar_k", "bar_rest", "hinge_k", "hinge_target"):
        base = getattr(model, name).copy()
        v = rng.standard_normal(base.shape)
        h = 1e-6 * np.abs(base).max()
        gs, es = [], []
        for s in (h, -h):
            setattr(model, name, base + s * v)
            gs.append(model.gradient(x))
            es.append(model.energy(x))
        setattr(model, name, base)
        fd = float(np.sum(lam * (gs[0] - gs[1]))) / (2 * h)
        assert float(np.sum(mixed[name] * v)) == pytest.approx(fd, rel=1e-6), name
        assert float(np.sum(partial[name] * v)) == pytest.approx((es[0] - es[1]) / (2 * h), rel=1e-6), name


# ------------------------------------------------------------------ end to end, against refolds
def _fold(scene):
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    return scene, res


@pytest.fixture(scope="module")
def miura_enhanced():
    """A free Miura-ori at 60 %, enhanced-linear hinges (MERLIN) and Ogden bars."""
    return _fold(bh.Scene(_miura(), percent=0.6, stiffness=PHYSICAL,
                          laws={"hinges": ("enhanced_linear", LIMITS), "bars": "ogden"}))


@pytest.fixture(scope="module")
def cantilever_afem():
    """A clamped square with one crease loaded out of plane, AFEM's enhanced-linear hinges
    with limits at +-0.5 rad (the crease folds past them) and St-Venant bars."""
    return _fold(bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi / 2)), stiffness=PHYSICAL,
                          terms=("bars", "fold_hinges", "facet_hinges"), supports=[0, 1, 5],
                          loads={2: (0.0, 0.0, 2e-5), 3: (1e-5, 0.0, 1e-5)}, percent=0.6,
                          laws={"hinges": ("enhanced_linear_afem",
                                           {"theta1": np.pi - 0.5, "theta2": np.pi + 0.5}),
                                "bars": "stvenant"}))


@pytest.fixture(scope="module")
def miura_super():
    """A free Miura-ori at 40 %, super-linear fold hinges, linear facet hinges and bars."""
    return _fold(bh.Scene(_miura(), percent=0.4, stiffness=PHYSICAL, laws={"fold_hinges": "super_linear"}))


def _creases(scene):
    return np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))


def _on_tan_branch(scene, res, limit):
    """Fold hinges of the equilibrium past the enhanced-linear limit (|fold angle| > limit)."""
    model, x = _model_at(scene, res)
    return int(np.sum(np.abs(model.fold_angles(x)[model.hinge_is_fold]) > limit))


def _directions(shape, count, seed):
    v = np.random.default_rng(seed).standard_normal((count,) + shape)
    return v / np.linalg.norm(v.reshape(count, -1), axis=1).reshape((count,) + (1,) * len(shape))


def _study(res, q, name, h, direction=1.0):
    """The refolded difference and its step study, which must show an O(h^2) sound extrapolation."""
    ref, step = refold.difference(res, q, name, h, direction)
    assert step <= 1e-3 * abs(ref), (name, ref, step)
    return ref


def _per_edge_checks(scene, res, q, edges, modulus=True):
    """fold_targets (on ``edges``), percent, crease_stiffness, E (if ``modulus``: on an unloaded
    sheet every stiffness scales with E, so only the energy depends on it) and vertices."""
    d = bh.sensitivity(res, q, ["fold_targets", "percent", "crease_stiffness", "E", "vertices"])
    model, _ = _model_at(scene, res)
    unit = np.eye(scene.mesh.n_edges)
    _check(d["fold_targets"][edges], [_study(res, q, "fold_targets", 1e-3, unit[e]) for e in edges],
           "fold_targets")
    _check(d["percent"], _study(res, q, "percent", 1e-3), "percent")
    k = np.zeros(scene.mesh.n_edges)
    k[model.hinge_edges[model.hinge_is_fold]] = model.hinge_k[model.hinge_is_fold]
    # a step of 1e-3 of each crease's own stiffness
    _check(d["crease_stiffness"][edges] * k[edges],
           [_study(res, q, "crease_stiffness", 1e-3, k[e] * unit[e]) for e in edges], "crease_stiffness")
    if modulus:
        _check(d["E"], _study(res, q, "E", 1e-3 * scene.stiffness.E), "E")
    dirs = _directions(scene.mesh.vertices.shape, 2, seed=5)
    _check([float(np.sum(d["vertices"] * v)) for v in dirs], [_study(res, q, "vertices", 1e-4, v) for v in dirs],
           "vertices")


def test_enhanced_linear_hinges_and_ogden_bars_match_refolds(miura_enhanced):
    scene, res = miura_enhanced
    assert _on_tan_branch(scene, res, 1.6) > 0
    edges = _creases(scene)
    for q in (("fold_angle", int(edges[3])), "energy"):
        _per_edge_checks(scene, res, q, edges[[0, 3, 9]], modulus=q == "energy")


def test_afem_hinges_and_stvenant_bars_match_refolds(cantilever_afem):
    scene, res = cantilever_afem
    assert _on_tan_branch(scene, res, 0.5) == 1
    edges = _creases(scene)
    for q in ("compliance", ("displacement", 3, 2)):
        _per_edge_checks(scene, res, q, edges)
        d = bh.sensitivity(res, q, "loads")["loads"]
        dirs = _directions(d.shape, 2, seed=2)
        _check([float(np.sum(d * v)) for v in dirs], [_study(res, q, "loads", 1e-6, v) for v in dirs], "loads")


def test_super_linear_fold_hinges_match_refolds(miura_super):
    scene, res = miura_super
    edges = _creases(scene)
    for q in (("fold_angle", int(edges[3])), "energy"):
        _per_edge_checks(scene, res, q, edges[[0, 3, 9]], modulus=q == "energy")


# ------------------------------------------------------------------ refusals
def test_a_super_linear_hinge_on_its_tangent_floor_is_refused():
    """A free single crease under the super-linear law folds to its target exactly, where the
    law's exact tangent vanishes and the model's Hessian is the floor: no derivative."""
    scene = bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi / 2)), percent=0.5,
                     laws="super_linear")
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    with pytest.raises(SensitivityError, match="super-linear hinge.*tangent is its floor"):
        bh.sensitivity(res, "energy", "percent")
    # the same crease with enhanced-linear hinges is differentiated (against the refold)
    linear = bh.Scene(scene.mesh, percent=0.5, laws="enhanced_linear")
    _, res = _fold(linear)
    q = ("fold_angle", int(_creases(linear)[0]))
    _check(bh.sensitivity(res, q, "percent")["percent"], _study(res, q, "percent", 1e-3), "percent")
