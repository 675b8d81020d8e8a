"""``barhinge.sensitivity(..., "vertices")`` with the contact term and through Origami
Simulator's normalised frame, against re-folded equilibria.

The reference is `barhinge.sensitivities.refold`'s: the flat sheet's coordinates are moved
by +-h, the scene is re-folded by Newton from the base state (the normalised frame and the
contact barrier rebuilt from the moved sheet, as a user's refold does), and central
differences at h and h/2 are combined by Richardson extrapolation.  Every derivative is
checked at every vertex (each coordinate its own refold), as the relative 2-norm error over
the (n, dim) array.  The sheets are jittered so that no two bars tie at the median stiffness
and no two nodes tie for an extreme of the frame (where the derivative does not exist:
those are refused, and checked so here).
"""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

import barhinge as bh
from barhinge.errors import SensitivityError
from barhinge.sensitivities import refold, rest_geometry

#: Relative 2-norm error of the adjoint against the extrapolated differences (the sensitivity goal).
RTOL = 1e-5
CONTACT_TERMS = ("bars", "fold_hinges", "facet_hinges", "faces", "contact")


def _jittered(mesh, seed, size):
    rng = np.random.default_rng(seed)
    return mesh.copy(vertices=mesh.vertices + size * rng.standard_normal(mesh.vertices.shape))


def _fd_all(res, q, h=1e-4, tol=1e-11):
    """The refolded central difference along every coordinate of every vertex."""
    shape = res.scene.mesh.vertices.shape
    out = np.zeros(shape)
    for i in range(out.size):
        e = np.zeros(out.size)
        e[i] = 1.0
        out.flat[i] = refold.difference(res, q, "vertices", h, e.reshape(shape), tol=tol)[0]
    return out


def _check(adjoint, reference, what):
    err = np.linalg.norm(adjoint - reference) / np.linalg.norm(reference)
    assert err <= RTOL, f"{what}: relative error {err:.3g}"
    return err


def _crease_scene(stiffness, seed=1):
    """A single crease folded flat onto itself, its layers held a thickness apart by the barrier."""
    mesh = _jittered(bh.triangulate(bh.patterns.single_crease(1.0, np.pi)), seed, 0.02)
    terms = CONTACT_TERMS if isinstance(stiffness, bh.OrigamiSimulator) else CONTACT_TERMS[:3] + ("contact",)
    return bh.Scene(mesh, stiffness=stiffness, terms=terms, thickness=0.05, percent=1.0)


def _crease(scene):
    return ("fold_angle", int(np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))[0]))


def _folded(scene, tol):
    res = bh.fold(scene, solver="newton", tol=tol)
    assert res.converged and res.certificate.stability == "stable"
    return res


@pytest.fixture(scope="module")
def stacked():
    """Origami Simulator's preset with its frame held at the pattern's (normalise=False)."""
    scene = _crease_scene(bh.OrigamiSimulator(normalise=False))
    res = _folded(scene, 1e-11)
    assert res.energies["contact"] > 0.1 * res.energies["fold_hinges"]  # the barrier is engaged
    return scene, res


@pytest.fixture(scope="module")
def miura_normalised():
    """A jittered Miura-ori 2 x 2 under Origami Simulator's default, normalised frame."""
    scene = bh.Scene(_jittered(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)), 3, 0.03),
                     percent=0.4)
    return scene, _folded(scene, 1e-12)


# ------------------------------------------------------------------ contact
def test_contact_vertices_match_refolds(stacked, monkeypatch):
    """The barrier's stiffness follows the median bar's, which follows the rest lengths."""
    scene, res = stacked
    for q in (_crease(scene), "energy", ("displacement", 3, 0)):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        fd = _fd_all(res, q)
        _check(d, fd, f"vertices of {q}")
    # the median's share is not negligible: without it the fold angle's derivative misses
    q = _crease(scene)
    monkeypatch.setattr(rest_geometry, "_median_weights", lambda model: np.zeros(len(model.bar_k)))
    d = bh.sensitivity(res, q, "vertices")["vertices"]
    assert np.linalg.norm(d - fd) / np.linalg.norm(fd) > 100 * RTOL


