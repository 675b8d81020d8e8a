"""Stability: named hard cases, each a row with a verdict.

Every case folds a scene with the explicit solver (Origami Simulator's
damped dynamics and its default parameters: Ghassaei, Demaine & Gershenfeld
2018, "Fast, interactive origami simulation using GPU computation",
Origami^7, pp. 1151-1166; `barhinge.OrigamiSimulator`), Newton
(`barhinge.solvers.newton`) and, where both run, the default path
(``solver="auto"``, `barhinge.solvers.auto`, at its default tolerance 1e-8) and
records how each run ended:

* ``converged``: the solver met its tolerance;
* ``budget``: the explicit solver used its step budget and says so
  (``Result.converged`` is False; fixed-step runs end here by design);
* ``error``: the solver stopped with a project exception
  (`SolverDivergedError`, `SolverDidNotConvergeError`, ...) whose message is kept;
* ``crashed``: any other exception;
* ``nan``: a returned state that is not finite.

A converged state is checked independently: the model's own gradient at the
returned positions, on the returned hinge branches, over the scene's force
scale, at most ``eq_tol``, and, where a closed form exists, the case's own
check (below).  Each run's outcome is then counted as one of
``converged`` (converged and both checks hold), ``project_error``,
``out_of_budget``, ``wrong`` (called converged, fails a check: a silent wrong
answer) or ``crash`` (a non-project exception or a non-finite state).

Determinism: every run on a sheet of at most ``repeat_max_nodes`` nodes is
folded a second time in the same process from the same inputs; status, step
count, message, positions and fold angles must agree bit for bit, else the
run's outcome is ``nondeterministic`` (unless it is already wrong or a crash).
Every budget is work, not wall time (explicit steps, Newton iterations and
stages, the auto path's attempts without ``time_limit``), so the outcome does
not depend on the machine's speed.  Measured on hypar at 100 %
(2026-12-19 and 12-20): Newton's negative-curvature escape
(`barhinge.solvers.newton._lowest_mode`) called scipy's ``eigsh`` first
without a start vector and then without ``rng``, from which SciPy (1.17.1
here) draws ARPACK's restart vectors with a fresh OS-seeded generator on
every call; on the clustered lowest eigenvalues of this sheet the escape
direction then differed between identical calls, which decided whether the
auto path's last attempt (``newton-many-stages``) converged or stalled.
Seeding both (`barhinge.linalg.linear.lanczos_start`, ``lanczos_rng``) makes
the same fold identical bit for bit in one process and in two.

Claims (robustness, outcomes counted and shown separately):

* ``case_<family>``, one per family: no run is ``wrong`` or a ``crash``.
  Stopping with a project error or at the step budget is an honest answer and
  does not break it, so this claim does **not** say an equilibrium was reached.
* ``equilibrium_reached``: per instance in which some solver is asked to
  converge (all but the fixed-step ``time_step`` sweep and the explicit-only
  largest ``mesh_size`` sheet), at least one solver returns a verified
  equilibrium; the instance outcome is ``converged``, else ``project_error``
  if some run stopped with one, else ``out_of_budget``.  Only ``converged``
  is acceptable.

and ``dt_limit`` (verification: the solver against its own linear stability
theory): the measured time-step limit against the linear stability analysis
below.

Cases
-----
``crease_180``
    One crease driven to +180 and -180 deg (100 %): the crease must reach the
    target within 1e-3 rad (nothing resists it).
``miura_flat``
    A 3 x 3 Miura driven to its flat-folded state (every crease +-180 deg, a
    state the rigid mechanism reaches): every crease within 1e-2 rad.
``sliver``
    Degree-4 vertices with sector angle alpha = 1e-2 ... 1e-4 rad: triangles
    with aspect ratios up to 1e4; equilibrium check only.
``stiffness_ratio``
    A 2 x 2 Miura at 50 % with facet and in-plane stiffness R times the fold
    stiffness (as in the fold_kinematics study), R = 1e2 ... 1e8; a converged
    state must satisfy the rigid-folding relation
    ``tan(rho_a / 2) = cos(alpha) tan(rho_b / 2)`` to ``1 / R + 1e-5`` rad
    (the fold_kinematics study measured at most 0.05 / R).
``time_step``
    A Miura at 60 % run for a fixed number of steps at dt = f x the preset's
    dt; each run must end ``budget`` or ``error`` (a divergence caught as
    `SolverDivergedError`).  The measured limit (bisection on f) is compared
    with the prediction: the spectral radius of the linearised semi-implicit
    Euler step at the flat state,
    ``v' = v - dt M^-1 (K x + C v), x' = x + dt v'``, with K the exact
    Hessian, C the bar dampers and M the nodal masses, crosses 1.
``hypar``
    Origami Simulator's hyperbolic paraboloid at 60 % and 100 % (100 %: every
    M/V crease driven to +-180 deg).  The pleated hypar of concentric squares
    and diagonals cannot be folded with its creases alone and flat facets
    (Demaine, Demaine, Hart, Price & Tachi 2011, "(Non)existence of pleated
    folds: how paper folds between creases", Graphs and Combinatorics 27:377);
    it folds with extra creases, which here are the triangulation's facet
    diagonals: the largest facet-hinge angle of each converged state is
    reported.  An equilibrium found at 100 % (seeded Lanczos, residual 9e-10)
    has every M/V crease at its target within 1e-7 deg, bars unstrained, facet
    diagonals folded 96 to 180 deg, and 24 zero modes (the certificate's
    ``mechanism``): not an isolated stable state.
``bistable``
    The waterbomb base and a Kresling strip folded from both sides (targets
    ``+p`` and ``-p``): each run must be right on its own; the mirror
    deviation ``max |theta(+p) + theta(-p)|`` is reported (not a verdict).
``cuts``
    Kirigami with cuts and holes (Miyamoto tower, the peer's cuts example).
``mesh_size``
    Miura sheets of 9 to ~10^5 nodes: explicit for a fixed number of steps
    (finite state, no crash), Newton up to ``newton_max_nodes``.
"""

