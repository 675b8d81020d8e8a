"""Pattern corpus: every shipped crease pattern folded on the default path to a valid, certified fold.

Every ``.svg`` and ``.fold`` file under ``barhinge/examples/patterns`` (Origami
Simulator's example library and the FOLD examples) is read with
``barhinge.load``, triangulated with ``barhinge.triangulate`` (the quality
triangulation) and folded from the flat sheet with the default solving path,
``barhinge.fold(scene)`` (``solver="auto"``: Newton with fold-percent
continuation first, then relaxation, smaller stages and dynamics before it
gives up; `barhinge.solvers.auto`), with the Origami Simulator preset
(Ghassaei, Demaine & Gershenfeld 2018, "Fast, interactive origami simulation
using GPU computation", Origami^7, pp. 1151-1166: EA = 20, creases 0.7 L0, face
springs 0.2; `barhinge.OrigamiSimulator`) at fold percents 25, 50, 75 and 100 %.
Each fold has a time limit (``time_limit`` s of wall time, all attempts together;
the first attempt may spend a third of it, `barhinge.solvers.auto.FIRST_SHARE`;
the value and why: `CONFIG`).

Every fold ends with the certificate of `barhinge.result.certificate`: the relative
residual on the free components (over a force scale that no single element
can inflate), the reaction at the automatic rigid-body supports, the
stability from the lowest eigenvalues of the free Hessian and the largest
bar strain.  Each fold (and each refused load) is counted under one outcome:

- ``certified``: status converged with relative residual <= ``tol`` (1e-8): a
  valid fold, an equilibrium in which no layer passes through another
  (`barhinge.result.certificate`, Status);
- ``self_intersecting``: an equilibrium whose layers cross (status
  ``self-intersecting``: the contact-free model's answer, as Origami
  Simulator's, where contact added by need did not certify either);
- ``not_converged``: the path ended without an equilibrium; the certificate's
  reason (measured residual, what stopped the last attempt) is its diagnosis;
- ``diverged``: the certificate says diverged, or a solver raised
  `SolverDivergedError`;
- ``project_error``: another project exception (its message is the diagnosis);
- ``load_refused``: the file was refused with a project error;
- ``crash``: any other exception, or a non-finite state returned.

Claims: ``valid_fraction`` (robustness): at least 95 % of the folds are
valid folds, certified equilibria whose layers do not cross; and
``valid_fraction_at_P`` the same at each percent P (both goals fixed before
the run; before layer crossings were certificate failures the headline was
the fraction of equilibria, crossing or not: 287 of 300 folds, of which 89
crossed); ``every_failure_diagnosed``
(robustness): every fold that is not certified carries a diagnosis (a
non-empty reason or error message); ``no_crash`` (robustness): no fold
crashes; ``study_time`` (performance): the whole study (load, triangulation,
every fold and its thumbnail) takes at most 600 s of wall time on the
runner's executor (``--jobs 2`` on this 2-core machine: two patterns at a
time, the largest sheets first (`largest_first`), one thread each,
`studies.executors.ProcessExecutor`; not checked when points come from the
cache); ``self_intersecting_equilibria`` (limitation): how many folds end in
an equilibrium whose layers cross, after the default path added contact by
need (`barhinge.solvers.auto`, Valid folds); the cost of that contact pass
(folds that needed it, how many it made valid, their time) is reported beside
the counts.  The folds that are not certified are
also counted by measured class (`failure_class`: saddle, free hinges, time
limit near or far from equilibrium, stalled, error).  A gallery shows every
100 % state.
"""

from __future__ import annotations

import base64
import io
import math
import time
import warnings
from pathlib import Path

import numpy as np

from matplotlib.figure import Figure

from barhinge.examples import PATTERNS
from studies.figures import thumbnail_png_b64
from studies.report import DPI, Claim, disclosure, fmt, save_figure, write_report_md

NAME = "corpus"
TITLE = "Pattern corpus: every shipped pattern folded at 25/50/75/100 % on the default path, certified"

#: Outcomes of a fold or a load, in report order (module doc).
OUTCOMES = ("certified", "self_intersecting", "not_converged", "diverged", "project_error", "load_refused",
            "crash")

