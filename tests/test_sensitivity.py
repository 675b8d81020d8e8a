"""barhinge.sensitivity against re-folded equilibria.

The reference for every derivative is independent of the adjoint
(`barhinge.sensitivities.refold`): the scene (or its model) is changed by +-h, re-folded
by Newton from the base state to a relative residual of 1e-12 (so the refold stays on the
base branch; `newton.iterate` raises if it does not converge), placed back in the base
state's gauge (the automatic supports' components where they were, by a rigid motion: the
gauge the docstring promises), and the quantity re-measured from the positions.  Central
differences at h and h/2 are combined by Richardson extrapolation.  Errors are relative
2-norms over each parameter's vector.  The refold's own parts (its alignment, its
perturbation of each parameter, the quantities' values) are checked here against direct
computations.
"""

from __future__ import annotations

import base64
import dataclasses
import json
import re

import numpy as np
import pytest

import barhinge as bh
from barhinge.errors import SensitivityError
from barhinge.linalg.rigid import components_of, minimal_supports
from barhinge.model.bar_hinge import Model
from barhinge.sensitivities import elements, refold

#: Relative 2-norm error of the adjoint against the extrapolated differences (the sensitivity goal).
RTOL = 1e-5


# ------------------------------------------------------------------ scenes
@pytest.fixture(scope="module")
def miura():
    """A Miura-ori 2 x 2 with Origami Simulator's preset, no supports (automatic ones), 40 %."""
    scene = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)), percent=0.4)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    return scene, res


@pytest.fixture(scope="module")
def cantilever():
    """A square with one crease, physical stiffness, its left panel clamped (nodes 0, 1, 5) and
    the free edge loaded out of plane: no rigid motion left, loads and a fold target."""
    scene = bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi / 2)),
                     stiffness=bh.PhysicalStiffness(E=1.0, nu=0.3, t=0.1, crease_length_scale=0.5),
                     terms=("bars", "fold_hinges", "facet_hinges"), supports=[0, 1, 5],
                     loads={2: (0.0, 0.0, 2e-5), 3: (1e-5, 0.0, 1e-5)}, percent=0.3)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    assert res.certificate.n_auto_supports == 0
    return scene, res


# ------------------------------------------------------------------ helpers
def _base_model(scene, res):
    """The scene's model at the result's branches and its state (model units)."""
    model = Model(scene)
    model.hinge_state = np.asarray(res.fold_angles)[model.hinge_edges]
    return model, model.from_pattern_units(res.positions)


def _check(adjoint, reference, what):
    adjoint, reference = np.atleast_1d(adjoint), np.atleast_1d(reference)
    err = np.linalg.norm(adjoint - reference) / np.linalg.norm(reference)
    assert err <= RTOL, f"{what}: relative error {err:.3g} (adjoint {adjoint}, refold {reference})"
    return err


def _unit(scene, edge):
    """The per-edge direction of one edge."""
    e = np.zeros(scene.mesh.n_edges)
    e[edge] = 1.0
    return e


def _fold_edges(scene):
    return np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))


def _fd(res, q, name, h, direction=1.0):
    return refold.difference(res, q, name, h, direction)[0]


# ------------------------------------------------------------------ tests
def test_fold_angle_per_fold_target_percent_and_crease_stiffness_match_refolds(miura):
    scene, res = miura
    edges = _fold_edges(scene)
    q = ("fold_angle", int(edges[3]))
    d = bh.sensitivity(res, q, ["fold_targets", "percent", "crease_stiffness"])
    assert d["fold_targets"].shape == (scene.mesh.n_edges,)
    off = np.setdiff1d(np.arange(scene.mesh.n_edges), edges)
    assert np.all(d["fold_targets"][off] == 0.0) and np.all(d["crease_stiffness"][off] == 0.0)
    fd_targets = np.array([_fd(res, q, "fold_targets", 1e-3, _unit(scene, e)) for e in edges])
    _check(d["fold_targets"][edges], fd_targets, "fold_targets")
    ref, step = refold.difference(res, q, "percent", 1e-3)
    _check(d["percent"], ref, "percent")
    assert step < 1e-3 * abs(ref)  # the two steps agree to O(h^2): the extrapolation is sound
    fd_k = np.array([_fd(res, q, "crease_stiffness", 1e-3, _unit(scene, e)) for e in edges[:4]])
    _check(d["crease_stiffness"][edges[:4]], fd_k, "crease_stiffness")