from __future__ import annotations

import math
import time
import warnings
from pathlib import Path

import numpy as np

from barhinge.examples import PATTERNS
from studies.report import Claim, disclosure, fmt, new_figure, save_figure, write_report_md

NAME = "stability"
TITLE = "Stability: hard cases of folding, each with a verdict"

PATTERN_ROOT = "origami-simulator/assets"  # inside the shipped patterns (barhinge.examples)

CONFIG = {
    "explicit_max_steps": 20000,
    "eq_tol": 1e-4,
    "sliver_alphas": [1e-2, 1e-3, 1e-4],
    "ratios": [1e2, 1e4, 1e6, 1e8],
    "dt_factors": [0.5, 1.0, 2.0, 4.0, 8.0],
    "dt_miura_cells": 3,
    "dt_steps": 3000,
    "dt_bisect": 7,
    "dt_rtol": 0.15,
    "hypar_percents": [0.6, 1.0],
    "bistable": ["Bases/waterbombBase.svg", "kresling"],
    "cuts": ["Kirigami/miyamotoTower.svg", "doc/cuts.svg"],
    "mesh_cells": [1, 5, 16, 50, 158],
    "mesh_explicit_steps": 100,
    "newton_max_nodes": 11000,
    # every run on a sheet of at most this many nodes is folded twice from the same
    # inputs and must give the same result bit for bit (outcome nondeterministic
    # otherwise); the two largest mesh_size sheets are folded once (cost)
    "repeat_max_nodes": 2000,
}
QUICK_CONFIG = {
    **CONFIG,
    "explicit_max_steps": 6000,
    "sliver_alphas": [1e-3],
    "ratios": [1e3],
    "dt_factors": [1.0, 8.0],
    "dt_miura_cells": 1,
    "dt_steps": 1500,
    "dt_bisect": 5,
    "hypar_percents": [],
    "bistable": ["Bases/waterbombBase.svg"],
    "cuts": [],
    "mesh_cells": [1, 5],
    "mesh_explicit_steps": 50,
    "newton_max_nodes": 200,
}