def test_contact_vertices_of_a_physical_sheet_match_refolds():
    """PhysicalStiffness: the median bar's ``E A / L``, its area from the triangles on it."""
    scene = _crease_scene(bh.PhysicalStiffness(E=1.0, nu=0.3, t=0.01, crease_length_scale=0.5))
    res = _folded(scene, 1e-11)
    assert res.energies["contact"] > 0.0
    for q in (_crease(scene), ("position", 4, 2)):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        _check(d, _fd_all(res, q, tol=1e-10), f"vertices of {q}")


def test_the_contact_distance_s_mixed_derivative_matches_differences(stacked):
    """``lam . dg/ddmin`` and ``dE_c/ddmin`` at fixed kappa (Euler's theorem on the barrier's
    homogeneity, `barhinge.sensitivities.elements`) against barriers rebuilt at dmin +- h."""
    from barhinge.contact.barrier import DHAT, BarrierTerm
    from barhinge.model.bar_hinge import Model
    from barhinge.sensitivities import elements

    scene, res = stacked
    model = Model(scene)
    x = model.from_pattern_units(res.positions)
    term = model.contact
    lam = np.random.default_rng(2).standard_normal(x.shape)

    def at(dmin):
        other = BarrierTerm(term.faces, term.rest, dmin, DHAT * dmin, term.kappa)
        g = np.zeros_like(x)
        other.gradient(x, g)
        return float(np.sum(lam * g)), other.energy(x)

    h = 1e-6 * term.dmin
    (gp, ep), (gm, em) = at(term.dmin + h), at(term.dmin - h)
    assert elements.contract(model, x, lam)["contact_dmin"] == pytest.approx((gp - gm) / (2 * h), rel=1e-7)
    assert elements.energy_partials(model, x)["contact_dmin"] == pytest.approx((ep - em) / (2 * h), rel=1e-7)


def test_a_tie_at_the_median_bar_is_refused():
    """The unjittered crease: equal bars at the median, where it has one-sided derivatives."""
    mesh = bh.triangulate(bh.patterns.single_crease(1.0, np.pi))
    scene = bh.Scene(mesh, stiffness=bh.OrigamiSimulator(normalise=False), terms=CONTACT_TERMS,
                     thickness=0.05, percent=1.0)
    res = _folded(scene, 1e-11)
    with pytest.raises(SensitivityError, match="median bar stiffness, and bars .* tie"):
        bh.sensitivity(res, "energy", "vertices")


@pytest.mark.parametrize("n", [7, 8])
def test_median_weights_are_the_median_s_derivative(n):
    """dk_med/dk_b against central differences of numpy's median (odd and even counts)."""
    k = np.random.default_rng(n).uniform(1.0, 2.0, n)
    w = rest_geometry._median_weights(types.SimpleNamespace(bar_k=k, source="bars"))
    h = 1e-7
    fd = [(np.median(k + h * e) - np.median(k - h * e)) / (2 * h) for e in np.eye(n)]
    np.testing.assert_allclose(w, fd, atol=1e-8)
    assert w.sum() == pytest.approx(1.0)


# ------------------------------------------------------------------ normalised frame
def test_vertices_through_the_normalised_frame_match_refolds(miura_normalised):
    """The frame's centre and radius move with the extreme nodes: a refold of the moved pattern
    (a new frame) against the adjoint through it, for a quantity of every kind."""
    scene, res = miura_normalised

    def weighted_squares(p):
        w = np.arange(p.size).reshape(p.shape) * 0.1
        return float(np.sum(w * p ** 2)), 2.0 * w * p

    for q in (("fold_angle", 5), "energy", ("position", 4, 0), ("displacement", 7, 2), weighted_squares):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        _check(d, _fd_all(res, q, tol=1e-12), f"vertices of {q}")


def test_supports_loads_and_displacements_through_the_normalised_frame_match_refolds():
    """Clamped nodes and a prescribed displacement (pattern units, so ``u s`` in the model: it
    scales with the frame) and a load; no automatic supports."""
    mesh = _jittered(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)), 3, 0.03)
    scene = bh.Scene(mesh, percent=0.4, supports=[12, 13, 7], displacements={7: (0.0, 0.0, 0.05)},
                     loads={20: (0.0, 0.0, 0.01)})
    res = _folded(scene, 1e-12)
    assert res.certificate.n_auto_supports == 0
    for q in (("fold_angle", 5), "compliance", ("position", 4, 0)):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        _check(d, _fd_all(res, q, tol=1e-12), f"vertices of {q}")


