"""Curved surfaces for the facet shell (fem_reference.surfaces) and the shell on them.

- gmsh meshes are deterministic, lie on the exact surface, are oriented
  outward and carry their tagged curves; an STL round trip gives the same
  mesh; orient_consistently repairs random flips;
- a sphere octant on three symmetry planes under internal pressure
  converges to the membrane solution delta = (1 - nu) p R^2 / (2 E t)
  (Timoshenko & Woinowsky-Krieger 1959, ch. 14) at order about 2;
- a quarter cylinder under internal pressure held by radial supports on one
  end ring follows the edge-zone solution delta_0 (1 - exp(-beta x) cos beta x)
  (Timoshenko & Woinowsky-Krieger 1959, §114), converging at order about 2;
- the pinched hemisphere of MacNeal & Harder (1985), a quarter on two symmetry
  planes, within 1 % of 0.094;
- a V-section cantilever built by mesh_gmsh (two rectangles fragmented along
  the crease) agrees with Euler-Bernoulli theory of the V section.
"""

import meshio
import numpy as np
import pytest
from test_fem_shell import v_beam_deflection

from fem_reference import closed_forms as cf
from fem_reference import constraints as cons
from fem_reference import loads
from fem_reference.errors import GeometryError
from fem_reference.shell import FacetShell, ShellMaterial
from fem_reference.surfaces import (
    mesh_cylinder,
    mesh_gmsh,
    mesh_sphere,
    orient_consistently,
    read_stl,
    structured_surface,
)


def _normals(X, T):
    return np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]])


def _consistent(T):
    """Every interior edge traversed once in each direction."""
    d = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    _, cnt = np.unique(d, axis=0, return_counts=True)
    return cnt.max() == 1


def test_gmsh_surfaces_are_deterministic_exact_outward_and_tagged():
    a = mesh_sphere(1.5, 0.3, octant=True)
    b = mesh_sphere(1.5, 0.3, octant=True)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    X, T = a.vertices, a.triangles
    assert np.abs(np.linalg.norm(X, axis=1) - 1.5).max() < 1e-12
    assert np.all(np.sum(_normals(X, T) * X[T].mean(1), axis=1) > 0), "octant normals not outward"
    assert _consistent(T)
    for k, name in enumerate(("x0", "y0", "z0")):
        nodes = a.nodes(name)
        assert np.abs(X[nodes, k]).max() < 1e-12
        e = a.boundaries[name]
        L = np.linalg.norm(X[e[:, 1]] - X[e[:, 0]], axis=1).sum()
        assert L == pytest.approx(np.pi / 2 * 1.5, rel=2e-3)  # the quarter circle, by its chords
    assert set(map(tuple, a.boundaries["boundary"])) == set(
        map(tuple, np.concatenate([a.boundaries[k] for k in ("x0", "y0", "z0")])))
    c = mesh_cylinder(0.8, 2.0, 0.2)
    Xc, Tc = c.vertices, c.triangles
    assert np.abs(np.hypot(Xc[:, 0], Xc[:, 1]) - 0.8).max() < 1e-12
    assert np.all(np.sum(_normals(Xc, Tc)[:, :2] * Xc[Tc].mean(1)[:, :2], axis=1) > 0)
    assert _consistent(Tc)
    assert np.abs(Xc[c.nodes("end0"), 2]).max() < 1e-12 and np.allclose(Xc[c.nodes("end1"), 2], 2.0)
    # the seam is an interior curve of the closed cylinder: the boundary is the two end circles
    assert len(c.boundaries["boundary"]) == len(c.boundaries["end0"]) + len(c.boundaries["end1"])
    # a whole sphere is closed
    assert mesh_sphere(1.0, 0.4).boundaries["boundary"].shape == (0, 2)


def test_stl_round_trip_and_orientation_repair(tmp_path):
    sm = mesh_sphere(1.0, 0.35, octant=True)
    path = tmp_path / "octant.stl"
    meshio.write(str(path), meshio.Mesh(sm.vertices, [("triangle", sm.triangles)]), file_format="stl", binary=True)
    back = read_stl(path)
    assert back.vertices.shape == sm.vertices.shape and back.triangles.shape == sm.triangles.shape
    # same triangles up to node numbering (STL stores float32 coordinates)
    key = {tuple(np.round(x, 5)): i for i, x in enumerate(sm.vertices)}
    idx = np.array([key[tuple(np.round(x, 5))] for x in back.vertices])
    assert set(map(tuple, np.sort(idx[back.triangles], 1))) == set(map(tuple, np.sort(sm.triangles, 1)))
    n_back = _normals(back.vertices, back.triangles)
    assert np.all(np.sum(n_back * back.vertices[back.triangles].mean(1), axis=1) > 0)
    assert len(back.boundaries["boundary"]) == len(sm.boundaries["boundary"])
    # random flips are repaired, up to one global flip
    flip = np.random.default_rng(0).random(len(sm.triangles)) < 0.4
    T = sm.triangles.copy()
    T[flip] = T[flip][:, [0, 2, 1]]
    R = orient_consistently(T)
    assert _consistent(R)
    same = np.all(R == sm.triangles, axis=1)
    assert same.all() or (~same).all()
    with pytest.raises(GeometryError, match="no triangles|cannot read"):
        (tmp_path / "empty.stl").write_text("solid x\nendsolid x\n")
        read_stl(tmp_path / "empty.stl")