def points(config: dict) -> list[dict]:
    """One point per case instance (each may hold several runs)."""
    c = config
    base = {"eq_tol": c["eq_tol"], "max_steps": c["explicit_max_steps"],
            "repeat_max_nodes": c["repeat_max_nodes"]}
    pts = [{**base, "case": "crease_180", "label": f"crease {s:+d}80 deg", "sign": s} for s in (1, -1)]
    pts.append({**base, "case": "miura_flat", "label": "Miura 3x3 at 100 %"})
    pts += [{**base, "case": "sliver", "label": f"degree-4 vertex alpha={a:g} rad", "alpha": a}
            for a in c["sliver_alphas"]]
    pts += [{**base, "case": "stiffness_ratio", "label": f"Miura 2x2, R={r:g}", "ratio": r} for r in c["ratios"]]
    pts.append({**base, "case": "time_step", "label": f"Miura {c['dt_miura_cells']}x{c['dt_miura_cells']} dt sweep",
                "cells": c["dt_miura_cells"], "factors": c["dt_factors"], "steps": c["dt_steps"],
                "bisect": c["dt_bisect"]})
    pts += [{**base, "case": "hypar", "label": f"hypar at {100 * p:g} %", "percent": p} for p in c["hypar_percents"]]
    pts += [{**base, "case": "bistable", "label": f"{Path(b).stem} both sides", "pattern": b} for b in c["bistable"]]
    pts += [{**base, "case": "cuts", "label": Path(p).stem, "pattern": p} for p in c["cuts"]]
    pts += [{**base, "case": "mesh_size", "label": f"Miura {n}x{n} ({(2 * n + 1) ** 2} nodes)", "cells": n,
             "steps": c["mesh_explicit_steps"], "newton_max_nodes": c["newton_max_nodes"]}
            for n in c["mesh_cells"]]
    return pts


# ------------------------------------------------------------------ runs and checks
def _load(rel: str):
    import barhinge as bh

    if rel == "kresling":
        return bh.triangulate(bh.patterns.kresling())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return bh.triangulate(bh.load(PATTERNS / PATTERN_ROOT / rel))


def equilibrium_residual(scene, res) -> float:
    """Largest nodal force of the scene's model at ``res`` over its force scale (independent check).

    The hinge branches are the returned fold angles (continuous past +-pi).
    """
    from barhinge import Model

    model = Model(scene)
    x = model.from_pattern_units(res.positions)
    model.hinge_state = np.asarray(res.fold_angles, float)[model.hinge_edges]
    g = model.gradient(x)
    g[model.fixed_dofs] = 0.0
    return float(np.abs(g).max(initial=0.0) / model.force_scale())


def _fold_once(scene, solver: str, eq_tol: float, check=None, **opts) -> dict:
    """One fold, classified (module doc); ``check(res) -> (ok, value)`` for converged states."""
    import barhinge as bh
    from barhinge.errors import BarhingeError

    t0 = time.perf_counter()
    row = {"solver": solver, "fixed_steps": "steps" in opts}  # a fixed step count: not asked to converge
    try:
        res = bh.fold(scene, solver=solver, **opts)
    except BarhingeError as exc:
        row.update(status="error", message=f"{type(exc).__name__}: {exc}"[:300], wall_s=time.perf_counter() - t0)
        return row
    except Exception as exc:  # reported: a non-project exception fails the case
        row.update(status="crashed", message=f"{type(exc).__name__}: {exc}"[:300], wall_s=time.perf_counter() - t0)
        return row
    row["wall_s"] = time.perf_counter() - t0
    row["steps"] = int(res.steps)
    row["_result"] = res
    if not (np.isfinite(res.positions).all() and np.isfinite(res.fold_angles).all()):
        row["status"] = "nan"
        return row
    row["status"] = "converged" if res.converged else "budget"
    row["max_strain"] = float(np.abs(res.bar_strain).max(initial=0.0))
    if res.converged:
        row["eq_residual"] = equilibrium_residual(scene, res)
        row["right"] = row["eq_residual"] <= eq_tol
        if check is not None:
            ok, value = check(res)
            row["check_value"] = float(value)
            row["right"] = bool(row["right"] and ok)
    return row