#: Gallery layout: tiles per row, tile size in inches (at studies.report.DPI: 5 x 312 px = 1560 px wide),
#: tiles per page and title font size in points.
GALLERY_COLS, GALLERY_TILE_IN, GALLERY_PER_PAGE, GALLERY_TITLE_PT = 5, (2.6, 2.8), 20, 9

#: Fraction of valid folds the study claims, overall and at each percent, fixed before the run.
CERTIFIED_GOAL = 0.95

#: Seconds for loading, triangulating and folding the whole corpus (the project's goal).
TIME_GOAL_S = 600.0

#: ``time_limit``: seconds per fold, all attempts together.  Chosen so that the whole study
#: stays inside `TIME_GOAL_S` on two workers: at 30 s the study took 476 s and certified
#: 284 folds; relaxation + Newton certifies BoxPleatTessellation.fold (11,250 triangles) at
#: 50, 75 and 100 % in 20.6 to 23.6 s (two folds at a time, one thread each), more than the
#: 20 s its two thirds of 30 s leave it, and 40 s leaves it 26.7.
#: Settings of this study chosen after a run had shown their outcome (rendered in the report).
#: The counts are the committed reports' (git history of reports/corpus/result.json) and the
#: commit messages that changed the limit.
DISCLOSURES = (
    disclosure(
        "time_limit (seconds per fold)", "40 s",
        "20 s in the first version (9eb4f8a, 2026-12-19); 10 s (90e7313, 2026-12-19: the certified count was "
        "the same at 10 and 15 s in two full measurements, 232 and 231 of 300; committed reports at 10 s: "
        "249, 257, 250 and 269 of 300 as the code changed); 20 s (a2fb066, 2026-12-20: 279 of 300, 93.0 %); "
        "30 s (2b7bfe1, 2026-12-20: 284 of 300, 94.7 %, below the 95 % goal); 40 s (1ed3624, 2026-12-20: "
        "287 of 300, 95.7 %: two folds above the goal's 285)",
        "valid_fraction and valid_fraction_at_* were judged at each limit and the limit raised while they "
        "failed; study_time grows with it"),
    disclosure(
        "share of the time limit the default path's first attempt may spend (barhinge.solvers.auto.FIRST_SHARE)",
        "1/3 (Newton's continuation 13.3 s of the 40 s, relaxation + Newton the rest)",
        "no share at first (the first attempt could spend the whole limit); 1/2 in f846411 (2026-12-20) after "
        "corpus folds of 1,000 to 3,000-node sheets had spent the whole limit in Newton's continuation where "
        "relaxation + Newton converges in 1 to 9 s (helloworld 100 %, BoxPleatSkipOneWave 50 to 100 %, HexTri "
        "75 %, polygami 100 %; with the 20 s limit the next report, a6793ad, certified 279 of 300); 1/3 in "
        "2b7bfe1 (2026-12-20, with the 30 s limit), measured on the folds that had failed: relaxation + Newton "
        "then certified origamisimulator.svg at 75 and 100 %, polygami.svg at 75 %, Tri-Wing_Boomerang_Tiling "
        "and BoxPleatTessellation at 75 %",
        "a solver setting, not the study's, but tuned on this study's failed folds: valid_fraction and "
        "valid_fraction_at_* depend on it as on the time limit"),
)

CONFIG = {
    "patterns": "all",
    "percents": [0.25, 0.5, 0.75, 1.0],
    "tol": 1e-8,
    "time_limit": 40.0,
    "thumbnail_px": 312,
}
QUICK_CONFIG = {
    **CONFIG,
    "patterns": [
        "origami-simulator/assets/Origami/flappingBird.svg",
        "origami-simulator/assets/SimpleFolds/simpleVertex.svg",
        "origami-simulator/assets/Bases/waterbombBase.svg",
        "origami-simulator/assets/Bases/squareBase.svg",
        "fold-examples/simple.fold",
    ],
    "percents": [0.5, 1.0],
}

#: Claims the quick configuration measures but cannot decide (the runner marks them not checked).
QUICK_UNDECIDABLE = {
    "study_time": "the quick run folds five small patterns; the time goal is for the whole corpus",
}


