"""Distributed loads on the facet shell (fem_reference.loads) against closed forms.

- the load vectors are work-consistent: on every rigid motion (which the
  element represents exactly, rotations included) they do the exact work of
  the distributed load, so force and moment resultants are exact;
- pure bending by edge moments is reproduced exactly (a quadratic deflection
  is in the Morley space), with the anticlastic curvature -nu kappa;
- a cantilever strip under a tip line force and under self-weight converges
  to Euler-Bernoulli (nu = 0) at order 2;
- a square plate under uniform pressure converges to Timoshenko &
  Woinowsky-Krieger's centre deflections (simply supported, Levy series;
  clamped 0.00126532) at order 2.
"""

import numpy as np
import pytest

from fem_reference import closed_forms as cf
from fem_reference import loads
from fem_reference.errors import BoundaryConditionError
from fem_reference.shell import FacetShell, ShellMaterial, v_section_strip
from fem_reference.surfaces import structured_surface


def _order(h, err):
    """Least-squares slope of log |err| against log h."""
    return float(np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0])


def _crumpled(seed):
    X, _, T, _ = v_section_strip(2.0, 0.5, 0.6, 4, 2)
    return X + 0.05 * np.random.default_rng(seed).standard_normal(X.shape), T




def test_load_vectors_do_the_exact_work_on_rigid_motions():
    X, T = _crumpled(1)
    shell = FacetShell(X, T, ShellMaterial(1.0, 0.3, 0.05))
    A = shell.area
    a, b, c = X[T[:, 0]], X[T[:, 1]], X[T[:, 2]]
    cen = (a + b + c) / 3.0
    n = shell.frames[:, 2]
    rng = np.random.default_rng(2)
    G = rng.standard_normal((3, 3))
    q0 = rng.standard_normal(3)
    # int over a triangle of x_i x_j = A/12 (sum_v x_v x_v^T + 9 cen cen^T)
    second = A[:, None, None] / 12.0 * (
        np.einsum("mi,mj->mij", a, a) + np.einsum("mi,mj->mij", b, b)
        + np.einsum("mi,mj->mij", c, c) + 9.0 * np.einsum("mi,mj->mij", cen, cen)
    )
    cases = {
        # linear traction q(x) = q0 + G x: resultant and moment exactly
        "surface": (loads.surface_load(shell, lambda p, nn: q0 + p @ G.T),
                    (A[:, None] * (q0 + cen @ G.T)).sum(0),
                    np.cross(A[:, None] * cen, np.broadcast_to(q0, cen.shape)).sum(0)
                    + np.einsum("kij,jl,mil->k", _eps(), G, second)),
        "pressure": (loads.pressure_load(shell, 2.5),
                     (2.5 * A[:, None] * n).sum(0), np.cross(2.5 * A[:, None] * cen, n).sum(0)),
        "gravity": (loads.gravity_load(shell, 3.0, [1.0, 0.0, -1.0]),
                    3.0 * A.sum() * np.array([1.0, 0.0, -1.0]) / np.sqrt(2),
                    np.cross((A[:, None] * cen).sum(0), 3.0 * np.array([1.0, 0.0, -1.0]) / np.sqrt(2))),
    }
    for name, (f, force, moment) in cases.items():
        for k in range(3):
            e = np.eye(3)[k]
            work_t = f @ shell.rigid_motion(e, np.zeros(3))
            work_r = f @ shell.rigid_motion(np.zeros(3), e)
            assert work_t == pytest.approx(force[k], rel=1e-12, abs=1e-12), f"{name}: force {k}"
            assert work_r == pytest.approx(moment[k], rel=1e-11, abs=1e-12), f"{name}: moment {k}"
    # the pressure load puts moments on the edge rotations, not only vertex forces
    f = loads.pressure_load(shell, 1.0)
    assert np.abs(f[3 * shell.n_nodes:]).max() > 1e-3 * np.abs(f[: 3 * shell.n_nodes]).max()


def _eps():
    e = np.zeros((3, 3, 3))
    e[0, 1, 2] = e[1, 2, 0] = e[2, 0, 1] = 1.0
    e[0, 2, 1] = e[2, 1, 0] = e[1, 0, 2] = -1.0
    return e