def compare_repeats(first: dict, second: dict) -> dict:
    """Whether two folds of the same inputs gave the same result, bit for bit.

    Compared: the status, the step count, the message of a stopped run, and
    the returned positions and fold angles byte for byte.  A run stopped by a
    project error returns no state: only its message (with the residuals it
    prints) is compared there.

    Returns
    -------
    dict
        ``identical`` (bool), ``max_dx`` (largest position difference over the
        sheet's extent, 0 when identical, None when a run returned no state) and
        ``detail`` (what differs, "" when identical).
    """
    diffs = []
    for key in ("status", "steps", "message"):
        if first.get(key) != second.get(key):
            diffs.append(f"{key} {first.get(key)!r} / {second.get(key)!r}"[:160])
    r1, r2 = first.get("_result"), second.get("_result")
    max_dx = None
    if r1 is not None and r2 is not None:
        x1, x2 = np.asarray(r1.positions, float), np.asarray(r2.positions, float)
        a1, a2 = np.asarray(r1.fold_angles, float), np.asarray(r2.fold_angles, float)
        if x1.shape != x2.shape or a1.shape != a2.shape:
            diffs.append("state shapes differ")
        else:
            extent = float(np.ptp(x1, axis=0).max()) or 1.0
            max_dx = float(np.abs(x1 - x2).max(initial=0.0)) / extent
            if x1.tobytes() != x2.tobytes() or a1.tobytes() != a2.tobytes():
                diffs.append(f"state differs: max |dx| = {max_dx:.3g} of the extent, max |d theta| = "
                             f"{float(np.abs(a1 - a2).max(initial=0.0)):.3g} rad")
    return {"identical": not diffs, "max_dx": max_dx, "detail": "; ".join(diffs)}


def _run(scene, solver: str, p: dict, check=None, repeat: bool = True, **opts) -> dict:
    """One fold classified (module doc), repeated once from the same inputs where ``p`` asks.

    ``p['repeat_max_nodes']``: sheets with more nodes are folded once (the
    repeat is not judged there, ``repeat`` is None in the row); ``repeat=False``
    for runs that are not rows of the table (the time-step bisection).
    """
    row = _fold_once(scene, solver, p["eq_tol"], check, **opts)
    row["repeat"] = None
    if repeat and scene.mesh.n_vertices <= p["repeat_max_nodes"]:
        row["repeat"] = compare_repeats(row, _fold_once(scene, solver, p["eq_tol"], check, **opts))
    return row


def _strip(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]


def _crease_180(p):
    import barhinge as bh

    target = p["sign"] * math.pi
    mesh = bh.triangulate(bh.patterns.single_crease(fold_angle=target))
    crease = np.flatnonzero(np.isin(mesh.assignments, ["M", "V"]))
    scene = bh.Scene(mesh, percent=1.0)
    check = lambda r: (abs(r.fold_angles[crease] - target).max() <= 1e-3,  # noqa: E731
                       abs(r.fold_angles[crease] - target).max())
    return [_run(scene, "explicit", p, check, max_steps=p["max_steps"]),
            _run(scene, "newton", p, check),
            _run(scene, "auto", p, check)]


def _miura_flat(p):
    import barhinge as bh

    mesh = bh.triangulate(bh.patterns.miura(3, 3))
    mv = np.isin(mesh.assignments, ["M", "V"])
    scene = bh.Scene(mesh, percent=1.0)
    check = lambda r: (abs(r.fold_angles[mv] - mesh.fold_angles[mv]).max() <= 1e-2,  # noqa: E731
                       abs(r.fold_angles[mv] - mesh.fold_angles[mv]).max())
    return [_run(scene, "explicit", p, check, max_steps=p["max_steps"]),
            _run(scene, "newton", p, check),
            _run(scene, "auto", p, check)]


def _sliver(p):
    import barhinge as bh

    scene = bh.Scene(bh.triangulate(bh.patterns.degree4_vertex(p["alpha"])), percent=0.5)
    return [_run(scene, "explicit", p, max_steps=p["max_steps"]),
            _run(scene, "newton", p),
            _run(scene, "auto", p)]


