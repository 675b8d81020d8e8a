"""Speed against error: wall time of each solver against fold-angle error and residual.

For each scene (a Miura-ori of 10 x 10 cells, Origami Simulator's flapping bird,
Huffman's waterbomb tessellation and the 51 x 51 box-pleated pyramid from
``barhinge/examples/patterns``, all with the Origami Simulator preset at fold percent
60 %, the peer's default), four solvers run from the flat sheet through
:func:`barhinge.compare_solvers`, which times only the solver's own work and
measures, at every checkpoint, the relative residual and the largest hinge-angle
difference from a reference equilibrium:

* ``explicit (peer)``: Origami Simulator's damped dynamics with its defaults
  (dt factor 0.9, damping ratio 0.45; Ghassaei, Demaine & Gershenfeld 2018,
  "Fast, interactive origami simulation using GPU computation", Origami^7,
  pp. 1151-1166, and the program's default parameters, as
  `barhinge.OrigamiSimulator`), residual checked every 100 steps;
* ``explicit (tuned)``: the same dynamics with dt factor 2.0 and damping ratio
  0.2.  These were chosen once, on a 5 x 5 Miura at 60 %, from a small grid
  (dt factor 0.6-2.0, damping 0.2-0.9): the peer's bar damping acts on relative
  velocities and so barely damps the slow folding modes, while it lowers the
  stable step; less damping allows a larger step (dt factor 1.5 with damping 0.45
  diverged).  They are not re-tuned per scene, so the table shows whether they
  transfer;
* ``relax``: `barhinge.solvers.relax` with its default method (kinetic-damping
  dynamic relaxation at the time of writing, FIRE before; the method used is
  recorded per run) and Gershgorin masses, tolerance 1e-12 (at 1e-10 its
  fold-angle error on the flapping bird stayed at 7e-9 rad), and its own step
  limit (``relax_max_steps``; None: the solver's default);
* ``newton``: Newton continuation on the exact Hessian (`barhinge.solvers.newton`),
  tolerance 1e-10.

The reference equilibrium is a separate Newton solve to a relative residual of
1e-12 (1e-10 where round-off stops it earlier), **accepted only where an
independent solver confirms it**: an explicit-dynamics run (the tuned preset
below; it shares the model's energy and forces, not one line of the Newton or
relax solvers) started from the flat sheet must converge to within
``reference_agreement`` (1e-9 rad) of it in fold angle.  The claims are judged
on confirmed scenes only.  A scene these patterns' multistability puts on two
branches (Huffman's waterbomb tessellation: explicit dynamics and relaxation
settle, at residuals of 1e-13, 0.548 rad from Newton's equilibrium) is
dropped from the claims with that reason (outcome ``reference_unconfirmed``)
and kept in the tables: times to an accuracy are not comparable across
equilibria.  Every run ends at a fold-angle error of ``stop_error`` (below the
smallest threshold), at its own convergence, or after ``max_time`` seconds of
solver time.

Each run ends in one outcome: ``converged`` (it reached ``stop_error`` or
met its own tolerance), ``out_of_budget`` (``max_time`` ran out),
``diverged`` (the explicit solver's divergence check), ``project_error``
(the solver stopped with its own error, e.g. relax at its step limit) or
``crash`` (a non-finite residual or fold-angle error).  The claims that a
solver *reaches* an accuracy count, per scene, ``reached`` or the outcome that
ended the run without reaching it (``converged_short``: met its own
tolerance first), so the report says what stopped each run.

Timing claims (the project's goals) are judged on ``timing_repeats`` runs by
:meth:`studies.report.Claim.timing`, the rule of every timing goal (inside
noise where the runs straddle the goal): the tuned explicit preset against
the peer's to 1e-3 rad, the speed-up of the fastest static solver (relax or
Newton) to 1e-6 rad over the peer-preset explicit run on every confirmed
scene (goal >= 100x; where the explicit run does not reach 1e-6 rad in its
budget, the speed-up counts with its lower bound budget / static time) and
Newton's time to 1e-6 rad on the 51 x 51 box pleat (goal < 3 s).  The first
run of each is the sweep's; the others repeat the same solve.

Outputs: per scene a Pareto plot (fold-angle error and residual against
solver time, one curve per solver, with the lower envelope) and a table of the
solver time to reach 1e-3, 1e-6 and 1e-9 rad.  Timings are single-threaded on
a machine shared with other jobs, so they are noisy; ratios within one scene
were measured in one run.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from barhinge.examples import PATTERNS
from studies.report import Claim, disclosure, fmt, new_figure, save_figure, write_report_md

NAME = "speed_vs_error"
TITLE = "Speed against error: solver time to fold-angle accuracy on four scenes"

PATTERN_ROOT = "origami-simulator/assets"  # inside the shipped patterns (barhinge.examples)

#: (name, source) of each scene; "miura:nx" is `barhinge.pattern.generators.miura(nx, nx)`.
SCENES = {
    "miura10": "miura:10",
    "flapping_bird": "Origami/flappingBird.svg",
    "huffman_waterbomb": "Tessellations/huffmanWaterbomb.svg",
    "box_pleat_pyramid": "Pleating/BoxPleatPyramid.fold",
    "miura3": "miura:3",
}

#: Solver variants: (compare_solvers name, preset overrides, solver options).
VARIANTS = {
    "explicit_peer": ("explicit", {}, {"tol": 1e-13, "check_every": 100}),
    "explicit_tuned": ("explicit", {"dt_factor": 2.0, "damping": 0.2}, {"tol": 1e-13, "check_every": 100}),
    "relax": ("relax", {}, {"tol": 1e-12}),
    "newton": ("newton", {}, {"tol": 1e-10}),
}

THRESHOLDS = [1e-3, 1e-6, 1e-9]

#: The project's goals, judged on repeated runs (Claim.timing): the best static solver reaches
#: 1e-6 rad this many times sooner than the explicit solver with the peer preset, on every scene ...
STATIC_SPEEDUP_GOAL = 100.0
#: ... and Newton reaches it on the 51 x 51 box pleat within this many seconds.
BOX_PLEAT_GOAL_S = 3.0
STATIC_VARIANTS = ("relax", "newton")

#: Why its points run one at a time whatever --jobs asks (studies package doc).
TIMED = "its claims are times to an accuracy and ratios of them"

CONFIG = {
    "scenes": ["miura10", "flapping_bird", "huffman_waterbomb", "box_pleat_pyramid"],
    "solvers": list(VARIANTS),
    "percent": 0.6,
    "max_time_s": 60.0,
    "stop_error": 1e-10,
    "reference_tol": 1e-12,
    "stored_rows": 200,
    "relax_max_steps": None,
    # the Newton reference is accepted where an explicit run converges to it this closely (rad)
    "reference_agreement": 1e-9,
    "reference_max_time_s": 120.0,
    # runs of every timed figure (the sweep's and repeats of the same solve)
    "timing_repeats": 3,
}
QUICK_CONFIG = {**CONFIG, "scenes": ["miura3", "flapping_bird"], "max_time_s": 2.0, "reference_max_time_s": 30.0}

#: Claims the quick configuration measures but cannot decide (the runner marks them not checked).
QUICK_UNDECIDABLE = {
    "static_speedup_1e-6": "the quick scenes (a 3 x 3 Miura, the flapping bird) with a 2 s budget cut the "
                           "explicit runs short: the speed-up goal is set on the full scenes and budget",
}

#: Settings of this study chosen after a run had shown their outcome (rendered in the report).
DISCLOSURES = (
    disclosure("relax tolerance", "1e-12 (relative residual)",
               "at 1e-10 relaxation's fold-angle error on the flapping bird stayed at 7e-9 rad, above the "
               "1e-9 threshold; the tolerance was tightened to 1e-12 (c5138ca, 2026-12-15, after the first "
               "report a303e60)",
               "the times of relax to 1e-9 rad and relax_reaches_1e-6 are measured at 1e-12"),
    disclosure("explicit (tuned) dt factor and damping", "2.0 and 0.2",
               "chosen once from a grid (dt factor 0.6-2.0, damping 0.2-0.9) by the time to converge on a "
               "5 x 5 Miura at 60 %, a scene outside this study; dt factor 1.5 with damping 0.45 diverged",
               "tuned_explicit_faster; the preset is not re-tuned per scene"),
    disclosure("reference confirmation and the dropped multistable scene",
               "Newton reference accepted where an explicit run converges within 1e-9 rad of it",
               "added (3987eb7, 2026-12-25) after the report had compared every solver with Newton's "
               "equilibrium and Huffman's waterbomb showed explicit and relax runs settled 0.548 rad away "
               "(relax_reaches_1e-6 failed there in every report from a303e60 to c72f4a3); the scene is now "
               "dropped from the claims, with the explicit run's distance as the reason, instead of counted "
               "against relax",
               "newton_reaches_1e-9, relax_reaches_1e-6 and the timing claims are judged on confirmed "
               "scenes only"),
)


def points(config: dict) -> list[dict]:
    """One point per (scene, solver variant)."""
    return [{"scene": s, "solver": v, "percent": config["percent"], "max_time_s": config["max_time_s"],
             "stop_error": config["stop_error"], "reference_tol": config["reference_tol"],
             "stored_rows": config["stored_rows"],
             **({"max_steps": config["relax_max_steps"]}
                if v == "relax" and config.get("relax_max_steps") is not None else {})}
            for s in config["scenes"] for v in config["solvers"]]


#: The solver variant whose run confirms the Newton reference (module doc).
CONFIRMING_VARIANT = "explicit_tuned"

#: Fold-angle error each variant's repeated runs stop at: the accuracy its timing claims need.
REPEAT_STOP = {"explicit_peer": 1e-6, "explicit_tuned": 1e-3, "relax": 1e-6, "newton": 1e-6}


def reference_points(config: dict) -> list[dict]:
    """One confirming explicit run per scene, to ``reference_agreement`` of the Newton reference."""
    return [{"scene": s, "solver": CONFIRMING_VARIANT, "percent": config["percent"],
             "max_time_s": config["reference_max_time_s"], "stop_error": config["reference_agreement"],
             "reference_tol": config["reference_tol"], "stored_rows": 20, "role": "confirm the reference"}
            for s in config["scenes"]]


def repeat_points(config: dict, scenes) -> list[dict]:
    """The timed solves of ``scenes`` again (``timing_repeats - 1`` times), each stopped at the accuracy its
    claim needs (a dropped scene's are not repeated: no claim is judged on them)."""
    return [{**p, "stop_error": REPEAT_STOP[p["solver"]], "stored_rows": 20, "repeat": i}
            for i in range(1, config["timing_repeats"]) for p in points(config) if p["scene"] in scenes]


@functools.lru_cache(maxsize=8)
def _mesh(scene: str):
    import warnings

    import barhinge as bh

    src = SCENES[scene]
    if src.startswith("miura:"):
        n = int(src.split(":")[1])
        return bh.triangulate(bh.patterns.miura(n, n))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return bh.triangulate(bh.load(PATTERNS / PATTERN_ROOT / src))


@functools.lru_cache(maxsize=8)
def _reference(scene: str, percent: float, tol: float):
    """Newton equilibrium at ``tol`` (1e-10 if round-off stops it).

    Returns ``(result, residual, None)``, or ``(None, nan, message)`` when
    Newton finds no equilibrium at all (the failure is cached too).
    """
    import barhinge as bh
    from barhinge.errors import SolverDidNotConvergeError

    sc = bh.Scene(_mesh(scene), percent=percent)
    try:
        try:
            res = bh.fold(sc, solver="newton", tol=tol)
        except SolverDidNotConvergeError:
            res = bh.fold(sc, solver="newton")
    except SolverDidNotConvergeError as exc:
        return None, float("nan"), f"{type(exc).__name__}: {exc}"
    return res, float(res.info["residual"]), None


def _thin(rows: list[dict], keep: int) -> list[dict]:
    """At most ``keep`` rows, log-spaced in index, always the first and the last."""
    if len(rows) <= keep:
        return rows
    idx = np.unique(np.geomspace(1, len(rows), keep).astype(int) - 1)
    return [rows[i] for i in idx] + ([rows[-1]] if idx[-1] != len(rows) - 1 else [])


def compute_point(point: dict) -> dict:
    """Run one solver variant on one scene; checkpoints, times to the thresholds, how it ended."""
    import barhinge as bh

    mesh = _mesh(point["scene"])
    ref, ref_res, ref_failure = _reference(point["scene"], point["percent"], point["reference_tol"])
    name, preset, opts = VARIANTS[point["solver"]]
    if "max_steps" in point:
        opts = {**opts, "max_steps": point["max_steps"]}
    scene = bh.Scene(mesh, stiffness=bh.OrigamiSimulator(**preset), percent=point["percent"])
    if ref is None:  # no equilibrium to measure angles against: record time and residual only
        flat = mesh.vertices_3d
        comp = bh.compare_solvers(scene, flat, solvers=[name], options={name: dict(opts)},
                                  max_time=point["max_time_s"])
    else:
        comp = bh.compare_solvers(scene, ref, solvers=[name], options={name: dict(opts)},
                                  stop_error=point["stop_error"], max_time=point["max_time_s"])
    rows = [r for r in comp.solver_rows(name) if r["t"] == 1.0]  # Newton: target-percent iterates only
    if ref is None:
        rows = [{**r, "fold_error": None} for r in rows]
    times = {}
    for e in THRESHOLDS:
        hit = next((r["time"] for r in rows if ref is not None and r["fold_error"] <= e), None)
        times[f"{e:g}"] = hit
    last = rows[-1] if rows else None
    finite = all((ref is None or math.isfinite(r["fold_error"])) and math.isfinite(r["residual"]) for r in rows)
    from barhinge.solvers.relax import DEFAULT_METHOD

    return {
        "scene": point["scene"], "solver": point["solver"], "vertices": mesh.n_vertices,
        "relax_method": DEFAULT_METHOD if name == "relax" else None,
        "finished": comp.finished[name], "finite": finite, "reference_residual": ref_res,
        "reference_failure": ref_failure,
        "time_to": times,
        "final": last,
        "min_fold_error": min((r["fold_error"] for r in rows), default=None) if ref is not None else None,
        "rows": _thin(rows, point["stored_rows"]),
        "n_rows": len(rows),
    }


#: Outcomes of one run, and of a run judged on whether it reached an accuracy (module doc).
RUN_OUTCOMES = ("converged", "out_of_budget", "diverged", "project_error", "crash")
REACH_OUTCOMES = ("reached", "converged_short", "out_of_budget", "diverged", "project_error", "crash")


def run_outcome(r: dict) -> str:
    """How a run ended: converged, out_of_budget, diverged, project_error or crash (module doc)."""
    why = str(r["finished"])
    if not r["finite"]:
        return "crash"
    if why in ("target", "converged"):
        return "converged"
    if why == "budget":
        return "out_of_budget"
    return "diverged" if why.startswith("diverged") else "project_error"


def reach_outcome(r: dict, threshold: str) -> str:
    """``reached`` if the run got to fold-angle error ``threshold`` (a key of ``time_to``), else how it ended."""
    if r["time_to"][threshold] is not None:
        return "reached"
    out = run_outcome(r)
    return "converged_short" if out == "converged" else out


def _count(outcomes, names=RUN_OUTCOMES) -> dict[str, int]:
    outcomes = list(outcomes)
    return {o: outcomes.count(o) for o in names}


def run(config: dict, map_points) -> dict:
    """Every scene x solver; the table of times to threshold and the claims."""
    res = map_points(compute_point, points(config))
    table = {}
    for r in res:
        table.setdefault(r["scene"], {})[r["solver"]] = r["time_to"]
    # fastest variant to each threshold per scene
    fastest = {}
    for scene, by in table.items():
        fastest[scene] = {}
        for e in THRESHOLDS:
            k = f"{e:g}"
            cands = [(t[k], s) for s, t in by.items() if t[k] is not None]
            fastest[scene][k] = min(cands)[1] if cands else None
    for r in res:
        r["outcome"] = run_outcome(r)
    confirm = {r["scene"]: r for r in map_points(compute_point, reference_points(config))}
    agreement = config["reference_agreement"]
    confirmed = {scene: r["min_fold_error"] is not None and r["min_fold_error"] <= agreement
                 for scene, r in confirm.items()}
    dropped = {scene: _drop_reason(r, agreement) for scene, r in confirm.items() if not confirmed[scene]}
    repeats = map_points(compute_point, repeat_points(config, [s for s, ok in confirmed.items() if ok]))
    # the time to each threshold of every run of a (scene, solver): the sweep's first, then the repeats
    runs_of = {(r["scene"], r["solver"]): [r["time_to"]] for r in res}
    for r in repeats:
        runs_of[(r["scene"], r["solver"])].append(r["time_to"])
    speedups = {}  # tuned explicit against the peer preset, where both reach 1e-3 rad (the sweep's run)
    for scene, by in table.items():
        a, b = by.get("explicit_peer", {}).get("0.001"), by.get("explicit_tuned", {}).get("0.001")
        if a is not None and b is not None and confirmed[scene]:
            speedups[scene] = a / b
    budget = f"{fmt(config['max_time_s'])} s"
    claims = [
        Claim.robustness(
            "no_silent_nan", _count(r["outcome"] for r in res), acceptable=[o for o in RUN_OUTCOMES if o != "crash"],
            text="every checkpoint of every run has a finite residual and fold-angle error; a run ends "
                 "converged, out of its time budget, diverged or with a project error (outcomes per run)"),
    ]
    for solver, e in (("newton", "1e-09"), ("relax", "1e-06")):
        mine = [r for r in res if r["solver"] == solver]
        if mine:
            claims.append(Claim.robustness(
                f"{solver}_reaches_{e.replace('e-0', 'e-')}",
                _count((reach_outcome(r, e) if confirmed[r["scene"]] else UNCONFIRMED for r in mine),
                       (*REACH_OUTCOMES, UNCONFIRMED)),
                acceptable=("reached", UNCONFIRMED),
                text=f"{'Newton' if solver == 'newton' else 'relaxation (the relax solver default method)'} "
                     f"reaches {float(e):g} rad on every scene whose reference an explicit run confirmed, "
                     f"before its run ends: the {budget} time budget, its own step limit or tolerance "
                     "(outcomes per scene say which ended each run that did not reach it; "
                     f"{UNCONFIRMED}: the scene is dropped, see the report)"))
    claims += _timing_claims(config, runs_of, confirmed)
    return {"runs": res, "time_to": table, "fastest": fastest, "tuned_speedup_1e-3": speedups,
            "static_speedup_1e-6": static_speedups(table),
            "reference_check": {s: {"confirmed": confirmed[s], "min_fold_error": r["min_fold_error"],
                                    "final": r["final"], "finished": r["finished"],
                                    "dropped_because": dropped.get(s)} for s, r in confirm.items()},
            "timing_runs": {f"{k[0]}|{k[1]}": v for k, v in runs_of.items()},
            "disclosures": list(DISCLOSURES), "claims": claims}


#: Outcome of a run on a scene whose reference no independent run confirmed (dropped from claims).
UNCONFIRMED = "reference_unconfirmed"


def _drop_reason(r: dict, agreement: float) -> str:
    """Why a scene is dropped: what the confirming explicit run reached instead of the reference."""
    fin = r["final"] or {}
    return (f"the explicit run ({_STYLE[CONFIRMING_VARIANT][1]}) came no closer than "
            f"{fmt(r['min_fold_error'], 3)} rad to Newton's equilibrium (needed: {fmt(agreement)} rad) and "
            f"ended {r['finished']} at residual {fmt(fin.get('residual'), 3)}, fold-angle distance "
            f"{fmt(fin.get('fold_error'), 3)} rad: " + _branch_words(r))


def _branch_words(r: dict) -> str:
    """Where the confirming run ended: in another equilibrium, near one, or nowhere yet."""
    residual = (r["final"] or {}).get("residual")
    if run_outcome(r) == "converged":
        return "another equilibrium of a multistable pattern"
    if residual is not None and residual <= 1e-6:  # forces nearly balanced, the angles far away
        return "near another equilibrium of a multistable pattern when its budget ran out"
    return "not converged within its budget"


def _timing_claims(config: dict, runs_of: dict, confirmed: dict) -> list[Claim]:
    """The project's timing goals, each judged on the repeated runs of every confirmed scene."""
    n = config["timing_repeats"]
    scenes = [s for s in config["scenes"] if confirmed[s]]
    budget = config["max_time_s"]
    claims = []

    def t(scene, solver, key, i):
        runs = runs_of.get((scene, solver))
        return runs[i][key] if runs and i < len(runs) else None

    if all(v in config["solvers"] for v in ("explicit_peer", "explicit_tuned")):
        tuned = []
        for i in range(n):
            ratios = [t(s, "explicit_peer", "0.001", i) / t(s, "explicit_tuned", "0.001", i) for s in scenes
                      if t(s, "explicit_peer", "0.001", i) is not None and t(s, "explicit_tuned", "0.001", i)]
            tuned.append(min(ratios, default=math.nan))
        claim = Claim.timing(
            "tuned_explicit_faster", tuned, 1.0, higher_is_better=True,
            text="explicit dynamics with dt factor 2.0 and damping 0.2 reach 1e-3 rad sooner than the peer "
                 "preset on every confirmed scene where both reach it (per run: the smallest speed-up)")
        claims.append(claim if scenes else claim.not_checked("no scene's reference was confirmed"))
    static = [v for v in STATIC_VARIANTS if v in config["solvers"]]
    if static and "explicit_peer" in config["solvers"]:
        ratios = []
        for i in range(n):
            per_scene = []
            for s in scenes:
                fast = [x for x in (t(s, v, "1e-06", i) for v in static) if x is not None]
                slow = t(s, "explicit_peer", "1e-06", i)
                # an explicit run short of 1e-6 rad counts with the lower bound budget / static time
                per_scene.append((slow if slow is not None else budget) / min(fast) if fast else 0.0)
            ratios.append(min(per_scene, default=math.nan))
        claim = Claim.timing(
            "static_speedup_1e-6", ratios, STATIC_SPEEDUP_GOAL, higher_is_better=True,
            text=f"the fastest static solver (relax or Newton) reaches 1e-6 rad at least "
                 f"{fmt(STATIC_SPEEDUP_GOAL)}x sooner than the explicit solver with the peer preset on every "
                 "confirmed scene (per run: the smallest speed-up; an explicit run short of 1e-6 rad within "
                 f"its {fmt(budget)} s counts with its lower bound)")
        claims.append(claim if scenes else claim.not_checked("no scene's reference was confirmed"))
    if "box_pleat_pyramid" in scenes and "newton" in config["solvers"]:
        times = [t("box_pleat_pyramid", "newton", "1e-06", i) for i in range(n)]
        claims.append(Claim.timing(
            "box_pleat_newton_s", [math.inf if x is None else x for x in times], BOX_PLEAT_GOAL_S,
            text=f"Newton reaches 1e-6 rad on the 51 x 51 box-pleated pyramid within {fmt(BOX_PLEAT_GOAL_S)} s "
                 "of solver time"))
    return claims


def static_speedups(table: dict) -> dict:
    """Per scene: the fastest static variant to 1e-6 rad and its speed-up over the peer-preset explicit run.

    ``{scene: {"static": name or None, "static_s": s or None, "explicit_s": s or None,
    "speedup": explicit_s / static_s or None}}``; the speed-up is None where either did not
    reach 1e-6 rad (then the explicit run's time budget bounds it from below, see the report).
    """
    out = {}
    for scene, by in table.items():
        cands = [(by[v]["1e-06"], v) for v in STATIC_VARIANTS if v in by and by[v]["1e-06"] is not None]
        t_static, name = min(cands) if cands else (None, None)
        t_exp = by.get("explicit_peer", {}).get("1e-06")
        ratio = t_exp / t_static if t_static and t_exp is not None else None
        out[scene] = {"static": name, "static_s": t_static, "explicit_s": t_exp, "speedup": ratio}
    return out


_STYLE = {"explicit_peer": ("C0", "explicit (peer)"), "explicit_tuned": ("C1", "explicit (tuned)"),
          "relax": ("C2", "relax"), "newton": ("C3", "Newton")}


def _front(runs: list[dict]) -> tuple[list[float], list[float]]:
    """Lower envelope of fold error against time over all solvers' checkpoints."""
    pts = sorted((r["time"], r["fold_error"]) for run in runs for r in run["rows"]
                 if r["time"] > 0 and r["fold_error"] is not None)
    ts, es, best = [], [], math.inf
    for t, e in pts:
        if e < best:
            best = e
            ts.append(t)
            es.append(e)
    return ts, es


def _cell_text(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")[:200]


def report(doc: dict, out_dir: Path) -> None:
    """Pareto plot per scene, the reference check and the table of times to threshold."""
    r = doc["result"]
    runs = r["runs"]
    figures = _pareto_figures(runs, out_dir)
    lines = ["| scene | solver | to 1e-3 rad (s) | to 1e-6 rad (s) | to 1e-9 rad (s) | final error (rad) | "
             "final residual | outcome | ended |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for x in runs:
        t = x["time_to"]
        cell = [fmt(t[k], 3) if t[k] is not None else "-" for k in ("0.001", "1e-06", "1e-09")]
        fin = x["final"] or {}
        why = str(x["finished"]).replace("|", "\\|")[:120]
        lines.append(f"| {x['scene']} | {_STYLE[x['solver']][1]} | {' | '.join(cell)} | "
                     f"{fmt(fin.get('fold_error'), 3)} | {fmt(fin.get('residual'), 3)} | "
                     f"{x.get('outcome') or run_outcome(x)} | {why} |")
    fast = ["| scene | fastest to 1e-3 | fastest to 1e-6 | fastest to 1e-9 |", "| --- | --- | --- | --- |"]
    for scene, by in r["fastest"].items():
        fast.append(f"| {scene} | " + " | ".join(_STYLE[by[k]][1] if by[k] else "none"
                                                 for k in ("0.001", "1e-06", "1e-09")) + " |")
    notes = _notes(runs)
    goals = _speedup_table(r, doc["config"]["max_time_s"])
    cfg = doc["config"]
    checks = r.get("reference_check", {})
    ref_lines = [
        f"The reference of each scene is Newton's equilibrium at a relative residual of {fmt(cfg['reference_tol'])}, "
        f"the solver under test for `newton_reaches_1e-9`; it is accepted only where an independent run, explicit "
        f"dynamics with the tuned preset from the flat sheet (no Newton or relax code), converges to within "
        f"{fmt(cfg.get('reference_agreement'))} rad of it in fold angle.  Claims are judged on confirmed scenes; "
        "a dropped scene stays in the tables below, its errors measured against an unconfirmed reference.", "",
        "| scene | confirmed | closest explicit approach (rad) | explicit run ended | dropped because |",
        "| --- | --- | --- | --- | --- |"]
    for scene, c in checks.items():
        ref_lines.append(f"| {scene} | {'yes' if c['confirmed'] else 'no'} | {fmt(c['min_fold_error'], 3)} | "
                         f"{_cell_text(c['finished'])} | {_cell_text(c['dropped_because'] or '-')} |")
    body = (
        "## Reference\n\n" + "\n".join(ref_lines) + "\n\n"
        f"Fold percent {fmt(cfg['percent'])}, Origami Simulator preset; each run stops at a fold-angle "
        f"error of {fmt(cfg['stop_error'])} rad, at its own convergence or after {fmt(cfg['max_time_s'])} s of "
        "solver time. '-' = not reached. Serial, single-threaded, on a machine shared with other jobs: "
        "timings are noisy, compare within a scene.\n\n"
        "## Time to fold-angle accuracy\n\n" + "\n".join(lines) + "\n\n"
        "## Fastest solver\n\n" + "\n".join(fast) + "\n\n"
        "## Static against explicit\n\n"
        "The project's goals, judged on repeated runs in the claims above (`static_speedup_1e-6`, "
        "`box_pleat_newton_s`): the best static solver reaches 1e-6 rad "
        f"{fmt(STATIC_SPEEDUP_GOAL)}x sooner than the explicit solver with the peer preset on every confirmed "
        f"scene, and Newton folds the 51 x 51 box pleat in under {fmt(BOX_PLEAT_GOAL_S)} s.  The table shows the "
        "sweep's run.\n\n"
        + "\n".join(goals) + "\n"
        + ("\n## Notes\n\n" + "\n".join(notes) + "\n" if notes else "")
    )
    write_report_md(out_dir, doc, body, figures)


def _pareto_figures(runs: list, out_dir: Path) -> list[tuple[str, str]]:
    """One figure per scene: fold-angle error and residual against solver time ((file, caption) pairs)."""
    scenes = list(dict.fromkeys(x["scene"] for x in runs))
    figures = []
    for scene in scenes:
        mine = [x for x in runs if x["scene"] == scene]
        fig, (ax1, ax2) = new_figure(1, 2)
        for x in mine:
            color, label = _STYLE[x["solver"]]
            t = [max(row["time"], 1e-5) for row in x["rows"]]
            if x.get("reference_failure") is None:
                ax1.loglog(t, [max(row["fold_error"], 1e-16) for row in x["rows"]], "-", color=color, label=label)
            ax2.loglog(t, [max(row["residual"], 1e-16) for row in x["rows"]], "-", color=color, label=label)
        ts, es = _front(mine)
        if ts:
            ax1.loglog(ts, es, "k:", lw=1.5, label="Pareto front")
        for e in THRESHOLDS:
            ax1.axhline(e, color="0.8", lw=0.6)
        ax1.set_xlabel("solver time (s)")
        ax1.set_ylabel("max fold-angle error (rad)")
        ax2.set_xlabel("solver time (s)")
        ax2.set_ylabel("relative residual")
        ax1.set_title(f"{scene} ({mine[0]['vertices']} vertices)", fontsize=8)
        ax1.legend(fontsize=6)
        figures.append((save_figure(fig, out_dir, f"pareto_{scene}.png"),
                        f"{scene}: fold-angle error and residual against solver time"))
    return figures


def _notes(runs: list) -> list[str]:
    """Notes on runs whose residual and fold-angle error tell different stories, and on failed references."""
    notes = []
    for x in runs:
        fin = x["final"] or {}
        if x.get("reference_failure"):
            continue
        if fin.get("residual", 1.0) <= 1e-4 and fin.get("fold_error", 0.0) > 1e-2:
            notes.append(f"- {x['scene']}, {_STYLE[x['solver']][1]}: residual {fmt(fin['residual'], 2)} but "
                         f"fold-angle error {fmt(fin['fold_error'], 3)} rad: near an equilibrium other than "
                         "the reference, or still creeping along a soft mode.")
        elif x["time_to"]["1e-09"] is None and x["finished"] == "converged":
            notes.append(f"- {x['scene']}, {_STYLE[x['solver']][1]}: met its residual tolerance at a fold-angle "
                         f"error of {fmt(fin.get('fold_error'), 3)} rad (the tolerance is on forces, not angles).")
    failed_refs = {x["scene"]: x["reference_failure"] for x in runs if x.get("reference_failure")}
    for scene, msg in failed_refs.items():
        notes.insert(0, f"- {scene}: the Newton reference failed ({msg[:300]}); its runs record time and "
                        "residual only, no fold-angle error.")
    return notes


def _speedup_table(r: dict, budget: float) -> list[str]:
    """The table of the best static solver's time to 1e-6 rad against the explicit one's (Markdown lines).

    ``budget``: the explicit run's time limit (s), a bound on the speed-up where it did not get there.
    """
    goals = ["| scene | best static to 1e-6 rad | its time (s) | explicit (peer) time (s) | speed-up | goal |",
             "| --- | --- | --- | --- | --- | --- |"]
    for scene, g in r.get("static_speedup_1e-6", static_speedups(r["time_to"])).items():
        if g["speedup"] is not None:
            ratio = f"{fmt(g['speedup'], 3)}x"
        elif g["static_s"] is not None:  # the explicit run did not get there within its budget
            ratio = f"> {fmt(budget / g['static_s'], 3)}x (explicit not there in {fmt(budget)} s)"
        else:
            ratio = "-"
        goal = f">= {fmt(STATIC_SPEEDUP_GOAL)}x"
        if scene == "box_pleat_pyramid":
            t_newton = r["time_to"][scene].get("newton", {}).get("1e-06")
            goal += f"; Newton {fmt(t_newton, 3) if t_newton is not None else '-'} s (goal < {fmt(BOX_PLEAT_GOAL_S)} s)"
        goals.append(f"| {scene} | {_STYLE[g['static']][1] if g['static'] else 'none'} | "
                     f"{fmt(g['static_s'], 3) if g['static_s'] is not None else '-'} | "
                     f"{fmt(g['explicit_s'], 3) if g['explicit_s'] is not None else '-'} | {ratio} | {goal} |")
    return goals