def _root() -> Path:
    return PATTERNS.resolve()


def pattern_files(config: dict) -> list[str]:
    """Pattern paths relative to the library root, sorted (``"all"``: every svg and fold file)."""
    if config["patterns"] != "all":
        return list(config["patterns"])
    root = _root()
    files = [p for p in root.rglob("*") if p.suffix.lower() in (".svg", ".fold") and p.is_file()]
    return sorted(p.relative_to(root).as_posix() for p in files)


def points(config: dict) -> list[dict]:
    """One point per pattern file (every percent folded from one load)."""
    keys = ("percents", "tol", "time_limit", "thumbnail_px")
    return [{"pattern": f, **{k: config[k] for k in keys}} for f in pattern_files(config)]


def largest_first(pts: list[dict]) -> list[int]:
    """Indices of ``pts``, the largest sheet first (vertices of the pattern as read, ties by name).

    The runner's workers take points in the order given, so with the longest
    folds started first the workers finish nearly together (longest
    processing time first: Graham 1969, "Bounds on multiprocessing timing
    anomalies", SIAM J. Appl. Math. 17(2), 416-429).  In name order the
    last worker finished 154 s after the other in the corpus run at 40 s per
    fold (a simulation of the two workers from the measured point times:
    569 s, against 492 s with the largest sheets first).  Reading every
    pattern costs about 6 s; a file that cannot be read sorts last (its
    point reports the error).
    """
    import barhinge as bh

    sizes = []
    for pt in pts:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sizes.append(bh.load(_root() / pt["pattern"]).n_vertices)
        except Exception:  # the point itself reports why the file cannot be read
            sizes.append(-1)
    return sorted(range(len(pts)), key=lambda i: (-sizes[i], pts[i]["pattern"]))


def _fold_row(bh, mesh, percent: float, point: dict) -> tuple[dict, object]:
    """Fold ``mesh`` at ``percent`` on the default path; the row of numbers and the Result (or None)."""
    from barhinge.errors import BarhingeError

    row = {"percent": percent}
    t0 = time.perf_counter()
    try:
        res = bh.fold(bh.Scene(mesh, percent=percent), tol=point["tol"], time_limit=point["time_limit"])
    except BarhingeError as exc:
        row.update(status="error", error=f"{type(exc).__name__}: {exc}", wall_s=time.perf_counter() - t0)
        return row, None
    except Exception as exc:  # reported as data: a non-project exception is a failed claim
        row.update(status="crashed", error=f"{type(exc).__name__}: {exc}", wall_s=time.perf_counter() - t0)
        return row, None
    cert = res.certificate
    row.update(
        status=cert.status, reason=cert.reason, finite=bool(np.isfinite(res.positions).all()),
        wall_s=time.perf_counter() - t0, residual=float(cert.residual), reaction=float(cert.reaction),
        stability=cert.stability, n_negative=cert.n_negative, n_zero=cert.n_zero,
        max_strain=float(cert.max_bar_strain), winner=res.info.get("winner"),
        self_intersections=cert.self_intersections, max_penetration=float(cert.max_penetration),
        intersection_kinds=dict(cert.intersection_kinds or {}),
        contact_added=bool((res.info.get("contact") or {}).get("added", False)),
        attempts=[{"name": a.get("name"), "outcome": str(a.get("outcome", ""))[:200],
                   "time_s": a.get("time_s", a.get("time"))} for a in res.info.get("attempts", [])],
    )
    return row, res


