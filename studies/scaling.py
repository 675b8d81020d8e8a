"""Scaling: explicit step cost and time to converge against node count, per solver.

Scenes are Miura-ori sheets of k x k cells, ``(2k + 1)^2`` nodes, with the
Origami Simulator preset at 60 % fold.  Three sweeps:

* **step cost**: nanoseconds per node per explicit step (all four terms),
  serial and with numba threads, from fixed step counts;
* **time to converge**: wall time of each solver to its own stopping test
  (explicit: the peer-like relative residual and kinetic energy ``tol``;
  relax and Newton: relative residual ``tol_static``), with the fitted
  exponent ``t ~ n^p`` and the peak resident memory of the process that ran it;
* **the peer's step rate**: our explicit steps per second on the patterns for
  which Origami Simulator's own rate was measured on this machine (headless
  Chromium, WebGL on the CPU; see :func:`peer_step_rates`): miura-ori.svg and
  flappingBird.svg from the peer's runs shipped in ``data/os-reference``
  (about 1,720 and 3,510 steps/s), and the 51x51 box-pleat FOLD files
  (2,601 to 2,704 vertices), for which one figure, 190 steps/s, was quoted
  for the group, so each of the three files is compared with it.

* **through the public call** (the figure the project's goals are set on): ns per
  node-step of ``bh.fold(model, solver="explicit", steps=S)`` with its checks
  every 100 steps, serial and threaded, on a gmsh-meshed single-crease sheet of
  10k nodes, the checks' share of the time and the model build in steps
  (`studies.explicit_timing`, the functions `benchmarks/explicit_fold.py` prints too).

Claims: every time-to-converge run converges or stops with a project error
(robustness); our serial step rate beats the peer's on every pattern, the
step cost is O(n), Newton's time grows more slowly than explicit's
(performance); at 10k nodes the threaded and the serial step cost against
the project's 150 ns/node-step goal; through ``bh.fold`` on the 10k gmsh
sheet, the project's goals: <= 100 ns per node-step serial, <= 60 ns
threaded, checks <= 5 % of the time, the model built in fewer than 100 steps
(performance).  Every timed figure is measured ``repeats`` times and judged
by :meth:`studies.report.Claim.timing`, the rule of every timing goal: a pass
when every run meets the goal, a fail when none does, "inside noise" when the
runs straddle it (min / median / max in the claim); tables show medians.

Every measurement runs in a fresh child process, so that peak memory
(``VmHWM``, `peak_rss_mb`) belongs to that measurement alone; the baseline of a child
that only imports barhinge is subtracted and reported, so small sheets show
the floor of the loaded compiled kernels (tens of MB) and the memory
exponent is fitted from 1e3 nodes up.  Timings come from a
shared machine: compare ratios within one run, not absolute values across runs.
"""

from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from studies import provenance
from studies.report import Claim, disclosure, fmt, loglog_slope, new_figure, save_figure, write_report_md
from barhinge.examples import PATTERNS
from studies.data import data_dir

NAME = "scaling"
TITLE = "Scaling: explicit step cost and time to converge against node count"

#: Peer runs shipped in ``data/os-reference``: folder -> pattern (relative to ``barhinge/examples/patterns``).
OS_REFERENCE_RUNS = {
    "miura-ori": "origami-simulator/assets/Tessellations/miura-ori.svg",
    "flappingBird": "origami-simulator/assets/Origami/flappingBird.svg",
}

#: Origami Simulator's step rate (steps/s) on the 51x51 box-pleat FOLD files, run in
#: headless Chromium on this project's 2-core machine.  It was quoted once for the
#: group ("the 51x51 box-pleat FOLD files (about 2,650 vertices) 190 steps/s", the
#: project's measurement notes), not per file, and no run of the peer on them ships in
#: data/os-reference, so it applies to each of the three files below.
BOX_PLEAT_PEER_RATE = 190.0
BOX_PLEAT_FILES = (
    "origami-simulator/assets/Pleating/BoxPleatInOutWave.fold",
    "origami-simulator/assets/Pleating/BoxPleatPyramid.fold",
    "origami-simulator/assets/Pleating/BoxPleatSkipOneWave.fold",
)


