"""Every energy term against finite differences, and its invariances.

Gradients are checked against central differences of the energy, Hessians
against central differences of the gradient, on seeded random geometries that
include nearly flat hinges, hinges near +-179 deg and past 180 deg (tracked
branch), and thin triangles.
"""

import numpy as np
import pytest

import _finite_differences as finite
from barhinge.pattern.crease_pattern import CreasePattern
from barhinge.terms import bars, dihedral, faces, hinges

EPS = 1e-6


def _coo_dense(rows, cols, vals, n):
    h = np.zeros((n, n))
    np.add.at(h, (rows, cols), vals)
    return h


def hinge_geometry(fold, rng, skew=0.3):
    """Hinge (u, v, wl, wr) = nodes (0, 1, 2, 3) with fold angle ``fold`` (FOLD sign)."""
    u = np.array([0.0, 0.0, 0.0])
    v = np.array([1.0 + 0.2 * rng.random(), 0.0, 0.0])
    # left wing on +y (face (u, v, wl) counterclockwise seen from +z), right wing on -y
    wl = np.array([0.3 + skew * rng.random(), 0.8 + 0.3 * rng.random(), 0.0])
    wr0 = np.array([0.6 - skew * rng.random(), -(0.7 + 0.3 * rng.random()), 0.0])
    # fold the right wing about the x axis: valley (fold > 0) lifts it towards +z
    c, s = np.cos(fold), np.sin(fold)
    wr = np.array([wr0[0], c * wr0[1], -s * wr0[1]])
    x = np.array([u, v, wl, wr])
    rot = _random_rotation(rng)
    return x @ rot.T + rng.normal(size=3)


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


FOLDS = [0.0, 1e-7, -1e-7, 0.3, -1.2, np.radians(179.0), -np.radians(179.0), np.pi - 1e-6]


@pytest.mark.parametrize("fold", FOLDS)
def test_fold_angle_sign_and_value(fold):
    rng = np.random.default_rng(1)
    x = hinge_geometry(fold, rng)
    got = dihedral.fold_angle_raw(x, 0, 1, 2, 3)
    assert abs(got - fold) < 1e-9, (got, fold)
    # the same number as the pattern's measurement (FOLD sign, left face = column 0)
    pat = CreasePattern(x, [[0, 1], [1, 2], [2, 0], [1, 3], [3, 0]], list("VBBBB"), np.zeros(5),
                        [[0, 1, 2], [1, 0, 3]])
    assert abs(pat.measured_fold_angles()[0] - got) < 1e-9


@pytest.mark.parametrize("fold", FOLDS + [np.radians(200.0), -np.radians(250.0)])
def test_hinge_energy_gradient_hessian_fd(fold):
    rng = np.random.default_rng(2)
    x = hinge_geometry(fold, rng)
    H = np.array([[0, 1, 2, 3]])
    k = np.array([0.8])
    target = np.array([0.4])
    ref = np.array([fold])  # branch reference: tracks angles past +-180 deg
    out = np.zeros(1)

    def energy(y):
        return hinges.energy(y, H, k, target, ref, out)

    def grad(y):
        g = np.zeros((4, 3))
        hinges.gradient(y, H, k, target, ref, np.zeros(1), g)
        return g

    th = np.zeros(1)
    hinges.angles(x, H, ref, th)
    assert abs(th[0] - fold) < 1e-9  # continuous branch, not wrapped into (-pi, pi]
    g = grad(x)
    gfd = finite.gradient(energy, x, EPS)
    assert np.abs(g - gfd).max() < 1e-7 * max(1.0, np.abs(g).max())
    rows, cols, vals = (np.zeros(144, np.int64), np.zeros(144, np.int64), np.zeros(144))
    hinges.hessian(x, H, k, target, ref, rows, cols, vals)
    hm = _coo_dense(rows, cols, vals, 12)
    hfd = finite.hessian(grad, x, EPS)
    assert np.abs(hm - hfd).max() < 1e-6 * max(1.0, np.abs(hm).max())
    assert np.abs(hm - hm.T).max() < 1e-13 * max(1.0, np.abs(hm).max())
    # the four angle gradients sum to zero (translation invariance, docs/derivations.md §dihedral-gradient)
    assert np.abs(g.sum(axis=0)).max() < 1e-12 * max(1.0, np.abs(g).max())


def test_hinge_gradient_is_ghassaei_n_over_h():
    """Wing gradient = unit face normal / wing height (the peer's crease forces)."""
    rng = np.random.default_rng(3)
    x = hinge_geometry(0.7, rng)
    g = np.zeros((4, 3))
    dihedral.fold_angle_gradient(x, 0, 1, 2, 3, g)
    hl, hr = dihedral.wing_heights(x, 0, 1, 2, 3)
    nl = np.cross(x[1] - x[0], x[2] - x[0])
    nr = np.cross(x[0] - x[1], x[3] - x[1])
    assert np.allclose(g[2], nl / np.linalg.norm(nl) / hl, atol=1e-12)
    assert np.allclose(g[3], nr / np.linalg.norm(nr) / hr, atol=1e-12)


