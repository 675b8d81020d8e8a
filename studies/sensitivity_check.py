"""Sensitivity check: adjoint derivatives against finite differences of refolded equilibria.

`barhinge.sensitivity` (the adjoint method: one solve with the free Hessian, then the
mixed derivatives of the energy's gradient written out in `barhinge.sensitivities.elements`
and the chain rule of `barhinge.sensitivities.parameters`; Tortorelli & Michaleris,
Inverse Problems in Engineering 1 (1994) 71-105) is checked on patterns the tests do not
use, for every parameter kind the package supports and several quantity kinds, against
central differences of refolded equilibria:

* the parameter is moved by ``+-h`` along a direction ``v`` (1 for a scalar; for a vector
  parameter ``directions`` random unit vectors, seeded, over the entries that carry it:
  fold edges for per-crease parameters, unsupported nodes for loads, every node for
  vertices), the changed scene is rebuilt from scratch (`barhinge.Scene` ->
  `barhinge.Model`, so its stiffness rules and rest geometry are computed anew) and refolded
  by Newton from the base state to a relative residual of 1e-12
  (`barhinge.sensitivities.refold.refold`: Newton raises if it cannot; the refolded sheet is
  moved rigidly back into the base state's gauge), and the quantity is measured again;
* central differences ``D(h)``, ``D(h/2)``, ``D(h/4)``; Richardson extrapolation
  ``R = (4 D(h/4) - D(h/2)) / 3`` (error O(h^4)); the step study's observed order
  ``log2(|D(h) - D(h/2)| / |D(h/2) - D(h/4)|)``, 2 for a central difference;
* the error of the adjoint directional derivative ``a = dq/dp . v`` is the relative 2-norm
  ``||a - R|| / ||R||`` over the directions of one (pattern, quantity, parameter).

And the first-order prediction of a finite change: ``q(p + Delta) ~ q(p) + a Delta`` against
the refolded ``q(p + Delta)`` at ``Delta`` and ``Delta / 2``; the remainder of a correct first
derivative falls as ``Delta^2`` (observed order 2), one of a wrong one as ``Delta``.

Classification.  The two sides share the model's energy (its gradient is what Newton
zeroes, its Hessian what the adjoint factors), the scene's parameter handling up to the
`barhinge.Model` constructor, and the quantities' values (`barhinge.sensitivities
.quantities.resolve`).  They do not share the derivative code: the refold never calls the
mixed derivatives, the chain rule or the quantities' gradients.  So the check shows that the
adjoint differentiates the model's own equilibria correctly; it says nothing of whether the
model is right about paper.  That is code verification, and the claims are of kind
``verification``, not validation.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from studies.report import Claim, disclosure, fmt, new_figure, save_figure, write_report_md

NAME = "sensitivity_check"
TITLE = "Sensitivity check: adjoint derivatives against finite differences of refolds"

#: Physical preset of the waterbomb case (unit modulus; L* as in Filipov et al. 2017's range).
_PHYSICAL = {"E": 1.0, "nu": 0.3, "t": 0.05, "crease_length_scale": 0.3}

#: The cases: pattern, fold percent, preset, and what is differentiated.  Quantities:
#: ``["fold_angle", k]`` (the k-th M/V edge), ``["displacement", node, comp]``, ``"energy"``,
#: ``"compliance"``, ``["spread", i, j]`` (a callable: squared distance of nodes i and j).
CASES = {
    "miura70": {
        "pattern": "miura", "args": [3, 2, 1.0, 1.5, 70.0], "percent": 0.35, "preset": "os",
        "quantities": [["fold_angle", 4], ["displacement", 17, 2], "energy"],
        "parameters": ["fold_targets", "percent", "crease_stiffness", "axial", "crease", "facet",
                       "face", "vertices"],
    },
    "waterbomb": {
        "pattern": "waterbomb", "args": [1, 1], "percent": 0.3, "preset": "physical",
        "supports": [0, 1, 2], "loads": {"5": [0.0, 0.0, 2e-3], "6": [1e-3, 0.0, 1e-3]},
        "quantities": ["compliance", ["displacement", 6, 2], ["spread", 4, 5]],
        "parameters": ["E", "t", "nu", "crease_length_scale", "loads", "fold_targets", "vertices"],
    },
    "brochurefold": {
        "pattern": "svg", "args": ["brochurefold.svg"], "percent": 0.3, "preset": "os",
        "quantities": [["fold_angle", 2], "energy"],
        "parameters": ["fold_targets", "percent", "crease_stiffness", "crease", "vertices"],
    },
    # the continuum panels (membranes and plates): their rest shapes move with "vertices"
    "yoshimura_continuum": {
        "pattern": "yoshimura", "args": [3, 2], "percent": 0.3, "preset": "physical",
        "panels": "continuum", "physical": {"t": 0.2}, "supports": [0, 4, 5, 9],
        "loads": {"3": [0.0, 0.0, 1e-3], "8": [0.0, 0.0, 1e-3], "12": [0.0, 0.0, 1e-3]},
        "quantities": ["compliance", ["fold_angle", 3]],
        "parameters": ["E", "t", "nu", "crease_length_scale", "fold_targets", "percent", "loads",
                       "vertices"],
    },
    # constitutive laws: MERLIN's enhanced-linear hinges (limits 0.3 rad either side of flat)
    # and Ogden bars; t = 0.3 keeps Newton's round-off floor below the refolds' 1e-12
    "square_twist_laws": {
        "pattern": "square_twist", "args": [], "percent": 0.5, "preset": "physical",
        "physical": {"t": 0.3},
        "laws": {"hinges": ["enhanced_linear", {"theta1": math.pi - 0.3, "theta2": math.pi + 0.3}],
                 "bars": "ogden"},
        "quantities": [["fold_angle", 0], "energy"],
        "parameters": ["fold_targets", "percent", "crease_stiffness", "t", "nu",
                       "crease_length_scale", "vertices"],
    },
    # the contact barrier engaged: a degree-4 vertex folded flat, its layers a thickness apart;
    # the flat sheet's nodes jittered in the plane (seeded) so that no two bars tie at the
    # barrier's median stiffness (where the derivative is one-sided and refused)
    "degree4_contact": {
        "pattern": "degree4_vertex", "args": [70.0, 90.0, 2.0], "percent": 1.0, "preset": "os",
        "jitter": [1, 0.03], "thickness": 0.02,
        "quantities": [["fold_angle", 0], "energy"],
        "parameters": ["vertices", "fold_targets", "percent", "crease_stiffness", "axial", "crease"],
        "steps": {"fold_targets": 5e-3, "percent": 1e-3, "crease_stiffness": 1e-3, "vertices": 1e-3,
                  "scalar": 1e-3},
    },
}

#: What each case is, for the report.
DESCRIPTIONS = {
    "miura70": "a 3 x 2 Miura-ori with sector angle 70 deg and sides 1 x 1.5 (Origami Simulator "
               "preset, unnormalised, automatic supports)",
    "waterbomb": "a 1 x 1 waterbomb base with PhysicalStiffness (E 1, nu 0.3, t 0.05, L* 0.3), nodes "
                 "0-2 clamped and the top corners loaded",
    "brochurefold": "the shipped Origami Simulator SVG SimpleFolds/brochurefold.svg (automatic supports)",
    "yoshimura_continuum": "a 3 x 2 Yoshimura sheet with PhysicalStiffness(panels=\"continuum\", t=0.2) (its "
                           "terms fold hinges, membranes and panel bending), the nodes at x <= 0.5 "
                           "clamped and the far edge loaded out of plane",
    "square_twist_laws": "the square twist (psi 30 deg) with PhysicalStiffness (t 0.3) under MERLIN's "
                         "enhanced-linear hinge law (limits pi -+ 0.3 rad) and Ogden bars (automatic "
                         "supports)",
    "degree4_contact": "a degree-4 vertex (alpha 70 deg) folded flat with the contact term (thickness "
                       "0.02), its flat nodes jittered by 0.03 in the plane (seed 1); Origami "
                       "Simulator preset, unnormalised, automatic supports",
}

#: Step ``h`` per parameter kind: relative to the parameter's value for the preset's scalars
#: and percent, absolute for the rest (rad; pattern length; the mean crease stiffness and
#: the loads' norm as units).
_STEP = {"fold_targets": 5e-2, "percent": 1e-2, "crease_stiffness": 1e-2, "loads": 1e-2,
         "vertices": 5e-3, "scalar": 1e-2}

CONFIG = {
    "cases": list(CASES),
    "directions": 3,
    "tol": 1e-12,
    "rtol": 1e-5,
    "order_atol": 0.3,
    "finite_change": {"miura70": ["percent", 0.05], "waterbomb": ["E", 0.1],
                      "brochurefold": ["percent", 0.05], "yoshimura_continuum": ["nu", 0.1],
                      "square_twist_laws": ["percent", 0.05], "degree4_contact": ["crease", 0.05]},
    "quantities_per_case": None,
    "order_floor": 1e-6,
}
#: Quick: one direction per vector parameter and the first quantity of each case (every
#: parameter kind still checked).
QUICK_CONFIG = {**CONFIG, "directions": 1, "quantities_per_case": 1}

#: Settings chosen after a run had shown its outcome (`studies.report.disclosure`).
DISCLOSURES = (
    disclosure(
        "the cases yoshimura_continuum, square_twist_laws and degree4_contact, and the contact case's steps",
        "three cases added (the continuum panels, constitutive laws, the contact barrier); degree4_contact "
        "with steps 1e-3 (5e-3 rad for fold targets) in place of _STEP",
        "added on 2026-12-25 when barhinge.sensitivity came to support these terms, after trial folds "
        "of each scene and single central differences: the square twist at t 0.05 (and a Kresling tube, "
        "tried first, whose derivatives were at round-off) stalled Newton above 1e-12, so t 0.3; at 95 % "
        "the degree-4 vertex's barrier was not engaged, so 100 %; there a step of 1e-2 in percent missed "
        "the adjoint by 20 % (the barrier's curvature), 1e-3 by 8e-8 and 1e-4 by 1e-10; the Yoshimura "
        "sheet at t 0.05 under loads of 1e-4 stalled Newton's refolds above 1e-12 (E, L*, percent), so t 0.2 "
        "and loads 1e-3; E was dropped from the square twist's parameters (a free sheet whose stiffnesses "
        "all scale with E: the fold angle does not depend on it, the relative error is 0 / 0)",
        "adjoint_vs_refold and the step-study claims now cover these three terms; rtol and the order "
        "tolerance are unchanged"),
    disclosure(
        "finite-difference steps (_STEP) and the waterbomb's loads",
        "1e-2 relative; 5e-2 rad for fold targets, 5e-3 for vertices; waterbomb loads 100x the first",
        "before the study's first commit (2682ed7, 2026-12-25), after its first quick and full runs: steps "
        "1e-3 relative (1e-4 for vertices) left most step differences at the refolds' round-off (the order "
        "unmeasurable for fold targets and vertices), and under the smaller loads the waterbomb's refolds "
        "stagnated at a relative residual of 3e-12; the adjoint's error was below 1e-8 in those runs too",
        "step_study_order is measurable on more directions; adjoint_vs_refold did not depend on it"),
    disclosure(
        "order_floor (step differences below it are left out of the step study's order)", "1e-6",
        "fixed after the first quick run, before the first commit (2682ed7)",
        "step_study_order is judged over the directions above it; those below are counted in the report"),
    disclosure(
        "the CPU-time claim (cpu_time)", "no claim; the CPU seconds are reported as a figure",
        "goal 180 s (full) / 30 s (quick) in 2682ed7; a cold-cache quick run then took 39 s of CPU, 34 s of "
        "it Numba compiling, and 94449a6 (2026-12-25) added an untimed warm-up per point so that the "
        "figure excludes compilation; the full report of 04d873a measured 5.76 s against 180 s, a claim "
        "that could hardly fail; it was removed (the issue's cost goal, the gradient against one Newton "
        "iteration, is measured in benchmarks/sensitivity_cost.py)",
        "none of the remaining claims depends on timing"),
)


# ------------------------------------------------------------------ scenes
def _scene(case: dict):
    import barhinge as bh

    if case["pattern"] == "miura":
        nx, ny, a, b, alpha = case["args"]
        pattern = bh.patterns.miura(nx, ny, a, b, math.radians(alpha))
    elif case["pattern"] == "degree4_vertex":
        alpha, theta, size = case["args"]
        pattern = bh.patterns.degree4_vertex(math.radians(alpha), math.radians(theta), size)
    elif case["pattern"] == "svg":
        pattern = bh.load(bh.examples.find(case["args"][0]))
    else:
        pattern = getattr(bh.patterns, case["pattern"])(*case["args"])
    mesh = bh.triangulate(pattern)
    if "jitter" in case:
        seed, size = case["jitter"]
        moved = mesh.vertices.copy()
        moved[:, :2] += size * np.random.default_rng(seed).standard_normal((len(moved), 2))
        mesh = mesh.copy(vertices=moved)
    loads = case.get("loads")
    options = {"percent": case["percent"], "supports": case.get("supports"), "laws": case.get("laws"),
               "loads": None if loads is None else {int(k): tuple(v) for k, v in loads.items()}}
    if "thickness" in case:
        options.update(terms=("bars", "fold_hinges", "facet_hinges", "faces", "contact"),
                       thickness=case["thickness"])
    if case["preset"] == "physical":
        stiffness = bh.PhysicalStiffness(**{**_PHYSICAL, **case.get("physical", {})},
                                         panels=case.get("panels", "filipov"))
        if "panels" not in case:
            options["terms"] = ("bars", "fold_hinges", "facet_hinges")
        return bh.Scene(mesh, stiffness=stiffness, **options)
    return bh.Scene(mesh, stiffness=bh.OrigamiSimulator(normalise=False), **options)


def _creases(scene) -> np.ndarray:
    return np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))


def _quantity(scene, spec):
    """The `barhinge.sensitivity` quantity of a JSON spec (module's CASES)."""
    if isinstance(spec, str):
        return spec
    if spec[0] == "fold_angle":
        return ("fold_angle", int(_creases(scene)[spec[1]]))
    if spec[0] == "displacement":
        return ("displacement", int(spec[1]), int(spec[2]))
    i, j = int(spec[1]), int(spec[2])

    def spread(pos):
        """Squared distance of nodes i and j (pattern length^2) and its gradient (n, 3)."""
        diff = pos[j] - pos[i]
        g = np.zeros_like(pos)
        g[j], g[i] = 2.0 * diff, -2.0 * diff
        return float(diff @ diff), g

    return spread


def _label(spec) -> str:
    return spec if isinstance(spec, str) else "(" + ", ".join(str(s) for s in spec) + ")"


def _directions(scene, res, name: str, count: int, seed: int, steps: dict | None = None):
    """Unit directions (count, *shape) of parameter ``name`` and its step ``h`` (module doc;
    ``steps`` a case's own steps, over `_STEP`)."""
    step = {**_STEP, **(steps or {})}
    if name not in ("fold_targets", "crease_stiffness", "loads", "vertices"):
        value = scene.percent if name == "percent" else getattr(scene.stiffness, name)
        return [1.0], step["percent" if name == "percent" else "scalar"] * abs(value)
    rng = np.random.default_rng(seed)
    if name in ("fold_targets", "crease_stiffness"):
        mask = np.zeros(scene.mesh.n_edges, bool)
        mask[_creases(scene)] = True
    elif name == "loads":
        mask = np.ones(res.positions.shape, bool)
        mask[list(scene.supports)] = False
    else:
        mask = np.ones(scene.mesh.vertices.shape, bool)
    out = []
    for _ in range(count):
        v = np.where(mask, rng.standard_normal(mask.shape), 0.0)
        out.append(v / np.linalg.norm(v))
    h = step[name]
    if name == "crease_stiffness":
        from barhinge.model.bar_hinge import Model

        model = Model(scene)
        h *= float(np.mean(model.hinge_k[model.hinge_is_fold]))
    elif name == "loads":
        h *= float(np.linalg.norm(list(scene.loads.values())))
    return out, h


def _value(scene, res, quantity, name, delta, tol):
    from barhinge.sensitivities import refold
    from barhinge.sensitivities.quantities import resolve

    return resolve(*refold.refold(scene, res, name, delta, tol), quantity).value


def _fold(case_name: str):
    import barhinge as bh

    scene = _scene(CASES[case_name])
    return scene, bh.fold(scene, solver="newton", tol=1e-12)


def _warm_up(case_name: str, spec, name: str) -> None:
    """One fold, one sensitivity and one refold, untimed: Numba compiles the kernels on
    their first call (about 35 s of CPU on a cold cache), a one-time cost the CPU claim
    leaves out."""
    import barhinge as bh

    scene, res = _fold(case_name)
    q = _quantity(scene, spec)
    bh.sensitivity(res, q, name)
    _value(scene, res, q, "percent", 1e-3 * scene.percent, 1e-12)


# ------------------------------------------------------------------ point functions
def compute_point(point: dict) -> dict:
    """One (case, quantity, parameter): adjoint against the step study of refolds."""
    import barhinge as bh

    _warm_up(point["case"], point["quantity"], point["parameter"])
    t0 = time.process_time()
    scene, res = _fold(point["case"])
    q = _quantity(scene, point["quantity"])
    name = point["parameter"]
    grad = bh.sensitivity(res, q, name)[name]
    dirs, h = _directions(scene, res, name, point["directions"], point["seed"],
                          CASES[point["case"]].get("steps"))
    adj, steps = [], []
    for v in dirs:
        adj.append(float(np.sum(np.asarray(grad) * v)))
        d = []
        for s in (h, h / 2.0, h / 4.0):
            plus, minus = (_value(scene, res, q, name, sgn * s * np.asarray(v), point["tol"])
                           for sgn in (1.0, -1.0))
            d.append((plus - minus) / (2.0 * s))
        steps.append(d)
    steps_a = np.array(steps)
    rich = (4.0 * steps_a[:, 2] - steps_a[:, 1]) / 3.0
    adj_a = np.array(adj)
    err = float(np.linalg.norm(adj_a - rich) / np.linalg.norm(rich))
    e1, e2 = np.abs(steps_a[:, 0] - steps_a[:, 1]), np.abs(steps_a[:, 1] - steps_a[:, 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        orders = np.log2(e1 / e2)
    return {**point, "h": h, "adjoint": adj, "steps": steps, "richardson": rich.tolist(),
            "error": err, "orders": orders.tolist(),
            "step_rel": (e2 / np.abs(rich)).tolist(),
            "fd_error": (np.abs(steps_a - adj_a[:, None]) / np.linalg.norm(rich)).tolist(),
            "cpu_s": time.process_time() - t0}


def finite_change_point(point: dict) -> dict:
    """First-order prediction ``q + a Delta`` against the refolded ``q(p + Delta)``."""
    import barhinge as bh
    from barhinge.sensitivities.quantities import resolve
    from barhinge.sensitivities.refold import _model

    _warm_up(point["case"], point["quantities"][0], point["parameter"])
    t0 = time.process_time()
    scene, res = _fold(point["case"])
    name, rel = point["parameter"], point["relative_change"]
    value = scene.percent if name == "percent" else getattr(scene.stiffness, name)
    out = []
    for spec in point["quantities"]:
        q = _quantity(scene, spec)
        base = resolve(*_model(scene, res), q).value
        a = float(bh.sensitivity(res, q, name)[name])
        rows = []
        for frac in (1.0, 0.5):
            delta = frac * rel * value
            new = _value(scene, res, q, name, delta, point["tol"])
            rows.append({"delta": delta, "change": new - base, "predicted": a * delta,
                         "remainder": abs(new - base - a * delta)})
        order = math.log2(rows[0]["remainder"] / rows[1]["remainder"])
        out.append({"quantity": _label(spec), "rows": rows, "order": order,
                    "relative_error": rows[0]["remainder"] / abs(rows[0]["change"])})
    return {**point, "results": out, "cpu_s": time.process_time() - t0}


def points(config: dict) -> list[dict]:
    """Every (case, quantity, parameter) of the configured cases."""
    pts = []
    for seed, case_name in enumerate(config["cases"]):
        case = CASES[case_name]
        for spec in case["quantities"][:config["quantities_per_case"]]:
            for name in case["parameters"]:
                pts.append({"case": case_name, "quantity": spec, "parameter": name,
                            "directions": config["directions"], "seed": 100 + seed, "tol": config["tol"]})
    return pts


# ------------------------------------------------------------------ analysis
def run(config: dict, map_points) -> dict:
    """Adjoint against refolds per parameter kind; finite changes; the run's CPU time."""
    rows = map_points(compute_point, points(config))
    changes = map_points(finite_change_point, [
        {"case": c, "parameter": config["finite_change"][c][0],
         "relative_change": config["finite_change"][c][1],
         "quantities": CASES[c]["quantities"][:config["quantities_per_case"]], "tol": config["tol"]}
        for c in config["cases"]])
    kinds = {}
    for r in rows:
        kinds[r["parameter"]] = max(kinds.get(r["parameter"], 0.0), r["error"])
    worst_kind = max(kinds, key=kinds.get)
    # the step study's order, where the step difference is well above the refolds' round-off
    # (relative residual 1e-12 over a relative step 1e-2 to 1e-3: up to ~1e-8 of the derivative)
    cut = config["order_floor"]
    orders = [(o, r) for r in rows for o, s in zip(r["orders"], r["step_rel"]) if s > cut]
    floor = sum(s <= cut for r in rows for s in r["step_rel"])
    worst_order = max((o for o, _ in orders), key=lambda o: abs(o - 2.0))
    fc = [x for c in changes for x in c["results"]]
    worst_fc = max((x["order"] for x in fc), key=lambda o: abs(o - 2.0))
    cpu = sum(r["cpu_s"] for r in rows) + sum(c["cpu_s"] for c in changes)
    return {
        "rows": rows, "changes": changes, "error_per_kind": kinds, "cpu_s": cpu,
        "disclosures": list(DISCLOSURES),
        "orders_used": len(orders), "orders_at_floor": floor,
        "claims": [
            Claim.at_most("adjoint_vs_refold", kinds[worst_kind], config["rtol"], kind="verification",
                          text=f"on every parameter kind ({len(kinds)}: {', '.join(kinds)}), every "
                               "quantity and pattern, the adjoint directional derivatives match the "
                               "Richardson-extrapolated central differences of Newton refolds to this "
                               f"relative 2-norm error (worst kind: {worst_kind})"),
            Claim.within("step_study_order", worst_order, 2.0, atol=config["order_atol"], kind="verification",
                         text="the central differences' error falls as h^2 (observed order "
                              "log2(|D(h)-D(h/2)|/|D(h/2)-D(h/4)|), worst over the directions whose step "
                              f"differences |D(h/2)-D(h/4)| exceed {cut:g} of the derivative, {len(orders)} of them; "
                              f"{floor} below, at the refolds' round-off, left out)"),
            Claim.within("first_order_remainder_order", worst_fc, 2.0, atol=config["order_atol"],
                         kind="verification",
                         text="the first-order prediction q + (dq/dp) Delta of a finite change misses the "
                              "refolded value by O(Delta^2) (observed order between Delta and Delta/2, worst "
                              "quantity)"),
        ],
    }


# ------------------------------------------------------------------ report
def report(doc: dict, out_dir: Path) -> None:
    """Per-kind table, per-point table, finite changes, and the step-study figure."""
    r = doc["result"]
    lines = ["| parameter kind | points | worst relative error | median observed order "
             "| orders measured / at round-off |", "| --- | --- | --- | --- | --- |"]
    for kind, err in r["error_per_kind"].items():
        sel = [x for x in r["rows"] if x["parameter"] == kind]
        cut = doc["config"]["order_floor"]
        ords = [o for x in sel for o, s in zip(x["orders"], x["step_rel"]) if s > cut]
        lines.append(f"| {kind} | {len(sel)} | {fmt(err, 3)} | "
                     f"{fmt(float(np.median(ords)), 3) if ords else 'round-off'} | "
                     f"{len(ords)} / {sum(len(x['orders']) for x in sel) - len(ords)} |")
    table_kind = "\n".join(lines)
    lines = ["| pattern | quantity | parameter | h | directions | relative error | orders |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for x in r["rows"]:
        ords = ", ".join(fmt(o, 3) if s > doc["config"]["order_floor"] else "floor"
                         for o, s in zip(x["orders"], x["step_rel"]))
        lines.append(f"| {x['case']} | {_label(x['quantity'])} | {x['parameter']} | {fmt(x['h'], 2)} | "
                     f"{len(x['adjoint'])} | {fmt(x['error'], 3)} | {ords} |")
    table_pts = "\n".join(lines)
    lines = ["| pattern | parameter | quantity | Delta | refolded change | predicted | relative miss | order |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in r["changes"]:
        for x in c["results"]:
            row = x["rows"][0]
            lines.append(f"| {c['case']} | {c['parameter']} | {x['quantity']} | {fmt(row['delta'], 3)} | "
                         f"{fmt(row['change'], 4)} | {fmt(row['predicted'], 4)} | "
                         f"{fmt(x['relative_error'], 3)} | {fmt(x['order'], 3)} |")
    table_fc = "\n".join(lines)
    cases = ", ".join(f"{k} at {fmt(100 * CASES[k]['percent'])} %" for k in doc["config"]["cases"])
    described = "; ".join(f"{k}: {DESCRIPTIONS[k]}" for k in doc["config"]["cases"])
    body = (
        f"Patterns (none used by the tests of barhinge.sensitivity): {cases}.  {described}.  "
        "Each refold is Newton from the base state "
        f"to 1e-12.  Total CPU {fmt(r['cpu_s'], 3)} s, without Numba's one-time compilation of the "
        "kernels (about 35 s of CPU on a cold cache, on the 2-core development machine), which an "
        "untimed warm-up before each point absorbs.\n\n"
        "What the two sides share: the model's energy, gradient and Hessian, the scene-to-model "
        "construction and the quantities' values; not the derivative code (mixed derivatives, chain "
        "rule, quantity gradients).  The claims are therefore verification of the adjoint against the "
        "model, not validation of the model.\n\n"
        "## Error per parameter kind\n\n" + table_kind + "\n\n"
        f"Observed orders: {r['orders_used']} step studies above the refolds' round-off, "
        f"{r['orders_at_floor']} below the cut (step difference <= {fmt(doc['config']['order_floor'])} of "
        "the derivative: the quantity's third derivative in the parameter is small there, so the "
        "truncation error sinks into the refolds' round-off and its order is not measurable).\n\n"
        "## First-order prediction of a finite change\n\n"
        "Delta is a stated fraction of the parameter's value (config finite_change).  A relative miss "
        "near or above 1 means the change is past the quantity's linear range (a displacement held in "
        "the automatic supports' gauge bends quickly with the fold); the order, 2 where the derivative "
        "is right and 1 where it is not, is what the claim checks.\n\n" + table_fc + "\n\n"
        "## Every point\n\n" + table_pts + "\n"
    )
    write_report_md(out_dir, doc, body, [_figure(r, out_dir)])


def _color(n: int):
    """The n-th of 20 distinct colours (matplotlib's tab20)."""
    from matplotlib import colormaps

    return colormaps["tab20"](n % 20)


def _figure(r: dict, out_dir: Path) -> tuple[str, str]:
    fig, ax = new_figure()
    hs = np.array([1.0, 0.5, 0.25])
    for n, kind in enumerate(r["error_per_kind"]):
        sel = [(x, k) for x in r["rows"] if x["parameter"] == kind for k in range(len(x["adjoint"]))]
        curves = np.array([x["fd_error"][k] for x, k in sel])
        worst = curves[np.argmax(curves[:, 0])]
        ax.loglog(hs, np.maximum(worst, 1e-16), "osd^v"[n % 5] + "-", ms=3, label=kind,
                  color=_color(n))
    ax.loglog(hs, 1e-4 * hs ** 2, "k--", lw=0.8, label="slope 2")
    ax.set_xlabel("step / h")
    ax.set_ylabel("|D(step) - adjoint| / ||R||")
    ax.legend(fontsize=5)
    return (save_figure(fig, out_dir, "step_study.png"),
            "Central differences of refolds against the adjoint, per parameter kind (the point of the "
            "largest error at h): the gap closes as h^2, towards the adjoint")