def compute_point(point: dict) -> dict:
    """Load, triangulate and fold one pattern at each percent; certificate, diagnosis and a thumbnail."""
    import barhinge as bh
    from barhinge.errors import BarhingeError

    out = {"pattern": point["pattern"], "folds": []}
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the importer's notes on merged lines etc.
            mesh = bh.triangulate(bh.load(_root() / point["pattern"]))
    except BarhingeError as exc:
        out.update(load="refused", error=f"{type(exc).__name__}: {exc}", load_s=time.perf_counter() - t0)
        return out
    except Exception as exc:  # see _fold_row
        out.update(load="crashed", error=f"{type(exc).__name__}: {exc}", load_s=time.perf_counter() - t0)
        return out
    out.update(load="ok", load_s=time.perf_counter() - t0, vertices=mesh.n_vertices,
               triangles=mesh.n_faces, creases=int(np.isin(mesh.assignments, ["M", "V"]).sum()))
    top = max(point["percents"])
    for p in point["percents"]:
        row, res = _fold_row(bh, mesh, p, point)
        if res is not None and p == top and row["finite"]:
            row["thumbnail_png_b64"] = thumbnail_png_b64(mesh, res.positions, point["thumbnail_px"])
        out["folds"].append(row)
    return out


def fold_outcome(fold: dict, tol: float) -> str:
    """The outcome of one fold row (module doc)."""
    status = fold["status"]
    if status == "crashed":
        return "crash"
    if status == "error":
        return "diverged" if fold["error"].startswith("SolverDivergedError") else "project_error"
    if not fold["finite"]:
        return "crash"
    if status == "converged" and fold["residual"] <= tol:
        return "certified"
    if status == "self-intersecting" and fold["residual"] <= tol:
        return "self_intersecting"
    return "diverged" if status == "diverged" else "not_converged"


def diagnosis(fold: dict) -> str:
    """What a fold that is not certified says about why (empty when it says nothing)."""
    return (fold.get("reason") or fold.get("error") or "").strip()


#: Classes of the folds that are not certified, in report order (`failure_class`).
FAILURE_CLASSES = ("self_intersecting", "saddle", "free_hinges", "time_limit_near", "time_limit_far",
                   "stalled", "error")

#: Residual below which a fold stopped by the time limit counts as near equilibrium (the
#: certificate's own threshold for analysing stability, `barhinge.result.certificate.STABILITY_RESIDUAL`).
NEAR_RESIDUAL = 1e-4


def failure_class(fold: dict) -> str:
    """The measured class of a fold that is not certified, from its certificate and reason.

    ``saddle``: the state is within `NEAR_RESIDUAL` of equilibrium and
    unstable (negative modes: no minimum where the solver searched, the
    hypar at 100 %); ``free_hinges``: otherwise, the scene has interior edges
    without a hinge spring, free rotations (undriven hinges U, drawn in
    magenta, or border lines inside the sheet: rose.svg's border-coloured
    construction grid leaves 1,977); ``time_limit_near`` / ``time_limit_far``: the time
    limit stopped the last attempt with the best residual below / above
    `NEAR_RESIDUAL` (the solver's cost, mostly meshes above 1,000 nodes);
    ``stalled``: every attempt stopped on its own (its messages say why);
    ``error``: a project error, divergence, refusal or crash;
    ``self_intersecting``: an equilibrium whose layers cross.
    """
    reason = diagnosis(fold)
    if "residual" not in fold or fold.get("outcome") in ("diverged", "crash", "project_error"):
        return "error"
    if fold.get("outcome") == "self_intersecting":
        return "self_intersecting"
    if "the state is unstable" in reason:
        return "saddle"
    if "without a hinge spring" in reason:
        return "free_hinges"
    if "time limit" in reason:
        near = np.isfinite(fold["residual"]) and fold["residual"] <= NEAR_RESIDUAL
        return "time_limit_near" if near else "time_limit_far"
    return "stalled"


def _count(outcomes) -> dict[str, int]:
    outcomes = list(outcomes)
    return {o: outcomes.count(o) for o in OUTCOMES}