def test_contact_through_the_normalised_frame_matches_refolds():
    """The contact distance is the thickness in model units, thickness / radius: it moves with
    the frame too (and the barrier's stiffness with it)."""
    scene = _crease_scene(bh.OrigamiSimulator())
    res = _folded(scene, 1e-11)
    assert res.energies["contact"] > 0.1 * res.energies["fold_hinges"]
    for q in (_crease(scene), "energy"):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        _check(d, _fd_all(res, q), f"vertices of {q}")


def test_the_held_frame_is_the_derivative_in_the_result_s_frame():
    """frame='held' on a square sheet (its extremes tie: 'follow' is refused there) against
    refolds of the same model with the frame fixed: the pattern mapped into the result's
    frame, folded with normalise=False, its vertices moved (a model coordinate is ``scale``
    pattern ones)."""
    mesh = bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0))
    scene = bh.Scene(mesh, percent=0.4)
    res = _folded(scene, 1e-12)
    with pytest.raises(SensitivityError, match="tie for .*frame='held'"):
        bh.sensitivity(res, "energy", "vertices")
    centre, scale = scene.stiffness.frame(mesh.vertices_3d)
    dim = mesh.vertices.shape[1]
    held = dataclasses.replace(scene, mesh=mesh.copy(vertices=(mesh.vertices - centre[:dim]) * scale),
                               stiffness=dataclasses.replace(scene.stiffness, normalise=False))
    held_res = _folded(held, 1e-12)
    for q in (("fold_angle", 5), "energy"):
        d = bh.sensitivity(res, q, "vertices", frame="held")["vertices"]
        _check(d, scale * _fd_all(held_res, q, h=1e-4, tol=1e-12), f"held vertices of {q}")
    with pytest.raises(SensitivityError, match="frame 'moving' unknown"):
        bh.sensitivity(res, "energy", "vertices", frame="moving")


# ------------------------------------------------------------------ command line
def test_the_command_line_folds_a_physical_sheet_with_panels(capsys, tmp_path):
    """``--panels`` (with the material options, as ``barhinge fold`` takes them): the table lists
    the physical sheet's parameters, those of the same fold, and the page its vertex map."""
    from barhinge.cli import main

    material = ["--E", "1000", "--t", "0.01", "--crease-length-scale", "1"]
    page = tmp_path / "twist.html"
    rc = main(["sensitivity", "singlesquaretwist.svg", "--percent", "0.3", "--edge", "6", "--top", "1",
               *material, "--panels", "filipov", "--html", str(page)])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert page.exists()
    printed = {line.split()[0]: float(line.split()[1]) for line in out.splitlines()
               if line.startswith("  ") and not line.startswith("    ") and len(line.split()) == 2}
    assert set(printed) == {"percent", "E", "t", "nu", "crease_length_scale"}
    with pytest.warns(bh.examples.ShippedExampleWarning):
        pattern = bh.load("singlesquaretwist.svg")
    stiffness = bh.PhysicalStiffness(E=1000.0, nu=0.3, t=0.01, crease_length_scale=1.0, panels="filipov")
    res = bh.fold(bh.Scene(bh.triangulate(pattern), stiffness=stiffness, percent=0.3), tol=1e-8)
    d = bh.sensitivity(res, ("fold_angle", 6), list(printed))
    for name, value in printed.items():
        assert value == pytest.approx(d[name], rel=1e-6), name
    # the continuum panels: the table and the vertex map (membranes' and plates' rest shapes)
    page = tmp_path / "hypar.html"
    rc = main(["sensitivity", "hypar.svg", "--percent", "0.3", "--top", "0", *material,
               "--panels", "continuum", "--html", str(page)])
    captured = capsys.readouterr()
    assert rc == 0 and page.exists(), captured.err
    assert "crease_length_scale" in captured.out and "d vertex" in captured.out
    # --panels is a material option: without the material it is refused, as by the fold command
    with pytest.raises(SystemExit):
        main(["sensitivity", "singlesquaretwist.svg", "--panels", "filipov"])
    assert "also needs --E" in capsys.readouterr().err