def _stiffness(p):
    import barhinge as bh

    r = p["ratio"]
    alpha = math.pi / 3
    mesh = bh.triangulate(bh.patterns.miura(2, 2, alpha=alpha))
    scene = bh.Scene(mesh, stiffness=bh.OrigamiSimulator(axial=20 * r, facet=0.7 * r, face=0.2 * r), percent=0.5)
    nj = 5
    ij = np.array(np.divmod(mesh.edges, nj)).transpose(1, 2, 0)
    mv = np.isin(mesh.assignments, ["M", "V"])
    zig = mv & (ij[:, 0, 1] == ij[:, 1, 1])
    straight = mv & (ij[:, 0, 0] == ij[:, 1, 0])

    def check(res):
        fa = np.abs(res.fold_angles)
        rho_a, rho_b = fa[straight].mean(), fa[zig].mean()
        err = abs(rho_a - 2 * math.atan(math.cos(alpha) * math.tan(rho_b / 2)))
        return err <= 1.0 / r + 1e-5, err

    rows = [_run(scene, "explicit", p, check, max_steps=p["max_steps"])]
    tol = 1e-10
    for _ in range(5):  # round-off floor grows with the contrast: relax as fold_kinematics does
        row = _run(scene, "newton", p, check, tol=tol, step_tol=max(1e-6, tol))
        if row["status"] != "error" or "DidNotConverge" not in row["message"]:
            break
        tol *= 10.0
    row["tol"] = tol
    rows.append(row)
    return rows


def predicted_dt_limit(model) -> float:
    """Largest stable dt of the linearised damped semi-implicit Euler step at the rest state.

    State (x, v): ``v' = v - dt M^-1 (K x + C v)``, ``x' = x + dt v'``, with K the
    Hessian of the undriven sheet (percent 0: the drive's negative curvature is
    the physical buckling that folds the sheet, not a numerical instability).  The
    amplification matrix is ``[[I - dt^2 A - dt B, dt (I - dt B)]...]`` written
    out below with ``A = M^-1 K``, ``B = M^-1 C``; the limit is where its
    spectral radius first exceeds 1 (bisection, 1e-4 relative).  The zero
    (rigid-body and mechanism) modes are 2 x 2 Jordan blocks at eigenvalue 1,
    which round-off splits by ~sqrt(eps); a margin of 1e-6 excludes them.
    """
    n = model.n_nodes
    percent = model.percent
    model.set_percent(0.0)  # without the fold drive, whose out-of-plane instability is physical
    try:
        k = model.hessian(model.x0).toarray()
    finally:
        model.set_percent(percent)
    c = np.zeros((n, n))
    for (i, j), cb in zip(model.bars, model.bar_damping):
        c[i, i] += cb
        c[j, j] += cb
        c[i, j] -= cb
        c[j, i] -= cb
    c = np.kron(c, np.eye(3))
    minv = np.repeat(1.0 / model.masses, 3)
    a = minv[:, None] * k
    b = minv[:, None] * c
    eye = np.eye(3 * n)

    def rho(dt):
        # v' = (I - dt B) v - dt A x ; x' = x + dt v' = (I - dt^2 A) x + dt (I - dt B) v
        top = np.hstack([eye - dt * dt * a, dt * (eye - dt * b)])
        bot = np.hstack([-dt * a, eye - dt * b])
        return float(np.abs(np.linalg.eigvals(np.vstack([top, bot]))).max())

    lo, hi = 0.0, model.dt
    while rho(hi) <= 1.0 + 1e-6:
        lo, hi = hi, 2.0 * hi
    while hi - lo > 1e-4 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rho(mid) <= 1.0 + 1e-6 else (lo, mid)
    return lo


def _time_step(p):
    import barhinge as bh
    from barhinge import Model

    n = p["cells"]
    scene = bh.Scene(bh.triangulate(bh.patterns.miura(n, n)), percent=0.6)
    model = Model(scene)
    dt0 = model.dt
    rows = []
    for f in p["factors"]:
        row = _run(scene, "explicit", p, steps=p["steps"], dt=f * dt0)
        row["dt_factor"] = f
        rows.append(row)

    def stable(f):
        row = _run(scene, "explicit", p, repeat=False, steps=p["steps"], dt=f * dt0)
        if row["status"] in ("crashed", "nan"):
            rows.append({**row, "dt_factor": f, "bisection": True})
        return row["status"] == "budget"

    predicted = predicted_dt_limit(model) / dt0
    lo, hi = 1.0, 2.0 * predicted
    if not stable(lo):
        lo = 0.0
    while stable(hi):
        lo, hi = hi, 2.0 * hi
    for _ in range(p["bisect"]):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return rows, {"dt_preset": dt0, "predicted_factor": predicted, "measured_factor_low": lo,
                  "measured_factor_high": hi, "measured_factor": 0.5 * (lo + hi)}


