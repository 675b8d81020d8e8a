"""Bending convergence: bar-and-hinge plates (PhysicalStiffness) against Kirchhoff.

A square plate of side a = 1 (E, nu, t from the configuration) is modelled by
the facet hinges of :class:`barhinge.PhysicalStiffness` alone (discrete-shell
weight ``k = D/6 * 3 |e|^2 / A_e`` of Grinspun, Hirani, Desbrun & Schroeder 2003,
"Discrete shells", eq. (3) with the rest-height ``h_e = A_e / (3 |e|)``; in-plane
dofs fixed, so the
linear response is pure bending) on each mesh family of
:func:`barhinge.pattern.generators.flat_sheet` and refined n = 8, 16, 32, ...  Loads are
nodal forces (tributary area q A / 3 per triangle corner, or a unit force at the
node nearest the centre), solved with
:func:`barhinge.linalg.linear.linear_response`.  The centre deflection is
reported as a coefficient c = w D / (q a^4) or w D / (P a^2).

Supports
--------
* clamped: the sheet is extended by ``ghost`` rings of cells outside the unit
  square and every node not strictly inside it is fixed (the set-up of
  tests/test_physical.py).  Right and union-jack meshes have nodes on the edges
  (a straight clamp); the equilateral mesh's rows do not line up with the
  square, so its clamped boundary is jagged at the scale h.
* simply supported: the sheet itself, every boundary node fixed in z, rotations
  free.  The equilateral sheet is the rectangle [0, 1] x [0, b(n)] with
  b = m h sqrt(3)/2 (m a whole number of rows, b = 0.974 to 1.001), so its
  reference is Navier's series for that rectangle at the probe node (load at
  the same node).

Point load
----------
The unit force at the probe node is the lattice's exact image of the
continuum's point force (a nodal force is the consistent load of a delta at a
node of piecewise-linear facets), and the Kirchhoff deflection under it is
finite (w ~ P r^2 log r / (8 pi D) near the load; Timoshenko &
Woinowsky-Krieger 1959 §34-35).  The error at the load node is then the
plate's first-order discretisation and boundary error plus a local error of
the singular source (the lattice's and the continuum's r^2 log r differ in
the cells around the load), which falls faster than h (measured below) and
may have the other sign.  For the simply supported equilateral rectangle the
study splits the two with a second probe ``far_offset`` above the load.
Measured (n = 32, 64, 128, 256): error at the load -0.325, -0.306, -0.195,
-0.110 %; at the far node -0.773, -0.455, -0.244, -0.127 % (order 0.92 over
the finest three); local part +0.45, +0.15, +0.049, +0.017 % (order about
1.5 per halving).  With the
common meshes n <= 128 the two cancel and the fitted order at the load is
0.37; this sweep is refined to n = 256 (config ``refine``), where the three
finest meshes give 0.74 and the last halving 0.83.

What the families converge to
-----------------------------
The energy density of the hinges on a flat mesh bent to z = x^T S x / 2,
W = 1/2 kappa^T B kappa with kappa = (w_xx, w_yy, w_xy), is derived here
without the model's hinge code (:func:`lattice_bending_tensor`: the dihedral
angle of each edge of a periodic cell is the jump of the piecewise-linear
interpolant's gradient across it, weighted by the discrete-shell
``3 |e|^2 / A_e``; docs/derivations_bending.md).  A lattice with two node
types (union jack: degree 8 and degree 4 nodes) relaxes its second
sublattice, so its continuum density is the Schur complement over that shift.
The closed forms, B / D:

* equilateral: [[1, -1/3, 0], [-1/3, 1, 0], [0, 0, 8/3]] (per k_B: 3 (2H)^2 - 8 K);
* right: [[1, 0, 1], [0, 1, 1], [1, 1, 6]] (per k_B: 3 S_xx^2 + 3 S_yy^2 + 18 S_xy^2
  + 6 S_xy (S_xx + S_yy));
* union jack, relaxed: [[5/6, -1/6, 0], [-1/6, 5/6, 0], [0, 0, 4]] (affine:
  diag(1, 1, 4)).

The same densities measured on the model's hinges (``density`` points) are an
identity check of the hinge code against this derivation; the predicted limits
below use the derived tensors only, so the reference of the right and
union-jack sweeps does not come from the code under test.
Kirchhoff is B = D [[1, nu, 0], [nu, 1, 0], [0, 0, 2 (1 - nu)]].  On polygonal
plates with w = 0 on the edges the Gaussian-curvature part (the nu terms)
integrates to zero, so any isotropic B with B11 = D gives Kirchhoff's
deflection.  The predicted limit of each family is an Argyris solution of the
plate with that family's B (``limit`` points); it equals Kirchhoff exactly for
the equilateral mesh (isotropic, nu_eff = -1/3) and not for the right-isosceles
(anisotropic, twist-stretch coupling) or union-jack (orthotropic, stiff in
twist) meshes.

References: Timoshenko & Woinowsky-Krieger 1959, *Theory of Plates and
Shells*, 2nd ed.: Navier's solution (§28-30, Table 8: simply supported
uniform, c = 0.00406), the central point load (§35, c = 0.01160), clamped
plates (§44, Table 35: c = 0.00126 uniform; §47: c = 0.00560 point, three
digits each); the clamped uniform coefficient to six digits, 0.00126532, from
Taylor & Govindjee 2004, Commun. Numer. Meth. Engng 20:757 (double cosine
series); the Argyris and Morley plates of fem_reference.plate; Grinspun
et al. 2003 (hinge weights); docs/derivations_bending.md (densities).  No
source printing more than three digits of the clamped point-load coefficient
is used: the Argyris plate is checked against Timoshenko's 0.00560 only
(:data:`PUBLISHED_SQUARE`).

Claim kinds: validation (equilateral sweeps against Kirchhoff, computed by
fem_reference: no code shared with the model), verification (the FE plates
against the published coefficients and their own convergence; the right and
union-jack sweeps against the plate of their own derived density),
limitation (the right and union-jack limits differ from Kirchhoff: a
property of those meshes, reported with its size), identity (measured
densities against the derivation; the equilateral limit equals Kirchhoff).
"""