@pytest.mark.parametrize("name", ["axial", "crease", "facet", "face"])
def test_origami_simulator_constants_match_refolds(miura, name):
    scene, res = miura
    q = ("fold_angle", int(_fold_edges(scene)[0]))
    d = bh.sensitivity(res, q, name)
    _check(d[name], _fd(res, q, name, 1e-3 * getattr(scene.stiffness, name)), name)


def test_position_derivative_holds_the_automatic_supports(miura):
    """A position is gauge dependent: the adjoint's is that of the refold placed with the
    automatic supports where they are, and the supported components do not move."""
    scene, res = miura
    model, x = _base_model(scene, res)
    held = minimal_supports(x, np.zeros_like(x, bool), components_of(model.n_nodes, model.bars))
    assert held.sum() == 6
    node, comp = np.argwhere(held)[0]
    d_held = bh.sensitivity(res, ("position", int(node), int(comp)), "percent")
    assert d_held["percent"] == 0.0
    # the refold's alignment puts the held components back exactly where they were
    moved, xr = refold.refold(scene, res, "percent", 0.05)
    assert np.abs((xr - x)[held]).max() < 1e-13 and np.abs(xr - x).max() > 1e-3
    edge = int(_fold_edges(scene)[1])
    # a node off the supports, out of plane; and a held node's free component
    for q in (("displacement", 6, 2), ("position", int(node), int(np.flatnonzero(~held[node])[0]))):
        d = bh.sensitivity(res, q, ["percent", "fold_targets"])
        _check(d["percent"], _fd(res, q, "percent", 1e-3), f"percent of {q}")
        _check(d["fold_targets"][edge], _fd(res, q, "fold_targets", 1e-3, _unit(scene, edge)),
               f"fold target of {q}")


def test_energy_derivative_matches_refolds(miura):
    scene, res = miura
    d = bh.sensitivity(res, "energy", ["percent", "crease"])
    _check(d["percent"], _fd(res, "energy", "percent", 1e-3), "percent")
    _check(d["crease"], _fd(res, "energy", "crease", 1e-3), "crease")


@pytest.mark.parametrize("name", ["E", "t", "nu", "crease_length_scale"])
def test_physical_parameters_of_the_compliance_match_refolds(cantilever, name):
    scene, res = cantilever
    d = bh.sensitivity(res, "compliance", name)
    _check(d[name], _fd(res, "compliance", name, 1e-3 * getattr(scene.stiffness, name)), name)


def test_loads_and_fold_targets_of_a_displacement_and_a_callable_match_refolds(cantilever):
    scene, res = cantilever
    rng = np.random.default_rng(7)
    directions = rng.standard_normal((2,) + res.positions.shape)
    directions /= np.linalg.norm(directions, axis=(1, 2))[:, None, None]

    def spread(pos):
        """Squared distance of nodes 2 and 3 (pattern units) and its gradient."""
        diff = pos[3] - pos[2]
        g = np.zeros_like(pos)
        g[3], g[2] = 2 * diff, -2 * diff
        return float(diff @ diff), g

    edge = int(_fold_edges(scene)[0])
    for q in (("displacement", 3, "z"), spread, "compliance"):
        d = bh.sensitivity(res, q, ["loads", "fold_targets"])
        assert d["loads"].shape == res.positions.shape
        ref = [_fd(res, q, "loads", 1e-6, v) for v in directions]
        _check([float(np.sum(d["loads"] * v)) for v in directions], ref, f"loads of {q}")
        _check(d["fold_targets"][edge], _fd(res, q, "fold_targets", 1e-3, _unit(scene, edge)),
               f"fold target of {q}")