def test_line_load_resultants_and_moment_couple():
    X, T = _crumpled(3)
    shell = FacetShell(X, T, ShellMaterial(1.0, 0.3, 0.05))
    E = shell.edges[[0, 5, 9]]
    d = X[E[:, 1]] - X[E[:, 0]]
    L = np.linalg.norm(d, axis=1)
    g = np.array([0.3, -1.0, 2.0])
    f = loads.line_load(shell, E, force=lambda p: np.outer(p[:, 0], g))  # q = x0 g, linear
    mid = 0.5 * (X[E[:, 0]] + X[E[:, 1]])
    total = np.sum(L * mid[:, 0]) * g
    for k in range(3):
        assert f @ shell.rigid_motion(np.eye(3)[k], np.zeros(3)) == pytest.approx(total[k], rel=1e-12)
    mu = np.array([[1.0, 2.0, -0.5], [0.0, 1.0, 0.0], [3.0, 0.0, 1.0]])
    f = loads.line_load(shell, E, moment=mu)
    M = (L[:, None] * mu).sum(0)
    for k in range(3):
        assert f @ shell.rigid_motion(np.zeros(3), np.eye(3)[k]) == pytest.approx(M[k], rel=1e-12)
        assert abs(f @ shell.rigid_motion(np.eye(3)[k], np.zeros(3))) < 1e-12


def test_pure_bending_by_edge_moments_is_exact():
    """Moments +-M per length on the ends x = 0, L of a free strip: M_x = M, M_y = 0, so
    kappa_x = M / (D (1 - nu^2)) and kappa_y = -nu kappa_x (Timoshenko & Woinowsky-Krieger
    1959, ch. 2, §10); the quadratic deflection is in the Morley space."""
    L, b, M = 1.0, 0.4, 0.7
    mat = ShellMaterial(1.0, 0.3, 0.02)
    sm = structured_surface(lambda u, v: np.c_[L * u, b * v, 0 * u], 6, 3)
    shell = FacetShell(sm.vertices, sm.triangles, mat, flat=sm.vertices[:, :2])  # frames along x, y
    # omega = (w_y, -w_x, 0): a sagging-up curvature needs -M e_y at x = L and +M e_y at x = 0
    f = loads.line_load(shell, sm.boundaries["u1"], moment=[0.0, -M, 0.0])
    f += loads.line_load(shell, sm.boundaries["u0"], moment=[0.0, M, 0.0])
    X = sm.vertices
    a = int(np.flatnonzero(np.all(np.isclose(X, [0, 0, 0]), axis=1))[0])
    bb = int(np.flatnonzero(np.all(np.isclose(X, [L, 0, 0]), axis=1))[0])
    c = int(np.flatnonzero(np.all(np.isclose(X, [0, b, 0]), axis=1))[0])
    fixed = np.zeros((len(X), 3), dtype=bool)
    fixed[a] = True
    fixed[bb, 1:] = True
    fixed[c, 2] = True
    res = shell.solve(fixed=fixed, load_vector=f)
    kx = M / (mat.D * (1 - mat.nu**2))
    np.testing.assert_allclose(res.curvature, np.tile([kx, -mat.nu * kx, 0.0], (len(sm.triangles), 1)),
                               rtol=0, atol=1e-9 * kx)
    assert res.energy == pytest.approx(0.5 * M * kx * L * b, rel=1e-10)
    np.testing.assert_allclose(np.abs(res.reactions).max(), 0.0, atol=1e-10 * M)