def _hypar(p):
    import barhinge as bh

    mesh = _load("Origami/hypar.svg")
    scene = bh.Scene(mesh, percent=p["percent"])
    rows = [_run(scene, "explicit", p, max_steps=p["max_steps"]),
            _run(scene, "newton", p),
            _run(scene, "auto", p)]
    facet = np.asarray(mesh.assignments) == "U"  # the triangulation's diagonals: facet hinges
    for row in rows:
        if row["status"] == "converged":  # how far the facets bent (Demaine et al. 2011: they must)
            row["facet_fold_max_deg"] = float(np.degrees(np.abs(row["_result"].fold_angles[facet]).max()))
    return rows


def _bistable(p):
    import barhinge as bh

    mesh = _load(p["pattern"])
    rows, angles = [], {}
    for s in (1.0, -1.0):
        scene = bh.Scene(mesh, percent=s)
        for solver, opts in (("explicit", {"max_steps": p["max_steps"]}), ("newton", {})):
            row = _run(scene, solver, p, **opts)
            row["percent"] = s
            if row["status"] == "converged":
                angles[(solver, s)] = row["_result"].fold_angles
            rows.append(row)
    mirror = {}
    for solver in ("explicit", "newton"):
        if (solver, 1.0) in angles and (solver, -1.0) in angles:
            mirror[solver] = float(np.abs(angles[(solver, 1.0)] + angles[(solver, -1.0)]).max())
    return rows, {"mirror_deviation": mirror}


def _cuts(p):
    import barhinge as bh

    scene = bh.Scene(_load(p["pattern"]), percent=0.6)
    return [_run(scene, "explicit", p, max_steps=p["max_steps"]),
            _run(scene, "newton", p),
            _run(scene, "auto", p)]


def _mesh_size(p):
    import barhinge as bh

    n = p["cells"]
    mesh = bh.triangulate(bh.patterns.miura(n, n))
    scene = bh.Scene(mesh, percent=0.6)
    rows = [_run(scene, "explicit", p, steps=p["steps"])]
    if mesh.n_vertices <= p["newton_max_nodes"]:
        rows.append(_run(scene, "newton", p))
    return rows, {"nodes": mesh.n_vertices}


_CASES = {"crease_180": _crease_180, "miura_flat": _miura_flat, "sliver": _sliver,
          "stiffness_ratio": _stiffness, "time_step": _time_step, "hypar": _hypar,
          "bistable": _bistable, "cuts": _cuts, "mesh_size": _mesh_size}


#: The outcomes a run (or an instance) is counted under, in report order.
OUTCOMES = ("converged", "project_error", "out_of_budget", "wrong", "crash", "nondeterministic")


def run_outcome(row: dict) -> str:
    """The outcome of one run (module doc).

    converged, project_error, out_of_budget, wrong or crash from the first
    fold; a converged, project_error or out_of_budget run whose repeat from the
    same inputs differs in any bit is ``nondeterministic`` instead.
    """
    status = row["status"]
    if status == "converged":
        out = "converged" if row.get("right") else "wrong"
    else:
        out = {"error": "project_error", "budget": "out_of_budget"}.get(status, "crash")
    rep = row.get("repeat")
    if out not in ("wrong", "crash") and rep is not None and not rep["identical"]:
        return "nondeterministic"
    return out


def instance_outcome(case: dict) -> str | None:
    """Whether some solver reached a verified equilibrium on this instance (None: none was asked to).

    ``converged`` if a run converged right (and reproducibly); else ``wrong``,
    ``crash`` or ``nondeterministic`` if a run was; else ``project_error`` if a
    run stopped with one; else ``out_of_budget``.
    """
    asked = [r for r in case["runs"] if not r["fixed_steps"]]
    if not asked:
        return None
    outs = [run_outcome(r) for r in asked]
    for o in ("converged", "wrong", "crash", "nondeterministic", "project_error"):
        if o in outs:
            return o
    return "out_of_budget"


