"""MerlinModel: dihedral kernels, exact derivatives, and the shared reference models rebuilt.

The strongest checks here are solver-independent: at every peer's *final*
converged state (positions and load factor stored in its JSON), the force
residual of our rebuilt model on the free dofs must vanish, which pins bars,
hinges, laws, supports and loads to the peer's own model.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from barhinge.errors import SceneError
from barhinge.merlin import MerlinModel, kresling
from barhinge.merlin.dihedral import dihedral_angle
from barhinge.terms import dihedral
from studies.data import data_dir

REF = data_dir() / "implicit-reference"


def _json(name):
    return json.loads((REF / name).read_text())


def _conventions_theta(xj, xk, xi, xl):
    """CONVENTIONS.md: sign(n . rij) * arccos(m.n / |m||n|), mapped to [0, 2 pi)."""
    rkj, rij, rkl = xk - xj, xi - xj, xk - xl
    m, n = np.cross(rij, rkj), np.cross(rkj, rkl)
    s = n @ rij
    sgn = np.sign(s) if abs(s) > 1e-8 else 1.0
    t = sgn * np.arccos(np.clip(m @ n / (np.linalg.norm(m) * np.linalg.norm(n)), -1, 1))
    return t + 2 * np.pi if t < 0 else t


def _theta(X):
    """MERLIN's dihedral of the hinge (j, k, i, l) = rows 0..3 of X (4, 3)."""
    return dihedral_angle(np.ascontiguousarray(X), 0, 1, 2, 3)


def _derivatives(X, g, H, want_hess):
    """Gradient and Hessian of MERLIN's dihedral of the hinge (j, k, i, l) = rows 0..3 of X
    (4, 3), as the MERLIN model evaluates them: minus those of the shared element's fold angle
    on (u, v, wl, wr) = (j, k, i, l) (``theta = pi - rho``); returns ``theta``."""
    g4, h12 = np.empty((4, 3)), np.empty((12, 12))
    X = np.ascontiguousarray(X)
    if want_hess:
        dihedral.fold_angle_hessian(X, 0, 1, 2, 3, g4, h12)
        H[:] = -h12
    else:
        dihedral.fold_angle_gradient(X, 0, 1, 2, 3, g4)
    g[:] = -g4.ravel()
    return _theta(X)


def test_dihedral_angle_matches_conventions_and_derivatives_match_fd():
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(20):
        X = rng.normal(size=(4, 3))
        assert _theta(X) == pytest.approx(_conventions_theta(*X), abs=1e-7)
        g, H = np.zeros(12), np.zeros((12, 12))
        assert _derivatives(X, g, H, True) == _theta(X)
        assert np.abs(g.reshape(4, 3).sum(axis=0)).max() < 1e-12  # rigid translation
        gn, Hn = np.zeros(12), np.zeros((12, 12))
        for p in range(12):
            Xp, Xm = X.ravel().copy(), X.ravel().copy()
            Xp[p] += h
            Xm[p] -= h
            gn[p] = (_theta(Xp.reshape(4, 3)) - _theta(Xm.reshape(4, 3))) / (2 * h)
            gp, gm = np.zeros(12), np.zeros(12)
            _derivatives(Xp.reshape(4, 3), gp, np.zeros((12, 12)), False)
            _derivatives(Xm.reshape(4, 3), gm, np.zeros((12, 12)), False)
            Hn[:, p] = (gp - gm) / (2 * h)
        scale = np.abs(Hn).max()
        assert np.abs(g - gn).max() < 1e-7 * max(1, np.abs(g).max())
        assert np.abs(H - Hn).max() < 1e-6 * scale
        assert np.array_equal(H, H.T)


def test_degenerate_hinge_is_refused():
    """A wing on the axis line has no dihedral: refused, never a silent angle."""
    X = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0], [0.5, -1.0, 0]])
    with pytest.raises(ZeroDivisionError, match="collinear"):
        _theta(X)


def test_a_hinge_that_collapses_during_a_solve_is_named():
    """A wing moved onto its hinge's axis: energy, force and stiffness refuse that state with
    a SceneError naming the hinge (the term adds nothing there: no silent zero)."""
    nodes = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.5, 1.0, 0], [0.5, -1.0, 0]])
    m = MerlinModel(nodes, [[0, 1], [0, 2], [1, 2], [0, 3], [1, 3]], 1.0, 1.0, [[0, 1, 2, 3]], 1.0,
                    hinge_law="linear", bar_law="linear")
    x = nodes.copy()
    x[3] = [0.25, 0.0, 0.0]  # wing l on the axis j-k
    for evaluate in (m.energy, m.gradient, m.hessian):
        with pytest.raises(SceneError, match=r"hinge 0 \[0, 1, 2, 3\]: a wing is collinear"):
            evaluate(x)
    assert np.isfinite(m.energy(nodes))