@pytest.mark.parametrize("case", ["tip_line_force", "self_weight"])
def test_cantilever_strip_converges_to_beam_theory_at_order_two(case):
    """nu = 0 strip clamped at x = 0: tip deflection q L^3 / (3 D) under a tip line force q
    and w L^4 / (8 D) under self-weight w per area (Euler-Bernoulli, D = E t^3 / 12)."""
    L, b = 1.0, 0.2
    mat = ShellMaterial(1.0, 0.0, 0.01)
    hs, errs = [], []
    for n in (8, 16, 32):
        sm = structured_surface(lambda u, v: np.c_[L * u, b * v, 0 * u], n, n // 8)
        shell = FacetShell(sm.vertices, sm.triangles, mat)
        fixed = np.zeros((len(sm.vertices), 3), dtype=bool)
        fixed[sm.nodes("u0")] = True
        if case == "tip_line_force":
            f = loads.line_load(shell, sm.boundaries["u1"], force=[0.0, 0.0, 1.0])
            ref = L**3 / (3 * mat.D)
        else:
            f = loads.gravity_load(shell, 1.0, direction=[0.0, 0.0, 1.0])
            ref = L**4 / (8 * mat.D)
        res = shell.solve(fixed=fixed, fixed_rotations=sm.boundaries["u0"], load_vector=f)
        w = res.displacements[sm.nodes("u1"), 2].mean()
        hs.append(L / n)
        errs.append(w / ref - 1)
        assert res.reactions[:, 2].sum() == pytest.approx(-b * (1.0 if case == "tip_line_force" else L), rel=1e-10)
    p = _order(hs, errs)
    assert abs(errs[-1]) < 1e-3, f"{case}: errors {errs}"
    assert 1.8 < p < 2.3, f"{case}: observed order {p:.2f}, errors {errs}"


@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
def test_square_plate_under_uniform_pressure_converges_to_timoshenko(support):
    """Centre deflection c q a^4 / D: c = 0.00406 (simply supported, Levy series,
    Timoshenko & Woinowsky-Krieger 1959 §30 Table 8) and 0.00126532 (clamped, Table 35)."""
    mat = ShellMaterial(1.0, 0.3, 0.01)
    ref = cf.square_plate_coefficient(support, "uniform")
    hs, errs = [], []
    for nc in (8, 16, 32):
        X, Q, T, _ = v_section_strip(1.0, 0.5, np.pi / 2, nc, nc // 2)
        X[:, 2] = 0.0
        shell = FacetShell(X, T, mat)
        on = np.isclose(Q[:, 0], 0) | np.isclose(Q[:, 0], 1) | np.isclose(np.abs(Q[:, 1]), 0.5)
        fixed = np.zeros((len(X), 3), dtype=bool)
        fixed[on] = True
        edges = shell.edges[on[shell.edges[:, 0]] & on[shell.edges[:, 1]]]
        res = shell.solve(fixed=fixed, fixed_rotations=edges if support == "clamped" else None,
                          load_vector=loads.pressure_load(shell, 1.0))
        c = int(np.flatnonzero(np.isclose(Q[:, 0], 0.5) & np.isclose(Q[:, 1], 0.0))[0])
        hs.append(1.0 / nc)
        errs.append(res.displacements[c, 2] * mat.D / ref - 1)
    p = _order(hs, errs)
    tol = 0.004 if support == "simply_supported" else 0.012
    assert abs(errs[-1]) < tol, f"{support}: errors {errs}"
    assert 1.8 < p < 2.2, f"{support}: observed order {p:.2f}, errors {errs}"


def test_bad_loads_raise_own_errors():
    X, T = _crumpled(0)
    shell = FacetShell(X, T, ShellMaterial(1.0, 0.3, 0.05))
    with pytest.raises(BoundaryConditionError, match="per facet"):
        loads.pressure_load(shell, np.ones(3))
    with pytest.raises(BoundaryConditionError, match="non-finite"):
        loads.surface_load(shell, [0.0, np.nan, 1.0])
    with pytest.raises(BoundaryConditionError, match="returned shape"):
        loads.surface_load(shell, lambda p, n: np.ones(3))
    with pytest.raises(BoundaryConditionError, match="not an edge"):
        loads.line_load(shell, [[0, len(X) - 1]], force=[1.0, 0, 0])
    with pytest.raises(BoundaryConditionError, match="direction"):
        loads.gravity_load(shell, 1.0, direction=[0.0, 0.0, 0.0])
    with pytest.raises(BoundaryConditionError, match="load_vector"):
        shell.solve(load_vector=np.ones(3))
