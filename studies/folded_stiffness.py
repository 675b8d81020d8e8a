"""Folded-sheet stiffness: bar-and-hinge against the facet shell on the same folded geometry.

Three cases, each solved by linear analysis at the folded, stress-free state
with `barhinge.PhysicalStiffness` (bars from E, nu, t; discrete-shell or N5B8
panel hinges; fold hinges ``k = L D / L*``) and with
`fem_reference.shell.FacetShell` on exactly the same triangles, its creases
hinged with the same stiffness per length ``D / L*``:

1. **V-folded strip in bending.**  A cantilever of two flanges folded about a
   straight crease, a tip force across the span.  Mesh refinement of the
   bar-and-hinge model (N5B8 rectangles: E and nu exact, Filipov, Liu, Tachi,
   Schenk & Paulino 2017, IJSS 124:26-45)
   against the shell at the same resolution and at the finest one; the welded
   V (creases as stiff as the sheet) is also checked against the thin P2 solid
   and Euler-Bernoulli beam theory of the V section.
2. **Miura cell in-plane.**  A Miura sheet stretched along its zig-zag
   direction S: the Poisson ratio nu_SL = -eps_L / eps_S and the stiffness,
   against the shell and the rigid-folding value -tan^2(alpha) cos^2(theta)
   (Schenk & Guest 2013, PNAS 110:3276, eq. for nu_SL), over the crease-to-panel stiffness
   ratio set by L*.
3. **Miura sheet in bending.**  Opposite couples at the two S ends: the sheet
   bends into a saddle, with a positive bending Poisson ratio
   nu_b = -k_L / k_S, opposite in sign to the in-plane one (Schenk & Guest
   2013; Wei, Guo, Dudte, Liang & Mahadevan 2013, PRL 110:215501).  The sign
   is claimed against the shell; the size of the curvatures is not: the
   bar-and-hinge sheet bends less than the shell under the same couples, and
   that gap (one bending hinge per N4B5 panel against the shell's Morley
   facets) is reported as a limitation with its figure.

The shell of the V strip is itself not converged at the finest mesh (its tip
deflection moves by 2 % over the last halving), so the bar-and-hinge strip is
compared with the shell's Richardson extrapolation from its three finest
meshes (refinement ratio 2, observed order from the three; Roache 1998,
*Verification and Validation in Computational Science and Engineering*,
ch. 5), whose error estimate is itself a claim.

Claim kinds: the bar-and-hinge model against the shell, the rigid-folding
formula or both models' common saddle is validation; the shell against the
solid and its own extrapolation is verification; the saddle's curvature gaps
and the stiff-crease Miura in-plane gaps (every crease scale but the softest)
are limitations.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from studies.report import Claim, disclosure, fmt, loglog_slope, new_figure, save_figure, write_report_md

NAME = "folded_stiffness"
TITLE = "Folded-sheet stiffness: bar-and-hinge vs the facet shell (V strip, Miura in-plane and bending)"

MATERIAL = {"E": 1.0e3, "nu": 0.3, "t": 0.01}

CONFIG = {
    "material": MATERIAL,
    # V strip: length, flange width, flange angle from the vertical (rad), L* / flange
    "v_strip": {"length": 2.0, "flange": 0.25, "half_angle": 0.6, "crease_scale": 0.2,
                "levels": [[8, 1], [16, 2], [32, 4], [64, 8]], "solid_level": [32, 4]},
    "miura": {"cells": 3, "a": 1.0, "b": 1.0, "alpha_deg": 60.0, "theta_deg": 45.0,
              "crease_scales": [100.0, 10.0, 1.0, 0.1], "panels": ["n4b5", "n5b8"]},
    "saddle": {"cells": 4, "crease_scales": [100.0, 1.0]},
    "tolerances": {"v_gap_finest": 0.03, "v_welded_solid": 0.02, "v_shell_converged": 0.05,
                   "miura_nu_soft": 0.03, "miura_stiffness_soft": 0.05, "miura_nu_kinematic": 0.05},
    # whether the V-strip sweep reaches the mesh the v_gap_finest tolerance is stated for
    "finest_decided": True,
}
QUICK_CONFIG = {
    **CONFIG,
    "v_strip": {**CONFIG["v_strip"], "levels": [[8, 1], [16, 2], [32, 4]], "solid_level": [16, 2]},
    "miura": {**CONFIG["miura"], "crease_scales": [100.0, 1.0], "panels": ["n4b5"]},
    "saddle": {"cells": 3, "crease_scales": [100.0]},
    # the quick sweep stops at 32 cells along the strip, coarser than the mesh the
    # v_gap_finest tolerance is stated for (64 cells): those claims are not checked
    "finest_decided": False,
}


# ----------------------------------------------------------------- geometry
def _v_strip_mesh(length, flange, half_angle, n_length, n_flange):
    """N5B8 mesh of the flat strip [0, length] x [-flange, flange] (crease on y = 0)
    and its folded coordinates: flat (x, y) -> (x, y sin a, |y| cos a)."""
    import barhinge as bh
    from barhinge.pattern.crease_pattern import CreasePattern

    xs = np.linspace(0.0, length, n_length + 1)
    ys = np.linspace(-flange, flange, 2 * n_flange + 1)
    ny = ys.size
    vertices = np.array([(x, y) for x in xs for y in ys])
    node = lambda i, j: i * ny + j  # noqa: E731
    edges, assign = [], []
    for i in range(n_length + 1):
        for j in range(ny - 1):
            edges.append((node(i, j), node(i, j + 1)))
            assign.append("B" if i in (0, n_length) else "F")
    for i in range(n_length):
        for j in range(ny):
            edges.append((node(i, j), node(i + 1, j)))
            assign.append("B" if j in (0, ny - 1) else ("V" if j == n_flange else "F"))
    faces = [[node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)]
             for i in range(n_length) for j in range(ny - 1)]
    fold = math.pi - 2.0 * half_angle
    angles = np.where(np.array(assign) == "V", fold, 0.0)
    flat = CreasePattern(vertices, edges, assign, angles, faces).validate()
    mesh = bh.triangulate(flat, panels="n5b8")
    q = mesh.vertices[:, :2]
    folded = np.column_stack([q[:, 0], q[:, 1] * math.sin(half_angle), np.abs(q[:, 1]) * math.cos(half_angle)])
    return mesh, folded


def _v_beam_deflection(length, flange, half_angle, E, t):
    """Euler-Bernoulli tip deflection of the V section under a unit tip force:
    I = 2 t b^3 cos^2(a) / 12 about the horizontal centroidal axis."""
    inertia = t * flange**3 * math.cos(half_angle) ** 2 / 6.0
    return length**3 / (3.0 * E * inertia)


def _bar_and_hinge_response(mesh, X, material, crease_scale, loads, supports=None):
    """Linear response (n, 3) of the PhysicalStiffness model of ``mesh`` at its folded,
    stress-free positions ``X`` (n, 3) to nodal ``loads`` (n, 3).

    ``supports`` as for `barhinge.Scene`; None: the automatic minimal supports
    (the loads must then be balanced).
    """
    import barhinge as bh
    from barhinge.linalg.linear import linear_response

    preset = bh.PhysicalStiffness(E=material["E"], nu=material["nu"], t=material["t"],
                                  crease_length_scale=crease_scale)
    scene = bh.Scene(mesh.copy(vertices=X), stiffness=preset, terms=("bars", "fold_hinges", "facet_hinges"),
                     supports=supports, percent=1.0)
    model = bh.Model(scene)
    return linear_response(model, model.x0, loads, supports="auto" if supports is None else "user")


def v_strip_point(point: dict) -> dict:
    """Tip deflection of the V cantilever: bar-and-hinge, hinged shell, and (welded) shell/solid/beam."""
    from fem_reference.shell import FacetShell, ShellMaterial
    from fem_reference.solid import ThinSolid

    m, g = point["material"], point["geometry"]
    mesh, X = _v_strip_mesh(g["length"], g["flange"], g["half_angle"], *point["level"])
    q = mesh.vertices[:, :2]
    n = len(q)
    clamp = np.flatnonzero(np.isclose(q[:, 0], 0.0))
    tip = np.flatnonzero(np.isclose(q[:, 0], g["length"]))
    loads = np.zeros((n, 3))
    loads[tip, 2] = -1.0 / tip.size
    crease_scale = g["crease_scale"] * g["flange"]
    out = {"level": point["level"], "nodes": n, "h": g["length"] / point["level"][0]}
    welded_scale = 1e-4 * g["flange"]  # creases 1e4 x stiffer than a flange's D / b: welded
    for key, scale in (("hinged", crease_scale), ("welded", welded_scale)):
        u = _bar_and_hinge_response(mesh, X, m, scale, loads, supports=[int(i) for i in clamp])
        out[f"bh_{key}"] = float(-u[tip, 2].mean())
    shell_kw = {"flat": q, "crease_edges": mesh.edges[mesh.assignments == "V"]}
    material = ShellMaterial(E=m["E"], nu=m["nu"], t=m["t"])
    fixed = np.zeros((n, 3), dtype=bool)
    fixed[clamp] = True
    for key, kw in (("hinged", {"crease_mode": "hinged", "crease_stiffness": material.D / crease_scale}),
                    ("welded", {})):
        shell = FacetShell(X, np.asarray(mesh.faces), material, **shell_kw, **kw)
        clamp_edges = shell.edges[np.all(np.isin(shell.edges, clamp), axis=1)]
        res = shell.solve(loads, fixed, fixed_rotations=clamp_edges)
        out[f"shell_{key}"] = float(-res.displacements[tip, 2].mean())
    if point["with_solid"]:
        solid = ThinSolid(X, np.asarray(mesh.faces), m["E"], m["nu"], m["t"])
        res = solid.solve(loads, fixed)
        # work-conjugate tip deflection (f . u) / |P| with |P| = 1
        out["solid_welded"] = float(solid.load_vector(loads) @ res.u)
    out["beam"] = _v_beam_deflection(g["length"], g["flange"], g["half_angle"], m["E"], m["t"])
    return out


# --------------------------------------------------------------- Miura sheets
def _miura_setup(cells, a, b, alpha, theta, panels):
    import barhinge as bh
    from barhinge.pattern import generators as patterns

    pattern = patterns.miura(cells, cells, a, b, alpha, theta=theta)
    corners = patterns.miura_folded(cells, cells, a, b, alpha, theta)
    mesh = bh.triangulate(pattern, panels=panels)
    flat = mesh.vertices[:, :2].copy()
    X = np.zeros((mesh.n_vertices, 3))
    X[: len(corners)] = corners
    if mesh.n_vertices > len(corners):  # N5B8 centres: the mean of their panel's corners
        centres = mesh.metadata["barhinge:panel_centre"]
        for face, c in zip(pattern.faces, centres):
            if c >= 0:
                X[c] = corners[list(face)].mean(axis=0)
    column = np.full(mesh.n_vertices, -1)
    row = np.full(mesh.n_vertices, -1)
    column[: len(corners)] = np.arange(len(corners)) // (2 * cells + 1)
    row[: len(corners)] = np.arange(len(corners)) % (2 * cells + 1)
    return mesh, flat, X, column, row


def _shell(mesh, flat, X, material, crease_scale):
    from fem_reference.shell import FacetShell

    creases = mesh.edges[np.isin(mesh.assignments, ["M", "V"])]
    return FacetShell(X, np.asarray(mesh.faces), material, flat=flat, crease_edges=creases,
                      crease_mode="hinged", crease_stiffness=material.D / crease_scale)


def miura_inplane_point(point: dict) -> dict:
    """Stretch a Miura sheet along S: nu_SL and the stiffness, bar-and-hinge and shell."""
    from fem_reference.shell import ShellMaterial

    m, g = point["material"], point["geometry"]
    alpha, theta = math.radians(g["alpha_deg"]), math.radians(g["theta_deg"])
    mesh, flat, X, col, row = _miura_setup(g["cells"], g["a"], g["b"], alpha, theta, point["panels"])
    n, c = mesh.n_vertices, g["cells"]
    left, right = np.flatnonzero(col == 0), np.flatnonzero(col == 2 * c)
    bottom, top = np.flatnonzero(row == 0), np.flatnonzero(row == 2 * c)
    force = 1e-3
    loads = np.zeros((n, 3))
    loads[right, 0] = force / right.size
    supports = [(int(i), "x") for i in left]
    supports += [(int(left[0]), "y"), (int(left[0]), "z"), (int(left[-1]), "z"), (int(right[0]), "z")]
    span_s = X[right, 0].mean() - X[left, 0].mean()
    span_l = X[top, 1].mean() - X[bottom, 1].mean()

    def strains(u):
        eps_s = (u[right, 0].mean() - u[left, 0].mean()) / span_s
        eps_l = (u[top, 1].mean() - u[bottom, 1].mean()) / span_l
        return -eps_l / eps_s, force / (span_l * eps_s)  # nu_SL, force per width per strain

    scale = point["crease_scale"] * g["a"]
    nu_bh, k_bh = strains(_bar_and_hinge_response(mesh, X, m, scale, loads, supports=supports))
    material = ShellMaterial(E=m["E"], nu=m["nu"], t=m["t"])
    fixed = np.zeros((n, 3), dtype=bool)
    for node, comp in supports:
        fixed[node, "xyz".index(comp)] = True
    res = _shell(mesh, flat, X, material, scale).solve(loads, fixed)
    nu_sh, k_sh = strains(res.displacements)
    return {"panels": point["panels"], "crease_scale": point["crease_scale"], "nodes": n,
            "nu_bh": nu_bh, "nu_shell": nu_sh, "stiffness_bh": k_bh, "stiffness_shell": k_sh,
            "nu_kinematic": -math.tan(alpha) ** 2 * math.cos(theta) ** 2}


def _curvatures(X, u):
    """Least-squares w = c + p.x + k_S x^2 / 2 + k_L y^2 / 2 + k_SL x y over all nodes."""
    x, y = X[:, 0] - X[:, 0].mean(), X[:, 1] - X[:, 1].mean()
    A = np.column_stack([np.ones_like(x), x, y, x * x / 2, y * y / 2, x * y])
    coef = np.linalg.lstsq(A, u[:, 2], rcond=None)[0]
    return float(coef[3]), float(coef[4])


def miura_saddle_point(point: dict) -> dict:
    """Opposite couples about the L axis at the two S ends: curvatures k_S, k_L of both models."""
    from fem_reference.shell import ShellMaterial

    m, g = point["material"], point["geometry"]
    alpha, theta = math.radians(g["alpha_deg"]), math.radians(g["theta_deg"])
    mesh, flat, X, col, _ = _miura_setup(point["cells"], g["a"], g["b"], alpha, theta, "n4b5")
    n, c = mesh.n_vertices, point["cells"]
    left, right = np.flatnonzero(col == 0), np.flatnonzero(col == 2 * c)
    loads = np.zeros((n, 3))
    for side, sign in ((left, -1.0), (right, 1.0)):  # x-forces proportional to height: a couple
        loads[side, 0] = sign * 1e-4 * (X[side, 2] - X[side, 2].mean())
    scale = point["crease_scale"] * g["a"]
    ks_bh, kl_bh = _curvatures(X, _bar_and_hinge_response(mesh, X, m, scale, loads))
    fixed = np.zeros((n, 3), dtype=bool)  # 3-2-1 supports: no reaction under balanced loads
    fixed[left[0]] = True
    fixed[left[-1], [0, 2]] = True
    fixed[right[0], 2] = True
    material = ShellMaterial(E=m["E"], nu=m["nu"], t=m["t"])
    ks_sh, kl_sh = _curvatures(X, _shell(mesh, flat, X, material, scale).solve(loads, fixed).displacements)
    return {"cells": c, "crease_scale": point["crease_scale"], "k_S_bh": ks_bh, "k_L_bh": kl_bh,
            "k_S_shell": ks_sh, "k_L_shell": kl_sh, "nu_b_bh": -kl_bh / ks_bh, "nu_b_shell": -kl_sh / ks_sh}


# ---------------------------------------------------------------------- run
def points(config: dict) -> list[dict]:
    """The V-strip refinement sweep (the main sweep)."""
    v = config["v_strip"]
    geometry = {k: v[k] for k in ("length", "flange", "half_angle", "crease_scale")}
    return [{"material": config["material"], "geometry": geometry, "level": list(level),
             "with_solid": list(level) == list(v["solid_level"])} for level in v["levels"]]


def _miura_geometry(config):
    g = config["miura"]
    return {k: g[k] for k in ("cells", "a", "b", "alpha_deg", "theta_deg")}


def _richardson(rows: list[dict], key: str) -> dict:
    """Richardson extrapolation of ``rows[i][key]`` from the three finest V-strip meshes.

    The meshes halve h (``h`` of each row); :func:`studies.crosscheck.richardson`
    gives the observed order, the extrapolated value and the finest mesh's
    relative error estimate (``{"order", "extrapolated", "error"}``).
    """
    from studies.crosscheck import richardson

    order, extrapolated, error = richardson([r["h"] for r in rows[-3:]], [r[key] for r in rows[-3:]])
    return {"order": float(order), "extrapolated": float(extrapolated), "error": float(error)}


def _stiff_crease_gaps(inplane: list[dict], soft_scale: float) -> list[Claim]:
    """Limitations of the Miura in-plane response at every crease scale but the softest."""
    claims = []
    for r in inplane:
        if r["crease_scale"] == soft_scale:
            continue
        key = f"{r['panels']}_Lstar_{fmt(r['crease_scale'])}"
        ratio = r["stiffness_bh"] / r["stiffness_shell"]
        claims += [
            Claim.limitation(
                f"miura_nu_gap_{key}", r["nu_bh"] - r["nu_shell"], reference=r["nu_shell"], relative=False,
                text=f"Miura in-plane, {r['panels']} panels, L*/a = {fmt(r['crease_scale'])}: the bar-and-hinge "
                     f"Poisson ratio nu_SL = {fmt(r['nu_bh'])} against the shell's {fmt(r['nu_shell'])} "
                     "(reference): nu_bh - nu_shell (value); with stiffer creases panel bending takes part, "
                     "which the panels' bending hinges represent differently from the shell's facets"),
            Claim.limitation(
                f"miura_stiffness_gap_{key}", ratio - 1.0, reference=r["stiffness_shell"],
                text=f"Miura in-plane, {r['panels']} panels, L*/a = {fmt(r['crease_scale'])}: the bar-and-hinge "
                     f"sheet is {fmt(ratio, 3)}x as stiff as the shell along S: k_bh / k_shell - 1 (value)"),
        ]
    return claims


def _saddle_claims(saddle: list) -> list:
    """Per crease scale of the Miura bending case: both models saddle, and the curvature gaps."""
    claims = []
    for r in saddle:
        both = r["nu_b_bh"] > 0 and r["nu_b_shell"] > 0
        ls = fmt(r["crease_scale"])
        claims.append(Claim.holds(f"saddle_Lstar_{ls}", r["nu_b_bh"], both, kind="validation",
                                  text=f"Miura bending (L*/a = {ls}): both models bend into a saddle (positive "
                                       f"bending Poisson ratio, opposite to the in-plane one; value nu_b of the "
                                       f"bar-and-hinge sheet, shell {fmt(r['nu_b_shell'])}, Schenk & Guest 2013)"))
        for axis in ("S", "L"):
            bh_k, sh_k = r[f"k_{axis}_bh"], r[f"k_{axis}_shell"]
            claims.append(Claim.limitation(
                f"saddle_k{axis}_gap_Lstar_{ls}", bh_k / sh_k - 1.0, reference=sh_k,
                text=f"Miura bending (L*/a = {ls}): the bar-and-hinge curvature k_{axis} = {fmt(bh_k)} under the "
                     f"same couples as the shell's {fmt(sh_k)} (reference): k_bh / k_shell - 1 (value); the "
                     "N4B5 panels' single bending hinge against the shell's facets"))
    return claims


def run(config: dict, map_points) -> dict:
    """All three cases and their claims."""
    tol = config["tolerances"]
    v_rows = map_points(v_strip_point, points(config))
    geometry = _miura_geometry(config)
    inplane = map_points(miura_inplane_point, [
        {"material": config["material"], "geometry": geometry, "panels": p, "crease_scale": s}
        for p in config["miura"]["panels"] for s in config["miura"]["crease_scales"]])
    saddle = map_points(miura_saddle_point, [
        {"material": config["material"], "geometry": geometry, "cells": config["saddle"]["cells"],
         "crease_scale": s} for s in config["saddle"]["crease_scales"]])

    finest = v_rows[-1]
    shell = {w: _richardson(v_rows, f"shell_{w}") for w in ("hinged", "welded")}
    bh_extrapolated = {w: _richardson(v_rows, f"bh_{w}") for w in ("hinged", "welded")}
    gaps = [abs(r["bh_hinged"] / r["shell_hinged"] - 1) for r in v_rows]
    order = loglog_slope([r["h"] for r in v_rows], gaps)
    solid_row = next(r for r in v_rows if "solid_welded" in r)
    soft = [r for r in inplane if r["crease_scale"] == max(config["miura"]["crease_scales"])]
    soft_n4b5 = next(r for r in soft if r["panels"] == soft[0]["panels"])
    levels = f"{v_rows[-3]['level'][0]}, {v_rows[-2]['level'][0]}, {v_rows[-1]['level'][0]} cells along"
    finest_claims = [
        Claim.at_most(
            f"v_shell_{w}_converged", shell[w]["error"], tol["v_shell_converged"], kind="verification",
            text=f"V strip, {w} crease: the shell's tip deflection is converged: Richardson error estimate of its "
                 f"finest mesh (meshes of {levels}; observed order {fmt(shell[w]['order'], 3)}), so the gap below "
                 "is the bar-and-hinge model's")
        for w in ("hinged", "welded")]
    finest_claims += [
        Claim.at_most("v_gap_finest", abs(finest["bh_hinged"] / shell["hinged"]["extrapolated"] - 1),
                      tol["v_gap_finest"], kind="validation",
                      text="V strip, hinged crease: bar-and-hinge tip deflection at the finest mesh within tolerance "
                           f"of the shell's Richardson extrapolation ({fmt(shell['hinged']['extrapolated'])}; "
                           f"bar-and-hinge extrapolated {fmt(bh_extrapolated['hinged']['extrapolated'])})"),
        Claim.at_most("v_welded_gap_finest", abs(finest["bh_welded"] / shell["welded"]["extrapolated"] - 1),
                      tol["v_gap_finest"], kind="validation",
                      text="welded V strip: bar-and-hinge at the finest mesh within tolerance of the shell's "
                           f"Richardson extrapolation ({fmt(shell['welded']['extrapolated'])})"),
    ]
    if not config["finest_decided"]:
        finest_claims = [c.not_checked() for c in finest_claims]
    claims = finest_claims + [
        Claim.holds("v_gap_shrinks", order, bool(np.all(np.diff(gaps) < 0)), kind="validation",
                    text="V strip: the bar-and-hinge/shell gap on the same mesh shrinks at every refinement "
                         "(value: fitted order)"),
        Claim.within("v_welded_shell_vs_solid", finest["shell_welded"] / solid_row["solid_welded"], 1.0,
                     rtol=tol["v_welded_solid"], kind="verification",
                     text=f"welded V strip: the finest shell agrees with the thin P2 solid on the "
                          f"{solid_row['level'][0]}-cell mesh (the FE reference checks itself)"),
        Claim.within("miura_nu_soft_vs_shell", soft_n4b5["nu_bh"], soft_n4b5["nu_shell"],
                     rtol=tol["miura_nu_soft"], kind="validation",
                     text="Miura in-plane, soft creases: bar-and-hinge nu_SL agrees with the shell"),
        Claim.within("miura_stiffness_soft_vs_shell", soft_n4b5["stiffness_bh"] / soft_n4b5["stiffness_shell"],
                     1.0, rtol=tol["miura_stiffness_soft"], kind="validation",
                     text="Miura in-plane, soft creases: bar-and-hinge stiffness agrees with the shell"),
        Claim.within("miura_nu_soft_vs_kinematic", soft_n4b5["nu_bh"], soft_n4b5["nu_kinematic"],
                     rtol=tol["miura_nu_kinematic"], kind="validation",
                     text="Miura in-plane, soft creases: nu_SL near the rigid-folding value -tan^2(a) cos^2(t) "
                          "(Schenk & Guest 2013; finite sheet)"),
    ]
    claims += _stiff_crease_gaps(inplane, max(config["miura"]["crease_scales"]))
    claims += _saddle_claims(saddle)
    return {"v_strip": v_rows, "v_gap_order": order, "v_shell_richardson": shell,
            "v_bh_richardson": bh_extrapolated, "miura_inplane": inplane, "miura_saddle": saddle,
            "disclosures": [disclosure(
                "V-strip reference", "the shell's Richardson extrapolation from its three finest meshes",
                "the claims compared the bar-and-hinge strip with the shell on the finest mesh (shell 117.9, "
                "146.9, 159.0, 162.0 over the four meshes: not converged); the extrapolation and its error claim "
                "replaced that (c87e1d7, 2026-12-25) after the comparison had passed, with the 3 % tolerance "
                "unchanged",
                "v_gap_finest, v_welded_gap_finest")],
            "claims": claims}


# ------------------------------------------------------------------- report
def report(doc: dict, out_dir: Path) -> None:
    """Figures: V-strip convergence, Miura nu_SL against L*; tables of every case."""
    r = doc["result"]
    v = r["v_strip"]
    fig, ax = new_figure()
    h = [row["h"] for row in v]
    ax.semilogx(h, [row["bh_hinged"] for row in v], "o-", label="bar-and-hinge (hinged)")
    ax.semilogx(h, [row["shell_hinged"] for row in v], "s-", label="facet shell (hinged)")
    ax.semilogx(h, [row["bh_welded"] for row in v], "o--", label="bar-and-hinge (welded)")
    ax.semilogx(h, [row["shell_welded"] for row in v], "s--", label="facet shell (welded)")
    ax.axhline(v[-1]["beam"], color="k", lw=0.8, label="beam theory (welded)")
    ax.set_xlabel("cell size h along the strip")
    ax.set_ylabel("tip deflection per unit force")
    ax.invert_xaxis()
    ax.legend(fontsize=7)
    v_png = save_figure(fig, out_dir, "v_strip.png")

    fig, ax = new_figure()
    for panels in sorted({row["panels"] for row in r["miura_inplane"]}):
        rows = [row for row in r["miura_inplane"] if row["panels"] == panels]
        s = [row["crease_scale"] for row in rows]
        ax.semilogx(s, [row["nu_bh"] for row in rows], "o-", label=f"bar-and-hinge {panels}")
        ax.semilogx(s, [row["nu_shell"] for row in rows], "s--", label=f"facet shell ({panels} triangles)")
    ax.axhline(r["miura_inplane"][0]["nu_kinematic"], color="k", lw=0.8, label="rigid folding")
    ax.set_xlabel("L* / a (larger: softer creases)")
    ax.set_ylabel("nu_SL")
    ax.legend(fontsize=7)
    m_png = save_figure(fig, out_dir, "miura_poisson.png")

    lines = ["## V-folded strip (cantilever, unit tip force)", "",
             "| cells | nodes | b&h hinged | shell hinged | gap | b&h welded | shell welded | solid | beam |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in v:
        gap = row["bh_hinged"] / row["shell_hinged"] - 1
        lines.append(f"| {row['level'][0]}x{2 * row['level'][1]} | {row['nodes']} | {fmt(row['bh_hinged'])} | "
                     f"{fmt(row['shell_hinged'])} | {gap:+.2%} | {fmt(row['bh_welded'])} | "
                     f"{fmt(row['shell_welded'])} | {fmt(row.get('solid_welded', float('nan')))} | "
                     f"{fmt(row['beam'])} |")
    rich = r.get("v_shell_richardson", {})
    lines += ["", "Richardson extrapolation of the three finest meshes (ratio 2): " + "; ".join(
        f"shell {w} {fmt(x['extrapolated'])} (order {fmt(x['order'], 3)}, finest-mesh error {fmt(x['error'], 3)}), "
        f"bar-and-hinge {w} {fmt(r['v_bh_richardson'][w]['extrapolated'])}" for w, x in rich.items()) + "."]
    lines += ["", f"Fitted order of the hinged gap against h: {fmt(r['v_gap_order'])}.  The hinged V is softer "
              "than beam theory because the section opens at the crease (distortion), which both models share.",
              "", "## Miura sheet stretched along S", "",
              "| panels | L*/a | nu_SL b&h | nu_SL shell | rigid folding | stiffness b&h | stiffness shell |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for row in r["miura_inplane"]:
        lines.append(f"| {row['panels']} | {fmt(row['crease_scale'])} | {fmt(row['nu_bh'])} | "
                     f"{fmt(row['nu_shell'])} | {fmt(row['nu_kinematic'])} | {fmt(row['stiffness_bh'])} | "
                     f"{fmt(row['stiffness_shell'])} |")
    lines += ["", "With soft creases the sheet deforms by its folding mechanism and both models find the "
              "rigid-folding Poisson ratio; as creases stiffen, panel bending takes part, and one bending hinge "
              "per panel (N4B5) or four spokes (N5B8) represent it differently from the shell's Morley "
              "facets: the gap at small L* is the panel-bending discretisation, not noise.",
              "", "## Miura sheet in bending (opposite couples at the S ends)", "",
              "| L*/a | k_S b&h | k_L b&h | nu_b b&h | k_S shell | k_L shell | nu_b shell | k_S gap | k_L gap |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in r["miura_saddle"]:
        lines.append(f"| {fmt(row['crease_scale'])} | {fmt(row['k_S_bh'])} | {fmt(row['k_L_bh'])} | "
                     f"{fmt(row['nu_b_bh'])} | {fmt(row['k_S_shell'])} | {fmt(row['k_L_shell'])} | "
                     f"{fmt(row['nu_b_shell'])} | {row['k_S_bh'] / row['k_S_shell'] - 1:+.1%} | "
                     f"{row['k_L_bh'] / row['k_L_shell'] - 1:+.1%} |")
    lines += ["", "Both models bend into the saddle with nearly the same nu_b, but the bar-and-hinge sheet bends "
              "less under the same couples (the gaps, reported as limitations): its N4B5 panels carry one "
              "bending hinge each, stiffer than the shell's facets, and more so as the creases stiffen."]
    write_report_md(out_dir, doc, "\n".join(lines),
                    [(v_png, "V strip: tip deflection against refinement"),
                     (m_png, "Miura nu_SL against the crease length scale")])