def compute_point(point: dict) -> dict:
    """Run one case; its runs with their outcomes and the extra numbers."""
    out = _CASES[point["case"]](point)
    rows, extra = out if isinstance(out, tuple) else (out, {})
    rows = _strip(rows)
    for r in rows:
        r["outcome"] = run_outcome(r)
    return {"case": point["case"], "label": point["label"], "runs": rows, "extra": extra}


def _count(outcomes) -> dict[str, int]:
    outcomes = list(outcomes)
    return {o: outcomes.count(o) for o in OUTCOMES}


def run(config: dict, map_points) -> dict:
    """All cases; a robustness claim per case family, one on reached equilibria, the time-step limit."""
    cases = map_points(compute_point, points(config))
    claims = []
    for fam in dict.fromkeys(c["case"] for c in cases):
        mine = [c for c in cases if c["case"] == fam]
        claims.append(Claim.robustness(
            f"case_{fam}", _count(r["outcome"] for c in mine for r in c["runs"]),
            acceptable=("converged", "project_error", "out_of_budget"),
            text=f"{fam} ({len(mine)} instance(s), outcomes counted per run): no run returns a wrong "
                 "converged state, crashes, goes non-finite or gives another result when folded again from "
                 "the same inputs (nondeterministic); a project error or the step budget is an honest stop "
                 "and allowed here (whether an equilibrium was reached: equilibrium_reached)"))
    reps = [r.get("repeat") for c in cases for r in c["runs"]]
    claims.append(Claim.robustness(
        "reproducible", {"identical": sum(1 for r in reps if r is not None and r["identical"]),
                         "differs": sum(1 for r in reps if r is not None and not r["identical"]),
                         "not_repeated": sum(1 for r in reps if r is None)},
        acceptable=("identical", "not_repeated"),
        text=f"every run on a sheet of at most {config['repeat_max_nodes']} nodes, folded a second time "
             "in the same process from the same inputs, returns the same status, steps, message, "
             "positions and fold angles bit for bit (outcomes counted per run)"))
    for c in cases:
        c["instance_outcome"] = instance_outcome(c)
    asked = [c for c in cases if c["instance_outcome"] is not None]
    unsolved = [c["label"] for c in asked if c["instance_outcome"] != "converged"]
    claims.append(Claim.robustness(
        "equilibrium_reached", _count(c["instance_outcome"] for c in asked), acceptable=("converged",),
        text=f"on each of the {len(asked)} instances where a solver is asked to converge, at least one "
             "solver returns an equilibrium that passes the independent checks (outcomes counted per "
             "instance: its best run)"))
    dt = next((c["extra"] for c in cases if c["case"] == "time_step"), None)
    if dt is not None:
        claims.append(Claim.within(
            "dt_limit", dt["measured_factor"], dt["predicted_factor"], rtol=config["dt_rtol"], kind="verification",
            text="the measured explicit stability limit (dt over the preset's dt, bisection on divergence "
                 "within a fixed step count) matches the linearised damped semi-implicit Euler prediction "
                 "(spectral radius of the amplification matrix, computed independently of the solver)"))
    relaxed = [f"{c['label']}: {r['tol']:g}" for c in cases for r in c["runs"]
               if r.get("tol") is not None and r["tol"] > 1e-10]
    disclosures = [disclosure(
        "Newton tolerance of the stiffness_ratio case", "1e-10, relaxed by 10x up to four times on a stop "
        "short of it", "the relaxation was added (in the first version, 67367fe, and widened to any stop short "
        "of the tolerance by 576bee0, both 2026-12-15, before the first committed report) after Newton "
        "stopped at the round-off floor of high "
        f"stiffness contrast; in this run {len(relaxed)} Newton run(s) met only a relaxed tolerance"
        + (f" ({'; '.join(relaxed)})" if relaxed else ""),
        "case_stiffness_ratio and equilibrium_reached count these runs as converged")]
    return {"cases": cases, "time_step": dt, "unsolved": unsolved, "disclosures": disclosures, "claims": claims}