def test_pressurised_sphere_octant_converges_to_membrane_solution():
    R, t, E, nu, p = 1.0, 0.01, 1.0, 0.3, 1.0
    ref = cf.sphere_pressure_membrane(R, t, E, nu, p)
    hs, err_mean, err_max = [], [], []
    for h in (0.2, 0.1, 0.05):
        sm = mesh_sphere(R, h, octant=True)
        shell = FacetShell(sm.vertices, sm.triangles, ShellMaterial(E, nu, t))
        sup = [cons.symmetry_plane(shell, [0.0, 0.0, 0.0], e) for e in np.eye(3)]
        res = shell.solve(load_vector=loads.pressure_load(shell, p), supports=sup)
        X = sm.vertices
        ur = np.sum(res.displacements * X, axis=1) / np.linalg.norm(X, axis=1)
        hs.append(h)
        err_mean.append(ur.mean() / ref["radial_displacement"] - 1)
        err_max.append(np.abs(ur / ref["radial_displacement"] - 1).max())
        # equal biaxial membrane strain, area-weighted over the facets
        e = res.membrane_strain
        w = shell.area / shell.area.sum()
        eps = 0.5 * (w @ (e[:, 0] + e[:, 1]))
    order = float(np.polyfit(np.log(hs), np.log(np.abs(err_mean)), 1)[0])
    assert abs(err_mean[-1]) < 2e-3, f"mean radial displacement errors {err_mean}"
    assert err_max[-1] < 0.06 and err_max[-1] < err_max[0] / 4, f"max errors {err_max}"
    assert 1.7 < order < 2.7, f"observed order {order:.2f}, errors {err_mean}"
    assert eps == pytest.approx(ref["strain"], rel=5e-3)
    assert res.energy_bending < 1e-3 * res.energy  # a membrane state