from __future__ import annotations

import numpy as np

from studies.flat_sheet.bending_lattice import FAMILIES, kirchhoff_B, lattice_bending_tensor
from studies.flat_sheet.bending_report import report  # noqa: F401 (the study's report entry point)
from studies.report import Claim, disclosure, fmt, loglog_slope

NAME = "bending_convergence"
TITLE = "Bending convergence: bar-and-hinge plates (PhysicalStiffness) against Kirchhoff FE"

CASES = (("clamped", "uniform"), ("clamped", "point"),
         ("simply_supported", "uniform"), ("simply_supported", "point"))

CONFIG = {
    "E": 1.0,
    "nu": 0.3,
    "t": 0.01,
    "families": list(FAMILIES),
    "cases": [list(c) for c in CASES],
    "n": [8, 16, 32, 64, 128],
    # extra meshes of one case, "family|support|load": the simply supported
    # equilateral point load is pre-asymptotic up to n = 128.  Measured (study
    # docstring, "Point load"): the error at the load node is the first-order
    # error of the whole plate (-0.24 %, -0.13 % at n = 128, 256 at the node 0.1
    # above the load) plus a local error of the singular source of the opposite
    # sign (+0.45, +0.15, +0.05, +0.017 % at n = 32 ... 256, order ~1.5); with
    # n <= 128 the two cancel and the fitted order is 0.37.
    "refine": {"equilateral|simply_supported|point": [256]},
    # far probe of a point load (offset along y from the load node), where the
    # local error of the source is absent: the decomposition above
    "far_offset": 0.1,
    "ghost": 2,
    # Argyris element size of the predicted limits (and the h of the FE-error check)
    "limit_h": [0.1, 0.05],
    # Morley meshes of the FE convergence check
    "morley_h": [0.125, 0.0625, 0.03125],
    # tolerances
    "density_atol": 1e-6,
    "fe_rtol": 5e-4,
    # |c / c_limit - 1| on the finest mesh
    "finest_max": 0.05,
    # least-squares order over the three finest meshes, claimed for every case
    "order_min": 0.7,
    # whether the meshes are those the order, finest-mesh and Argyris criteria
    # are stated for (bar-and-hinge n up to 128, Argyris h = 0.05); False in
    # quick mode: those claims are shown as not checked
    "asymptotic": True,
}
#: Quick mode: n <= 32 is pre-asymptotic (the full run's simply supported
#: equilateral point-load error changes sign between n = 16 and 32) and the
#: Argyris meshes are twice as coarse, so the order, finest-mesh and Argyris
#: claims are not checked (not loosened); the Morley-order and density claims are.
QUICK_CONFIG = {**CONFIG, "n": [8, 16, 32], "refine": {}, "limit_h": [0.2, 0.1],
                "morley_h": [0.25, 0.125, 0.0625], "asymptotic": False}