def test_flat_hinge_is_pi_and_fold_sign():
    # flat sheet in xy, triangles counter-clockwise from +z; wing i lifted to +z -> theta < pi
    xj, xk = np.array([0.0, 0, 0]), np.array([1.0, 0, 0])
    # i lies on the panel listing j -> k counter-clockwise (j, k, i), l on the other
    xi = np.array([0.5, 1.0, 0])
    xl = np.array([0.5, -1.0, 0])
    assert _theta(np.array([xj, xk, xi, xl])) == pytest.approx(math.pi)
    lifted = np.array([0.5, 0.8, 0.6])
    assert _theta(np.array([xj, xk, lifted, xl])) < math.pi


def _fd_hessian(model, x, h=1e-6):
    n = x.size
    Hn = np.zeros((n, n))
    for p in range(n):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[p] += h
        xm[p] -= h
        Hn[:, p] = (model.gradient(xp.reshape(-1, 3)).ravel() - model.gradient(xm.reshape(-1, 3)).ravel()) / (2 * h)
    return Hn


@pytest.mark.parametrize("name", ["python-merlin2__kresling.json", "python-merlin2__simple_fold.json",
                                  "afem__simple_hinge.json"])
def test_gradient_and_hessian_against_fd_on_reference_models(name):
    # AFEM's own current-length hinge has no energy: check its conservative twin here
    m = MerlinModel.from_reference_json(REF / name, hinge_length_mode="rest")
    out = m.reference["outputs"]
    rng = np.random.default_rng(3)
    # the folded final state (Kresling hinges beyond theta1/theta2: tan branches)
    x = np.asarray(out["final_node_positions"]) + 1e-3 * rng.normal(size=m.x0.shape)
    scale = np.abs(m.x0).max()
    g = m.gradient(x)
    h = 1e-6 * scale  # central differences: O(h^2) truncation vs O(eps E / h) round-off
    for p in rng.choice(x.size, 12, replace=False):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[p] += h
        xm[p] -= h
        fd = (m.energy(xp.reshape(-1, 3)) - m.energy(xm.reshape(-1, 3))) / (2 * h)
        assert fd == pytest.approx(g.ravel()[p], rel=1e-5, abs=1e-6 * np.abs(g).max())
    H = m.hessian(x).toarray()
    Hn = _fd_hessian(m, x, h=1e-6 * scale)
    assert np.abs(H - Hn).max() < 1e-6 * np.abs(H).max()
    assert np.abs(H - H.T).max() <= 1e-12 * np.abs(H).max()


def test_afem_current_length_mode_tangent_and_no_energy():
    m = MerlinModel.from_reference_json(REF / "afem__kresling.json")
    assert m.hinge_length_mode == "current"
    x = np.asarray(m.reference["outputs"]["final_node_positions"])
    H = m.hessian(x).toarray()
    Hn = _fd_hessian(m, x)
    assert np.abs(H - Hn).max() < 1e-6 * np.abs(H).max()
    with pytest.raises(SceneError, match="has no energy"):
        m.energy(x)


@pytest.mark.parametrize("name, factor", [
    ("python-merlin2__kresling.json", lambda o: o["final_load_factor_or_reaction"][0]),
    ("python-merlin2__simple_fold.json", lambda o: o["final_load_factor_or_reaction"][0]),
    ("afem__kresling.json", lambda o: o["load_factor_history"][-1]),
    ("afem__simple_hinge.json", lambda o: o["load_factor_history"][-1]),
    ("sim-fast-py__kresling_prelimit.json", lambda o: o["load_factor_history"][-1]),
])
def test_rebuilt_model_is_in_equilibrium_at_the_peer_final_state(name, factor):
    m = MerlinModel.from_reference_json(REF / name)
    out = m.reference["outputs"]
    m.load_factor = factor(out)
    x = np.asarray(out["final_node_positions"])
    r = m.gradient(x)
    r[m.fixed_dofs] = 0.0
    # residual relative to the largest load applied (peers converge on ||du|| < 1e-6 .. 1e-4)
    f = abs(m.load_factor) * np.abs(m.load).max()
    assert np.abs(r).max() < 1e-6 * f, np.abs(r).max() / f
    # and the peer's final angles are ours at its final positions
    key = {"python-merlin2": "final_fold_angles_rad", "AFEM": "final_hinge_angles_rad",
           "Sim-FAST": "final_spring_angle_rad"}
    k = next(v for p, v in key.items() if p in m.reference["peer"])
    ours = m.dihedral_angles(x)
    if "python-merlin2" in m.reference["peer"]:
        ours = ours[len(m.reference["model"]["bend_hinges(j,k,i,l)"]):]
    assert np.abs(ours - np.asarray(out[k])).max() < 1e-6