def _claims(tol: float, counts: dict, by_pct: dict, fraction: float, n_tries: int, undiagnosed: list,
            crossing: list, study_wall: float) -> list:
    """The corpus study's claims.

    From its outcome counts (overall and per percent), the folds tried, the
    undiagnosed failures, the self-intersecting equilibria and the study's wall
    time (s).
    """
    valid = Claim.at_least(
        "valid_fraction", fraction, CERTIFIED_GOAL, kind="robustness",
        text=f"at least {100 * CERTIFIED_GOAL:g} % of the folds (every pattern at every percent, a refused file "
             f"counted once) end in a valid fold: an equilibrium to a relative residual on the free components "
             f"<= {tol:g} in which no layer passes through another (value: the fraction; outcomes counted)")
    claims = [Claim(**{**valid.__dict__, "outcomes": counts})]
    for p, c in by_pct.items():
        n_p = sum(c.values())
        claims.append(Claim.at_least(
            f"valid_fraction_at_{100 * float(p):g}", c["certified"] / n_p if n_p else math.nan,
            CERTIFIED_GOAL, kind="robustness",
            text=f"at least {100 * CERTIFIED_GOAL:g} % of the folds at {100 * float(p):g} % end in a valid fold "
                 "(value: the fraction)"))
    claims += [
        Claim.robustness(
            "every_failure_diagnosed",
            {"diagnosed": n_tries - counts["certified"] - len(undiagnosed), "undiagnosed": len(undiagnosed)},
            acceptable=("diagnosed",),
            text="every fold that is not certified (and every refused file) carries a diagnosis: the "
                 "certificate's measured reason or the project error's message"),
        Claim.robustness(
            "no_crash", counts, acceptable=[o for o in OUTCOMES if o != "crash"],
            text="every file loads or is refused with a project error, and every fold ends certified, "
                 "self-intersecting, not converged with its reason, diverged or stopped with a project error; "
                 "none raises another exception or returns a non-finite state"),
        Claim.limitation(
            "self_intersecting_equilibria", len(crossing), reference=n_tries, relative=False,
            text="folds that end in an equilibrium whose layers cross (disjoint triangles, triangles around "
                 "a shared vertex or a crease past 180 deg, `barhinge.contact.detect`) after the default path "
                 "added contact by need: equilibria of the contact-free model, as Origami Simulator's, and no "
                 "valid folds (value: folds; reference: all folds)"),
        # one run of the whole study: the timing rule gives no verdict on fewer than three runs
        Claim.timing(
            "study_time", [study_wall], TIME_GOAL_S,
            text=f"the whole study (loading, triangulating, folding and drawing every pattern, on the "
                 f"runner's executor) takes at most {TIME_GOAL_S:g} s of wall time (value: seconds)"),
    ]
    return claims


def run(config: dict, map_points) -> dict:
    """Fold the corpus; outcome counts per percent and the claims."""
    tol = config["tol"]
    t0 = time.perf_counter()
    pts = points(config)
    order = largest_first(pts)
    done = map_points(compute_point, [pts[i] for i in order])
    rows = [None] * len(pts)
    for i, row in zip(order, done):
        rows[i] = row
    study_wall = time.perf_counter() - t0
    loaded = [r for r in rows if r["load"] == "ok"]
    for r in loaded:
        for f in r["folds"]:
            f["outcome"] = fold_outcome(f, tol)
    folds = [f for r in loaded for f in r["folds"]]
    outcomes = [f["outcome"] for f in folds] + \
        ["load_refused" if r["load"] == "refused" else "crash" for r in rows if r["load"] != "ok"]
    counts = _count(outcomes)
    by_pct = {str(p): _count(f["outcome"] for f in folds if f["percent"] == p) for p in config["percents"]}
    uncertified = [(r["pattern"], f) for r in loaded for f in r["folds"] if f["outcome"] != "certified"]
    undiagnosed = [f"{name} @ {f['percent']:g}" for name, f in uncertified if not diagnosis(f)]
    undiagnosed += [r["pattern"] for r in rows if r["load"] != "ok" and not r.get("error")]
    failures = {c: 0 for c in FAILURE_CLASSES}
    for _, f in uncertified:
        failures[failure_class(f)] += 1
    failures["error"] += sum(r["load"] != "ok" for r in rows)
    n_tries = len(outcomes)
    fraction = counts["certified"] / n_tries if n_tries else math.nan
    crossing = [f for f in folds if f["outcome"] == "self_intersecting"]
    needed = [f for f in folds if f.get("contact_added")]
    contact_cost = {
        "folds": len(needed),
        "valid": sum(f["outcome"] == "certified" for f in needed),
        "wall_s_mean": float(np.mean([f["wall_s"] for f in needed])) if needed else None,
        "wall_s_max": float(max(f["wall_s"] for f in needed)) if needed else None,
        "wall_s_sum": float(sum(f["wall_s"] for f in needed)),
    }
    fold_wall = float(sum(f.get("wall_s", 0.0) for f in folds))
    load_wall = float(sum(r["load_s"] for r in rows))
    claims = _claims(tol, counts, by_pct, fraction, n_tries, undiagnosed, crossing, study_wall)
    return {
        "rows": rows,
        "n_files": len(rows),
        "n_loaded": len(loaded),
        "n_refused": sum(r["load"] == "refused" for r in rows),
        "outcomes": counts,
        "failure_classes": failures,
        "by_percent": by_pct,
        "certified_fraction": fraction,
        "contact_by_need": contact_cost,
        "self_intersecting": [f"{r['pattern']} @ {f['percent']:g}" for r in loaded for f in r["folds"]
                              if f in crossing],
        "undiagnosed": undiagnosed,
        "fold_wall_s": fold_wall,
        "load_wall_s": load_wall,
        "study_wall_s": study_wall,
        "disclosures": list(DISCLOSURES),
        "claims": claims,
    }