def _random_directions(shape, count, seed):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((count,) + shape)
    return v / np.linalg.norm(v.reshape(count, -1), axis=1)[:, None, None]


def test_vertices_of_a_clamped_physical_sheet_match_refolds(cantilever):
    """The flat sheet's coordinates move rest lengths, bar areas, hinge stiffnesses and the
    clamped nodes themselves (the supports sit at x0)."""
    scene, res = cantilever
    for q in ("compliance", ("displacement", 3, 2), ("position", 3, 0), "energy"):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        assert d.shape == scene.mesh.vertices.shape
        dirs = _random_directions(d.shape, 2, seed=5)
        _check([float(np.sum(d * v)) for v in dirs], [_fd(res, q, "vertices", 1e-4, v) for v in dirs],
               f"vertices of {q}")


def test_vertices_of_an_unnormalised_origami_simulator_sheet_match_refolds():
    """Face springs' rest angles and length-proportional hinges; automatic supports."""
    scene = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)),
                     stiffness=bh.OrigamiSimulator(normalise=False), percent=0.4)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    for q in (("fold_angle", int(_fold_edges(scene)[2])), ("displacement", 6, 2)):
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        dirs = _random_directions(d.shape, 2, seed=9)
        _check([float(np.sum(d * v)) for v in dirs], [_fd(res, q, "vertices", 1e-4, v) for v in dirs],
               f"vertices of {q}")


def test_an_active_contact_barrier_matches_refolds():
    """A crease folded flat against the contact barrier: the barrier's energy is part of the
    equilibrium, and its stiffness follows the bars' (`kappa_for`), so 'axial' moves it."""
    pat = bh.patterns.single_crease(1.0, np.pi)
    scene = bh.Scene(bh.triangulate(pat), terms=("bars", "fold_hinges", "facet_hinges", "faces",
                                                 "contact"), thickness=0.05, percent=1.0)
    res = bh.fold(scene, solver="newton", tol=1e-11)
    assert res.converged and res.certificate.stability == "stable"
    assert res.energies["contact"] > 0.1 * res.energies["fold_hinges"]  # the barrier is active
    q = ("fold_angle", int(_fold_edges(scene)[0]))
    d = bh.sensitivity(res, q, ["axial", "crease", "percent"])
    for name in ("axial", "crease"):
        _check(d[name], _fd(res, q, name, 1e-3 * getattr(scene.stiffness, name)), name)
    _check(d["percent"], _fd(res, q, "percent", 1e-3), "percent")


def test_first_order_prediction_error_is_second_order(cantilever):
    """q(p + dp) - q(p) - dq/dp dp = O(dp^2): halving dp quarters the remainder."""
    scene, res = cantilever
    q = ("displacement", 2, "z")
    d = bh.sensitivity(res, q, "E")["E"]
    base = res.positions[2, 2] - scene.mesh.vertices_3d[2, 2]
    remainders = []
    for dp in (0.02, 0.01):
        model, x = refold.refold(scene, res, "E", dp)
        after = model.to_pattern_units(x)[2, 2] - scene.mesh.vertices_3d[2, 2]
        remainders.append(abs(after - base - d * dp))
        assert remainders[-1] < 0.1 * abs(after - base)
    assert 3.0 < remainders[0] / remainders[1] < 5.0, remainders


def test_refold_changes_each_parameter_as_the_scene_would(cantilever, miura):
    """The refold's perturbation of a model parameter is the scene's own change: a model
    built from the changed scene has the same targets, loads and stiffnesses."""
    scene, res = cantilever
    edge = int(_fold_edges(scene)[0])
    model, _ = refold.changed(scene, res, "fold_targets", 0.1 * _unit(scene, edge))
    fa = np.array(scene.mesh.fold_angles, dtype=float)
    fa[edge] += 0.1
    mesh = dataclasses.replace(scene.mesh, fold_angles=fa)
    np.testing.assert_allclose(model.hinge_target, Model(dataclasses.replace(scene, mesh=mesh)).hinge_target,
                               rtol=0, atol=1e-15)
    model, _ = refold.changed(scene, res, "percent", 0.1)
    np.testing.assert_allclose(model.hinge_target, Model(dataclasses.replace(scene, percent=0.4)).hinge_target,
                               rtol=0, atol=1e-15)
    f = np.zeros_like(res.positions)
    f[4] = (1.0, 2.0, 3.0)
    model, _ = refold.changed(scene, res, "loads", f)
    np.testing.assert_array_equal(model.loads, scene.load_array() + f)
    model, _ = refold.changed(scene, res, "E", 1.0)
    np.testing.assert_allclose(model.bar_k, 2.0 * Model(scene).bar_k, rtol=1e-15)


