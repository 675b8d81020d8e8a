"""The constant-strain membrane term (barhinge.terms.membranes): the patch test against the
St Venant-Kirchhoff closed form, finite differences of the gradient and Hessian, rigid-body
invariance, and the plane-stress moduli of a sheet (E_2D = E t and nu exact, where the
Filipov bars give nu = 1/3)."""

import numpy as np
import pytest
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation

import _finite_differences as finite
import barhinge
from barhinge.pattern import generators as patterns
from barhinge.terms import membranes as mem
from barhinge.terms.assembly import StencilPattern

E, NU, T = 2.0, 0.3, 0.1


def distorted_mesh(n=5, seed=0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)
    p = np.stack(np.meshgrid(s, s), axis=-1).reshape(-1, 2)
    inner = (p > 0).all(axis=1) & (p < 1).all(axis=1)
    p[inner] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) / (n - 1)
    tri = Delaunay(p).simplices.astype(np.int64)
    return np.c_[p, np.zeros(len(p))], tri


def term(x0, tri):
    area, shape = mem.rest_shape(x0, tri)
    lam, mu = mem.plane_stress_lame(E, NU)
    nt = len(tri)
    return tri, shape, area * T, np.full(nt, lam), np.full(nt, mu)


def energy(x, args):
    return mem.energy(x, *args, np.zeros(len(args[0])))


def gradient(x, args):
    g = np.zeros_like(x)
    mem.gradient(x, *args, g)
    return g


def svk_density(F):
    """A0-free closed form: t (lambda'/2 (tr E)^2 + mu E:E) of a (3 x 2) deformation gradient."""
    lam, mu = E * NU / (1 - NU**2), E / (2 * (1 + NU))
    G = 0.5 * (F.T @ F - np.eye(2))
    return T * (0.5 * lam * np.trace(G) ** 2 + mu * np.sum(G * G))


def test_patch_test_any_homogeneous_deformation_on_a_distorted_mesh():
    x0, tri = distorted_mesh()
    args = term(x0, tri)
    R = Rotation.from_rotvec([0.4, -0.9, 0.3]).as_matrix()
    U = np.array([[1.3, 0.2], [0.2, 0.8], [0.0, 0.0]])  # stretch and shear in the plane
    F = R @ U
    x = x0[:, :2] @ F.T + np.array([0.5, -1.0, 2.0])
    area = 0.5 * np.abs(np.cross(x0[tri[:, 1]] - x0[tri[:, 0]], x0[tri[:, 2]] - x0[tri[:, 0]])[:, 2]).sum()
    assert energy(x, args) == pytest.approx(area * svk_density(F), rel=1e-12)


def test_gradient_and_hessian_match_finite_differences():
    x0, tri = distorted_mesh(4, seed=1)
    args = term(x0, tri)
    x = x0 + np.random.default_rng(2).normal(0.0, 0.05, x0.shape)
    g = gradient(x, args)
    fd = finite.gradient(lambda y: energy(y, args), x)
    fdh = finite.hessian(lambda y: gradient(y, args), x)
    assert np.abs(g - fd).max() < 1e-7 * np.abs(g).max()
    pat = StencilPattern(len(x), [tri])
    vals = np.empty(pat.slot.shape[0])
    mem.hessian_values(x, *args, vals)
    H = pat.matrix(vals).toarray()
    assert np.abs(H - fdh).max() < 1e-6 * np.abs(H).max()
    assert np.array_equal(H, H.T)


def test_directional_strain_contracts_the_gradient_and_matches_finite_differences():
    """`directional`: E of each triangle, its derivative along lam against central differences,
    and lam . grad W = A0 h [lambda' tr(E) tr(dE) + 2 mu E : dE] (what the sensitivities use)."""
    x0, tri = distorted_mesh(4, seed=5)
    args = term(x0, tri)
    rng = np.random.default_rng(6)
    x = x0 + rng.normal(0.0, 0.05, x0.shape)
    lam = rng.normal(0.0, 1.0, x0.shape)
    strain, dstrain = np.zeros((len(tri), 3)), np.zeros((len(tri), 3))
    mem.directional(x, tri, args[1], lam, strain, dstrain)

    def green(y):
        f = np.einsum("tik,tia->tka", y[tri], args[1])
        e = 0.5 * (np.einsum("tka,tkb->tab", f, f) - np.eye(2))
        return np.stack([e[:, 0, 0], e[:, 1, 1], e[:, 0, 1]], axis=1)

    h = 1e-6
    np.testing.assert_allclose(strain, green(x), atol=1e-14)
    fd = (green(x + h * lam) - green(x - h * lam)) / (2 * h)
    assert np.abs(dstrain - fd).max() < 1e-8 * np.abs(dstrain).max()
    _, _, ah, lm, mu = args
    tr, dtr = strain[:, :2].sum(axis=1), dstrain[:, :2].sum(axis=1)
    ee = strain[:, 0] * dstrain[:, 0] + strain[:, 1] * dstrain[:, 1] + 2 * strain[:, 2] * dstrain[:, 2]
    contracted = np.sum(ah * (lm * tr * dtr + 2 * mu * ee))
    assert contracted == pytest.approx(np.sum(gradient(x, args) * lam), rel=1e-12)


def test_rigid_motion_changes_neither_energy_nor_the_size_of_the_forces():
    x0, tri = distorted_mesh(4, seed=3)
    args = term(x0, tri)
    x = x0 + np.random.default_rng(4).normal(0.0, 0.05, x0.shape)
    R = Rotation.from_rotvec([1.1, 0.2, -0.7]).as_matrix()
    y = x @ R.T + np.array([3.0, -2.0, 1.0])
    assert energy(y, args) == pytest.approx(energy(x, args), rel=1e-12)
    assert np.allclose(gradient(y, args), gradient(x, args) @ R.T, atol=1e-12 * np.abs(gradient(x, args)).max())


@pytest.mark.parametrize("family", ["right", "union_jack", "equilateral"])
def test_sheet_has_plane_stress_moduli_for_nu_0_3(family):
    """Uniaxial stress sigma_xx = E eps in a sheet: u = eps (x, -nu y) is in equilibrium with
    no force on its interior and its y-edges, and the x-edge forces sum to E t eps b (the
    sheet's E_2D and Poisson ratio, exact; the Filipov bars would need nu = 1/3)."""
    sheet = patterns.flat_sheet(family, 4, size=1.0)
    st = barhinge.PhysicalStiffness(E=E, nu=NU, t=T, crease_length_scale=1.0, panels="continuum")
    model = barhinge.Model(barhinge.Scene(sheet, stiffness=st, terms=("membranes",)))
    x0 = model.x0
    eps = 1e-3
    u = np.zeros_like(x0)
    u[:, 0] = eps * (x0[:, 0] - x0[:, 0].min())
    u[:, 1] = -NU * eps * (x0[:, 1] - x0[:, 1].min())
    f = (model.hessian(x0) @ u.ravel()).reshape(-1, 3)
    xmin, xmax = x0[:, 0].min(), x0[:, 0].max()
    right = np.isclose(x0[:, 0], xmax)
    left = np.isclose(x0[:, 0], xmin)
    height = x0[:, 1].max() - x0[:, 1].min()
    scale = E * T * eps * height
    assert np.abs(f[~(left | right)]).max() < 1e-12 * scale
    assert np.abs(f[:, 1]).max() < 1e-12 * scale
    assert f[right, 0].sum() == pytest.approx(scale, rel=1e-12)
    assert f[left, 0].sum() == pytest.approx(-scale, rel=1e-12)