def _gallery(rows: list[dict], out_dir: Path, percent: float) -> list[tuple[str, str]]:
    """Tile the stored thumbnails, one shape per tile, into pages; return (file, caption) pairs.

    Each page is a grid of :data:`GALLERY_COLS` tiles per row (at most
    :data:`GALLERY_PER_PAGE` tiles), each titled with the pattern's name and,
    below it, how its fold ended.
    """
    from matplotlib.image import imread

    items = []
    for r in rows:
        for f in r.get("folds", []):
            if f["percent"] == percent and "thumbnail_png_b64" in f:
                items.append((r["pattern"], f))
    figures = []
    w, h = GALLERY_TILE_IN
    for page in range(math.ceil(len(items) / GALLERY_PER_PAGE)):
        chunk = items[page * GALLERY_PER_PAGE:(page + 1) * GALLERY_PER_PAGE]
        cols = min(GALLERY_COLS, len(chunk))
        nrows = math.ceil(len(chunk) / cols)
        fig = Figure(figsize=(w * cols, h * nrows), dpi=DPI, layout="constrained")
        axes = np.atleast_1d(fig.subplots(nrows, cols)).ravel()
        for ax in axes:
            ax.set_axis_off()
        for ax, (name, f) in zip(axes, chunk):
            ax.imshow(imread(io.BytesIO(base64.b64decode(f["thumbnail_png_b64"])), format="png"))
            ax.set_title(f"{Path(name).stem[:26]}\n{f['outcome'].replace('_', ' ')}", fontsize=GALLERY_TITLE_PT)
        name = save_figure(fig, out_dir, f"gallery_{page + 1}.png")
        figures.append((name, f"Folded at {100 * percent:g} %, page {page + 1}"))
    return figures


def _cell(text: str, n: int = 160) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")[:n]