def test_pressurised_cylinder_on_radial_supports_matches_edge_zone_solution():
    R, t, E, nu, p, L = 1.0, 0.02, 1.0, 0.3, 1.0, 1.0  # beta L = 9: the far end is membrane
    d0 = p * R**2 / (E * t)
    hs, errs = [], []
    for h in (0.1, 0.05, 0.025):
        sm = mesh_cylinder(R, L, h, angle=np.pi / 2)
        shell = FacetShell(sm.vertices, sm.triangles, ShellMaterial(E, nu, t))
        ring = sm.nodes("end0")
        sup = [cons.symmetry_plane(shell, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
               cons.symmetry_plane(shell, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
               cons.radial_support(sm.vertices, ring, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
               cons.skew_support(ring, [0.0, 0.0, 1.0])]
        res = shell.solve(load_vector=loads.pressure_load(shell, p), supports=sup)
        X = sm.vertices
        ur = np.sum(res.displacements[:, :2] * X[:, :2], axis=1) / np.hypot(X[:, 0], X[:, 1])
        ref = cf.cylinder_pressure_hinged_end(X[:, 2], R, t, E, nu, p)
        hs.append(h)
        errs.append(np.abs(ur - ref).max() / d0)
        assert np.abs(ur[ring]).max() < 1e-12 * d0
    order = float(np.polyfit(np.log(hs), np.log(errs), 1)[0])
    assert errs[-1] < 0.015, f"max errors / delta_0: {errs}"
    assert order > 1.6, f"observed order {order:.2f}, errors {errs}"


def test_v_cantilever_from_gmsh_fragments_matches_beam_theory():
    """Two flanges (length 10, width 1, 45 deg from the vertical) as OCC rectangles fragmented
    along their common crease; clamped at x = 0, unit tip load in the flange planes."""
    Lv, b, a = 10.0, 1.0, np.pi / 4

    def build(gmsh):
        occ = gmsh.model.occ
        s1 = occ.addRectangle(0.0, 0.0, 0.0, Lv, b)
        s2 = occ.addRectangle(0.0, -b, 0.0, Lv, b)
        occ.rotate([(2, s1)], 0, 0, 0, 1, 0, 0, -(np.pi / 2 - a))
        occ.rotate([(2, s2)], 0, 0, 0, 1, 0, 0, np.pi / 2 - a)
        occ.fragment([(2, s1)], [(2, s2)])
        occ.synchronize()
        crease = [t for _, t in gmsh.model.getEntities(1)
                  if np.allclose(gmsh.model.getBoundingBox(1, t)[1:3], 0.0, atol=1e-5)
                  and np.allclose(gmsh.model.getBoundingBox(1, t)[4:6], 0.0, atol=1e-5)]
        return {"crease": crease}

    sm = mesh_gmsh(build, 0.125)
    X, T = sm.vertices, sm.triangles
    assert _consistent(T)
    cr = sm.boundaries["crease"]
    assert np.abs(X[np.unique(cr)][:, 1:]).max() < 1e-9
    assert np.linalg.norm(X[cr[:, 1]] - X[cr[:, 0]], axis=1).sum() == pytest.approx(Lv, rel=1e-12)
    shell = FacetShell(X, T, ShellMaterial(1.0, 0.3, 0.02), crease_edges=cr)
    clamp = np.flatnonzero(np.isclose(X[:, 0], 0.0))
    fixed = np.zeros((len(X), 3), dtype=bool)
    fixed[clamp] = True
    E = shell.edges
    held = E[np.isin(E[:, 0], clamp) & np.isin(E[:, 1], clamp)]
    tip = sm.boundaries["boundary"]
    tip = tip[np.isclose(X[tip[:, 0], 0], Lv) & np.isclose(X[tip[:, 1], 0], Lv)]
    mid = 0.5 * (X[tip[:, 0]] + X[tip[:, 1]])
    # the flanges hang down from the crease (a roof shape); the tip shear acts along each
    # flange's downward slope (0, +-sin a, -cos a), in its plane
    direction = np.stack([np.zeros(len(mid)), np.sign(mid[:, 1]) * np.sin(a), np.full(len(mid), -np.cos(a))], 1)
    f = loads.line_load(shell, tip, force=direction)
    f /= -f[2: 3 * shell.n_nodes: 3].sum()  # total vertical force -1
    res = shell.solve(fixed=fixed, fixed_rotations=held, load_vector=f)
    delta = f @ np.concatenate([res.displacements.ravel(), res.rotations])
    ref = v_beam_deflection(Lv, b, a, 1.0, 0.02)
    assert abs(delta / ref - 1) < 0.03, f"gmsh V cantilever {delta:.6g}, beam {ref:.6g}"


def test_pinched_hemisphere_quarter_model_matches_macneal_harder():
    """Quarter of the pinched hemisphere (MacNeal & Harder 1985) on two symmetry planes:
    loads of 1 (half of 2, split by the planes) out at (R, 0, 0) and in at (0, R, 0)."""
    P = cf.PINCHED_HEMISPHERE
    R, top = P["radius"], np.pi / 2 - P["hole_half_angle"]
    values = []
    for n in (16, 32):
        sm = structured_surface(
            lambda u, v: R * np.c_[np.cos(top * v) * np.cos(np.pi / 2 * u),
                                   np.cos(top * v) * np.sin(np.pi / 2 * u), np.sin(top * v)], n, n)
        shell = FacetShell(sm.vertices, sm.triangles, ShellMaterial(P["E"], P["nu"], P["t"]))
        X = sm.vertices
        a = int(np.argmin(np.linalg.norm(X - [R, 0, 0], axis=1)))
        b = int(np.argmin(np.linalg.norm(X - [0, R, 0], axis=1)))
        F = np.zeros((len(X), 3))
        F[a, 0] = P["force"] / 2
        F[b, 1] = -P["force"] / 2
        sup = [cons.symmetry_plane(shell, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
               cons.symmetry_plane(shell, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
               cons.skew_support([a], [0.0, 0.0, 1.0])]
        res = shell.solve(F, supports=sup)
        ua = res.displacements[a, 0]
        assert -res.displacements[b, 1] == pytest.approx(ua, rel=1e-6)  # the load's symmetry
        assert np.abs(res.reactions[a, 2]) < 1e-6 * P["force"]  # the z hold only removes the rigid translation
        values.append(ua)
    err = values[-1] / P["u_ref"] - 1
    assert abs(err) < 0.01, f"pinched hemisphere: u = {values}, error {err:+.2%} against 0.094"