def meshes(config: dict, family: str, support: str, load: str) -> list[int]:
    """Mesh parameters n of one sweep: ``config['n']`` and the case's ``refine`` entries, ascending."""
    extra = config.get("refine", {}).get(f"{family}|{support}|{load}", [])
    return sorted({int(n) for n in list(config["n"]) + list(extra)})


#: The published centre-deflection coefficients the Argyris plate is checked against, per
#: (support, load): (value, source with the digits it prints, relative tolerance).  The simply
#: supported ones are Levy's series summed to convergence (fem_reference.closed_forms), so
#: their tolerance is the FE's; the clamped ones are what the literature prints.
PUBLISHED_SQUARE = {
    ("clamped", "uniform"): (0.00126532, "Taylor & Govindjee 2004, Commun. Numer. Meth. Engng 20:757 "
                             "(six digits)", 5e-4),
    # Timoshenko's value comes from an approximate solution and prints three digits; the
    # tolerance (0.5 %) was set after the Argyris plate had given 0.005611 (disclosed)
    ("clamped", "point"): (0.00560, "Timoshenko & Woinowsky-Krieger 1959, §47 (three digits)", 5e-3),
}

#: Settings of this study chosen after a run had shown their outcome (rendered in the report).
DISCLOSURES = (
    disclosure(
        "refine (equilateral, simply supported, point load)", "n up to 256 for this one sweep",
        "with the common meshes n <= 128 the fitted order at the load node was 0.37, below the 0.7 "
        "criterion.  First, 5ba2d57 (2026-12-15), after a run had shown the error crossing zero, exempted this "
        "case from the order claim in the full run too (config order_exempt; quick mode had it already), and "
        "the first report (26131e1, the same day) passed 43 of 43 claims with it exempt; 8a05dfc (2026-12-19) "
        "removed the exemption and the next report (6c8c925) FAILED the claim at 0.37; then cd9831f "
        "(2026-12-19) refined the sweep to n = 256 (order 0.74 over the three finest meshes, PASS from 76f853c "
        "on), the criterion left unchanged, and the split of the error into the plate's first-order part "
        "(far probe: order 0.92) and a local part of the singular load was measured and is reported",
        "order_equilateral_simply_supported_point passes on the refined sweep only; its order over "
        "n <= 128 is shown beside it (order_unrefined)"),
    disclosure(
        "PUBLISHED_SQUARE clamped point tolerance", "0.5 % of Timoshenko's 0.00560",
        "the reference was 0.005612 at 5e-4, a fourth digit taken from this package's own Argyris plate; "
        "it was replaced (ae65a7a, 2026-12-25) by the printed three-digit value after the Argyris plate had "
        "given 0.005611 (0.2 % above it)",
        "argyris_clamped_point checks the FE plate against the literature at the digits it prints"),
)


