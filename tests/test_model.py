"""Model assembly: energy/gradient/Hessian consistency, rigid modes, preset formulas."""

import json
from pathlib import Path

import numpy as np
import pytest

import _finite_differences as finite
import barhinge as bh
from barhinge.errors import SceneError
from barhinge.model.bar_hinge import Model
from barhinge.stiffness.presets import OrigamiSimulator
from barhinge.scene import Scene
from studies.data import data_dir

OSREF = data_dir() / "os-reference"


def _mesh(name):
    return bh.load(OSREF / name / "mesh.fold")


def _fd_check(model, x, eps=1e-6):
    return model.gradient(x), finite.gradient(model.energy, x, eps), finite.hessian(model.gradient, x, eps)


@pytest.mark.parametrize("terms", [None, ("bars",), ("fold_hinges", "facet_hinges"), ("faces",)])
def test_model_gradient_and_hessian_against_fd(terms):
    mesh = _mesh("simpleVertex")
    rng = np.random.default_rng(0)
    load = rng.normal(size=(mesh.n_vertices, 3))
    model = Model(Scene(mesh, terms=terms, percent=0.6, loads=load))
    x = model.x0 + 0.08 * rng.normal(size=model.x0.shape)
    model.track(x)
    g, gfd, hfd = _fd_check(model, x)
    assert np.abs(g - gfd).max() < 1e-6 * max(1.0, np.abs(g).max())
    h = model.hessian(x)
    assert h.shape == (3 * model.n_nodes, 3 * model.n_nodes)
    hd = h.toarray()
    assert np.abs(hd - hfd).max() < 1e-6 * max(1.0, np.abs(hd).max())
    assert np.abs(hd - hd.T).max() < 1e-12 * np.abs(hd).max()


def test_scene_builds_only_named_terms():
    mesh = _mesh("simpleVertex")
    m = Model(Scene(mesh, terms=("bars",)))
    assert len(m.hinges) == 0 and len(m.faces) == 0 and len(m.bars) == mesh.n_edges
    assert set(m.energy_terms(m.x0)) == {"bars", "external"}
    m = Model(Scene(mesh, terms=("faces", "fold_hinges")))
    assert len(m.bars) == 0 and m.hinge_is_fold.all() and len(m.faces) == 8


def test_free_sheet_has_six_zero_eigenvalues():
    """Flat free sheet at rest: exactly the six rigid-body modes are zero-energy."""
    mesh = _mesh("simpleVertex")
    model = Model(Scene(mesh, percent=0.0))
    w = np.linalg.eigvalsh(model.hessian(model.x0).toarray())
    scale = w.max()
    assert np.sum(np.abs(w) < 1e-9 * scale) == 6, w[:8]
    assert w[6] > 1e-3 * scale ** 0 * 1e-3  # the seventh mode has real stiffness


def test_folded_state_hessian_symmetric_and_matches_fd():
    mesh = _mesh("flappingBird")
    model = Model(Scene(mesh, percent=1.0))
    rng = np.random.default_rng(4)
    # a genuinely folded state: rotate the nodes on one side of the z = 0 line
    x = model.x0.copy()
    side = x[:, 2] > 0.05
    c, s = np.cos(2.5), np.sin(2.5)
    x[side, 1], x[side, 2] = c * x[side, 1] - s * x[side, 2], s * x[side, 1] + c * x[side, 2]
    x += 0.01 * rng.normal(size=x.shape)
    model.track(x)
    g, gfd, hfd = _fd_check(model, x)
    assert np.abs(g - gfd).max() < 1e-6 * max(1.0, np.abs(g).max())
    hd = model.hessian(x).toarray()
    assert np.abs(hd - hfd).max() < 2e-6 * np.abs(hd).max()