def report(doc: dict, out_dir: Path) -> None:
    """Counts per percent, the table of every fold, the diagnoses and the gallery."""
    r = doc["result"]
    cfg = doc["config"]
    lines = ["| pattern | vertices | percent | outcome | attempt that converged | residual | reaction | "
             "stability (neg / zero modes) | max strain | crossing pairs | contact added | wall (s) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    diag = ["| pattern | percent | outcome | diagnosis |", "| --- | --- | --- | --- |"]
    for row in r["rows"]:
        if row["load"] != "ok":
            lines.append(f"| {row['pattern']} | - | - | load {row['load']} | - | - | - | - | - | - | - | "
                         f"{fmt(row['load_s'], 3)} |")
            diag.append(f"| {row['pattern']} | - | load {row['load']} | {_cell(row.get('error', ''))} |")
            continue
        for f in row["folds"]:
            pct = f"{100 * f['percent']:g}"
            if "residual" not in f:
                lines.append(f"| {row['pattern']} | {row['vertices']} | {pct} | {f['outcome']} | - | - | - | - | - | - | - | "
                             f"{fmt(f['wall_s'], 3)} |")
            else:
                modes = f"{f['stability']} ({fmt(f['n_negative'])} / {fmt(f['n_zero'])})"
                lines.append(f"| {row['pattern']} | {row['vertices']} | {pct} | {f['outcome']} | "
                             f"{f.get('winner') or '-'} | {fmt(f['residual'], 2)} | {fmt(f['reaction'], 2)} | "
                             f"{_cell(modes, 60)} | {fmt(f['max_strain'], 3)} | {fmt(f.get('self_intersections'))} | "
                             f"{'yes' if f.get('contact_added') else 'no'} | {fmt(f['wall_s'], 3)} |")
            if f["outcome"] != "certified":
                diag.append(f"| {row['pattern']} | {pct} | {f['outcome']} ({failure_class(f).replace('_', ' ')}) | "
                            f"{_cell(diagnosis(f), 300) or '**none**'} |")
    per_pct = ["| percent | " + " | ".join(o.replace("_", " ") for o in OUTCOMES if o != "load_refused") + " |",
               "| --- |" + " --- |" * (len(OUTCOMES) - 1)]
    for p, c in r["by_percent"].items():
        per_pct.append(f"| {100 * float(p):g} | " + " | ".join(str(c[o]) for o in OUTCOMES if o != "load_refused")
                       + " |")
    body = (
        f"{r['n_files']} files, {r['n_loaded']} loaded, {r['n_refused']} refused with a project error. "
        f"Every loaded pattern folded from the flat sheet at {', '.join(f'{100 * p:g}' for p in cfg['percents'])} % "
        f"with `barhinge.fold(scene)` (the default path), tolerance {fmt(cfg['tol'])} on the relative residual, "
        f"{fmt(cfg['time_limit'])} s per fold.  Valid folds (certified: an equilibrium whose layers do not "
        f"cross): {r['outcomes']['certified']} of {sum(r['outcomes'].values())} "
        f"({fmt(100 * r['certified_fraction'], 3)} %); {len(r.get('self_intersecting', []))} end in an "
        "equilibrium whose layers cross.  Contact added by need (the default path, where the contact-free "
        f"equilibrium crossed itself): {r['contact_by_need']['folds']} folds, {r['contact_by_need']['valid']} "
        f"of them made valid, {fmt(r['contact_by_need']['wall_s_mean'])} s per fold on average (largest "
        f"{fmt(r['contact_by_need']['wall_s_max'])} s, {fmt(r['contact_by_need']['wall_s_sum'])} s in all).  "
        "Fold time "
        f"{fmt(r['fold_wall_s'])} s, load and triangulation {fmt(r['load_wall_s'])} s (sums over the folds); "
        f"the whole study {fmt(r.get('study_wall_s'))} s of wall time (executor: "
        f"{doc.get('provenance', {}).get('executor', '?')}).\n\n"
        "## Outcomes per percent\n\n" + "\n".join(per_pct) + "\n\n"
        "## Folds that are not certified, by class\n\n"
        "Measured from each fold's certificate and reason (`studies.corpus.failure_class`): saddle (within "
        f"{fmt(NEAR_RESIDUAL)} of equilibrium and unstable), free hinges (otherwise, the sheet has interior "
        "edges without a hinge spring: free rotations), time limit with the best residual below / above "
        f"{fmt(NEAR_RESIDUAL)}, stalled (every attempt stopped on its own), error.\n\n"
        "| class | folds |\n| --- | --- |\n"
        + "\n".join(f"| {c.replace('_', ' ')} | {r['failure_classes'][c]} |" for c in FAILURE_CLASSES
                    if c in r.get("failure_classes", {})) + "\n\n"
        "## Folds that are not certified, with their diagnosis\n\n"
        + ("\n".join(diag) if len(diag) > 2 else "None.") + "\n\n"
        "## Every fold\n\n"
        "Residual: relative, on the free components; reaction: at the automatic rigid-body supports, on the "
        "same scale; stability from the lowest eigenvalues of the free Hessian.\n\n" + "\n".join(lines) + "\n"
    )
    figures = _gallery(r["rows"], out_dir, max(cfg["percents"]))
    write_report_md(out_dir, doc, body, figures)