def test_kresling_generator_reproduces_reference_geometry_and_model():
    d = _json("python-merlin2__kresling.json")
    nodes, panels = kresling(8, 2, 1.0)
    assert np.array_equal(nodes, np.asarray(d["inputs"]["node_input(before N5B8 centre nodes)"]))
    assert panels == d["inputs"]["panels(0-based)"]
    g = MerlinModel.kresling()
    mod = d["model"]
    assert np.array_equal(g.bars, np.asarray(mod["bars(node_i,node_j) [order: bending-hinge bars, "
                                                  "folding-hinge bars, boundary bars]"]))
    assert np.array_equal(g.hinges, np.asarray(mod["fold_hinges(j,k,i,l)"]))
    assert np.abs(g.hinge_rest_angle - np.asarray(mod["fold_rest_angle_rad"])).max() < 1e-14
    assert np.abs(g.bar_rest_length - np.asarray(mod["bar_rest_length"])).max() < 1e-14
    assert np.abs(g.hinge_length - np.asarray(mod["fold_hinge_length"])).max() < 1e-14
    assert g.fixed_dofs[:8].all() and not g.fixed_dofs[8:].any()
    assert np.array_equal(g.load[8:, 2], -np.ones(8)) and not g.load[:8].any()


def test_kresling_generator_general_shapes():
    nodes, panels = kresling(6, 4, height=[1.0, 0.5, 0.8], twist=0.3)
    assert nodes.shape == (24, 3) and len(panels) == 36
    assert np.allclose(np.unique(nodes[:, 2]), [0, 1.0, 1.5, 2.3])
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    assert np.allclose(r, 1.0)
    for tri in panels:  # every normal points away from the axis
        p = nodes[tri]
        nrm = np.cross(p[1] - p[0], p[2] - p[0])
        assert nrm[:2] @ p.mean(axis=0)[:2] > 0
    m = MerlinModel.from_panels(nodes, panels, bar_area=0.1, bar_modulus=1e3, hinge_k=1e-2)
    assert len(m.hinges) == 3 * 6 * 3 - 6  # interior edges of 3 storeys
    # At rest the energy is zero and the force is round-off: the rest lengths and angles
    # are measured outside the compiled kernel, whose floating-point contraction (FMA) may
    # round differently (seen: 6.8e-15 in about one run in three on this machine).  The
    # bound is 1e-12 of the bars' force scale E A = 100: a rest-length misfit of 1e-12
    # strain (or a rest angle off by 1e-8 rad at k = 1e-2) would exceed it.
    assert m.energy(m.x0) <= 1e-24 * 100.0
    assert np.abs(m.gradient(m.x0)).max() <= 1e-12 * 100.0


def test_errors_name_the_element():
    with pytest.raises(SceneError, match=r"bars\[1\].*outside 0..2"):
        MerlinModel(np.zeros((3, 3)) + np.eye(3), [[0, 1], [1, 5]], 1.0, 1.0, np.zeros((0, 4)), 1.0)
    with pytest.raises(SceneError, match="panel 0 has 4 vertices"):
        MerlinModel.from_panels(np.eye(4, 3), [[0, 1, 2, 3]], bar_area=1, bar_modulus=1, hinge_k=1)
    with pytest.raises(SceneError, match=r"hinge_law\[0\]: unknown law"):
        MerlinModel(np.eye(4, 3), [[0, 1]], 1.0, 1.0, [[0, 1, 2, 3]], 1.0, hinge_law="cubic")
    with pytest.raises(SceneError, match="unknown peer"):
        p = Path(__file__).parent / "_not_a_peer.json"
        try:
            p.write_text('{"peer": "nobody"}')
            MerlinModel.from_reference_json(p)
        finally:
            p.unlink()