# --------------------------------------------------------------------------- meshes
def plate_sheet(family: str, n: int, support: str, ghost: int):
    """The bar-and-hinge sheet and its supports for one plate.

    Returns
    -------
    sheet : CreasePattern
    inside : ndarray of bool, shape (n_nodes,)
        Nodes strictly inside the plate (free in z).
    b : float
        Side of the plate along y (1 except the simply supported equilateral sheet).
    """
    from barhinge.pattern import generators as patterns

    h = 1.0 / n
    g = ghost if support == "clamped" else 0
    sheet = patterns.flat_sheet(family, n + 2 * g, size=1.0 + 2 * g * h)
    x = sheet.vertices.copy()
    if g:
        x[:, 0] -= g * h
        if family == "equilateral":
            x[:, 1] -= 0.5 * (x[:, 1].max() - 1.0)  # the square centred on the rows
        else:
            x[:, 1] -= g * h
        sheet = sheet.copy(vertices=x)
        b = 1.0
    else:
        b = float(x[:, 1].max())
    eps = 1e-9 * h
    inside = (x[:, 0] > eps) & (x[:, 0] < 1.0 - eps) & (x[:, 1] > eps) & (x[:, 1] < b - eps)
    return sheet, inside, b


def compute_point(point: dict) -> dict:
    """Centre-deflection coefficient of one bar-and-hinge plate (module doc).

    Point keys: family, support, load, n, ghost, E, nu, t, far_offset.  Returns
    the coefficient ``c``, the probe node position, the plate side ``b``, mesh
    sizes and the Kirchhoff reference ``c_kirchhoff`` for that plate and probe;
    for a point load on the simply supported equilateral rectangle also the
    deflection coefficient ``c_far`` at the node nearest ``far_offset`` above
    the load and its Navier reference ``c_far_kirchhoff`` (load at the probe).
    """
    import barhinge as bh
    from barhinge.linalg.linear import linear_response
    from fem_reference import closed_forms as cf

    family, support, load, n = point["family"], point["support"], point["load"], int(point["n"])
    sheet, inside, b = plate_sheet(family, n, support, int(point["ghost"]))
    x = sheet.vertices
    tri = np.asarray(sheet.faces)
    d1, d2 = x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]
    area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    probe = int(np.argmin(np.linalg.norm(x - [0.5, 0.5 * b], axis=1)))
    loads = np.zeros((len(x), 3))
    if load == "uniform":  # q = 1: tributary area A/3 per corner, on the free nodes
        nodal = np.zeros(len(x))
        np.add.at(nodal, tri.ravel(), np.repeat(area / 3.0, 3))
        loads[:, 2] = np.where(inside, nodal, 0.0)
    else:  # P = 1 at the probe node
        loads[probe, 2] = 1.0
    fixed = np.zeros((len(x), 3), bool)
    fixed[:, :2] = True  # pure bending: in-plane dofs do not enter the linear response
    fixed[~inside, 2] = True
    preset = bh.PhysicalStiffness(E=point["E"], nu=point["nu"], t=point["t"], crease_length_scale=1.0)
    scene = bh.Scene(sheet, stiffness=preset, terms=("facet_hinges",), supports=fixed, loads=loads, percent=0.0)
    model = bh.Model(scene)
    u = linear_response(model, model.x0, loads, supports="user")
    D = preset.D
    c = float(u[probe, 2] * D)
    px, py = float(x[probe, 0]), float(x[probe, 1])
    extra = {}
    if support == "simply_supported" and b != 1.0:
        if load == "uniform":
            ref = float(cf.navier_uniform(np.array(px), np.array(py), 1.0, b, 1.0, 1.0)[0])
        else:
            ref = float(cf.navier_point(np.array(px), np.array(py), 1.0, b, 1.0, 1.0, px, py, terms=799))
            far = int(np.argmin(np.linalg.norm(x - [px, py + float(point["far_offset"])], axis=1)))
            fx, fy = float(x[far, 0]), float(x[far, 1])
            extra = {"c_far": float(u[far, 2] * D), "far": [fx, fy], "c_far_kirchhoff": float(
                cf.navier_point(np.array(fx), np.array(fy), 1.0, b, 1.0, 1.0, px, py, terms=799))}
    else:
        ref = float(cf.square_plate_coefficient(support, load))
    return {"c": c, "c_kirchhoff": ref, "probe": [px, py], "b": b, "h": 1.0 / n,
            "n_nodes": int(len(x)), "n_free": int(inside.sum()), "n_hinges": int(len(model.hinges)), **extra}