def test_unwrap_continues_past_pi():
    assert abs(dihedral.unwrap(-np.pi + 0.1, np.pi - 0.05) - (np.pi + 0.1)) < 1e-12
    assert abs(dihedral.unwrap(np.pi - 0.1, -np.pi + 0.05) - (-np.pi - 0.1)) < 1e-12
    assert abs(dihedral.unwrap(0.2, 4 * np.pi) - (4 * np.pi + 0.2)) < 1e-12


def _random_triangle(rng, thin=False):
    x = rng.normal(size=(3, 3))
    if thin:  # a sliver: third vertex 1e-3 off the opposite side
        x[2] = 0.5 * (x[0] + x[1]) + 1e-3 * np.cross(x[1] - x[0], rng.normal(size=3))
    return x


@pytest.mark.parametrize("thin", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_face_energy_gradient_hessian_fd(seed, thin):
    rng = np.random.default_rng(seed)
    x = _random_triangle(rng, thin)
    F = np.array([[0, 1, 2]])
    k = np.array([0.2])
    rest = rng.uniform(0.3, 1.4, size=(1, 3))
    out = np.zeros(1)

    def energy(y):
        return faces.energy(y, F, k, rest, out)

    def grad(y):
        g = np.zeros((3, 3))
        faces.gradient(y, F, k, rest, g)
        return g

    g = grad(x)
    scale = max(1.0, np.abs(g).max())
    assert np.abs(g - finite.gradient(energy, x, EPS)).max() < 1e-6 * scale
    rows, cols, vals = np.zeros(81, np.int64), np.zeros(81, np.int64), np.zeros(81)
    faces.hessian(x, F, k, rest, rows, cols, vals)
    hm = _coo_dense(rows, cols, vals, 9)
    hfd = finite.hessian(grad, x, EPS)
    tol = (1e-4 if thin else 1e-6) * max(1.0, np.abs(hm).max())
    assert np.abs(hm - hfd).max() < tol
    assert np.abs(hm - hm.T).max() < 1e-12 * max(1.0, np.abs(hm).max())


@pytest.mark.parametrize("seed", [0, 1])
def test_bar_energy_gradient_hessian_fd(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(3, 3))
    B = np.array([[0, 1], [1, 2], [2, 0]])
    k = rng.uniform(1, 30, size=3)
    rest = rng.uniform(0.5, 2.0, size=3)
    out = np.zeros(3)

    def grad(y):
        g = np.zeros((3, 3))
        bars.gradient(y, B, k, rest, g)
        return g

    g = grad(x)
    gfd = finite.gradient(lambda y: bars.energy(y, B, k, rest, out), x, EPS)
    assert np.abs(g - gfd).max() < 1e-6 * np.abs(g).max()
    rows, cols, vals = np.zeros(108, np.int64), np.zeros(108, np.int64), np.zeros(108)
    bars.hessian(x, B, k, rest, rows, cols, vals)
    hm = _coo_dense(rows, cols, vals, 9)
    assert np.abs(hm - finite.hessian(grad, x, EPS)).max() < 1e-6 * np.abs(hm).max()
    # damped gradient: zero relative velocity adds nothing; a rigid velocity adds nothing
    gd = np.zeros((3, 3))
    bars.gradient_damped(x, np.ones((3, 3)), B, k, rest, np.ones(3), gd)
    assert np.allclose(gd, g, atol=1e-13)


def _rigid_invariance(grad, x, rng):
    """Forces sum to zero and have zero net moment (translation, rotation invariance)."""
    g = grad(x)
    scale = max(1.0, np.abs(g).max())
    assert np.abs(g.sum(axis=0)).max() < 1e-11 * scale
    assert np.abs(np.cross(x, g).sum(axis=0)).max() < 1e-11 * scale * max(1.0, np.abs(x).max())
    # and the gradient of a rigidly moved state is the rotated gradient
    rot = _random_rotation(rng)
    g2 = grad(x @ rot.T + rng.normal(size=3))
    assert np.abs(g2 - g @ rot.T).max() < 1e-10 * scale


def test_forces_vanish_under_rigid_motions():
    rng = np.random.default_rng(7)
    x = hinge_geometry(1.1, rng)
    H = np.array([[0, 1, 2, 3]])

    def gh(y):
        g = np.zeros((4, 3))
        hinges.gradient(y, H, np.array([1.0]), np.array([0.2]), np.array([1.1]), np.zeros(1), g)
        return g

    _rigid_invariance(gh, x, rng)
    F = np.array([[0, 1, 2], [1, 0, 3]])
    rest = rng.uniform(0.5, 1.2, size=(2, 3))

    def gf(y):
        g = np.zeros((4, 3))
        faces.gradient(y, F, np.array([0.2, 0.3]), rest, g)
        return g

    _rigid_invariance(gf, x, rng)
    B = np.array([[0, 1], [1, 2], [2, 0], [1, 3], [3, 0]])

    def gb(y):
        g = np.zeros((4, 3))
        bars.gradient(y, B, np.full(5, 20.0), np.full(5, 0.9), g)
        return g

    _rigid_invariance(gb, x, rng)
