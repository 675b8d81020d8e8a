"""``"vertices"`` through the plate elements' rest shapes (`barhinge.sensitivities.rest_geometry_plates`).

Two references, neither produced by the code under test:

* kernel level: central differences, in the rest coordinates X at fixed positions x, of
  ``lam . g(x; X)`` and of the plate energy ``W(x; X)``, each rebuilding the patches
  (`barhinge.terms.plates.build_patches`) at ``X +- h e_i``; Richardson-extrapolated from h and
  h/2 (error O(h^4));
* end to end: `barhinge.sensitivities.refold.difference` (Newton refolds from the base state
  at +-h and +-h/2, Richardson), on a clamped, loaded sheet with fold hinges, bars and
  panel bending (the bars carry the in-plane stiffness, so the plates' part is seen alone),
  and on the scene's own continuum terms (membranes and plates together).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

import barhinge as bh
from _creased_sheets import creased_union_jack
from barhinge.errors import SensitivityError
from barhinge.sensitivities import refold
from barhinge.sensitivities import rest_geometry_plates as rg
from barhinge.terms import plates as pl

D, NU = 1.3, 0.3
#: Relative error goal of the sensitivities.
RTOL = 1e-5
ARRAYS = ("stencil", "coef", "const", "moduli", "area", "k0")


def distorted_mesh(n=6, seed=0):
    """An n x n grid, nodes moved in the plane and out of it, Delaunay triangles."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)
    p = np.stack(np.meshgrid(s, s), axis=-1).reshape(-1, 2)
    p += rng.uniform(-0.2, 0.2, p.shape) / (n - 1)
    return np.c_[p, 0.05 * rng.standard_normal(len(p))], Delaunay(p).simplices.astype(np.int64)