def points(config: dict) -> list[dict]:
    """The main sweep: every family x case x n."""
    return [
        {"family": f, "support": s, "load": ld, "n": n, "ghost": config["ghost"],
         "E": config["E"], "nu": config["nu"], "t": config["t"], "far_offset": config["far_offset"]}
        for f in config["families"] for s, ld in config["cases"] for n in meshes(config, f, s, ld)
    ]


# --------------------------------------------------------------------------- densities
def density_point(point: dict) -> dict:
    """Homogenised bending density B / D of a periodic mesh family (module doc).

    A flat sheet of ``point['n']`` cells is bent to ``z = eps x^T S x / 2`` (eps
    small, so the hinge angles are linear in z) for the six S that identify the
    quadratic form, optionally with the second sublattice lifted by
    ``eps delta h^2``; the hinge energy of the edges whose midpoints fall in a
    window of whole periodic cells is divided by the window's area.

    Returns
    -------
    dict
        ``B_affine`` (3, 3) and ``B`` (3, 3, relaxed over the sublattice shift),
        both divided by D, and ``sublattices``.
    """
    import barhinge as bh
    from barhinge.pattern import generators as patterns

    family, n = point["family"], int(point["n"])
    sheet = patterns.flat_sheet(family, n)
    preset = bh.PhysicalStiffness(E=1.0, nu=0.3, t=0.01, crease_length_scale=1.0)
    model = bh.Model(bh.Scene(sheet, stiffness=preset, terms=("facet_hinges",), percent=0.0))
    h = 1.0 / n
    x0 = model.x0
    if family == "equilateral":
        dy = h * np.sqrt(3.0) / 2.0
        lo = np.array([4 * h + h / 4, 4 * dy + dy / 4])
        hi = lo + [8 * h, 8 * dy]
        second = np.zeros(len(x0), bool)
    else:
        lo = np.array([4 * h + h / 4] * 2)
        hi = lo + 8 * h
        ij = np.rint(x0[:, :2] / h).astype(int)
        second = (ij.sum(axis=1) % 2 == 1) if family == "union_jack" else np.zeros(len(x0), bool)
    mid = 0.5 * (x0[model.hinges[:, 0], :2] + x0[model.hinges[:, 1], :2])
    sel = np.all((mid >= lo) & (mid < hi), axis=1)
    area = float(np.prod(hi - lo))
    eps = 1e-5
    xx, yy = x0[:, 0] - 0.5, x0[:, 1] - 0.5
    basis = [0.5 * xx**2, 0.5 * yy**2, xx * yy] + ([second * h**2] if second.any() else [])
    m = len(basis)

    def energy(coef):
        X = x0.copy()
        X[:, 2] = eps * sum(c * f for c, f in zip(coef, basis))
        theta = model.fold_angles(X)
        return 0.5 * float(np.sum(model.hinge_k[sel] * theta[sel] ** 2)) / area / eps**2 / preset.D

    eye = np.eye(m)
    Q = np.zeros((m, m))
    for i in range(m):
        Q[i, i] = 2.0 * energy(eye[i])
    for i in range(m):
        for j in range(i + 1, m):
            Q[i, j] = Q[j, i] = energy(eye[i] + eye[j]) - 0.5 * (Q[i, i] + Q[j, j])
    B = Q[:3, :3] - (np.outer(Q[:3, 3:], Q[3:, :3]) / Q[3, 3] if m > 3 else 0.0)
    return {"family": family, "B_affine": Q[:3, :3], "B": B, "sublattices": 2 if m > 3 else 1}


