"""The panel-bending term (barhinge.terms.plates): constant curvature exact on a distorted
mesh, finite differences of the gradient and Hessian, rigid-body invariance, the free edge's
natural condition, the patch stopping at a crease, and the Kirchhoff plate coefficients
(Timoshenko & Woinowsky-Krieger) on right and union-jack meshes at order >= 1."""

import numpy as np
import pytest
import scipy.sparse.linalg as spl
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation

import _finite_differences as finite
import barhinge
from barhinge.pattern import generators as patterns
from barhinge.terms import plates as pl
from barhinge.terms.assembly import StencilPattern
from fem_reference.closed_forms import square_plate_coefficient

D, NU = 1.3, 0.3


def distorted_mesh(n=7, seed=0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)
    p = np.stack(np.meshgrid(s, s), axis=-1).reshape(-1, 2)
    inner = (p > 0).all(axis=1) & (p < 1).all(axis=1)
    p[inner] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) / (n - 1)
    return np.c_[p, np.zeros(len(p))], Delaunay(p).simplices.astype(np.int64)


def patches(x0, tri, boundary=pl.FREE):
    across = pl.edge_neighbours(tri, lambda u, v: True)
    across[across < 0] = boundary
    arr = pl.build_patches(x0, tri, across, D, NU)
    return across, (arr["stencil"], arr["coef"], arr["const"], arr["moduli"], arr["area"], arr["k0"])


def energies(x, args):
    out = np.zeros(len(args[4]))
    pl.energy(x, *args, out)
    return out


def gradient(x, args):
    g = np.zeros_like(x)
    pl.gradient(x, *args, g)
    return g


def hessian(x, args):
    pat = StencilPattern(len(x), [args[0]])
    vals = np.empty(pat.slot.shape[0])
    pl.hessian_values(x, *args, vals)
    return pat.matrix(vals)


def kirchhoff_density(S):
    """D/2 [(tr S)^2 - 2 (1 - nu) det S]: the plate's energy per area at curvature S."""
    return 0.5 * D * (np.trace(S) ** 2 - 2 * (1 - NU) * np.linalg.det(S))


def test_constant_curvature_is_exact_on_a_distorted_mesh():
    """z = x^T S x / 2: every triangle whose edges are all inside the patch gets the plate's
    energy A D/2 [(tr S)^2 - 2 (1 - nu) det S]; one with a free edge no more (its slope
    across that edge is free)."""
    x0, tri = distorted_mesh()
    across, args = patches(x0, tri)
    S = np.array([[0.7, 0.25], [0.25, -0.4]])
    amp = 1e-6  # the curvature (1) is exact to O(amp^2) relative
    x = x0.copy()
    x[:, 2] = amp * 0.5 * np.einsum("ij,jk,ik->i", x0[:, :2], S, x0[:, :2])
    e = energies(x, args) / amp**2
    exact = args[4] * kirchhoff_density(S)
    inside = (across >= 0).all(axis=1)
    assert inside.sum() > 20
    np.testing.assert_allclose(e[inside], exact[inside], rtol=1e-8)
    assert (e[~inside] <= exact[~inside] * (1 + 1e-8)).all()


@pytest.mark.parametrize("boundary", [pl.FREE, pl.CLAMPED])
def test_gradient_and_hessian_match_finite_differences(boundary):
    x0, tri = distorted_mesh(5, seed=1)
    _, args = patches(x0, tri, boundary)
    x = x0 + np.random.default_rng(2).normal(0.0, 0.05, x0.shape)
    g = gradient(x, args)
    fd = finite.gradient(lambda y: energies(y, args).sum(), x)
    fdh = finite.hessian(lambda y: gradient(y, args), x)
    assert np.abs(g - fd).max() < 1e-7 * np.abs(g).max()
    H = hessian(x, args).toarray()
    assert np.abs(H - fdh).max() < 1e-6 * np.abs(H).max()
    assert np.array_equal(H, H.T)


def test_directional_curvature_contracts_the_gradient_and_matches_finite_differences():
    """`directional`: G lam of each element against central differences of the curvatures (1),
    and lam . grad W = A0 (G lam)^T C' (k - k0) (eq. 5, what the sensitivities use)."""
    x0, tri = distorted_mesh(5, seed=3)
    _, args = patches(x0, tri)
    stencil, coef, const, moduli, area, k0 = args
    rng = np.random.default_rng(4)
    x = x0 + rng.normal(0.0, 0.05, x0.shape)
    lam = rng.normal(0.0, 1.0, x0.shape)
    gk = np.zeros((len(area), 3))
    pl.directional(x, stencil, coef, const, area, lam, gk)

    def curvatures(y):
        out = np.zeros((len(area), 3))
        pl.curvatures(y, stencil, coef, const, area, out)
        return out

    h = 1e-6
    fd = (curvatures(x + h * lam) - curvatures(x - h * lam)) / (2 * h)
    assert np.abs(gk - fd).max() < 1e-7 * np.abs(gk).max()
    contracted = np.einsum("t,tj,tjl,tl->", area, gk, moduli, curvatures(x) - k0)
    assert contracted == pytest.approx(np.sum(gradient(x, args) * lam), rel=1e-12)