@pytest.mark.parametrize("name", ["simpleVertex", "flappingBird", "miura-ori"])
def test_preset_matches_peer_formulas(name):
    """dt, damping and stiffness equal Origami Simulator's formulas (and its reported dt)."""
    mesh = _mesh(name)
    ref = json.loads((OSREF / name / "reference.json").read_text())
    model = Model(Scene(mesh, percent=0.6))
    L = np.linalg.norm(model.x0[mesh.edges[:, 1]] - model.x0[mesh.edges[:, 0]], axis=1)
    assert np.allclose(model.bar_k, 20.0 / L, rtol=1e-12)
    assert np.allclose(model.bar_damping, 0.45 * 2 * np.sqrt(20.0 / L), rtol=1e-12)
    assert np.allclose(model.hinge_k, 0.7 * L[model.hinge_edges], rtol=1e-12)
    assert np.allclose(model.face_k, 0.2)
    assert np.all(model.masses == 1.0)
    # the peer's dt, computed by it in float32 from the same mesh
    for run in ref["runs"]:
        assert abs(model.dt - run["dt"]) < 1e-6 * run["dt"]
    # the mesh is already normalised: bounding sphere of radius 1
    assert abs(model.radius - 1.0) < 1e-6
    # the hinges are exactly the edges the peer gives an angular spring
    raw = json.loads((OSREF / name / "mesh.fold").read_text())
    sprung = {i for i, a in enumerate(raw["edges_foldAngle"]) if a is not None}
    assert set(model.hinge_edges.tolist()) == sprung


def test_preset_overrides_and_units():
    mesh = _mesh("simpleVertex")
    big = mesh.copy(vertices=mesh.vertices * 250.0 + 3.0)
    preset = OrigamiSimulator(axial=40.0, damping=0.2, crease=1.0)
    model = Model(Scene(big, stiffness=preset))
    assert abs(model.radius - 1.0) < 1e-9
    back = model.to_pattern_units(model.x0)
    assert np.allclose(back, big.vertices_3d, atol=1e-9 * 250)
    L = np.linalg.norm(model.x0[big.edges[:, 1]] - model.x0[big.edges[:, 0]], axis=1)
    assert np.allclose(model.bar_k, 40.0 / L)
    assert np.allclose(model.bar_damping, 0.2 * 2 * np.sqrt(40.0 / L))
    assert OrigamiSimulator.from_dict(json.loads(json.dumps(preset.to_dict()))) == preset
    with pytest.raises(SceneError):
        OrigamiSimulator(integration="rk4")


def test_set_percent_and_targets():
    mesh = _mesh("simpleVertex")
    model = Model(Scene(mesh, percent=0.6))
    fold = model.hinge_is_fold
    assert np.allclose(model.hinge_target[fold], 0.6 * mesh.fold_angles[model.hinge_edges[fold]])
    assert np.allclose(model.hinge_target[~fold], 0.0)
    model.set_percent(1.0)
    assert np.allclose(np.abs(model.hinge_target[fold]), np.pi)


def test_supports_loads_and_errors():
    mesh = _mesh("simpleVertex")
    sc = Scene(mesh, supports=[0, (1, "z"), (2, 1)], displacements={3: (0.0, 0.0, 0.01)},
               loads={4: (0.0, 1.0, 0.0)})
    m = Model(sc)
    assert m.fixed_dofs[0].all() and m.fixed_dofs[1].tolist() == [False, False, True]
    assert m.fixed_dofs[2].tolist() == [False, True, False] and m.fixed_dofs[3].all()
    assert np.allclose(m.prescribed[3], [0, 0, 0.01 * m.scale])
    assert m.loads[4, 1] == 1.0
    # external work enters the potential
    x = m.x0.copy()
    x[4, 1] += 0.1
    assert abs(m.energy_terms(x)["external"] + 0.1) < 1e-12
    with pytest.raises(SceneError, match="node 99"):
        Scene(mesh, supports=[99])
    with pytest.raises(SceneError, match="unknown term"):
        Scene(mesh, terms=("springs",))
    quad = mesh.copy(faces=[[0, 8, 7, 5]] + mesh.faces[1:])
    with pytest.raises(SceneError, match="triangulate"):
        Scene(quad)