# --------------------------------------------------------------------------- FE limits
def limit_point(point: dict) -> dict:
    """Argyris plate with bending tensor ``B`` (times D = 1): centre coefficient.

    ``point``: ``B`` (3, 3) in kappa = (w_xx, w_yy, w_xy), ``support``,
    ``load``, ``h`` (element size), ``b`` (side along y).  The supports are
    kinematic (fem_reference.plate's per-derivative Argyris sets), so they hold
    for any B.
    """
    from skfem import Basis, BilinearForm, LinearForm
    from skfem.helpers import dd

    from fem_reference.meshing import mesh_rectangle
    from fem_reference.plate import _support_dofs_argyris, new_element
    from fem_reference.solve import solve_condensed

    B = np.asarray(point["B"], dtype=float)
    b = float(point["b"])
    sheet = mesh_rectangle(1.0, b, float(point["h"]), points=[[0.5, b / 2]])
    mesh = sheet.mesh
    centre = int(sheet.point_nodes[0])
    basis = Basis(mesh, new_element("argyris"), intorder=6)  # hess : hess of quintics is degree 6

    @BilinearForm
    def bending(u, v, w):
        ku, kv = dd(u), dd(v)
        a = (ku[0, 0], ku[1, 1], ku[0, 1])
        c = (kv[0, 0], kv[1, 1], kv[0, 1])
        return sum(B[i, j] * a[i] * c[j] for i in range(3) for j in range(3))

    @LinearForm
    def pressure(v, w):
        return 1.0 * v

    K = bending.assemble(basis)
    if point["load"] == "uniform":
        f = pressure.assemble(basis)
    else:
        f = np.zeros(basis.N)
        f[basis.nodal_dofs[0, centre]] = 1.0
    facets = np.asarray(mesh.boundaries["boundary"])
    fixed = _support_dofs_argyris(basis, mesh, facets, point["support"], "boundary")
    u = solve_condensed(K, f, fixed, what="anisotropic Argyris plate")
    return {"c": float(u[basis.nodal_dofs[0, centre]]), "n_dofs": int(basis.N)}


def morley_point(point: dict) -> dict:
    """Isotropic Morley plate (fem_reference.plate.square_plate): centre coefficient."""
    from fem_reference.closed_forms import bending_rigidity
    from fem_reference.plate import square_plate

    E, nu, t = point["E"], point["nu"], point["t"]
    res = square_plate(1.0, E, nu, t, point["support"], point["load"], point["h"], element=point["element"])
    return {"c": float(res.center_deflection * bending_rigidity(E, nu, t)), "n_dofs": res.n_dofs}


# --------------------------------------------------------------------------- analysis
def _order(h, err) -> float:
    """Least-squares slope of log|err| against log h."""
    return loglog_slope(h, err)


def _densities(config: dict, derived: dict, dens: dict) -> tuple[dict, list]:
    """The model's hinges against the derived densities (an identity check of the hinge code).

    Returns the ``densities`` entry of the result (per family) and its claims.
    """
    claims = []
    densities = {}
    for f in config["families"]:
        B = derived[f]["B"]
        measured = np.asarray(dens[f]["B"])
        densities[f] = {"B": B.tolist(), "B_affine": derived[f]["B_affine"].tolist(),
                        "B_measured": measured.tolist(), "B_affine_measured": dens[f]["B_affine"],
                        "clamped_equivalent": [B[0, 0], B[1, 1], 2 * B[0, 1] + B[2, 2]]}
        dev = float(max(np.abs(measured - B).max(),
                        np.abs(np.asarray(dens[f]["B_affine"]) - derived[f]["B_affine"]).max()))
        claims.append(Claim.at_most(
            f"density_{f}", dev, config["density_atol"], kind="identity",
            text=f"hinge energy density of the {f} mesh measured on the model's hinges equals the one derived "
                 "from the mesh geometry and the discrete-shell weight (docs/derivations_bending.md); max "
                 "|B/D - derived| over the affine and relaxed tensors"))
    return densities, claims


