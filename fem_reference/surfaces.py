"""Triangulated curved surfaces for the facet shell: gmsh (OpenCASCADE), STL, parametric grids.

Every function returns a :class:`SurfaceMesh`: vertices ``(n, 3)``, triangles
``(m, 3)`` oriented consistently (the right-hand normal points outward on the
cylinders and spheres), and tagged curves as edge lists ``(k, 2)`` of node
pairs, ready for :class:`fem_reference.shell.FacetShell` (supports on
``SurfaceMesh.nodes(name)``, line loads or hinges on ``boundaries[name]``).

gmsh runs with the fixed options of :mod:`fem_reference.meshing` (one thread,
Frontal-Delaunay, fixed random factor, uniform size ``h`` from a size callback,
no size from curvature), so the same call gives the same mesh every time;
gmsh's silent failures raise :class:`~fem_reference.errors.MeshingError`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import GeometryError, MeshingError
from .meshing import _check_log, _GmshSession

__all__ = [
    "SurfaceMesh",
    "orient_consistently",
    "structured_surface",
    "mesh_cylinder",
    "mesh_sphere",
    "mesh_gmsh",
    "read_stl",
]


@dataclass(frozen=True, eq=False)
class SurfaceMesh:
    """A triangulated surface in 3D with tagged curves.

    Attributes
    ----------
    vertices : ndarray, shape (n, 3)
        Node coordinates [length].
    triangles : ndarray of int, shape (m, 3)
        Consistently oriented facets.
    boundaries : dict of str -> ndarray of int, shape (k, 2)
        Named edge sets (node pairs, smaller index first).  ``"boundary"``
        holds every boundary edge of the triangulation.
    h : float
        Target element size (nan for imported meshes) [length].
    """

    vertices: np.ndarray
    triangles: np.ndarray
    boundaries: dict = field(default_factory=dict)
    h: float = float("nan")

    def nodes(self, name):
        """Sorted unique nodes of a named edge set, shape (j,).

        Raises
        ------
        GeometryError
            Unknown name.
        """
        if name not in self.boundaries:
            raise GeometryError(f"surface mesh has no curve {name!r}; it has {sorted(self.boundaries)}")
        return np.unique(self.boundaries[name])


def _edges_of(T):
    e = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    return np.sort(e, axis=1)


def _boundary_edges(T):
    e, cnt = np.unique(_edges_of(T), axis=0, return_counts=True)
    return e[cnt == 1]


def orient_consistently(triangles):
    """Flip triangles so that every shared edge is traversed in opposite directions.

    Breadth-first over the facet adjacency, starting from triangle 0 of each
    connected piece (its orientation is kept).

    Parameters
    ----------
    triangles : ndarray of int, shape (m, 3)

    Returns
    -------
    ndarray of int, shape (m, 3)

    Raises
    ------
    GeometryError
        The surface is non-orientable (a Moebius strip) or an edge has more
        than two triangles.
    """
    T = np.array(triangles, dtype=np.int64)
    m = T.shape[0]
    tail = T.ravel()
    head = np.roll(T, -1, axis=1).ravel()
    key = np.minimum(tail, head) * (T.max() + 1) + np.maximum(tail, head)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    cut = np.flatnonzero(np.diff(ks)) + 1
    groups = np.split(order, cut)
    nbr = [[] for _ in range(m)]
    for g in groups:
        if g.size > 2:
            raise GeometryError(f"edge of triangles {sorted(set((g // 3).tolist()))} is shared by more than two")
        if g.size == 2:
            a, b = g // 3
            nbr[a].append((b, g[0], g[1]))
            nbr[b].append((a, g[1], g[0]))
    flip = np.full(m, -1, dtype=np.int64)
    for start in range(m):
        if flip[start] >= 0:
            continue
        flip[start] = 0
        queue = [start]
        while queue:
            f = queue.pop()
            for g, ef, eg in nbr[f]:
                # same direction (tail_f == tail_g) before flips means opposite orientation
                same = tail[ef] == tail[eg]
                want = flip[f] ^ int(same)
                if flip[g] < 0:
                    flip[g] = want
                    queue.append(g)
                elif flip[g] != want:
                    raise GeometryError(
                        f"triangles {f} and {g}: the surface is not orientable (Moebius-like); "
                        "the facet shell needs a consistent normal"
                    )
    out = T.copy()
    out[flip == 1] = out[flip == 1][:, [0, 2, 1]]
    return out


def _outward(X, T, centre, axis=None):
    """Flip all triangles if their normals point towards the centre (or the axis) on average."""
    a, b, c = X[T[:, 0]], X[T[:, 1]], X[T[:, 2]]
    n = np.cross(b - a, c - a)
    r = (a + b + c) / 3.0 - centre
    if axis is not None:
        r = r - np.outer(r @ axis, axis)
    return T[:, [0, 2, 1]] if np.sum(n * r) < 0 else T


def structured_surface(mapping, n_u, n_v):
    """Crossed structured triangulation of a parametric patch.

    The unit square is divided into ``n_u x n_v`` cells, each split into four
    triangles about its centre (no preferred diagonal), and mapped to 3D.

    Parameters
    ----------
    mapping : callable
        ``mapping(u, v) -> (k, 3)`` for arrays ``u, v`` of shape (k,) in [0, 1].
    n_u, n_v : int
        Cells along u and v.

    Returns
    -------
    SurfaceMesh
        Curves ``"u0"``, ``"u1"``, ``"v0"``, ``"v1"`` (the sides u = 0, ...),
        ``"boundary"``; triangles counter-clockwise in (u, v), so the normal
        is ``X_u x X_v``.  ``vertices`` rows: the ``(n_u + 1)(n_v + 1)`` grid
        nodes (u-major) then the cell centres.
    """
    if n_u < 1 or n_v < 1:
        raise GeometryError(f"structured_surface: need n_u, n_v >= 1, got {n_u}, {n_v}")
    us, vs = np.linspace(0.0, 1.0, n_u + 1), np.linspace(0.0, 1.0, n_v + 1)
    gu, gv = np.meshgrid(us, vs, indexing="ij")
    corner = np.arange(gu.size).reshape(gu.shape)
    cu, cv = np.meshgrid(0.5 * (us[1:] + us[:-1]), 0.5 * (vs[1:] + vs[:-1]), indexing="ij")
    centre = gu.size + np.arange(cu.size).reshape(cu.shape)
    uv = np.concatenate([np.c_[gu.ravel(), gv.ravel()], np.c_[cu.ravel(), cv.ravel()]])
    a, b, c, d = corner[:-1, :-1], corner[1:, :-1], corner[1:, 1:], corner[:-1, 1:]
    tri = np.concatenate(
        [np.stack([a, b, centre], -1), np.stack([b, c, centre], -1),
         np.stack([c, d, centre], -1), np.stack([d, a, centre], -1)]
    ).reshape(-1, 3)
    X = np.asarray(mapping(uv[:, 0], uv[:, 1]), dtype=float)
    if X.shape != (uv.shape[0], 3) or not np.all(np.isfinite(X)):
        raise GeometryError(f"structured_surface: mapping must return finite ({uv.shape[0]}, 3), got {X.shape}")

    def side(line):
        return np.sort(np.stack([line[:-1], line[1:]], axis=1), axis=1)

    bnd = {"u0": side(corner[0, :]), "u1": side(corner[-1, :]),
           "v0": side(corner[:, 0]), "v1": side(corner[:, -1])}
    bnd["boundary"] = _boundary_edges(tri)
    return SurfaceMesh(X, tri, bnd)


def _gmsh_surface_mesh(gmsh, surfaces, h, namer):
    """Mesh the model, extract the triangles of ``surfaces`` and their curves (named by ``namer``)."""
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.0)
    gmsh.model.mesh.setSizeCallback(lambda dim, tag, x, y, z, lc: h)
    gmsh.model.mesh.generate(2)
    _check_log(gmsh, "surface meshing")
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    node_tags = np.asarray(node_tags, dtype=np.int64)
    xyz = np.asarray(coords, dtype=float).reshape(-1, 3)
    tris = []
    for s in surfaces:
        etypes, _, enodes = gmsh.model.mesh.getElements(2, s)
        for et, en in zip(etypes, enodes):
            if et != 2:
                raise MeshingError(f"gmsh produced element type {et} on surface {s}, expected triangles")
            tris.append(np.asarray(en, dtype=np.int64).reshape(-1, 3))
    if not tris or sum(t.shape[0] for t in tris) == 0:
        raise MeshingError("gmsh produced zero triangles (a silent failure); check the geometry and h")
    tri = np.concatenate(tris)
    curves = {}
    bnd = gmsh.model.getBoundary([(2, s) for s in surfaces], combined=False, oriented=False)
    for _, c in sorted({(d, abs(t)) for d, t in bnd}):
        etypes, _, enodes = gmsh.model.mesh.getElements(1, c)
        segs = [np.asarray(en, dtype=np.int64).reshape(-1, 2) for et, en in zip(etypes, enodes) if et == 1]
        if segs:
            curves[c] = np.concatenate(segs)
    used = np.unique(tri)
    pos = np.full(node_tags.max() + 1, -1, dtype=np.int64)
    pos[node_tags] = np.arange(node_tags.size)
    lookup = np.full(node_tags.max() + 1, -1, dtype=np.int64)
    lookup[used] = np.arange(used.size)
    X = xyz[pos[used]]
    T = lookup[tri]
    named = {}
    for c, segs in curves.items():
        e = np.sort(lookup[segs], axis=1)
        if (e < 0).any():
            continue  # a curve of a surface that was not kept
        named[f"curve{c}"] = e
        name = namer(X[np.unique(e)])
        if name:
            named[name] = np.concatenate([named[name], e]) if name in named else e
    return X, T, named


def _finish(X, T, named, h, centre=None, axis=None):
    T = orient_consistently(T)
    if centre is not None:
        T = _outward(X, T, centre, axis)
    # a degenerate triangle is refused, never dropped
    a, b, c = X[T[:, 0]], X[T[:, 1]], X[T[:, 2]]
    dbl = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if np.any(dbl <= 1e-12 * h**2):
        i = int(np.argmin(dbl))
        raise MeshingError(f"gmsh produced a degenerate triangle {i}; try another h")
    named["boundary"] = _boundary_edges(T)
    return SurfaceMesh(X, T, named, float(h))


def _check_h(h, scale, what):
    if not (np.isfinite(h) and h > 0):
        raise GeometryError(f"{what}: mesh size h must be a positive number, got {h!r}")
    if not (np.isfinite(scale) and scale > 0):
        raise GeometryError(f"{what}: dimensions must be positive, got {scale!r}")


def mesh_cylinder(radius, length, h, *, angle=2 * np.pi, start=0.0):
    """gmsh mesh of a circular cylinder (or a sector of it) about the z axis.

    Parameters
    ----------
    radius, length : float
        R and L; the surface is ``x^2 + y^2 = R^2``, ``0 <= z <= L`` [length].
    h : float
        Element size [length].
    angle, start : float
        The sector ``start <= theta <= start + angle`` [rad]; the default is
        the whole cylinder.

    Returns
    -------
    SurfaceMesh
        Outward normals; curves ``"end0"`` (z = 0), ``"end1"`` (z = L) and, for
        a sector, ``"side0"`` (theta = start) and ``"side1"``; a whole
        cylinder's seam is an interior curve ``"seam"``.
    """
    _check_h(h, min(radius, length), "mesh_cylinder")
    if not 0 < angle <= 2 * np.pi:
        raise GeometryError(f"mesh_cylinder: angle must lie in (0, 2 pi], got {angle}")
    full = np.isclose(angle, 2 * np.pi)
    tol = 1e-7 * max(radius, length)

    def namer(P):
        if np.all(np.abs(P[:, 2]) < tol):
            return "end0"
        if np.all(np.abs(P[:, 2] - length) < tol):
            return "end1"
        th = np.arctan2(P[:, 1], P[:, 0])
        for name, t0 in (("side0", start), ("side1", start + angle)):
            d = np.angle(np.exp(1j * (th - t0)))
            if np.all(np.abs(d) < 1e-7):
                return "seam" if full else name
        return None

    with _GmshSession() as gmsh:
        occ = gmsh.model.occ
        try:
            if full:
                c = occ.addCircle(0.0, 0.0, 0.0, radius)
            else:
                c = occ.addCircle(0.0, 0.0, 0.0, radius, angle1=start, angle2=start + angle)
            out = occ.extrude([(1, c)], 0.0, 0.0, length)
            occ.synchronize()
            _check_log(gmsh, "geometry construction")
            surfs = [t for d, t in out if d == 2]
            X, T, named = _gmsh_surface_mesh(gmsh, surfs, min(h, length), namer)
        except MeshingError:
            raise
        except Exception as exc:  # gmsh raises bare Exception
            raise MeshingError(f"gmsh failed on the cylinder: {exc}") from exc
    return _finish(X, T, named, h, centre=np.zeros(3), axis=np.array([0.0, 0.0, 1.0]))


def mesh_sphere(radius, h, *, octant=False):
    """gmsh mesh of a sphere about the origin, or of its octant x, y, z >= 0.

    Parameters
    ----------
    radius : float
        R [length].
    h : float
        Element size [length].
    octant : bool
        Mesh only the octant (for models with three symmetry planes).

    Returns
    -------
    SurfaceMesh
        Outward normals; an octant has curves ``"x0"``, ``"y0"``, ``"z0"``
        (its arcs in the planes x = 0, y = 0, z = 0).
    """
    _check_h(h, radius, "mesh_sphere")
    tol = 1e-7 * radius

    def namer(P):
        if not octant:
            return None  # the seam of a whole sphere is no boundary
        for k, name in enumerate(("x0", "y0", "z0")):
            if np.all(np.abs(P[:, k]) < tol):
                return name
        return None

    with _GmshSession() as gmsh:
        occ = gmsh.model.occ
        try:
            if octant:
                v = occ.addSphere(0.0, 0.0, 0.0, radius, angle1=0.0, angle2=np.pi / 2, angle3=np.pi / 2)
            else:
                v = occ.addSphere(0.0, 0.0, 0.0, radius)
            occ.synchronize()
            _check_log(gmsh, "geometry construction")
            bnd = gmsh.model.getBoundary([(3, v)], oriented=False)
            surfs = [t for d, t in bnd if gmsh.model.getType(2, abs(t)) == "Sphere"]
            surfs = [abs(t) for t in surfs]
            if not surfs:
                raise MeshingError("gmsh: the sphere has no spherical face")
            X, T, named = _gmsh_surface_mesh(gmsh, surfs, min(h, radius), namer)
        except MeshingError:
            raise
        except Exception as exc:
            raise MeshingError(f"gmsh failed on the sphere: {exc}") from exc
    return _finish(X, T, named, h, centre=np.zeros(3))


def mesh_gmsh(build, h):
    """Mesh every surface that ``build`` creates with gmsh's OpenCASCADE kernel.

    Parameters
    ----------
    build : callable
        ``build(gmsh)`` adds geometry through ``gmsh.model.occ`` (it need not
        synchronise) and may return a dict of curve names to lists of curve
        tags; every curve is also tagged ``"curve{tag}"``.  Fragment the
        surfaces with lines (``occ.fragment``) to make creases conforming mesh
        edges.
    h : float
        Element size [length].

    Returns
    -------
    SurfaceMesh
        Consistently oriented (the first triangle of each connected piece
        keeps gmsh's orientation).
    """
    _check_h(h, 1.0, "mesh_gmsh")
    with _GmshSession() as gmsh:
        try:
            names = build(gmsh) or {}
            gmsh.model.occ.synchronize()
            _check_log(gmsh, "geometry construction")
            surfs = [t for _, t in gmsh.model.getEntities(2)]
            if not surfs:
                raise MeshingError("mesh_gmsh: build() created no surface")
            X, T, named = _gmsh_surface_mesh(gmsh, surfs, h, lambda P: None)
        except MeshingError:
            raise
        except Exception as exc:
            raise MeshingError(f"gmsh failed: {exc}") from exc
    for name, tags in names.items():
        parts = [named[f"curve{abs(int(t))}"] for t in tags if f"curve{abs(int(t))}" in named]
        if not parts:
            raise MeshingError(f"mesh_gmsh: curve set {name!r} ({tags}) has no mesh edges")
        named[name] = np.concatenate(parts)
    return _finish(X, T, named, h)


def read_stl(path, merge_tol=None):
    """Read a triangulated surface from an STL file (meshio), merge duplicate nodes, orient it.

    Parameters
    ----------
    path : str or path-like
    merge_tol : float, optional
        Nodes closer than this merge (STL stores every triangle's corners
        separately); default 1e-9 times the model size.

    Returns
    -------
    SurfaceMesh
        Curve ``"boundary"`` only.

    Raises
    ------
    GeometryError
        The file holds no triangles, or a degenerate one after merging.
    """
    import meshio

    try:
        m = meshio.read(path, file_format="stl")
    except Exception as exc:
        raise GeometryError(f"{path}: cannot read as STL ({exc})") from exc
    tri = [c.data for c in m.cells if c.type == "triangle"]
    if not tri:
        raise GeometryError(f"{path}: no triangles in the STL file")
    T = np.concatenate(tri).astype(np.int64)
    P = np.asarray(m.points, dtype=float)
    scale = float(np.ptp(P, axis=0).max())
    tol = 1e-9 * scale if merge_tol is None else float(merge_tol)
    key = np.round(P / tol).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    T = inv.ravel()[T]
    used, T = np.unique(T, return_inverse=True)
    T = T.reshape(-1, 3)
    X = P[first][used]
    rep = (T[:, 0] == T[:, 1]) | (T[:, 1] == T[:, 2]) | (T[:, 0] == T[:, 2])
    if rep.any():
        raise GeometryError(f"{path}: triangle {int(np.flatnonzero(rep)[0])} collapses when nodes closer than {tol:g} merge")
    T = orient_consistently(T)
    return SurfaceMesh(X, T, {"boundary": _boundary_edges(T)})
