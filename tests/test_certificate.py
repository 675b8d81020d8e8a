"""The certificate of a Result: residual on a robust scale, reaction, stability, status."""

import numpy as np
import pytest
import scipy.linalg

import _finite_differences as finite
import barhinge as bh
from barhinge.pattern import generators as patterns
from barhinge.result.certificate import Certificate, certify, force_scale
from barhinge.errors import SceneError, SolverDivergedError
from barhinge.meshing import triangulate
from barhinge.solvers import newton


def sliver_strip(h=1e-6, w=2.0):
    """Three panels of a 3 x w strip, two valley creases at 45 deg, and one sliver.

    The middle panel is cut into four triangles around vertex 8, placed h off
    the crease x = 1: triangle (1, 8, 5) has base w and height h, area 1e-6
    for the defaults, and is a wing of the driven crease 1-5, so the hinge
    force on node 8 is about k dtheta / h (1.1e6) while every other node
    carries about 1.
    """
    v = np.array([(0, 0), (1, 0), (2, 0), (3, 0), (0, w), (1, w), (2, w), (3, w), (1 + h, 0.5 * w)], float)
    faces = [(0, 1, 5), (0, 5, 4), (1, 8, 5), (1, 2, 8), (8, 2, 6), (8, 6, 5), (2, 3, 7), (2, 7, 6)]
    count = {}
    for f in faces:
        for a in range(3):
            e = tuple(sorted((f[a], f[(a + 1) % 3])))
            count[e] = count.get(e, 0) + 1
    edges = list(count)
    asg = ["V" if e in ((1, 5), (2, 6)) else ("B" if count[e] == 1 else "F") for e in edges]
    ang = [np.pi / 4 if a == "V" else 0.0 for a in asg]
    return bh.CreasePattern(v, edges, asg, ang, faces=[np.array(f) for f in faces])


def _crease_angles(result):
    return np.degrees(result.fold_angles[result.mesh.assignments == "V"])


def test_sliver_cannot_inflate_the_force_scale():
    cp = sliver_strip()
    tri = cp.vertices[[1, 8, 5]]
    d1, d2 = tri[1] - tri[0], tri[2] - tri[0]
    area = 0.5 * abs(d1[0] * d2[1] - d1[1] * d2[0])
    assert area == pytest.approx(1e-6, rel=1e-6)
    model = bh.Model(bh.Scene(cp, percent=1.0))
    g = model.gradient(model.x0)
    node_force = np.linalg.norm(g, axis=1)
    assert node_force.max() > 1e6  # the sliver's node: the old scale
    typical = np.median(node_force[node_force > 0])
    assert force_scale(model) == pytest.approx(typical)
    assert force_scale(model) < 2.0


def test_sliver_explicit_is_not_reported_converged_off_target():
    """Before the fix: converged=True after 500 steps with the creases at 98 and 56 deg."""
    scene = bh.Scene(sliver_strip(), percent=1.0)
    try:
        # divergence limits wide open so that the run shows what the stopping test accepts
        res = bh.fold(scene, solver="explicit", max_steps=20_000, max_strain=10.0, energy_limit=1e9)
    except SolverDivergedError:
        pytest.skip("explicit now stops this run as a divergence: no false convergence possible")
    off = np.abs(_crease_angles(res) - 45.0).max()
    assert res.converged == (res.certificate.status == "converged")
    assert not (res.converged and off > 0.5), (res.certificate, _crease_angles(res))
    if not res.converged:
        assert res.certificate.residual > res.certificate.tol
        assert "out of budget" in res.certificate.reason or "stalled" in res.certificate.reason


def test_residual_matches_finite_differences_of_the_energy():
    scene = bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6)
    res = bh.fold(scene, solver="explicit", steps=300)
    model = bh.Model(scene)
    x = model.from_pattern_units(res.positions)
    model.track(x)
    cert = certify(model, x, tol=1e-8)
    # central differences of the total energy, independent of the analytic gradient
    eps = 1e-6 * model.radius
    g = finite.gradient(model.energy, x, eps)
    hinge_ref = model.hinge_state.copy()
    model.hinge_state = np.zeros_like(hinge_ref)
    g0 = finite.gradient(model.energy, model.x0, eps)  # the drive at the flat start (no loads here)
    model.hinge_state = hinge_ref
    p = np.linalg.norm(g0, axis=1)
    scale = np.median(p[p > 1e-9 * p.max()])
    assert cert.force_scale == pytest.approx(scale, rel=1e-5)
    # free components plus automatic supports = every component (no user supports)
    assert max(cert.residual, cert.reaction) == pytest.approx(np.abs(g).max() / scale, rel=1e-5)
    assert cert.status == "not converged" and cert.residual > 1e-4
    assert cert.n_auto_supports == 6


def _compressed_strip(shorten, z_held):
    """A 4 x 4 flat sheet, left edge clamped, right edge pushed by ``shorten`` along -x."""
    cp = patterns.flat_sheet("right", 4, size=1.0)
    v = cp.vertices
    left, right = np.flatnonzero(np.isclose(v[:, 0], 0)), np.flatnonzero(np.isclose(v[:, 0], 1))
    sup = np.zeros((len(v), 3), bool)
    sup[left] = sup[right] = True
    if z_held:
        sup[:, 2] = True
    disp = {int(i): (-shorten, 0.0, 0.0) for i in right}
    return bh.Scene(cp, supports=sup, displacements=disp, percent=0.0)