@functools.lru_cache(maxsize=1)
def peer_step_rates() -> dict[str, dict]:
    """Origami Simulator's measured step rate per pattern, with where each figure comes from.

    Returns
    -------
    dict
        ``{pattern: {"steps_per_s": float, "source": str}}``, patterns relative
        to ``barhinge/examples/patterns``.  For the peer's shipped runs the rate is the mean
        of ``steps_per_s_here`` over the runs in ``reference.json`` (one per
        fold percent).
    """
    out = {}
    for folder, pattern in OS_REFERENCE_RUNS.items():
        runs = json.loads((data_dir() / "os-reference" / folder / "reference.json").read_text())["runs"]
        out[pattern] = {"steps_per_s": float(np.mean([r["steps_per_s_here"] for r in runs])),
                        "source": f"data/os-reference/{folder}/reference.json (mean of {len(runs)} runs)"}
    for pattern in BOX_PLEAT_FILES:
        out[pattern] = {"steps_per_s": BOX_PLEAT_PEER_RATE,
                        "source": "one figure quoted for the 51x51 box-pleat FOLD files as a group"}
    return dict(sorted(out.items()))


#: Why its points run one at a time whatever --jobs asks (studies package doc).
TIMED = "its claims are nanoseconds per node-step and threaded speed-ups"

CONFIG = {
    "percent": 0.6,
    "step_cells": [4, 8, 16, 32, 64, 112],
    "step_node_steps": 2.0e7,  # node-steps per step-cost measurement
    "converge_cells": {"explicit": [2, 4, 8, 16], "relax": [2, 4, 8, 16, 24], "newton": [2, 4, 8, 16, 32, 48]},
    "tol": 1e-6,
    "tol_static": 1e-8,
    "max_steps": 400_000,
    "peer_patterns": sorted([*OS_REFERENCE_RUNS.values(), *BOX_PLEAT_FILES]),
    "peer_steps": 2000,
    "step_cost_goal_ns": 150.0,
    "fold_nodes": 10_000,
    "fold_steps": 2000,
    # the project's goals through bh.fold: ns/node-step serial and threaded, checks' share, build in steps
    "fold_goals": {"serial_ns": 100.0, "threads_ns": 60.0, "check_share": 0.05, "build_steps": 100.0},
    # repeated runs of every timed figure (studies.report.Claim.timing judges their spread)
    "repeats": 5,
}
QUICK_CONFIG = {
    **CONFIG,
    "step_cells": [16, 32],
    "step_node_steps": 2.0e6,
    "converge_cells": {"explicit": [2, 4], "newton": [16, 24]},
    "peer_patterns": ["origami-simulator/assets/Origami/flappingBird.svg"],
    "peer_steps": 500,
    "fold_nodes": 2000,
    "fold_steps": 300,
    "repeats": 3,
}

#: Claims the quick configuration measures but cannot decide (the runner marks them not checked).
QUICK_UNDECIDABLE = {
    "step_cost_flat_in_n": "the quick sweep has two sheets of 1e3 nodes or more, a factor 4 apart: too short "
                           "a baseline for a log-log slope within +-0.25 on a shared machine",
    "newton_scales_better": "the quick explicit runs stop at 81 nodes, where per-call overhead, not the "
                            "asymptotic cost, sets the time; Newton's sheets (1,089 and 2,401 nodes) do not "
                            "overlap them",
    **{f"fold_{k}": "the quick gmsh sheet has 2,000 nodes, not the 10k of the goal"
       for k in ("serial_ns", "threads_ns", "check_share", "build_steps")},
}