def test_n5b8_builder_rebuilds_simple_fold_from_its_description():
    """MerlinModel.n5b8 from the MERLIN-style inputs alone (nodes, panels, supports,
    loads, E, nu, t, L_s) gives python-merlin2's discretised model and path."""
    from barhinge.solvers.arclength import mgdcm

    d = _json("python-merlin2__simple_fold.json")
    inp, mod, opt = d["inputs"], d["model"], d["inputs"]["options"]
    m = MerlinModel.n5b8(inp["node_input(before N5B8 centre nodes)"], inp["panels(0-based)"],
                         modulus=opt["mod_elastic"], poisson=opt["poisson"], thickness=opt["thickness"],
                         l_scale_factor=opt["l_scale_factor"], supports=inp["supp(node,fx,fy,fz; 1=fixed)"],
                         loads=inp["load(node,x,y,z)"])
    assert np.array_equal(m.x0, np.asarray(mod["node_coords"]))  # hexagon centre (30, 10) appended
    barkey = next(k for k in mod if k.startswith("bars("))
    assert np.array_equal(m.bars, np.asarray(mod[barkey]))
    assert np.array_equal(m.hinges, np.vstack([mod["bend_hinges(j,k,i,l)"], mod["fold_hinges(j,k,i,l)"]]))
    for ours, key in ((m.bar_rest_length, "bar_rest_length"), (m.bar_area, "bar_area"),
                      (m.hinge_k, ("k_b_per_length", "k_f_per_length")),
                      (m.hinge_length, ("bend_hinge_length", "fold_hinge_length")),
                      (m.hinge_rest_angle, ("bend_rest_angle_rad", "fold_rest_angle_rad"))):
        ref = np.concatenate([mod[k] for k in key]) if isinstance(key, tuple) else np.asarray(mod[key])
        assert np.abs(ours - ref).max() <= 1e-13 * np.abs(ref).max(), key
    nb = len(mod["bend_hinges(j,k,i,l)"])
    assert list(m.hinge_law) == [3] * nb + [1] and np.all(m.bar_law == 2)  # super-linear, enhanced, Ogden
    out = d["outputs"]
    p = mgdcm(m, lambda_bar=1e-5, max_increments=100, tol=1e-6, monitor=(4, 2, -1),
              regularisation=1e-8, stop=lambda x, u, i: abs(u[4, 2]) > 12)
    lam = np.asarray(out["load_factor_history"]).ravel()
    assert p.n_increments == len(lam)
    assert np.abs(p.load_factor[1:] - lam).max() < 1e-4 * np.abs(lam).max()


@pytest.mark.parametrize("nu", [0.1, 0.3, 0.45])  # nu = 0: spokes have no area
def test_n5b8_square_panel_has_the_plane_stress_modulus_and_poisson_ratio(nu):
    """Filipov et al. (2017) calibrate the N5B8 square so that uniaxial stress gives
    the sheet's E t and nu: stretch one in x by 1e-7 (linear response, exact K)."""
    E, t, a = 1e3, 0.1, 2.0
    m = MerlinModel.n5b8([(0, 0, 0), (a, 0, 0), (a, a, 0), (0, a, 0)], [[0, 1, 2, 3]],
                         modulus=E, poisson=nu, thickness=t)
    assert m.n_nodes == 5 and np.allclose(m.x0[4], (a / 2, a / 2, 0))
    K = m.hessian(m.x0).toarray()
    fixed = np.zeros((5, 3), bool)
    fixed[:, 2] = True
    fixed[[0, 1, 2, 3], 0] = True  # both x edges held in x
    fixed[0, 1] = True
    u = np.zeros((5, 3))
    eps = 1e-7
    u[[1, 2], 0] = eps * a
    f = fixed.ravel()
    U = u.ravel().copy()
    U[~f] = np.linalg.solve(K[np.ix_(~f, ~f)], -K[np.ix_(~f, f)] @ U[f])
    F = (K @ U).reshape(5, 3)
    assert F[[1, 2], 0].sum() / (a * eps) == pytest.approx(E * t, rel=1e-9)
    U = U.reshape(5, 3)
    assert -(U[3, 1] - U[0, 1]) / a / eps == pytest.approx(nu, rel=1e-9, abs=1e-12)


def test_n5b8_errors_name_the_panel():
    with pytest.raises(SceneError, match=r"panel 1 = \[1, 2, 2\] needs 3 or more distinct nodes"):
        MerlinModel.n5b8(np.eye(4, 3), [[0, 1, 2], [1, 2, 2]], modulus=1, poisson=0.3, thickness=0.1)
    with pytest.raises(SceneError, match=r"edge \[0, 1\] is shared by panels \[0, 1, 2\]"):
        MerlinModel.n5b8(np.vstack([np.eye(3), [[1, 1, 1], [2, 0, 1]]]), [[0, 1, 2], [0, 1, 3], [1, 0, 4]],
                         modulus=1, poisson=0.3, thickness=0.1)
