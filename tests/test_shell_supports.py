"""Supports in local frames and multi-point constraints on the facet shell (fem_reference.constraints).

- the Scordelis-Lo roof (MacNeal & Harder 1985) under self-weight, a quarter
  model on two symmetry planes, converges to 0.3024 at order about 2;
- the quarter model reproduces the full model node for node;
- skew supports: the whole problem rotated by a random rotation (geometry,
  loads, symmetry planes, diaphragm directions) gives the rotated answer;
- multi-point constraints: two sheets tied node to node along a line (three
  translation equations per node pair, no rotation tie) equal one sheet with a
  zero-stiffness hinge along that line;
- contradictory or insufficient supports raise the package's errors.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fem_reference import constraints as cons
from fem_reference import loads
from fem_reference.closed_forms import SCORDELIS_LO as SL
from fem_reference.errors import BoundaryConditionError, SingularSystemError
from fem_reference.shell import FacetShell, ShellMaterial
from fem_reference.surfaces import structured_surface

MAT_SL = ShellMaterial(SL["E"], SL["nu"], SL["t"])


def _roof(n, quarter=True, rotation=None):
    """Scordelis-Lo roof, axis along x, crown on y = 0; (shell, mesh, supports, load vector)."""
    R, L, phi = SL["radius"], SL["length"], SL["half_angle"]
    if quarter:
        def mapping(u, v):
            return np.c_[0.5 * L * u, R * np.sin(phi * v), R * np.cos(phi * v)]
    else:
        def mapping(u, v):
            x, th = L * (u - 0.5), phi * (2 * v - 1)
            return np.c_[x, R * np.sin(th), R * np.cos(th)]
    sm = structured_surface(mapping, n if quarter else 2 * n, n if quarter else 2 * n)
    Rm = np.eye(3) if rotation is None else rotation
    X = sm.vertices @ Rm.T
    shell = FacetShell(X, sm.triangles, MAT_SL)
    f = loads.gravity_load(shell, SL["weight"], direction=Rm @ [0.0, 0.0, -1.0])
    ex, ey, ez = Rm.T  # rotated axes
    ends = [sm.nodes("u1")] if quarter else [sm.nodes("u0"), sm.nodes("u1")]
    sup = []
    for d in ends:  # rigid diaphragms: displacements in the end planes held
        sup += [cons.skew_support(d, ey), cons.skew_support(d, ez)]
    if quarter:
        sup += [cons.symmetry_plane(shell, [0, 0, 0], ex), cons.symmetry_plane(shell, [0, 0, 0], ey)]
    else:
        crown_mid = np.flatnonzero(np.all(np.isclose(sm.vertices[:, :2], 0.0), axis=1))
        sup.append(cons.skew_support(crown_mid, ex))
    return shell, sm, sup, f


def _free_edge_mid(sm):
    X = sm.vertices
    return int(np.flatnonzero(np.isclose(X[:, 0], 0.0) & np.isclose(
        np.arctan2(X[:, 1], X[:, 2]), SL["half_angle"]))[0])


def test_scordelis_lo_roof_quarter_model_converges_to_macneal_harder():
    hs, w = [], []
    for n in (8, 16, 32):
        shell, sm, sup, f = _roof(n)
        res = shell.solve(load_vector=f, supports=sup)
        w.append(-res.displacements[_free_edge_mid(sm), 2])
        hs.append(1.0 / n)
        # the supports carry the whole weight
        assert res.reactions[:, 2].sum() == pytest.approx(-f[2: 3 * shell.n_nodes: 3].sum(), rel=1e-9)
    w = np.array(w)
    order = np.log2((w[1] - w[0]) / (w[2] - w[1]))
    err = w[-1] / SL["w_ref"] - 1
    assert abs(err) < 0.015, f"Scordelis-Lo: w = {w}, error at 32 x 32 {err:+.2%}"
    assert 1.5 < order < 2.5, f"Scordelis-Lo: observed order {order:.2f} from {w}"


def test_quarter_model_on_symmetry_planes_equals_full_model():
    shell_q, _, sup_q, f_q = _roof(6)
    shell_f, _, sup_f, f_f = _roof(6, quarter=False)
    rq = shell_q.solve(load_vector=f_q, supports=sup_q)
    rf = shell_f.solve(load_vector=f_f, supports=sup_f)
    Xq, Xf = shell_q.vertices, shell_f.vertices
    key = {tuple(np.round(x, 9)): i for i, x in enumerate(Xf)}
    idx = np.array([key[tuple(np.round(x, 9))] for x in Xq])
    scale = np.abs(rf.displacements).max()
    err = np.abs(rq.displacements - rf.displacements[idx]).max() / scale
    assert err < 1e-9, f"quarter vs full: max difference {err:.2e} of the largest displacement"
    assert rq.energy == pytest.approx(rf.energy / 4, rel=1e-9)


def test_rotated_problem_with_skew_supports_gives_the_rotated_answer():
    Rm = Rotation.from_rotvec([0.4, -0.9, 0.7]).as_matrix()
    shell0, sm, sup0, f0 = _roof(6)
    shell1, _, sup1, f1 = _roof(6, rotation=Rm)
    r0 = shell0.solve(load_vector=f0, supports=sup0)
    r1 = shell1.solve(load_vector=f1, supports=sup1)
    scale = np.abs(r0.displacements).max()
    err = np.abs(r1.displacements - r0.displacements @ Rm.T).max() / scale
    assert err < 1e-9, f"rotated problem: displacements differ by {err:.2e} (relative)"
    np.testing.assert_allclose(r1.rotations, r0.rotations, atol=1e-9 * np.abs(r0.rotations).max())
    np.testing.assert_allclose(r1.reactions, r0.reactions @ Rm.T, atol=1e-9 * np.abs(r0.reactions).max())
    # the same supports written as the legacy fixed mask in the unrotated frame agree too
    X = sm.vertices
    fixed = np.zeros((len(X), 3), dtype=bool)
    fixed[sm.nodes("u1"), 1:] = True
    fixed[np.isclose(X[:, 0], 0.0), 0] = True
    fixed[np.isclose(X[:, 1], 0.0), 1] = True
    plane = np.isclose(X[:, 0], 0.0)
    crown = np.isclose(X[:, 1], 0.0)
    E = shell0.edges
    held = E[(plane[E[:, 0]] & plane[E[:, 1]]) | (crown[E[:, 0]] & crown[E[:, 1]])]
    r2 = shell0.solve(fixed=fixed, fixed_rotations=held, load_vector=f0)
    assert np.abs(r2.displacements - r0.displacements).max() < 1e-9 * scale


def _tied_plate(tie):
    """Simply supported 1 x 1 plate with a line x = 0.5 across it; pressure 1.

    ``tie``: two separate meshes whose coincident nodes on the line are tied by
    LinearConstraints (translations only); otherwise one mesh with a
    zero-stiffness hinge on the line."""
    mat = ShellMaterial(1.0, 0.3, 0.02)
    left = structured_surface(lambda u, v: np.c_[0.5 * u, v, 0 * u], 4, 8)
    right = structured_surface(lambda u, v: np.c_[0.5 + 0.5 * u, v, 0 * u], 4, 8)
    X = np.vstack([left.vertices, right.vertices])
    T = np.vstack([left.triangles, right.triangles + len(left.vertices)])
    a = left.nodes("u1")
    b = right.nodes("u0") + len(left.vertices)
    a = a[np.argsort(X[a, 1])]
    b = b[np.argsort(X[b, 1])]
    if not tie:  # merge b into a
        keep = np.setdiff1d(np.arange(len(X)), b)
        remap = np.arange(len(X))
        remap[b] = a
        new = np.full(len(X), -1)
        new[keep] = np.arange(keep.size)
        T = new[remap[T]]
        X = X[keep]
        a = new[a]
        crease = np.stack([a[:-1], a[1:]], axis=1)
        shell = FacetShell(X, T, mat, crease_edges=crease, crease_mode="hinged", crease_stiffness=0.0)
        sup = []
    else:
        shell = FacetShell(X, T, mat)
        sup = [cons.LinearConstraint([i, j], [e, -e]) for i, j in zip(a, b) for e in np.eye(3)]
    on = (np.isclose(X[:, 0], 0) | np.isclose(X[:, 0], 1) | np.isclose(X[:, 1], 0) | np.isclose(X[:, 1], 1))
    fixed = np.zeros((len(X), 3), dtype=bool)
    fixed[on] = True
    if tie:  # the tie's own nodes on the outline are held once, on the left copy
        fixed[b] = False
    res = shell.solve(fixed=fixed, load_vector=loads.pressure_load(shell, 1.0), supports=sup)
    return X, res


def test_multi_point_ties_equal_a_free_hinge():
    Xt, rt = _tied_plate(True)
    Xh, rh = _tied_plate(False)
    key = {tuple(np.round(x, 9)): i for i, x in enumerate(Xh)}
    idx = np.array([key[tuple(np.round(x, 9))] for x in Xt])
    scale = np.abs(rh.displacements).max()
    err = np.abs(rt.displacements - rh.displacements[idx]).max() / scale
    assert err < 1e-9, f"tied sheets vs hinged sheet: {err:.2e} (relative)"
    assert rt.energy == pytest.approx(rh.energy, rel=1e-9)
    # the tie forces are internal: reactions of the tied model sum to minus the load
    assert rt.reactions[:, 2].sum() == pytest.approx(-1.0, rel=1e-9)


def test_radial_support_directions():
    X = np.array([[2.0, 0.0, 5.0], [0.0, -3.0, 1.0], [1.0, 1.0, 0.0]])
    c = cons.radial_support(X, [0, 1, 2], [0.0, 0.0, 7.0], [0.0, 0.0, 2.0])
    np.testing.assert_allclose(c.directions, [[1, 0, 0], [0, -1, 0], [2**-0.5, 2**-0.5, 0]], atol=1e-15)
    with pytest.raises(BoundaryConditionError, match="on the axis"):
        cons.radial_support(X, [0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0])


def test_bad_supports_raise_own_errors():
    shell, sm, sup, f = _roof(2)
    n = sm.nodes("u1")[0]
    bad = sup + [cons.skew_support([n], [0.0, 1.0, 1.0], 1.0)]  # contradicts u_y = u_z = 0
    with pytest.raises(BoundaryConditionError, match="contradictory"):
        shell.solve(load_vector=f, supports=bad)
    with pytest.raises(SingularSystemError, match="rigid motion"):
        shell.solve(load_vector=f, supports=sup[:2])
    with pytest.raises(BoundaryConditionError, match="no node"):
        cons.symmetry_plane(shell, [100.0, 0, 0], [1.0, 0, 0])
    with pytest.raises(BoundaryConditionError, match="not a NodeConstraint"):
        shell.solve(load_vector=f, supports=[np.eye(3)])
    # a redundant multi-point constraint (the same tie twice) is reported
    tie = cons.LinearConstraint([0, 1], [[1.0, 0, 0], [-1.0, 0, 0]])
    with pytest.raises(SingularSystemError):
        shell.solve(load_vector=f, supports=sup + [tie, tie])