def report(doc: dict, out_dir: Path) -> None:
    """Table of every case and run; the time-step sweep figure."""
    r = doc["result"]
    lines = ["| case | instance | equilibrium reached | solver | status | outcome | steps | wall (s) | "
             "eq. residual | check | repeat | note |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in r["cases"]:
        inst = c.get("instance_outcome")
        reached = "n/a (fixed steps)" if inst is None else ("yes" if inst == "converged" else f"**no** ({inst})")
        for i, run_ in enumerate(c["runs"]):
            note = str(run_.get("message", "")).replace("|", "\\|").replace("\n", " ")[:140]
            if "dt_factor" in run_:
                note = f"dt = {fmt(run_['dt_factor'])} x preset " + note
            if "percent" in run_:
                note = f"percent {fmt(run_['percent'])} " + note
            if "facet_fold_max_deg" in run_:
                note = f"facet diagonals folded up to {fmt(run_['facet_fold_max_deg'], 3)} deg " + note
            rep = run_.get("repeat")
            repeat = ("not repeated" if rep is None else "identical" if rep["identical"]
                      else rep["detail"].replace("|", "\\|")[:140])
            outcome = run_.get("outcome") or run_outcome(run_)
            if outcome in ("wrong", "crash"):
                outcome = f"**{outcome}**"
            lines.append(f"| {c['case'] if i == 0 else ''} | {c['label'] if i == 0 else ''} | "
                         f"{reached if i == 0 else ''} | "
                         f"{run_['solver']} | {run_['status']} | {outcome} | {run_.get('steps', '-')} | "
                         f"{fmt(run_.get('wall_s'), 3)} | {fmt(run_.get('eq_residual'), 2)} | "
                         f"{fmt(run_.get('check_value'), 2)} | {repeat} | {note} |")
    extras = []
    for c in r["cases"]:
        if c["case"] == "bistable":
            extras.append(f"- {c['label']}: mirror deviation max |theta(+p) + theta(-p)| = "
                          + ", ".join(f"{k} {fmt(v, 3)} rad" for k, v in c["extra"]["mirror_deviation"].items()))
    figures = []
    dt = r["time_step"]
    if dt is not None:
        extras.append(f"- time step: preset dt = {fmt(dt['dt_preset'])}, predicted limit "
                      f"{fmt(dt['predicted_factor'])} x preset, measured between {fmt(dt['measured_factor_low'])} "
                      f"and {fmt(dt['measured_factor_high'])} x preset")
        fig, ax = new_figure()
        tc = next(c for c in r["cases"] if c["case"] == "time_step")
        fs = [x["dt_factor"] for x in tc["runs"]]
        ok = [1 if x["status"] == "budget" else 0 for x in tc["runs"]]
        ax.semilogx(fs, ok, "o", label="sweep: 1 = stable over the fixed steps")
        ax.axvline(dt["predicted_factor"], color="C1", label="predicted limit")
        ax.axvspan(dt["measured_factor_low"], dt["measured_factor_high"], color="C2", alpha=0.3,
                   label="measured limit")
        ax.set_xlabel("dt / preset dt")
        ax.set_ylabel("stable")
        ax.legend(fontsize=6)
        figures.append((save_figure(fig, out_dir, "time_step.png"), "Explicit time-step sweep"))
    flaky = [f"{c['label']} ({x['solver']})" for c in r["cases"] for x in c["runs"]
             if x.get("repeat") is not None and not x["repeat"]["identical"]]
    if flaky:
        extras.insert(0, "- folded again from the same inputs, a different result (module doc, "
                         f"Determinism): {', '.join(flaky)}")
    unsolved = r.get("unsolved") or []
    if unsolved:
        extras.insert(0, f"- no solver reached a verified equilibrium on: {', '.join(unsolved)}")
    body = ("Each case folds from the flat sheet; the table lists every run. Status: converged, budget "
            "(flagged as not converged), error (project exception, message kept), crashed, nan. Outcome: "
            "converged (and the independent checks hold), project_error, out_of_budget, wrong (called "
            "converged, fails a check), crash (a non-project exception or a non-finite state).\n\n"
            + "\n".join(extras) + "\n\n## Cases\n\n" + "\n".join(lines) + "\n")
    write_report_md(out_dir, doc, body, figures)