# ------------------------------------------------------------------ element kernels
def test_contracted_mixed_derivatives_match_differences_of_the_gradient(cantilever, miura):
    """lam . dg/de of `elements.contract` against central differences of Model.gradient in
    each element parameter array, on a random lam and a random direction of the array."""
    rng = np.random.default_rng(3)
    for scene, res in (cantilever, miura):
        model, x = _base_model(scene, res)
        model.set_percent(res.percent)
        if not len(model.faces) or not model.face_k.any():
            model.face_k = np.full(len(model.faces), 0.3)  # the cantilever names no faces
        lam = rng.standard_normal(x.shape)
        mixed = elements.contract(model, x, lam)
        for name, attr in (("bar_k", "bar_k"), ("bar_rest", "bar_rest"), ("hinge_k", "hinge_k"),
                           ("hinge_target", "hinge_target"), ("face_k", "face_k"),
                           ("face_rest", "face_rest"), ("loads", "loads")):
            base = getattr(model, attr).copy()
            if base.size == 0:
                continue
            v = rng.standard_normal(base.shape)
            h = 1e-6 * max(1.0, np.abs(base).max())
            gs = []
            for s in (h, -h):
                setattr(model, attr, base + s * v)
                gs.append(model.gradient(x))
            setattr(model, attr, base)
            fd = float(np.sum(lam * (gs[0] - gs[1]))) / (2 * h)
            ad = float(np.sum(mixed[name] * v))
            assert abs(ad - fd) <= 1e-7 * max(abs(fd), 1e-300) + 1e-12, (name, ad, fd)


# ------------------------------------------------------------------ refusals
def test_a_result_without_its_scene_is_refused(miura):
    scene, res = miura
    bare = dataclasses.replace(res, scene=None)
    with pytest.raises(SensitivityError, match="pass scene="):
        bh.sensitivity(bare, "energy", "percent")
    d = bh.sensitivity(bare, "energy", "percent", scene=scene)
    assert d["percent"] == pytest.approx(bh.sensitivity(res, "energy", "percent")["percent"], rel=1e-12)


def test_another_scene_is_refused(miura, cantilever):
    scene, res = miura
    other = dataclasses.replace(scene, percent=0.5)  # not the percent the result was folded at
    with pytest.raises(SensitivityError, match="not an equilibrium of the scene given"):
        bh.sensitivity(res, "energy", "percent", scene=other)


def test_unconverged_and_mechanism_states_are_refused(miura):
    scene, _ = miura
    short = bh.fold(scene, solver="explicit", max_steps=5)
    assert short.scene is scene  # every solver's result keeps the scene it folded
    assert not short.certificate.equilibrium
    with pytest.raises(SensitivityError, match="certified equilibrium"):
        bh.sensitivity(short, "energy", "percent")
    # without facet hinges the triangulated panels fold freely along their diagonals
    loose = dataclasses.replace(scene, terms=("bars", "fold_hinges"))
    res = bh.fold(loose, solver="newton")
    assert res.scene is loose
    assert res.certificate.equilibrium and res.certificate.stability == "mechanism"
    with pytest.raises(SensitivityError, match="mechanism"):
        bh.sensitivity(res, ("fold_angle", int(_fold_edges(scene)[0])), "percent")