def _fe_references(config: dict, lim: dict, mor_pts: list, mor: list, decided: bool,
                   claims: list) -> dict:
    """FE references against Timoshenko & Woinowsky-Krieger 1959 / the Levy series.

    Returns the ``fe`` entry of the result (per case); its claims are appended to ``claims``.
    """
    fams, cases = config["families"], [tuple(c) for c in config["cases"]]
    h_fine = min(config["limit_h"])
    fe = {}
    for s, ld in cases:
        ref, source, rtol = PUBLISHED_SQUARE.get(
            (s, ld), (_kirchhoff_square(s, ld), "Levy's series (Timoshenko & Woinowsky-Krieger 1959, §30)",
                      config["fe_rtol"]))
        a = lim[("kirchhoff", s, ld, h_fine)]
        rows = [r for p, r in zip(mor_pts, mor) if (p["support"], p["load"]) == (s, ld)]
        mh = np.array([p["h"] for p in mor_pts if (p["support"], p["load"]) == (s, ld)])
        merr = np.array([r["c"] / ref - 1 for r in rows])
        fe[f"{s}_{ld}"] = {"reference": ref, "argyris": a, "argyris_h": h_fine,
                           "morley_h": mh.tolist(), "morley": [r["c"] for r in rows],
                           "morley_order": _order(mh, merr)}
        argyris = Claim.within(
            f"argyris_{s}_{ld}", a, ref, rtol=rtol, kind="verification",
            text=f"Argyris Kirchhoff plate ({s}, {ld}, h = {h_fine}) reproduces the coefficient of {source}")
        claims.append(argyris if decided else argyris.not_checked())
        if ld == "uniform":
            claims.append(Claim.between(
                f"morley_order_{s}", fe[f"{s}_{ld}"]["morley_order"], 1.6, 2.4, kind="verification",
                text=f"Morley ({s}, uniform) converges at O(h^2) to the coefficient of {source}"))
        if "equilateral" in fams:
            e = lim[("equilateral", s, ld, h_fine)]
            claims.append(Claim.within(
                f"nu_free_{s}_{ld}", e, a, rtol=1e-6, kind="identity",
                text=f"the equilateral mesh's isotropic limit (nu_eff = -1/3) gives Kirchhoff's "
                     f"deflection ({s}, {ld}): the Gaussian term does not act on a polygonal plate"))
    return fe


def _sweep(config: dict, f: str, s: str, ld: str, rows: list, main: np.ndarray, lim: dict,
           decided: bool, claims: list) -> dict:
    """One bar-and-hinge sweep (family ``f``, support ``s``, load ``ld``) against its limits.

    ``rows`` are its points' results, finest mesh last; ``main`` (len(rows),) bool marks the
    meshes of ``config["n"]`` alone (the order over their three finest is shown beside a
    refined case's).  Returns the sweep's entry of the result; its claims are appended to
    ``claims``.
    """
    h_fine = min(config["limit_h"])
    h = np.array([r["h"] for r in rows])
    c = np.array([r["c"] for r in rows])
    c_k = np.array([r["c_kirchhoff"] for r in rows])
    # predicted limit: Kirchhoff (equilateral, per plate and probe) or the family's B
    c_lim = c_k if f == "equilateral" else np.full(len(c), lim[(f, s, ld, h_fine)])
    err_k = c / c_k - 1.0
    err_l = c / c_lim - 1.0
    # first-order extrapolation from the two finest meshes (observed order ~1)
    extrap = float(2.0 * err_l[-1] - err_l[-2])
    lim_fe_err = (abs(lim[(f, s, ld, h_fine)] / lim[(f, s, ld, max(config["limit_h"]))] - 1)
                  if f != "equilateral" else 0.0)
    key = f"{f}_{s}_{ld}"
    far = {}
    if all("c_far" in r for r in rows):
        err_far = np.array([r["c_far"] / r["c_far_kirchhoff"] - 1.0 for r in rows])
        far = {"error_far": err_far.tolist(), "local": (err_l - err_far).tolist(),
               "order_far": _order(h[-3:], err_far[-3:]),
               "far": [r["far"] for r in rows], "c_far": [r["c_far"] for r in rows],
               "c_far_kirchhoff": [r["c_far_kirchhoff"] for r in rows]}
    sweep = {
        "family": f, "support": s, "load": ld, "n": [r["n_nodes"] for r in rows],
        "h": h.tolist(), "c": c.tolist(), "c_kirchhoff": c_k.tolist(), "c_limit": c_lim.tolist(),
        "error_kirchhoff": err_k.tolist(), "error_limit": err_l.tolist(),
        "order": _order(h[-3:], err_l[-3:]), "order_all": _order(h, err_l),
        "refined": bool(main.sum() < len(rows)),
        "order_unrefined": _order(h[main][-3:], err_l[main][-3:]), **far,
        "extrapolated_error": extrap,
        "limit_vs_kirchhoff": float(c_lim[-1] / c_k[-1] - 1.0), "limit_fe_change": lim_fe_err,
        "probe": [r["probe"] for r in rows], "b": [r["b"] for r in rows],
    }
    target = ("Kirchhoff" if f == "equilateral"
              else "the anisotropic plate of its derived density (Argyris FE)")
    # the equilateral family's limit is Kirchhoff (fem_reference): validation; the others'
    # is the plate of their own derived density: verification of the model against it
    kind = "validation" if f == "equilateral" else "verification"
    order_claim = Claim.at_least(
        f"order_{key}", sweep["order"], config["order_min"], kind=kind,
        text=f"{f}, {s}, {ld}: the error against {target} falls with h at a fitted order of at "
             f"least {fmt(config['order_min'])} (least-squares slope over the three finest meshes; "
             "first order is expected, the margin allows for three pre-asymptotic meshes)")
    finest_claim = Claim.at_most(
        f"finest_{key}", abs(float(err_l[-1])), config["finest_max"], kind=kind,
        text=f"{f}, {s}, {ld}: on the finest mesh (h = {fmt(h[-1])}) the coefficient is within "
             f"{fmt(100 * config['finest_max'])} % of {target}")
    claims += [order_claim, finest_claim] if decided else [order_claim.not_checked(),
                                                            finest_claim.not_checked()]
    if f != "equilateral":
        claims.append(Claim.limitation(
            f"gap_{key}", sweep["limit_vs_kirchhoff"], reference=float(c_k[-1]),
            text=f"{f}, {s}, {ld}: this mesh family converges to its own anisotropic plate, not to "
                 "Kirchhoff: c_limit / c_Kirchhoff - 1 (value), against the Kirchhoff coefficient "
                 "(reference)"))
    return sweep


