"""Cost of an adjoint sensitivity against one Newton iteration, and its agreement with refolds.

Goal (issue 28): the gradient of one quantity with respect to every parameter at most 3x
one Newton iteration of the same scene, on a 10k-node sheet; agreement with finite
differences of refolded equilibria within a relative 2-norm error of 1e-5 on every
parameter kind, on patterns the tests have not seen.

Cost.  A triangulated Miura-ori of ``--cells`` x ``--cells`` unit cells (50: 10,201 nodes,
30,603 unknowns) of 20 mm panels with a thick `barhinge.PhysicalStiffness` sheet (E 4 GPa,
nu 0.3, t 10 mm, L* 1 mm; bars, fold and facet hinges), folded 30 % by Newton to 1e-10.
Thinner sheets are certified mechanisms at this size, which `barhinge.sensitivity`
refuses: the certificate counts a free eigenvalue below 1e-9 max |K_ii| as zero, and at
t = 3 mm, L* = 2 mm the lowest (0.0144) is below that threshold (about 0.03); at t = 10 mm
it is 7.7 against 0.2.  Timed, as the smallest process CPU time of
``--repeat`` calls after a warm-up:

* one Newton iteration, as ``benchmarks/newton_iteration.py`` splits it: gradient and
  free-block Hessian assembly, the numeric Cholesky factorisation (its symbolic analysis
  reused, as every iteration of a run does), one solve and one energy evaluation;
* ``barhinge.sensitivity(result, ("fold_angle", e), every parameter, scene=model)``: the
  first call on the Model that was folded (its Hessian's sparsity pattern built, the
  factor's ordering and symbolic analysis not yet), the first call on a fresh Model of
  the scene (both built), a repeated call (both kept per model, as in a designer's loop),
  and the call with the `Scene` (a Model built inside: what ``scene`` omitted costs).

Agreement.  Two sheets not in the tests: a Miura-ori 3 x 2 (sides 1 and 1.3, sector angle
1.2 rad, Origami Simulator, 55 %, automatic supports) and a Miura-ori 2 x 1 with
physical stiffness clamped at one end (its first two columns of vertices) and loaded at the
other (45 %).  For each parameter
kind the adjoint against `barhinge.sensitivities.refold.difference` (Newton refolds to
1e-11, `REFOLD_TOL`; Richardson on h and h/2), the relative 2-norm error over the parameter's vector
(fold targets and crease stiffnesses: every crease; loads and vertices: three random unit
directions).

The machine is shared: compare figures of one run; CPU time, not wall time.

Measured (2026-12-25, shared 2-core machine, load 2.5, CHOLMOD, defaults), after the
Model's stiffness rules and the Hessian's pattern were made cheap to build (the same day,
before: 2.2x, 2.7-3.7x, 1.8x and 4.0-5.2x): one Newton iteration 0.394 s (factorisation
0.351); the adjoint w.r.t. all nine parameter kinds 0.897 s on the folded Model (2.3x),
0.949 s on a fresh Model (2.4x: its Hessian pattern built too), 0.656 s repeated (1.7x),
1.14 s with the Scene (2.9x: a Model built, what `bh.sensitivity(result, ...)` does by
default); largest relative error against refolds 1.2e-7 (vertices), every other kind
below 4e-8.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/sensitivity_cost.py [--cells 50] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import barhinge as bh
from barhinge.linalg.factorization import Cholesky
from barhinge.linalg.linear import StaticProblem, shifted_factor
from barhinge.sensitivities import refold
from barhinge.sensitivities.parameters import ORIGAMI_SIMULATOR, PHYSICAL

from _timing import min_cpu

#: the goal: adjoint gradient / one Newton iteration
GOAL = 3.0
#: residual of the refolds: 1e-12 is below the round-off floor of the clamped physical sheet
#: (a refold stopped at 1.1e-12), and 1e-11 is far below what the 1e-5 agreement needs
REFOLD_TOL = 1e-11
MODEL_PARAMETERS = ("fold_targets", "percent", "crease_stiffness", "loads", "vertices")


def _cpu(fn):
    t = time.process_time()
    fn()
    return time.process_time() - t


def _fold_edge(scene):
    """A crease near the middle of the sheet."""
    fold = np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))
    v = scene.mesh.vertices_3d
    mid = 0.5 * (v[scene.mesh.edges[fold, 0]] + v[scene.mesh.edges[fold, 1]])
    return int(fold[np.argmin(np.linalg.norm(mid - v.mean(axis=0), axis=1))])


def cost(cells: int, repeat: int) -> dict:
    """CPU seconds of one Newton iteration and of the adjoint on the Miura of ``cells``."""
    sheet = bh.PhysicalStiffness(E=4e9, nu=0.3, t=1e-2, crease_length_scale=1e-3)
    pattern = bh.patterns.miura(cells, cells, 0.02, 0.02, np.radians(60))
    scene = bh.Scene(bh.triangulate(pattern), stiffness=sheet,
                     terms=("bars", "fold_hinges", "facet_hinges"), percent=0.3)
    model = bh.Model(scene)
    t = time.process_time()
    res = bh.fold(model, solver="newton", tol=1e-10)
    fold_cpu = time.process_time() - t
    assert res.converged, res.certificate.reason
    x = model.from_pattern_units(res.positions)
    # one Newton iteration (benchmarks/newton_iteration.py's split)
    prob = StaticProblem(model, percent_start=model.percent)
    prob.set_t(1.0)
    prob.refresh_supports(x)
    k = prob.reduced_hessian(x)
    chol = Cholesky()
    shifted_factor(k, factor=chol)
    g = prob.gradient(x).reshape(-1)[prob.free]
    parts = dict(
        assembly=min_cpu(lambda: (prob.gradient(x), prob.reduced_hessian(x)), repeat),
        factor=min_cpu(lambda: shifted_factor(k, factor=chol), repeat),
        solve=min_cpu(lambda: chol.solve(-g), repeat),
        energy=min_cpu(lambda: prob.energy(x), repeat),
    )
    iteration = sum(parts.values())
    q = ("fold_angle", _fold_edge(scene))
    wrt = MODEL_PARAMETERS + PHYSICAL
    folded = _cpu(lambda: bh.sensitivity(res, q, wrt, scene=model))
    fresh = bh.Model(scene)
    first = _cpu(lambda: bh.sensitivity(res, q, wrt, scene=fresh))
    repeated = min_cpu(lambda: bh.sensitivity(res, q, wrt, scene=fresh), repeat)
    with_scene = _cpu(lambda: bh.sensitivity(res, q, wrt, scene=scene))
    return dict(nodes=model.n_nodes, free=len(prob.free), fold_cpu=fold_cpu,
                newton_iterations=res.steps, iteration=iteration, parts=parts, folded=folded, first=first,
                repeated=repeated, with_scene=with_scene, cholesky=chol.backend)


def _error(adjoint, reference):
    adjoint, reference = np.atleast_1d(adjoint), np.atleast_1d(reference)
    return float(np.linalg.norm(adjoint - reference) / np.linalg.norm(reference))


def _unit(n, i):
    e = np.zeros(n)
    e[i] = 1.0
    return e


def agreement(scene, quantity, names, seed: int = 11) -> list[tuple[str, float, float, int]]:
    """``(name, relative error, largest step study / |reference|, refolds)`` per parameter."""
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable", res.certificate.reason
    d = bh.sensitivity(res, quantity, names)
    fold = np.flatnonzero(np.isin(np.asarray(scene.mesh.assignments), ["M", "V"]))
    rng = np.random.default_rng(seed)
    out = []
    for name in names:
        if name in ("fold_targets", "crease_stiffness"):
            h = 1e-3 if name == "fold_targets" else 1e-3 * float(np.median(bh.Model(scene).hinge_k))
            dirs = [_unit(scene.mesh.n_edges, e) for e in fold]
            ad = [d[name][e] for e in fold]
        elif name in ("loads", "vertices"):
            shape = res.positions.shape if name == "loads" else scene.mesh.vertices.shape
            dirs = [v / np.linalg.norm(v) for v in rng.standard_normal((3,) + shape)]
            scale = max(float(np.abs(bh.Model(scene).loads).max()), 1e-12)
            h = 1e-2 * scale if name == "loads" else 1e-4
            ad = [float(np.sum(d[name] * v)) for v in dirs]
        else:
            dirs = [1.0]
            h = 1e-3 * (getattr(scene.stiffness, name) if name != "percent" else 1.0)
            ad = [d[name]]
        pairs = [refold.difference(res, quantity, name, h, v, tol=REFOLD_TOL) for v in dirs]
        ref = np.array([p[0] for p in pairs])
        step = max(p[1] for p in pairs) / max(float(np.linalg.norm(ref)), 1e-300)
        out.append((name, _error(ad, ref), step, 4 * len(dirs)))
    return out


def _unseen_scenes():
    """The two sheets of the module doc."""
    os_scene = bh.Scene(bh.triangulate(bh.patterns.miura(3, 2, 1.0, 1.3, 1.2)), percent=0.55)
    mesh = bh.triangulate(bh.patterns.miura(2, 1, 1.0, 1.0, 1.1))
    v = mesh.vertices_3d
    # the first two columns of vertices clamped (one column is a straight line: a hinge)
    left = np.flatnonzero(v[:, 0] < v[:, 0].min() + np.sin(1.1) + 1e-9)
    right = np.flatnonzero(v[:, 0] > v[:, 0].max() - 1e-9)
    loads = {int(i): (0.0, 0.0, 1e-5) for i in right}
    phys = bh.Scene(mesh, stiffness=bh.PhysicalStiffness(E=1.0, nu=0.25, t=0.05, crease_length_scale=0.3),
                    terms=("bars", "fold_hinges", "facet_hinges"), supports=[int(i) for i in left],
                    loads=loads, percent=0.45)
    return [("miura 3x2 OrigamiSimulator, fold angle", os_scene, ("fold_angle", _fold_edge(os_scene)),
             ("fold_targets", "percent", "crease_stiffness") + ORIGAMI_SIMULATOR),
            ("miura 2x1 physical, clamped, compliance", phys, "compliance", MODEL_PARAMETERS + PHYSICAL)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"shared machine, load {os.getloadavg()[0]:.1f}; smallest CPU time of {args.repeat} (s)\n")
    c = cost(args.cells, args.repeat)
    p = c["parts"]
    print(f"miura {args.cells}x{args.cells} physical: {c['nodes']} nodes, {c['free']} free unknowns, "
          f"Cholesky {c['cholesky']}; Newton fold {c['fold_cpu']:.1f} s CPU in "
          f"{c['newton_iterations']} iterations")
    print(f"one Newton iteration     {c['iteration']:8.4f} s  (assembly {p['assembly']:.4f}, factor "
          f"{p['factor']:.4f}, solve {p['solve']:.4f}, energy {p['energy']:.4f})")
    for label, key in (("adjoint, folded Model", "folded"), ("adjoint, fresh Model", "first"),
                       ("adjoint, repeated call", "repeated"), ("adjoint, with the Scene", "with_scene")):
        ratio = c[key] / c["iteration"]
        verdict = "meets" if ratio <= GOAL else "MISSES"
        print(f"{label:24s} {c[key]:8.4f} s  = {ratio:5.2f} x one iteration ({verdict} the "
              f"{GOAL:g}x goal)")
    print(f"  (one quantity w.r.t. {', '.join(MODEL_PARAMETERS + PHYSICAL)})\n")
    print(f"{'sheet / parameter':52s} {'rel. error':>11s} {'step study':>11s} {'refolds':>8s}")
    worst = 0.0
    for label, scene, q, names in _unseen_scenes():
        print(label)
        for name, err, step, n in agreement(scene, q, names):
            worst = max(worst, err)
            print(f"  {name:50s} {err:11.2e} {step:11.2e} {n:8d}")
    print(f"\nlargest relative error {worst:.2e} ({'meets' if worst <= 1e-5 else 'MISSES'} the 1e-5 goal)")


if __name__ == "__main__":
    main()