def test_schedules_and_unknown_terms_are_refused(miura, monkeypatch):
    """(Laws are differentiated: tests/test_sensitivity_laws.py.)"""
    scene, res = miura
    driven = Model(scene)
    driven.set_targets(np.full(len(driven.hinges), res.percent))
    with pytest.raises(SensitivityError, match="set_targets"):
        bh.sensitivity(res, "energy", "percent", scene=driven)
    from barhinge.sensitivities import adjoint

    monkeypatch.setattr(adjoint, "TERMS", ("bars", "fold_hinges", "facet_hinges"))  # as if faces were new
    with pytest.raises(SensitivityError, match="'faces' has no mixed derivatives"):
        bh.sensitivity(res, "energy", "percent")


def test_parameters_a_preset_or_term_does_not_have_are_refused(miura, cantilever):
    _, res = miura
    with pytest.raises(SensitivityError, match="PhysicalStiffness"):
        bh.sensitivity(res, "energy", "E")
    with pytest.raises(SensitivityError, match="normalised frame"):
        bh.sensitivity(res, "energy", "vertices")
    with pytest.raises(SensitivityError, match="unknown wrt"):
        bh.sensitivity(res, "energy", "stiffness")
    with pytest.raises(SensitivityError, match="OrigamiSimulator"):
        bh.sensitivity(cantilever[1], "energy", "axial")
    panels = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2), panels="n5b8"),
                      stiffness=cantilever[0].stiffness, terms=("bars", "fold_hinges", "facet_hinges"),
                      percent=0.3)
    folded = bh.fold(panels, solver="newton")
    for name in ("t", "nu", "vertices"):
        with pytest.raises(SensitivityError, match="panel mesh"):
            bh.sensitivity(folded, "energy", name)
    with pytest.raises(SensitivityError, match="carries no hinge"):
        border = int(np.flatnonzero(np.asarray(miura[0].mesh.assignments) == "B")[0])
        bh.sensitivity(res, ("fold_angle", border), "percent")


def test_the_kept_factor_goes_with_its_model(miura):
    """The adjoint keeps each model's free-block gather and Cholesky analysis for the next
    call, in a table that must not keep the model alive."""
    import gc
    import weakref

    from barhinge.sensitivities import adjoint

    scene, res = miura
    model = Model(scene)
    q = ("fold_angle", int(_fold_edges(scene)[0]))
    first = bh.sensitivity(res, q, "percent", scene=model)["percent"]
    assert model in adjoint._BLOCKS
    assert bh.sensitivity(res, q, "percent", scene=model)["percent"] == first  # the kept factor
    ref = weakref.ref(model)
    del model
    gc.collect()
    assert ref() is None


def test_the_command_line_prints_the_adjoint_of_the_same_fold(capsys):
    from barhinge.cli import main

    rc = main(["sensitivity", "flappingBird.svg", "--percent", "0.5", "--edge", "45", "--top", "3"])
    out = capsys.readouterr().out
    assert rc == 0, out
    printed = {line.split()[0]: float(line.split()[1]) for line in out.splitlines()
               if line.startswith("  ") and not line.startswith("    ") and len(line.split()) == 2}
    with pytest.warns(bh.examples.ShippedExampleWarning):
        scene = bh.Scene(bh.triangulate(bh.load("flappingBird.svg")), percent=0.5)
    d = bh.sensitivity(bh.fold(scene, tol=1e-8), ("fold_angle", 45), ["percent", "crease", "face"])
    for name in ("percent", "crease", "face"):
        assert printed[name] == pytest.approx(d[name], rel=1e-6), name
    assert len([line for line in out.splitlines() if line.startswith("    edge")]) == 3
    assert main(["sensitivity", "flappingBird.svg", "--edge", "10000"]) == 2
    assert "is not a crease" in capsys.readouterr().err


def _page_data(path) -> dict:
    """The JSON the viewer page embeds (as tests/test_viewer.py reads it)."""

    text = path.read_text(encoding="utf-8")
    return json.loads(re.search(r'<script type="application/json" id="barhinge-data">(.*?)</script>',
                                text, re.S).group(1))