@pytest.mark.parametrize("shorten, expect", [(0.01, "stable"), (0.05, "unstable")])
def test_compressed_flat_sheet_is_unstable_past_buckling(shorten, expect):
    # the flat compressed state: solved with z held, then certified with z free
    # (it is an equilibrium of both: every force is in the plane)
    flat = newton.iterate(bh.Model(_compressed_strip(shorten, z_held=True)), tol=1e-12)
    model = bh.Model(_compressed_strip(shorten, z_held=False))
    cert = certify(model, flat.x, tol=1e-10)
    assert cert.status == "converged"
    assert cert.stability == expect
    # independent count: dense eigenvalues of the Hessian on the unsupported components
    free = np.flatnonzero(~model.fixed_dofs.reshape(-1))
    k = model.hessian(flat.x).toarray()[np.ix_(free, free)]
    vals = scipy.linalg.eigvalsh(k)
    assert cert.n_negative == int(np.count_nonzero(vals < -cert.zero_tol))
    assert cert.lowest_eigenvalues[0] == pytest.approx(vals[0], rel=1e-8, abs=1e-12)
    assert (cert.n_negative > 0) == (expect == "unstable")


def test_free_sheet_counts_rigid_motions_as_supports_not_mechanisms():
    res = bh.fold(bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6), solver="newton")
    cert = res.certificate
    assert cert.status == "converged" and cert.n_auto_supports == 6
    assert cert.stability == "stable" and cert.n_zero == 0
    # the full Hessian (no support at all) has exactly the six rigid motions at zero
    model = bh.Model(bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6))
    x = model.from_pattern_units(res.positions)
    model.track(x)
    vals = scipy.linalg.eigvalsh(model.hessian(x).toarray())
    assert int(np.count_nonzero(np.abs(vals) <= cert.zero_tol)) == 6
    assert cert.n_free == 3 * model.n_nodes - 6


def test_bars_only_sheet_is_a_mechanism_with_one_mode_per_out_of_plane_node():
    # bars alone do not resist out-of-plane motion of a flat sheet: n - 3 zero
    # modes once the three out-of-plane rigid motions are held
    cp = patterns.flat_sheet("right", 2)
    model = bh.Model(bh.Scene(cp, terms=("bars",), percent=0.0))
    cert = certify(model, model.x0, tol=1e-8)
    assert cert.status == "converged" and cert.residual == 0.0
    assert cert.stability == "mechanism"
    assert cert.n_zero == cp.n_vertices - 3 and cert.n_negative == 0


@pytest.mark.parametrize("tol", [np.inf, np.nan, 0.0, -1e-6, "small"])
def test_unusable_tolerances_are_refused(tol):
    scene = bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6)
    for solver in ("explicit", "newton", "relax", "auto"):
        with pytest.raises(SceneError, match="tol"):
            bh.fold(scene, solver=solver, tol=tol)


def test_nan_displacement_target_is_refused():
    model = bh.MerlinModel.kresling(n=6, layers=2)
    with pytest.raises(SceneError, match="target"):
        bh.fold(model, solver="arclength", control="displacement", node=int(model.n_nodes - 1), dof=2,
                target=float("nan"))


def test_converged_is_the_certificate_status_and_summary_prints_it():
    scene = bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6)
    short = bh.fold(scene, solver="explicit", max_steps=200)
    assert short.certificate.status == "not converged" and short.converged is False
    assert "out of budget" in short.certificate.reason
    text = short.summary()
    assert "status            not converged" in text and "stability" in text
    done = bh.fold(scene, solver="newton")
    assert done.converged and done.certificate.residual <= done.certificate.tol
    # as_dict / from_dict round trip (JSON form of the writers)
    assert Certificate.from_dict(done.certificate.as_dict()) == done.certificate


def test_a_not_converged_saddle_says_it_is_unstable():
    """Near equilibrium but unstable: the reason names the negative modes (hypar at 100 %).

    The state is a converged Miura equilibrium moved off balance by 1e-6 of its
    size (residual between tol and STABILITY_RESIDUAL); the Hessian passed is
    minus the model's, whose eigenvalues are all negative, so the state is a
    saddle (here a maximum) as far as the certificate can tell.
    """
    model = bh.Model(bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.6))
    x = newton.iterate(model, tol=1e-12).x
    model.track(x)
    moved = x + 1e-6 * np.random.default_rng(1).standard_normal(x.shape)
    stable = certify(model, moved, tol=1e-8)
    assert stable.status == "not converged" and 1e-8 < stable.residual < 1e-4
    assert stable.stability == "stable" and "unstable" not in stable.reason
    saddle = certify(model, moved, tol=1e-8, hessian=lambda y: -model.hessian(y))
    assert saddle.stability == "unstable" and saddle.n_negative > 0
    assert f"the state is unstable: {saddle.n_negative} negative mode(s)" in saddle.reason
    assert f"lowest {saddle.lowest_eigenvalues[0]:.3g}" in saddle.reason
    # a converged saddle is an equilibrium all the same: its reason stays empty
    assert certify(model, x, tol=1e-8, hessian=lambda y: -model.hessian(y)).reason == ""