#: Settings of this study chosen after a run had shown their outcome (rendered in the report).
DISCLOSURES = (
    disclosure(
        "which step cost the 150 ns/node-step goal at 10k nodes judges",
        "the serial and the threaded cost, each its own timing claim (step_cost_10k_serial, "
        "step_cost_10k_threads) since ae65a7a (2026-12-25)",
        "the first version (728ed85, 2026-12-15) judged the serial cost; 28bc83d (the same day), in the commit "
        "of the first report, judged the best of serial and 2 threads instead, and that report shows why: "
        "236.5 ns serial (a FAIL under the first rule), 132.8 ns threaded, PASS 5 of 5; 16d5f33 (2026-12-19) "
        "judged the threaded cost alone and showed the serial one as a limitation (6c8c925: threads 185.1 ns "
        "FAIL, serial 318.0 ns not judged); ae65a7a judged both again on repeated runs (04d873a: median "
        "threads 165.2 ns, serial 313.1 ns, both FAIL)",
        "step_cost_10k_serial is judged as the first version did; between 28bc83d and ae65a7a the serial "
        "cost, the default, was above the goal in every report and no claim failed on it"),
)


# --------------------------------------------------------- child process
def _scene(spec):
    import barhinge as bh

    if "pattern" in spec:
        pattern = bh.load(PATTERNS / spec["pattern"])
    else:
        pattern = bh.patterns.miura(spec["cells"], spec["cells"])
    return bh.Scene(bh.triangulate(pattern), stiffness=bh.OrigamiSimulator(), percent=spec["percent"])


def child(spec: dict) -> dict:
    """One measurement, run inside a fresh process (see `_in_child`)."""
    import time

    import barhinge as bh

    out = {}
    if spec["task"] == "baseline":  # the interpreter with barhinge imported, nothing run
        pass
    elif spec["task"] == "steps":
        model = bh.Model(_scene(spec))
        n = model.n_nodes
        steps = spec.get("fixed_steps") or max(200, int(spec["node_steps"] / n))
        for parallel in (False, True):
            bh.fold(model, solver="explicit", steps=100, parallel=parallel)  # JIT and caches warm
            walls = []
            for _ in range(spec["repeats"]):
                t0 = time.perf_counter()
                bh.fold(model, solver="explicit", steps=steps, parallel=parallel, check_every=steps)
                walls.append(time.perf_counter() - t0)
            key = "parallel" if parallel else "serial"
            # every run is kept (timing claims judge their spread); the scalar is their median
            out[f"ns_per_node_step_{key}_runs"] = [1e9 * w / (n * steps) for w in walls]
            out[f"ns_per_node_step_{key}"] = float(np.median(out[f"ns_per_node_step_{key}_runs"]))
            out[f"steps_per_s_{key}_runs"] = [steps / w for w in walls]
            out[f"steps_per_s_{key}"] = float(np.median(out[f"steps_per_s_{key}_runs"]))
        out.update(nodes=n, steps=steps)
    elif spec["task"] == "fold_gmsh":  # the figures through bh.fold (studies.explicit_timing)
        from studies import explicit_timing as bench

        scene = bench.sheet(spec["nodes"])
        model = bh.Model(scene)
        n, steps = model.n_nodes, spec["steps"]
        runs = {"serial_ns": [], "threads_ns": [], "check_share": [], "build_steps": []}
        for _ in range(spec["repeats"]):  # each figure once per repeat: its spread is judged
            wall, _ = bench.through_fold(model, steps, 1, False)
            wall_threads, _ = bench.through_fold(model, steps, 1, True)
            runs["serial_ns"].append(1e9 * wall / (n * steps))
            runs["threads_ns"].append(1e9 * wall_threads / (n * steps))
            runs["check_share"].append(bench.check_share(model, 1))
            runs["build_steps"].append(bench.build_time(scene, 1) / (wall / steps))
        out.update(nodes=n, steps=steps, runs=runs, **{k: float(np.median(v)) for k, v in runs.items()})
    elif spec["task"] == "converge":
        scene = _scene(spec)
        options = {"explicit": {"tol": spec["tol"], "max_steps": spec["max_steps"]},
                   "relax": {"tol": spec["tol_static"], "max_steps": spec["max_steps"]},
                   "newton": {"tol": spec["tol_static"]}}[spec["solver"]]
        bh.fold(_scene({**spec, "cells": 1}), solver=spec["solver"], **options)  # JIT warm
        t0 = time.perf_counter()
        try:
            result = bh.fold(scene, solver=spec["solver"], **options)
            out.update(converged=bool(result.converged), steps=int(result.steps), error="")
        except bh.BarhingeError as exc:  # reported as data: a solver that stopped with its error
            out.update(converged=False, steps=-1, error=f"{type(exc).__name__}: {exc}"[:300])
        out.update(wall_s=time.perf_counter() - t0, nodes=scene.mesh.n_vertices)
    out["peak_rss_mb"] = peak_rss_mb()
    return out