def quad_pairs(n=3, seed=1):
    """An n x n grid of quads, each split in two: panels of two triangles (the ghost patches)."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n + 1)
    p = np.stack(np.meshgrid(s, s), axis=-1).reshape(-1, 2)
    p += rng.uniform(-0.1, 0.1, p.shape) / n
    x0 = np.c_[p, 0.03 * rng.standard_normal(len(p))]
    tri = []
    for i in range(n):
        for j in range(n):
            a, d = i * (n + 1) + j, (i + 1) * (n + 1) + j
            b, c = a + 1, d + 1
            tri += [(a, b, c), (a, c, d)]
    tri = np.array(tri, dtype=np.int64)
    diagonal = {tuple(sorted((t[0], t[2]))) for t in tri}
    return x0, tri, pl.edge_neighbours(tri, lambda u, v: (u, v) in diagonal)


def _arrays(x0, tri, across):
    a = pl.build_patches(x0, tri, across, D, NU)
    return [a[k] for k in ARRAYS]


def _scalars(x, lam, arrays):
    """``lam . g(x)`` and ``W(x)`` of the plate arrays (the forward kernels)."""
    g = np.zeros_like(x)
    pl.gradient(x, *arrays, g)
    return float(np.sum(lam * g)), pl.energy(x, *arrays, np.zeros(len(arrays[4])))


def _finite_differences(x0, tri, across, x, lam, h, directions):
    """Richardson-extrapolated central differences of (lam . g, W) in X along each of
    ``directions`` (m, n, 3): (2, m)."""
    out = []
    for step in (h, h / 2):
        fd = np.zeros((2, len(directions)))
        for i, v in enumerate(directions):
            fd[:, i] = (np.subtract(_scalars(x, lam, _arrays(x0 + step * v, tri, across)),
                                    _scalars(x, lam, _arrays(x0 - step * v, tri, across)))) / (2 * step)
        out.append(fd)
    return (4.0 * out[1] - out[0]) / 3.0


def _unit_directions(x0):
    """Every rest coordinate in turn, (3 n, n, 3)."""
    return np.eye(x0.size).reshape(x0.size, *x0.shape)


def _pulled_back(x0, tri, across, x, lam):
    """(R1) with the partials of lam . g and of W, (2, n, 3)."""
    arrays = _arrays(x0, tri, across)
    plate = dict(zip(ARRAYS, arrays))
    k = np.zeros((len(tri), 3))
    pl.curvatures(x, *arrays[:3], arrays[4], k)
    dk = k - plate["k0"]
    gk = np.zeros_like(k)
    pl.directional(x, *arrays[:3], arrays[4], lam, gk)
    area = plate["area"][:, None, None]
    mixed = rg.mixed_partials(x, plate, lam)
    mixed["plate_moduli"] = 0.5 * area * (gk[:, :, None] * dk[:, None, :] + dk[:, :, None] * gk[:, None, :])
    energy = rg.energy_partials(x, plate)
    energy["plate_moduli"] = 0.5 * area * dk[:, :, None] * dk[:, None, :]
    out = np.zeros((2,) + x0.shape)
    for row, d in enumerate((mixed, energy)):
        rg.pullback(x0, tri, across, D, NU, plate["stencil"], d, out[row])
    return out


def _rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


CASES = {
    # own and neighbour six-node patches, the pair quadratic at the border, free rotation
    "free border": (distorted_mesh, pl.FREE),
    # clamped slopes (const) in place of the condensation
    "clamped border": (distorted_mesh, pl.CLAMPED),
    # two-triangle panels: ghost patches, odd (free) and even (clamped) ghosts
    "ghosts, free": (quad_pairs, pl.FREE),
    "ghosts, clamped": (quad_pairs, pl.CLAMPED),
}


@pytest.mark.parametrize("case", CASES)
def test_kernel_matches_differences_of_rebuilt_patches(case):
    """The whole (n, 3) derivative on the ghost meshes (16 nodes); on the 36-node distorted
    meshes six random directions (each difference rebuilds the patches four times).  Measured
    (relative, lam . g / W, h = 1e-5): free border 5e-11 / 6e-11, clamped 5e-11 / 5e-11,
    ghosts free 7e-9 / 7e-9, ghosts clamped 7e-9 / 6e-9 (the ghost meshes at h = 1e-4: 7e-5, an
    O(h^4) truncation: 7e-9 at 1e-5, 5e-10 at 1e-6)."""
    make, border = CASES[case]
    if make is distorted_mesh:
        x0, tri = make()
        across = pl.edge_neighbours(tri, lambda u, v: True)
    else:
        x0, tri, across = make()
    across[across == pl.FREE] = border
    rng = np.random.default_rng(3)
    x = x0 + 0.05 * rng.standard_normal(x0.shape)
    lam = rng.standard_normal(x0.shape)
    dirs = (_unit_directions(x0) if make is quad_pairs
            else rng.standard_normal((6,) + x0.shape) / np.sqrt(x0.size))
    ours = np.einsum("rnk,mnk->rm", _pulled_back(x0, tri, across, x, lam), dirs)
    ref = _finite_differences(x0, tri, across, x, lam, 1e-5, dirs)
    for row, what in enumerate(("lam . g", "W")):
        err = _rel(ours[row], ref[row])
        print(f"{case}, {what}: {err:.2g}")
        assert err <= RTOL, f"{case}, {what}: relative error {err:.3g}"


def test_element_jets_reproduce_build_patches():
    """The forward-mode twin's values are build_patches' arrays (to round-off)."""
    x0, tri = distorted_mesh()
    across = pl.edge_neighbours(tri, lambda u, v: (u * v) % 7 != 1)
    arr = pl.build_patches(x0, tri, across, D, NU)
    for t in range(len(tri)):
        nodes, jets = rg.element_jet(x0, tri, across, D, NU, arr["stencil"][t], t)
        assert jets["coef"].der.shape == (3 * len(nodes), 3, len(nodes))
        for key in ("coef", "const", "moduli", "area", "k0"):
            ref = arr[key][t][:, :len(nodes)] if key == "coef" else arr[key][t]
            np.testing.assert_allclose(jets[key].val, ref, rtol=0, atol=1e-13 * max(1.0, np.abs(ref).max()))


def _sheet(cells, crease_x, held_x):
    """A union-jack sheet with a mountain crease at x = crease_x folded to 40 % of -90 deg, the
    nodes left of held_x clamped, the right edge loaded out of plane; bars, fold hinges and
    panel bending (PhysicalStiffness(panels="continuum")), no membranes."""
    sheet, on = creased_union_jack(cells, crease_x)
    v = sheet.vertices
    right = np.flatnonzero(np.isclose(v[:, 0], 1.0))
    material = bh.PhysicalStiffness(E=10.0, nu=0.3, t=0.05, crease_length_scale=1.0, panels="continuum")
    return bh.Scene(sheet, stiffness=material, percent=0.4, terms=("bars", "fold_hinges", "panel_bending"),
                    supports=[int(i) for i in np.flatnonzero(v[:, 0] < held_x)],
                    loads={int(i): (0.0, 0.0, 2e-5) for i in right}), np.flatnonzero(on)


def _check_random_directions(res, quantities, seed):
    """``bh.sensitivity(res, q, "vertices")`` of each quantity against refolds (h = 1e-3, Newton
    to 1e-10) along two seeded random unit directions, to `RTOL` relative."""
    rng = np.random.default_rng(seed)
    for q in quantities:
        d = bh.sensitivity(res, q, "vertices")["vertices"]
        assert d.shape == res.scene.mesh.vertices.shape
        dirs = rng.standard_normal((2,) + d.shape)
        dirs /= np.linalg.norm(dirs.reshape(2, -1), axis=1)[:, None, None]
        ours = [float(np.sum(d * v)) for v in dirs]
        ref = [refold.difference(res, q, "vertices", 1e-3, v, tol=1e-10)[0] for v in dirs]
        err = _rel(np.array(ours), np.array(ref))
        assert err <= RTOL, f"vertices of {q}: relative error {err:.3g} ({ours} vs {ref})"


def test_vertices_of_a_clamped_plate_sheet_match_refolds():
    """4 x 4 cells, crease at x = 1/2, the two left columns of nodes held.  Newton's floor on
    this sheet is above 1e-11 (measured 3.0e-11), so the refolds go to 1e-10; at h = 1e-3
    that allows about 1e-7 in a derivative.  Measured (relative, each of two random
    directions): compliance 6e-9, 1e-8; fold angle 1e-9, 6e-7; energy 2e-10, 2e-11.  Over the
    whole (25, 2) vector (50 directions, too slow for here): compliance 4.7e-6 at h = 1e-2,
    1.3e-7 at 1e-3; fold angle 4.2e-6, 1.2e-7; energy 2.5e-6, 2.5e-10."""
    scene, crease = _sheet(4, 0.5, 0.3)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    _check_random_directions(res, ("compliance", ("fold_angle", int(crease[0])), "energy"), seed=5)


def test_a_one_cell_wide_panel_is_refused_naming_the_face():
    """The 3 x 3 sheet with its crease at x = 2/3 leaves a panel one cell wide: its pair
    quadratics' nodes lie on two lines (one conic), build_patches takes the ghost patch,
    and any move of a node off those lines brings the pair back (a jump, no derivative)."""
    scene, _ = _sheet(3, 2.0 / 3.0, 0.5)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    with pytest.raises(SensitivityError, match=r"face \d+.*one conic"):
        bh.sensitivity(res, "energy", "vertices")


def test_vertices_of_the_whole_continuum_sheet_match_refolds():
    """The scene's own continuum terms (membranes and panel bending together, with its fold
    hinges): both rest-shape pullbacks at once, against refolds in two random directions."""
    scene, crease = _sheet(4, 0.5, 0.3)
    scene = bh.Scene(scene.mesh, stiffness=scene.stiffness, percent=0.4, supports=scene.supports,
                     loads=scene.loads)
    assert {"membranes", "panel_bending"} <= set(scene.terms)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    _check_random_directions(res, ("compliance", "energy"), seed=7)