def run(config: dict, map_points) -> dict:
    """Sweeps, densities, predicted limits, fitted orders and claims."""
    nu = config["nu"]
    fams, cases = config["families"], [tuple(c) for c in config["cases"]]
    bh_rows = map_points(compute_point, points(config))
    dens = {d["family"]: d for d in map_points(density_point, [{"family": f, "n": 16} for f in fams])}

    # predicted limit per family and case: Argyris with the family's derived B (square
    # plate; not the measured one); the equilateral limit is Kirchhoff (checked below)
    derived = {f: lattice_bending_tensor(f) for f in fams}
    lim_pts, lim_keys = [], []
    tensors = {"kirchhoff": kirchhoff_B(nu), **{f: derived[f]["B"] for f in fams}}
    for name, B in tensors.items():
        for s, ld in cases:
            for h in config["limit_h"]:
                lim_pts.append({"B": B.tolist(), "support": s, "load": ld, "h": h, "b": 1.0})
                lim_keys.append((name, s, ld, h))
    lim = {k: r["c"] for k, r in zip(lim_keys, map_points(limit_point, lim_pts))}
    mor_pts = [{"E": config["E"], "nu": nu, "t": config["t"], "support": s, "load": ld, "h": h,
                "element": "morley"} for s, ld in cases for h in config["morley_h"]]
    mor = map_points(morley_point, mor_pts)

    decided = bool(config["asymptotic"])
    densities, claims = _densities(config, derived, dens)
    fe = _fe_references(config, lim, mor_pts, mor, decided, claims)
    pts = points(config)
    sweeps = {}
    for f in fams:
        for s, ld in cases:
            rows = [r for p, r in zip(pts, bh_rows) if (p["family"], p["support"], p["load"]) == (f, s, ld)]
            main = np.array([p["n"] in config["n"] for p in pts
                             if (p["family"], p["support"], p["load"]) == (f, s, ld)])
            sweeps[f"{f}_{s}_{ld}"] = _sweep(config, f, s, ld, rows, main, lim, decided, claims)
    return {"densities": densities, "fe": fe, "sweeps": sweeps,
            "limits": {f"{k[0]}|{k[1]}|{k[2]}|{k[3]}": v for k, v in lim.items()},
            "disclosures": list(DISCLOSURES), "claims": claims}


def _kirchhoff_square(support: str, load: str) -> float:
    from fem_reference import closed_forms as cf

    return float(cf.square_plate_coefficient(support, load))