def test_the_command_line_writes_a_page_coloured_by_the_vertex_derivative(tmp_path, capsys):
    """``--html``: one frame, the folded state, with the map ``d_vertex`` = |dq/dvertex| per vertex.
    Under Origami Simulator's normalised frame the frame is held; it does not move with a vertex
    off the bounding box and off the bounding sphere, so there the map is the full derivative,
    checked against refolded central differences of the normalised scene itself."""
    from barhinge.cli import main
    from barhinge.cli.sensitivity import vertex_sensitivity

    out = tmp_path / "bird.html"
    rc = main(["sensitivity", "flappingBird.svg", "--percent", "0.5", "--edge", "45", "--top", "0",
               "--html", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert f"{out} written" in printed
    data = _page_data(out)
    entry = data["maps"]["d_vertex"]
    assert entry["label"] == "|d fold angle of edge 45 / d vertex|" and entry["unit"] == "rad/unit"
    assert len(data["positions"]) == 1 and len(entry["data"]) == 1  # the folded state alone
    with pytest.warns(bh.examples.ShippedExampleWarning):
        scene = bh.Scene(bh.triangulate(bh.load("flappingBird.svg")), percent=0.5)
    res = bh.fold(scene, tol=1e-8)
    norms = vertex_sensitivity(res, ("fold_angle", 45))
    assert entry["hi"] == pytest.approx(norms.max(), rel=1e-9) and norms.max() > 0
    # the map's bytes are the norms over [lo, hi] (one byte each)
    stored = np.frombuffer(base64.b64decode(entry["data"][0]), dtype=np.uint8)
    np.testing.assert_allclose(entry["lo"] + stored / 255 * (entry["hi"] - entry["lo"]), norms,
                               atol=(entry["hi"] - entry["lo"]) / 255)
    # a vertex strictly inside the bounding box and the sphere: the frame does not move with it
    v = scene.mesh.vertices
    centre = 0.5 * (v.min(0) + v.max(0))
    radius = np.linalg.norm(v - centre, axis=1)
    inside = np.flatnonzero(np.all((v > v.min(0) + 1e-9) & (v < v.max(0) - 1e-9), axis=1)
                            & (radius < radius.max() - 1e-9))
    node = int(inside[np.argmax(norms[inside])])
    h = 1e-4 * float(np.ptp(v))
    fd = [refold.difference(res, ("fold_angle", 45), "vertices", h, np.eye(v.size)[v.shape[1] * node + c]
                            .reshape(v.shape), tol=1e-10)[0] for c in range(v.shape[1])]
    assert np.linalg.norm(fd) == pytest.approx(norms[node], rel=1e-5)


def test_the_command_line_html_needs_an_html_name(tmp_path, capsys):
    from barhinge.cli import main

    assert main(["sensitivity", "flappingBird.svg", "--html", str(tmp_path / "x.png")]) == 2
    assert "NAME.html" in capsys.readouterr().err


def test_the_command_line_html_reports_an_unsupported_vertex_derivative(tmp_path, capsys, monkeypatch):
    """A panel (N5B8) mesh, and the contact term where its median bar ties, have no vertex
    derivative: the page is not written, the error says why (and the derivative table before
    it is printed as without --html)."""
    from barhinge.cli import main

    triangulate = bh.triangulate
    monkeypatch.setattr(bh, "triangulate", lambda pattern: triangulate(pattern, panels="n5b8"))
    out = tmp_path / "bird.html"
    rc = main(["sensitivity", "flappingBird.svg", "--percent", "0.5", "--edge", "45", "--html", str(out)])
    assert rc == 2 and not out.exists()
    assert "panel mesh" in capsys.readouterr().err
    # at 60 % the bird's layers touch and the fold takes the contact term, whose stiffness
    # follows the median bar: equal bars of the symmetric bird tie there
    monkeypatch.setattr(bh, "triangulate", triangulate)
    assert main(["sensitivity", "flappingBird.svg", "--html", str(out)]) == 2 and not out.exists()
    assert "contact term: its stiffness follows the median bar" in capsys.readouterr().err