def test_rigid_motion_changes_neither_energy_nor_the_size_of_the_forces():
    x0, tri = distorted_mesh(5, seed=3)
    _, args = patches(x0, tri)
    x = x0 + np.random.default_rng(4).normal(0.0, 0.05, x0.shape)
    R = Rotation.from_rotvec([1.1, 0.2, -0.7]).as_matrix()
    y = x @ R.T + np.array([3.0, -2.0, 1.0])
    assert energies(y, args).sum() == pytest.approx(energies(x, args).sum(), rel=1e-11)
    g = gradient(x, args)
    assert np.allclose(gradient(y, args), g @ R.T, atol=1e-10 * np.abs(g).max())


@pytest.mark.parametrize("family", ["right", "union_jack", "equilateral"])
def test_free_edges_hold_the_anticlastic_field_in_equilibrium(family):
    """z = kappa (x^2 - nu y^2) / 2 has M_yy = 0: a plate with free edges at y = 0, b is in
    equilibrium under edge moments at x = 0, L only, so the linear forces K z vanish on every
    node more than two rows from those ends, the free y-edges' included."""
    sheet = patterns.flat_sheet(family, 8, size=1.0)
    x0 = sheet.vertices_3d.copy()
    tri = np.asarray(sheet.faces, dtype=np.int64)
    _, args = patches(x0, tri)
    K = hessian(x0, args)[2::3][:, 2::3]
    z = 0.5 * (x0[:, 0] ** 2 - NU * x0[:, 1] ** 2)
    r = K @ z
    h = 1.0 / 8
    far = (x0[:, 0] > x0[:, 0].min() + 2.5 * h) & (x0[:, 0] < x0[:, 0].max() - 2.5 * h)
    edge = far & (np.isclose(x0[:, 1], x0[:, 1].min()) | np.isclose(x0[:, 1], x0[:, 1].max()))
    assert edge.sum() >= 4
    assert np.abs(r[far]).max() < 1e-10 * np.abs(r).max()


def test_patch_stops_at_a_crease():
    """Folding a sheet about a valley crease moves two flat panels rigidly: no bending energy
    (a patch across the crease would read the fold as curvature)."""
    sheet = patterns.flat_sheet("right", 4, size=1.0)
    v = sheet.vertices
    on = np.isclose(v[sheet.edges, 0], 0.5).all(axis=1)
    assign = sheet.assignments.copy()
    assign[on] = "V"
    angles = sheet.fold_angles.copy()
    angles[on] = np.pi / 2
    sheet = sheet.copy(assignments=assign, fold_angles=angles)
    st = barhinge.PhysicalStiffness(E=1.0, nu=NU, t=0.01, crease_length_scale=1.0, panels="continuum")
    model = barhinge.Model(barhinge.Scene(sheet, stiffness=st))
    R = Rotation.from_rotvec([0.0, 1.0, 0.0]).as_matrix()
    x = model.x0.copy()
    right = x[:, 0] > 0.5 + 1e-9
    pivot = np.array([0.5, 0.0, 0.0])
    x[right] = (x[right] - pivot) @ R.T + pivot
    e = model.energy_terms(x)
    assert e["fold_hinges"] > 0
    assert abs(e["panel_bending"]) < 1e-12 * e["fold_hinges"]
    assert abs(e["membranes"]) < 1e-12 * e["fold_hinges"]


def centre_coefficient(family, n, support):
    """w_max D / (q a^4) of the unit square plate under a uniform load (lumped A/3 per node);
    ``family`` "gmsh": an unstructured gmsh mesh of size 1 / n."""
    if family == "gmsh":
        from barhinge.meshing.gmsh_mesh import mesh as gmsh_mesh

        sheet = gmsh_mesh(patterns.flat_sheet("right", 1, size=1.0), 1.0 / n)
    else:
        sheet = patterns.flat_sheet(family, n, size=1.0)
    x0 = sheet.vertices_3d.copy()
    tri = np.asarray(sheet.faces, dtype=np.int64)
    boundary = pl.CLAMPED if support == "clamped" else pl.FREE
    _, args = patches(x0, tri, boundary)
    K = hessian(x0, args)[2::3][:, 2::3]
    f = np.zeros(len(x0))
    np.add.at(f, tri.ravel(), np.repeat(args[4] / 3.0, 3))
    eps = 1e-9
    free = np.flatnonzero(((x0[:, :2] > eps) & (x0[:, :2] < 1 - eps)).all(axis=1))
    w = spl.spsolve(K[free][:, free].tocsc(), f[free])
    centre = np.argmin(np.linalg.norm(x0[free, :2] - 0.5, axis=1))
    return w[centre] * D


@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
@pytest.mark.parametrize("family", ["right", "union_jack"])
def test_kirchhoff_plate_coefficients_converge(family, support):
    ref = square_plate_coefficient(support, "uniform")
    err = [abs(centre_coefficient(family, n, support) / ref - 1) for n in (16, 32)]
    order = np.log2(err[0] / err[1])
    assert err[1] < 0.02 and order >= 1.0, (
        f"{family} {support}: relative errors {err} at n = 16, 32 (order {order:.2f})")


def test_clamped_plate_converges_on_an_unstructured_gmsh_mesh():
    ref = square_plate_coefficient("clamped", "uniform")
    err = [abs(centre_coefficient("gmsh", n, "clamped") / ref - 1) for n in (16, 32)]
    order = np.log2(err[0] / err[1])
    assert err[1] < 0.02 and order >= 1.0, f"gmsh clamped: errors {err} at h = 1/16, 1/32 (order {order:.2f})"
