"""Cross-check on real patterns: where the linear bar-and-hinge stiffness is close to the facet shell and where not.

`studies.cross_check` (module `studies.crosscheck`) on folded states of a
Miura sheet, a waterbomb tessellation (Origami Simulator's
``waterbomb.svg``) and a deployed Kresling cell, each under its natural load
cases, with `barhinge.PhysicalStiffness` (E, nu, t, L*) and the facet shell
of `fem_reference.shell` on the same folded triangles refined 2, 4, 8 times
per edge (the waterbomb 4, 8, 16; 1, 2, 4 in the quick run), creases hinged with the bar-and-hinge
fold-hinge stiffness per length ``D / L*``:

* **Miura sheet** (``barhinge.pattern.generators.miura``, folded to 50 %): in-plane
  stretch along each pattern axis, three-point bending along each.
* **Waterbomb tessellation** (``waterbomb.svg``, folded to 20 %): in-plane
  compression along x (the sheet's natural mode: the waterbombs close) and
  three-point bending.  20 %, not more: the equilibrium of the contact-free
  model both models share crosses itself from about 25 % (153 pairs of
  disjoint triangles at 25 %, 369 at 30 %), a shape no sheet takes.  Every
  edge of its triangles is a crease, and its
  triangles are small against the sheet's thickness (median edge 6.4 t,
  t = 1 % of the sheet): the shell's compliance is pre-asymptotic up to 8
  subdivisions, so the waterbomb runs on levels 4, 8, 16.  Measured
  (observed order of the shell's compliance and Richardson error of the
  finest level, per consecutive triple of levels) at 20 %: stretch-x 0.85
  and 7.6 % on (2, 4, 8), 1.53 and 1.2 % on (4, 8, 16); bend-x 0.12 and
  3.5 %, 1.29 and 1.0 %.  At 30 % (the fold used before): stretch-x 0.52 and
  17 % on (2, 4, 8), 1.41 and 2.0 % on (4, 8, 16); bend-x 0.41 and 8.4 %,
  1.43 and 1.7 %; on the equilibrium reached before cd26b44: stretch-x 0.05,
  1.41, 1.74 on (2, 4, 8), (4, 8, 16), (8, 16, 32); bend-x 0.37, 1.42, 1.74.
  Not the hinges where creases meet: with the creases welded
  (hinge stiffness x 1e4) the sequence is the same (orders 1.65 and 1.69
  on 4, 8, 16); not a vertex singularity: the strain energy of the facets
  touching a pattern vertex falls about 3-fold per level; a thinner shell
  (t / 4) stays pre-asymptotic longer, a thicker one (4 t) the same.
* **Kresling cell** (``barhinge.pattern.generators.kresling``, the deployed tube as a
  stress-free rest state; the seam of the flat pattern stays a cut in both
  models): axial compression and twist about the axis.

Anchor: the hinged plate strip in cylindrical bending (nu = 0), whose
compliance ``P L^3 / (48 D W) + P L^2 / (16 k W)`` and crease rotation
``P L / (4 k W)`` are known in closed form: the shell must reproduce both
(verification: the reference checks itself), the bar-and-hinge crease
rotation too (statically determinate: an identity), and its plate-bending
gap is a limitation.

Each gap comes with the shell's own Richardson error and its load
sensitivity (the change of the shell's compliance over three ways of
spreading each bar-and-hinge nodal force near its node).  Where the latter
is of the gap's size, as for the Miura sheet pulled at the tips of its
zig-zag edges (quick run: k_bh / k_shell about 19, load sensitivity 1.2),
the gap measures the load model as much as the sheet.

Claim kinds: every bar-and-hinge/shell gap is a limitation (reported with
its figure, never a pass) and, beside it, a validation claim in the sense of
ASME V&V 20-2009 (Standard for Verification and Validation in Computational
Fluid Dynamics and Heat Transfer, section 1-5): the model agrees with the
continuum where its comparison error |k_bh / k_shell - 1| is within the
reference's own uncertainty, the shell's Richardson error plus its load
sensitivity; the shell's own convergence and the closed-form anchor of the
shell are verification; the bar-and-hinge crease rotation of the strip holds
by statics (identity); the time of one check on a sheet of a few thousand
facets is a performance claim, judged on repeated checks.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from studies.crosscheck.refinement import MIN_ORDER
from studies.report import Claim, disclosure, fmt, new_figure, save_figure, write_report_md

NAME = "cross_check"
#: the point cache follows the cross-check itself as well as the two models
CACHE_DEPENDS = ("barhinge", "fem_reference", "studies.crosscheck")
TITLE = "Cross-check on real patterns: bar-and-hinge against the facet shell, Miura, waterbomb, Kresling"

MATERIAL = {"E": 1.0e3, "nu": 0.3, "t": 0.01}

#: Why its points run one at a time whatever --jobs asks (studies package doc).
TIMED = "its time claim is the wall time of one cross-check of a few thousand facets"

CONFIG = {
    "material": MATERIAL,
    "levels": [2, 4, 8],
    # crease length scale L* in units of the pattern's panel size (a = 1 for the generators)
    "patterns": [
        {"name": "miura", "kind": "miura", "cells": 4, "alpha_deg": 60.0, "percent": 0.5, "crease_scale": 1.0,
         "cases": [["stretch-x", 1e-3], ["stretch-y", 1e-3], ["bend-x", 1e-4], ["bend-y", 1e-4]]},
        {"name": "waterbomb", "kind": "svg", "file": "Tessellations/waterbomb.svg", "percent": 0.2,
         "crease_scale": 0.1, "thickness": 0.01, "levels": [4, 8, 16],
         "cases": [["stretch-x", -1e-3], ["bend-x", 1e-4]]},
        {"name": "kresling", "kind": "kresling", "n": 6, "layers": 2, "crease_scale": 1.0,
         "cases": [["compress-z", 1e-3], ["twist-z", 1e-3]]},
    ],
    "strip": {"length": 1.0, "width": 0.25, "cells": [16, 4], "crease_scale": 1.0},
    # a sheet of a few thousand facets for the time claim (Miura cells per side)
    "timing_cells": 20,
    "tolerances": {"shell_converged": 0.05, "strip_shell": 1e-6, "strip_rotation": 1e-6, "time_s": 60.0},
    # repeated checks of the timing sheet (studies.report.Claim.timing judges their spread)
    "timing_repeats": 3,
}
QUICK_CONFIG = {
    **CONFIG,
    "levels": [1, 2, 4],
    "patterns": [
        {**CONFIG["patterns"][0], "cells": 3},
        {**CONFIG["patterns"][1], "levels": [1, 2, 4]},
        {**CONFIG["patterns"][2], "layers": 1},
    ],
    "strip": {**CONFIG["strip"], "cells": [8, 2]},
    "timing_cells": 8,
}


#: Settings of this study chosen after a run had shown their outcome (rendered in the report).
DISCLOSURES = (
    disclosure(
        "waterbomb fold percent", "20 %",
        "30 % from the study's first version; the reports of 9767212 and 04d873a (2026-12-25, after the "
        "fold status learnt to say so) showed the 30 % equilibrium of the contact-free model crossing "
        "itself (369 pairs of disjoint triangles; waterbomb_folds FAILED) and the gaps k_bh / k_shell - 1 "
        "measured about that shape (stretch-x +1.01, bend-x +0.81); at 25 % it still crosses (153 pairs), at "
        "20 % it is a valid fold (0 pairs), so the comparison moved there (2026-12-25; measured before the "
        "move: stretch-x +0.68, bend-x +0.78 on levels 4, 8, 16, shell errors 1.2 % and 1.0 %)",
        "waterbomb_folds and every waterbomb claim (the gaps, the agreement bands, the shell's convergence)"),
    disclosure(
        "waterbomb shell levels", "4, 8, 16 subdivisions (the other patterns 2, 4, 8)",
        "on 2, 4, 8 the waterbomb's shell was pre-asymptotic (observed orders 0.52 and 0.41, Richardson "
        "errors 17 % and 8.4 %: waterbomb_*_shell_converged failed); the levels were raised to 4, 8, 16 "
        "(orders 1.41 and 1.43, errors 2.0 % and 1.7 %), the 5 % tolerance unchanged.  The raise is 8f88243 "
        "(2026-12-20), after the reports 76f853c and 9681100 had FAILED both claims on 2, 4, 8; 9a057c5 "
        "(2026-12-20) restated the 2, 4, 8 figures for the equilibrium the default path now reaches",
        "waterbomb_stretch_x_shell_converged, waterbomb_bend_x_shell_converged and the waterbomb gaps"),
    disclosure(
        "the *_agrees claims and their band", "|k_bh / k_shell - 1| at most the shell's Richardson error plus "
        "its load sensitivity (the sum, ASME V&V 20-2009)",
        "added in c87e1d7 (2026-12-25) after every committed report since 76f853c (2026-12-19) had shown the "
        "gaps, then limitations only, with the load sensitivities beside them; the band is the case's own "
        "uncertainty, no tolerance was tuned, and the first report with the claims (9767212) passed 4 of the 8 "
        "and failed 4 (04d873a the same).  Where the load sensitivity is large the claim can hardly fail: both "
        "Kresling cases (sensitivity 25 %, band 29 % and 28 %) pass, the twist with a 24.6 % gap; the Miura "
        "stretch-y case (sensitivity 105 %) fails by 3 % of its band",
        "a pass of *_agrees where the band is wide says the check cannot resolve the gap, not that the model "
        "agrees: read it with the load sensitivity in the report's table"),
    disclosure(
        "Richardson order floor (studies.crosscheck.refinement.MIN_ORDER)", f"{MIN_ORDER:g}",
        "added in 92ec1bb (2026-12-19) after the all-hinged waterbomb's shell had extrapolated to a negative "
        "compliance; below it the study's error estimate is the last difference |c3 - c2| / |c3|, which "
        "understates a slowly converging sequence's error, so a shell_converged claim could pass on it.  Since "
        "this disclosure the shell_converged claims fail where the observed order is below the floor (or not "
        "defined); no committed report had a case there (every order of 04d873a is 1.41 or more)",
        "*_shell_converged, and through them every gap's and *_agrees' reference"),
)



def _shell_converged(key: str, pattern: str, c: dict, tolerance: float) -> Claim:
    """The verification claim that a case's shell compliance is converged (``c``: the case's result).

    Without a reliable observed order (below `MIN_ORDER` or not defined) the error
    estimate is the last difference, which understates a slowly converging
    sequence's error: the claim then fails instead of passing on that estimate.
    """
    text = (f"{pattern}, {c['name']}: the shell's compliance is converged (Richardson estimate of the finest "
            f"level's error, observed order {fmt(c['observed_order'])}) within tolerance, so the gap above is "
            "the bar-and-hinge model's and not the reference's")
    order = c["observed_order"]
    if order is not None and order >= MIN_ORDER:
        return Claim.at_most(f"{key}_shell_converged", c["shell_error"], tolerance, kind="verification", text=text)
    return Claim.holds(f"{key}_shell_converged", c["shell_error"], False, kind="verification",
                       text=text + f"; fails: the observed order is below {fmt(MIN_ORDER)} or not defined, where "
                                   "the error estimate (the last difference) understates the error")

# ------------------------------------------------------------------ scenes
def pattern_scene(spec, material, panels="filipov", h=None):
    """The scene of a pattern spec, folded to its percent with contact off.

    Parameters
    ----------
    spec : dict
        One entry of ``CONFIG["patterns"]`` (``kind`` "miura", "svg" or "kresling" and its
        geometry, ``percent``, ``crease_scale``, optionally ``thickness``).
    material : dict
        ``E``, ``nu`` and ``t`` (``t`` relative to the pattern's size), as `MATERIAL`.
    panels : {"filipov", "continuum"}
        The panel model of `barhinge.PhysicalStiffness`: the study's "filipov" runs its
        terms (bars, fold and facet hinges), "continuum" the preset's own.
    h : float, optional
        A gmsh element size as a fraction of the pattern's size: the flat patterns are meshed
        by `barhinge.meshing.gmsh_mesh.mesh`, conforming to the creases, instead of one
        triangulated panel per face (the study's).  The Kresling ignores it: it is built
        folded, with no flat pattern to mesh.

    Returns
    -------
    scene : barhinge.Scene
    result : barhinge.Result or None
        The fold; None for the Kresling, whose rest state is the folded tube.
    positions : ndarray, shape (n, 3)
        The state to check about, pattern units.
    size : float
        The pattern's size (its largest extent; 1 for the generators), which scales the
        thickness, the crease length scale and the study's forces.
    """
    import warnings

    import barhinge as bh
    from barhinge.examples import PATTERNS

    if spec["kind"] == "miura":
        c = spec["cells"]
        pattern = bh.patterns.miura(c, c, 1.0, 1.0, math.radians(spec["alpha_deg"]))
        mesh = bh.triangulate(pattern)
        size = 1.0
    elif spec["kind"] == "svg":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", bh.PatternWarning)
            pattern = bh.load(PATTERNS / "origami-simulator" / "assets" / spec["file"])
        mesh = bh.triangulate(pattern)
        size = float(np.ptp(mesh.vertices, axis=0).max())
    else:
        flat = bh.triangulate(bh.patterns.kresling(spec["n"], spec["layers"]))
        X = bh.patterns.kresling_folded(spec["n"], spec["layers"])
        mesh = flat.copy(vertices=X, fold_angles=flat.measured_fold_angles(X))
        size = 1.0
    if h is not None and spec["kind"] != "kresling":
        from barhinge.meshing.gmsh_mesh import mesh as gmsh_mesh

        mesh = gmsh_mesh(pattern, h * float(np.ptp(pattern.vertices, axis=0).max()))
    t = spec.get("thickness", material["t"] / size) * size
    paper = bh.PhysicalStiffness(E=material["E"], nu=material["nu"], t=t,
                                 crease_length_scale=spec["crease_scale"] * size, panels=panels)
    terms = ("bars", "fold_hinges", "facet_hinges") if panels == "filipov" else None
    if spec["kind"] == "kresling":
        scene = bh.Scene(mesh, stiffness=paper, terms=terms, percent=1.0)
        return scene, None, mesh.vertices_3d, size
    scene = bh.Scene(mesh, stiffness=paper, terms=terms, percent=spec["percent"])
    # the contact-free model's equilibrium, as the shell's (studies.crosscheck.check._state); its
    # status (fold_status) says when the layers cross
    result = bh.fold(scene, contact="off")
    return scene, result, result.positions, size


def pattern_point(point: dict) -> dict:
    """Fold one pattern and cross-check every load case of it."""
    from studies.crosscheck import cross_check, natural_load_case

    spec = point["pattern"]
    t0 = time.perf_counter()
    scene, result, X, size = pattern_scene(spec, point["material"])
    fold_s = time.perf_counter() - t0
    out = {"name": spec["name"], "nodes": scene.mesh.n_vertices, "facets": len(scene.mesh.faces),
           "fold_s": fold_s, "fold_status": "at rest" if result is None else result.status, "cases": []}
    if result is not None and not result.equilibrium:
        return out
    for case, force in spec["cases"]:
        f, supports = natural_load_case(scene.mesh, X, case, force * size)
        state = scene if result is None else result
        check = cross_check(state, {case: f}, scene=None if result is None else scene, supports=supports,
                            levels=point["levels"])
        row = check.cases[case].numbers()
        row.update({"check_s": check.wall_time, "shell_facets": check.shell_facets, "verdict": check.verdict})
        out["cases"].append(row)
    return out


def strip_point(point: dict) -> dict:
    """The hinged plate strip of the closed-form anchor (nu = 0, line load across the crease)."""
    from studies.crosscheck import cross_check, hinged_strip

    g = point["strip"]
    L, W = g["length"], g["width"]
    nx, ny = g["cells"]
    m = point["material"]
    lstar = g["crease_scale"] * W
    P = 1e-6
    scene, f, paper = hinged_strip(L, W, (nx, ny), E=m["E"], t=m["t"], crease_length_scale=lstar, force=P)
    check = cross_check(scene, {"mid": f}, levels=point["levels"])
    case = check.cases["mid"]
    k = paper.D / lstar
    return {"cells": [nx, ny], "exact": P * L**3 / (48 * paper.D * W) + P * L**2 / (16 * k * W),
            "theta_exact": P * L / (4 * k * W), "shell": case.compliance_shell_extrapolated / P,
            "bh": case.compliance_bh / P, "order": case.observed_order, "shell_error": case.shell_error,
            "theta_shell": float(np.mean(case.crease_rotation_shell)),
            "theta_bh": float(np.mean(case.crease_rotation_bh)), "stiffness_ratio": case.stiffness_ratio}


def timing_point(point: dict) -> dict:
    """One bend-x check on a Miura sheet of a few thousand facets (the fold is not timed)."""
    spec = {"name": "timing", "kind": "miura", "cells": point["cells"], "alpha_deg": 60.0, "percent": 0.5,
            "crease_scale": 1.0, "cases": [["bend-x", 1e-4]]}
    out = pattern_point({"pattern": spec, "material": point["material"], "levels": [1, 2, 4]})
    case = out["cases"][0] if out["cases"] else {}
    return {"facets": out["facets"], "fold_s": out["fold_s"], "check_s": case.get("check_s", math.nan),
            "shell_facets": case.get("shell_facets", []), "status": out["fold_status"]}


def points(config: dict) -> list[dict]:
    """One point per pattern (the main sweep)."""
    return [{"pattern": spec, "material": config["material"], "levels": spec.get("levels", config["levels"])}
            for spec in config["patterns"]]


# ---------------------------------------------------------------------- run
def run(config: dict, map_points) -> dict:
    """Every pattern and load case, the closed-form strip, the timing; the claims."""
    tol = config["tolerances"]
    rows = map_points(pattern_point, points(config))
    strip = map_points(strip_point, [{"strip": config["strip"], "material": config["material"],
                                      "levels": config["levels"]}])[0]
    timings = map_points(timing_point, [{"cells": config["timing_cells"], "material": config["material"],
                                         "repeat": i} for i in range(config["timing_repeats"])])
    timing = {**timings[0], "check_s_runs": [t["check_s"] for t in timings]}
    quick = config["levels"] != CONFIG["levels"]
    claims = []
    for r in rows:
        claims.append(Claim.robustness(
            f"{r['name']}_folds", {r["fold_status"]: 1}, acceptable=["converged", "at rest"],
            text=f"{r['name']}: the scene folds to a certified equilibrium (or is at rest) before the check"))
        for c in r["cases"]:
            key = f"{r['name']}_{c['name'].replace('-', '_')}"
            gap = c["stiffness_ratio"] - 1.0
            close = "close to" if abs(gap) <= 0.1 else ("stiffer than" if gap > 0 else "softer than")
            claims.append(Claim.limitation(
                f"{key}_gap", gap, reference=c["compliance_shell_extrapolated"],
                text=f"{r['name']}, {c['name']}: the bar-and-hinge stiffness is {close} the continuum's: "
                     f"k_bh / k_shell - 1 (value; stress-free Hessian {fmt(c['stiffness_ratio_stress_free'] - 1)}), "
                     f"displacements differ by {fmt(c['displacement_difference'])}, membrane strains by "
                     f"{fmt(c['strain_difference'])}, crease rotations by {fmt(c['crease_rotation_difference'])} "
                     "(relative L2); reference: the shell's extrapolated compliance; the way the nodal load "
                     f"is spread in the shell changes its compliance by {fmt(c['load_sensitivity'])} (where that "
                     "is of the gap's size, the gap measures the load model as much as the sheet)"))
            # ASME V&V 20: the comparison error against the reference's uncertainty (numerical + input)
            u_val = c["shell_error"] + c["load_sensitivity"]
            agrees = Claim.at_most(
                f"{key}_agrees", abs(gap), u_val, kind="validation",
                text=f"{r['name']}, {c['name']}: the bar-and-hinge stiffness agrees with the continuum within the "
                     f"reference's uncertainty: |k_bh / k_shell - 1| (value) at most the shell's Richardson error "
                     f"{fmt(c['shell_error'])} plus its load sensitivity {fmt(c['load_sensitivity'])} "
                     "(ASME V&V 20-2009)")
            conv = _shell_converged(key, r["name"], c, tol["shell_converged"])
            if quick:
                why = ("the quick shell levels (1, 2, 4 subdivisions of the pattern's own triangles) are too "
                       "coarse for the 5 % tolerance")
                conv, agrees = conv.not_checked(why), agrees.not_checked(
                    "the quick shell levels are too coarse: their Richardson error widens the band")
            claims += [agrees, conv]
    claims += [
        Claim.within("strip_shell_closed_form", strip["shell"], strip["exact"], rtol=tol["strip_shell"],
                     kind="verification",
                     text="hinged plate strip (nu = 0): the shell's extrapolated midspan deflection equals "
                          "P L^3 / (48 D W) + P L^2 / (16 k W) (beam theory with a rotational spring)"),
        Claim.within("strip_shell_rotation", strip["theta_shell"], strip["theta_exact"],
                     rtol=tol["strip_rotation"], kind="verification",
                     text="hinged plate strip: the shell's crease rotation equals M / (k W), M = P L / 4"),
        Claim.within("strip_bh_rotation", strip["theta_bh"], strip["theta_exact"], rtol=tol["strip_rotation"],
                     kind="identity",
                     text="hinged plate strip: the bar-and-hinge crease rotation equals M / (k W) (statically "
                          "determinate: the fold hinge k = L D / L* is exact)"),
        Claim.limitation("strip_bh_gap", strip["stiffness_ratio"] - 1.0, reference=strip["exact"],
                         text=f"hinged plate strip ({strip['cells'][0]} x {strip['cells'][1]} cells): the "
                              "bar-and-hinge stiffness against the closed form, k_bh / k_exact - 1 (value): its "
                              "plate-bending part (facet hinges on the quads' diagonals) is stiffer than Kirchhoff's"),
    ]
    t_claim = Claim.timing(
        "time_few_thousand_facets", timing["check_s_runs"], tol["time_s"],
        text=f"one cross_check (bend-x, shell levels 1, 2, 4: {timing['shell_facets']} facets) of a folded Miura "
             f"sheet of {timing['facets']} facets takes at most a minute (seconds of wall time per repeated "
             "check, the fold excluded)")
    if timing["facets"] < 2000:
        t_claim = t_claim.not_checked(f"the quick timing sheet has {timing['facets']} facets, not a few thousand")
    claims.append(t_claim)
    return {"patterns": rows, "strip": strip, "timing": timing, "disclosures": list(DISCLOSURES),
            "claims": claims}


# ------------------------------------------------------------------- report
def report(doc: dict, out_dir: Path) -> None:
    """A bar chart of the stiffness ratios and a table per pattern."""
    r = doc["result"]
    fig, ax = new_figure()
    labels, ratios, free, errs = [], [], [], []
    for p in r["patterns"]:
        for c in p["cases"]:
            labels.append(f"{p['name']}\n{c['name']}")
            ratios.append(c["stiffness_ratio"])
            free.append(c["stiffness_ratio_stress_free"])
            errs.append(c["shell_error"] * c["stiffness_ratio"])
    pos = np.arange(len(labels))
    ax.bar(pos - 0.2, ratios, 0.4, yerr=errs, capsize=3, label="at the folded equilibrium")
    ax.bar(pos + 0.2, free, 0.4, label="prestress removed")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(pos)
    ax.set_xticklabels(labels, fontsize=6)
    ax.set_ylabel("k_bh / k_shell (error bar: shell discretisation)")
    ax.legend(fontsize=7)
    png = save_figure(fig, out_dir, "stiffness_ratios.png")

    lines = ["Linear response about each folded state; differences are relative L2 norms (displacements at the "
             "pattern's nodes, reactions over the load, membrane strain per triangle, crease rotations).  'load "
             "spread': the relative change of the shell's compliance over three ways of distributing each "
             "bar-and-hinge nodal force near its node; where it is as large as the gap, the load case has no "
             "unique continuum counterpart.", ""]
    for p in r["patterns"]:
        lines += [f"## {p['name']} ({p['nodes']} nodes, {p['facets']} facets; fold: {p['fold_status']}, "
                  f"{p['fold_s']:.1f} s)", "",
                  "| case | k_bh/k_shell | prestress removed | shell error | order | load spread | du | dR | "
                  "d strain | d crease rotation | check time (s) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for c in p["cases"]:
            lines.append(f"| {c['name']} | {fmt(c['stiffness_ratio'])} | {fmt(c['stiffness_ratio_stress_free'])} | "
                         f"{fmt(c['shell_error'])} | {fmt(c['observed_order'])} | {fmt(c['load_sensitivity'])} | "
                         f"{fmt(c['displacement_difference'])} | {fmt(c['reaction_difference'])} | "
                         f"{fmt(c['strain_difference'])} | {fmt(c['crease_rotation_difference'])} | "
                         f"{c['check_s']:.1f} |")
        lines += [""] + [f"- {c['name']}: {c['verdict']}" for c in p["cases"]] + [""]
    s = r["strip"]
    t = r["timing"]
    lines += ["## Closed-form anchor: hinged plate strip", "",
              f"{s['cells'][0]} x {s['cells'][1]} cells, nu = 0: deflection exact {fmt(s['exact'])}, shell "
              f"(extrapolated, order {fmt(s['order'])}) {fmt(s['shell'])}, bar-and-hinge {fmt(s['bh'])}; crease "
              f"rotation exact {fmt(s['theta_exact'])}, shell {fmt(s['theta_shell'])}, bar-and-hinge "
              f"{fmt(s['theta_bh'])}.", "",
              "## Time", "",
              f"Miura sheet of {t['facets']} facets: fold {t['fold_s']:.1f} s, cross-check {t['check_s']:.1f} s "
              f"(shell meshes of {t['shell_facets']} facets).", "",
              "What the linear cross-check does not cover is listed in `studies/crosscheck/__init__.py` and "
              "`docs/cross_check.md`: large rotations, snap-through and contact, the shell's missing "
              "initial-stress stiffness, crease width and plasticity, distributed loads other than the spread "
              "nodal forces, rotation supports."]
    write_report_md(out_dir, doc, "\n".join(lines), [(png, "stiffness ratio per pattern and load case")])