def peak_rss_mb() -> float:
    """Peak resident memory of this process since it started its program (MB).

    Linux's ``VmHWM`` (``/proc/self/status``) belongs to the address space the
    program runs in.  ``ru_maxrss`` is a fallback only: on Linux it survives
    ``exec``, so a child started from a large process (a test run at 800 MB)
    reports its parent's high-water mark instead of its own.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024.0  # kB
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _in_child(spec: dict) -> dict:
    """Run ``child(spec)`` in a fresh interpreter (its own peak memory) and return its result.

    The child records the repository files it loads (`studies.provenance.loaded_files`) and
    sends them back; this process notes them (`studies.provenance.note_loaded`), so that they
    reach this point's loaded record: an edit to the code the child ran stales the report as
    it would if the point had run here.
    """
    root = Path(__file__).resolve().parents[1]
    code = ("import json, sys; from studies import provenance; provenance.track_loads(); "
            "from studies.scaling import child; out = child(json.loads(sys.argv[1])); "
            "print('RESULT' + json.dumps({'out': out, 'loaded': provenance.loaded_files()}))")
    proc = subprocess.run([sys.executable, "-c", code, json.dumps(spec)], capture_output=True, text=True,
                          cwd=root)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"scaling child {spec} failed (exit {proc.returncode}): {proc.stderr[-2000:]}")
    sent = json.loads(lines[-1][len("RESULT"):])
    provenance.note_loaded(sent["loaded"], root)
    return sent["out"]


# ------------------------------------------------------------ point functions
def baseline_point(point: dict) -> dict:
    """Peak memory of a child that only imports barhinge (MB)."""
    return _in_child({"task": "baseline", **point})


def step_point(point: dict) -> dict:
    """Explicit step cost on a k x k Miura sheet (every repeated run kept)."""
    return {"cells": point["cells"], **_in_child({"task": "steps", **point})}


def converge_point(point: dict) -> dict:
    """Time for one solver to converge on a k x k Miura sheet."""
    return {"cells": point["cells"], "solver": point["solver"], **_in_child({"task": "converge", **point})}


def peer_point(point: dict) -> dict:
    """Our explicit step rate on a pattern the peer was timed on."""
    r = _in_child({"task": "steps", "pattern": point["pattern"], "percent": point["percent"],
                   "fixed_steps": point["steps"], "repeats": point["repeats"]})
    return {"pattern": point["pattern"], **r}


def fold_point(point: dict) -> dict:
    """The figures through ``bh.fold`` on the gmsh single-crease sheet, per repeated run."""
    return _in_child({"task": "fold_gmsh", **point})


def points(config: dict) -> list[dict]:
    """The step-cost sweep (the main sweep)."""
    return [{"cells": k, "percent": config["percent"], "node_steps": config["step_node_steps"],
             "repeats": config["repeats"]} for k in config["step_cells"]]


def _exponent(rows, key):
    rows = [r for r in rows if r.get(key, 0) > 0]
    if len(rows) < 2:
        return float("nan")
    return loglog_slope([r["nodes"] for r in rows], [r[key] for r in rows])


def _fold_claims(config: dict, through: dict) -> list:
    """The timing claims of a whole explicit fold (``through``: its point result) against the goals."""
    goals = config["fold_goals"]
    sheet = f"bh.fold(solver='explicit') on the gmsh single-crease sheet of {through['nodes']} nodes"
    runs = through["runs"]
    return [
        Claim.timing("fold_serial_ns", runs["serial_ns"], goals["serial_ns"],
                     text=f"{sheet}, serial, checks every 100 steps included: ns per node-step within the "
                          f"project's goal of {fmt(goals['serial_ns'])}"),
        Claim.timing("fold_threads_ns", runs["threads_ns"], goals["threads_ns"],
                     text=f"the same with numba's threads (2 on this machine): within {fmt(goals['threads_ns'])} "
                          "ns per node-step"),
        Claim.timing("fold_check_share", runs["check_share"], goals["check_share"],
                     text="the checks between chunks (divergence, residual, energy, vertex strain) take at most "
                          f"{fmt(100 * goals['check_share'])} % of the time (CPU, serial)"),
        Claim.timing("fold_build_steps", runs["build_steps"], goals["build_steps"],
                     text=f"building the Model costs fewer than {fmt(goals['build_steps'])} serial steps"),
    ]


def run(config: dict, map_points) -> dict:
    """The three sweeps, fitted exponents and claims."""
    base = map_points(baseline_point, [{"percent": config["percent"]}])[0]["peak_rss_mb"]
    steps = map_points(step_point, points(config))
    conv_pts = [{"cells": k, "solver": s, "percent": config["percent"], "tol": config["tol"],
                 "tol_static": config["tol_static"], "max_steps": config["max_steps"]}
                for s, cells in config["converge_cells"].items() for k in cells]
    conv = map_points(converge_point, conv_pts)
    peers = map_points(peer_point, [{"pattern": p, "percent": config["percent"], "steps": config["peer_steps"],
                                     "repeats": config["repeats"]} for p in config["peer_patterns"]])
    through = map_points(fold_point, [{"nodes": config["fold_nodes"], "steps": config["fold_steps"],
                                       "repeats": config["repeats"]}])[0]
    rates = peer_step_rates()
    for r in peers:
        r.update(peer_steps_per_s=rates[r["pattern"]]["steps_per_s"], peer_source=rates[r["pattern"]]["source"])
    for r in [*steps, *conv, *peers]:
        r["memory_mb"] = r["peak_rss_mb"] - base
    exponents = {s: _exponent([r for r in conv if r["solver"] == s and r["converged"]], "wall_s")
                 for s in config["converge_cells"]}
    mem_exponents = {s: _exponent([r for r in conv if r["solver"] == s and r["nodes"] >= 1000], "memory_mb")
                     for s in config["converge_cells"]}
    # below ~1e3 nodes the per-call overhead shows; the O(n) claim is on the larger sheets
    step_exponent = _exponent([r for r in steps if r["nodes"] >= 1000], "ns_per_node_step_serial")
    # the 10k-node cost, interpolated in log-log between the bracketing sizes
    nodes = np.array([r["nodes"] for r in steps], dtype=float)

    def at_10k(key):
        """The 10k-node cost of each repeated run (run i of every sheet), interpolated in log-log."""
        cost = np.array([r[f"{key}_runs"] for r in steps])  # (sheets, repeats)
        return [float(np.exp(np.interp(np.log(1e4), np.log(nodes), np.log(c)))) for c in cost.T]

    reach = nodes.min() <= 1e4 <= nodes.max()
    cost_10k = at_10k("ns_per_node_step_serial") if reach else [math.nan]
    cost_10k_threads = at_10k("ns_per_node_step_parallel") if reach else [math.nan]
    # the peer ratio of each repeated run: the smallest over the patterns
    peer_ratio = [min(r["steps_per_s_serial_runs"][i] / r["peer_steps_per_s"] for r in peers)
                  for i in range(config["repeats"])]
    no_10k = f"the step-cost sweep ({int(nodes.min())} to {int(nodes.max())} nodes) does not bracket 10k nodes"
    outcomes = {"converged": sum(bool(r["converged"]) for r in conv),
                "project_error": sum(bool(r["error"]) for r in conv),
                "out_of_budget": sum(not r["converged"] and not r["error"] for r in conv)}
    goal = config["step_cost_goal_ns"]
    claims = [
        Claim.robustness("all_runs_end_cleanly", outcomes, acceptable=("converged", "project_error"),
                         text="every time-to-converge run converged or stopped with the project's own error "
                              "(a run that returns unconverged, out of budget, breaks it)"),
        Claim.timing("faster_than_peer", peer_ratio, 1.0, higher_is_better=True,
                     text="our serial explicit step rate beats Origami Simulator's measured one on every pattern "
                          "it was timed on (per run: the smallest ratio over the patterns)"),
        Claim.between("step_cost_flat_in_n", step_exponent, -0.25, 0.25, kind="performance",
                      text="the explicit step costs O(n): ns per node-step has a log-log slope near 0 "
                           "from 1e3 nodes up"),
        Claim.holds("newton_scales_better", exponents.get("newton", math.nan),
                    exponents.get("newton", math.nan) < exponents.get("explicit", math.nan), kind="performance",
                    text="Newton's time to converge grows more slowly with n than the explicit "
                         "solver's (value: Newton's exponent)"),
    ]
    threads = Claim.timing(
        "step_cost_10k_threads", cost_10k_threads, goal,
        text=f"explicit step cost at 10k nodes with numba's threads (2 on this machine) within the project's "
             f"{fmt(goal)} ns/node-step goal, which allows threads (interpolated in log-log, per run)")
    serial = Claim.timing(
        "step_cost_10k_serial", cost_10k, goal,
        text=f"the serial (one-thread, default) explicit step cost at 10k nodes within the same {fmt(goal)} "
             "ns/node-step goal (serial is the default because numba's threads spin while waiting and are "
             "slower than serial on a busy machine)")
    claims += [threads, serial] if reach else [threads.not_checked(no_10k), serial.not_checked(no_10k)]
    claims += _fold_claims(config, through)
    return {"baseline_rss_mb": base, "steps": steps, "converge": conv, "peers": peers, "through_fold": through,
            "disclosures": list(DISCLOSURES),
            "time_exponents": exponents, "memory_exponents": mem_exponents, "step_exponent": step_exponent,
            "step_cost_10k_ns": float(np.median(cost_10k)), "step_cost_10k_ns_threads": float(np.median(cost_10k_threads)),
            "step_cost_10k_ns_runs": cost_10k, "step_cost_10k_ns_threads_runs": cost_10k_threads, "claims": claims}


# ------------------------------------------------------------------- report
def report(doc: dict, out_dir: Path) -> None:
    """Step cost and time-to-converge figures; tables of every sweep."""
    r = doc["result"]
    fig, ax = new_figure()
    n = [s["nodes"] for s in r["steps"]]
    ax.loglog(n, [s["ns_per_node_step_serial"] for s in r["steps"]], "o-", label="serial")
    ax.loglog(n, [s["ns_per_node_step_parallel"] for s in r["steps"]], "s-", label="numba threads")
    for p in r["peers"]:
        ax.loglog([p["nodes"]], [1e9 / (p["peer_steps_per_s"] * p["nodes"])], "k^")
    ax.loglog([], [], "k^", label="Origami Simulator (measured)")
    ax.set_xlabel("nodes")
    ax.set_ylabel("ns per node per step")
    ax.legend(fontsize=7)
    step_png = save_figure(fig, out_dir, "step_cost.png")

    fig, ax = new_figure()
    for solver in r["time_exponents"]:
        rows = [c for c in r["converge"] if c["solver"] == solver and c["converged"]]
        if rows:
            ax.loglog([c["nodes"] for c in rows], [c["wall_s"] for c in rows], "o-",
                      label=f"{solver} (p = {fmt(r['time_exponents'][solver], 3)})")
    ax.set_xlabel("nodes")
    ax.set_ylabel("wall time to converge (s)")
    ax.legend(fontsize=7)
    conv_png = save_figure(fig, out_dir, "time_to_converge.png")

    lines = ["## Explicit step cost (Miura k x k, all four terms)", "",
             "| cells | nodes | steps | ns/node-step serial | ns/node-step threads | steps/s serial | memory MB |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in r["steps"]:
        lines.append(f"| {s['cells']} | {s['nodes']} | {s['steps']} | {fmt(s['ns_per_node_step_serial'])} | "
                     f"{fmt(s['ns_per_node_step_parallel'])} | {fmt(s['steps_per_s_serial'])} | "
                     f"{fmt(s['memory_mb'])} |")
    lines += ["", f"Log-log slope of the serial step cost: {fmt(r['step_exponent'], 3)}; at 10k nodes "
              f"(interpolated in log-log, median of the runs): {fmt(r.get('step_cost_10k_ns_threads'))} "
              f"ns/node-step with numba's threads and {fmt(r['step_cost_10k_ns'])} ns/node-step serial (one "
              "thread, the default).  Every figure in the tables is the median of the repeated runs; the "
              "claims above give their spread.", "",
              "## Through bh.fold on a gmsh mesh", "",
              f"`bh.fold(model, solver='explicit', steps={r['through_fold']['steps']})` on the gmsh single-crease "
              f"sheet of {r['through_fold']['nodes']} nodes, checks every 100 steps: "
              f"{fmt(r['through_fold']['serial_ns'])} ns/node-step serial, "
              f"{fmt(r['through_fold']['threads_ns'])} with threads; the checks take "
              f"{fmt(100 * r['through_fold']['check_share'])} % of the time; the model build costs "
              f"{fmt(r['through_fold']['build_steps'])} serial steps.", "",
              "## Against the peer's measured step rate", "",
              "| pattern | nodes | ours steps/s (serial) | ours (threads) | Origami Simulator steps/s | ratio | "
              "peer figure from |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for p in r["peers"]:
        lines.append(f"| {p['pattern'].split('/')[-1]} | {p['nodes']} | {fmt(p['steps_per_s_serial'])} | "
                     f"{fmt(p['steps_per_s_parallel'])} | {fmt(p['peer_steps_per_s'])} | "
                     f"{fmt(p['steps_per_s_serial'] / p['peer_steps_per_s'])} | {p.get('peer_source', '-')} |")
    lines += ["", "## Time to converge", "",
              "| solver | cells | nodes | converged | steps / iterations | wall s | memory MB | note |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in r["converge"]:
        lines.append(f"| {c['solver']} | {c['cells']} | {c['nodes']} | {c['converged']} | {c['steps']} | "
                     f"{fmt(c['wall_s'])} | {fmt(c['memory_mb'])} | {c['error'][:80]} |")
    lines += ["", "Fitted exponents t ~ n^p: " + ", ".join(f"{s} {fmt(p, 3)}" for s, p in r["time_exponents"].items())
              + "; memory ~ n^q: " + ", ".join(f"{s} {fmt(q, 3)}" for s, q in r["memory_exponents"].items())
              + f".  Memory is peak RSS above a child that only imports barhinge ({fmt(r['baseline_rss_mb'])} MB)."]
    write_report_md(out_dir, doc, "\n".join(lines),
                    [(step_png, "Explicit step cost against node count"),
                     (conv_png, "Wall time to converge against node count")])
