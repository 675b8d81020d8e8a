"""Fold targets fitted to a folded shape: adjoint gradients against finite differences.

Goal (issue 28): on a sheet with at least 50 fold targets fitted, at least 20x fewer
equilibrium solves with adjoint gradients than with finite-difference gradients, to the
same optimum.

The sheet: a triangulated Miura-ori of ``--cells`` x ``--cells`` unit cells (3: 49 nodes,
60 creases) with Origami Simulator's preset at 50 %.  ``--target`` picks what the folded
shape is fitted to:

* ``perturbed`` (default, the original benchmark): the same sheet folded with every
  crease's full target moved by a seeded uniform ``+-0.3`` rad; the mismatch is the sum
  of squared errors of every node-to-node distance (independent of where the sheet sits).
* ``saddle``: the surface z = c (x^2 - y^2) with c = 0.05 per pattern unit (`SADDLE_C`;
  a least-squares saddle through the sheet folded at the pattern's own targets has
  c = 0.031, so the target asks for some 60 % more twist than the sheet has: reachable
  in part).
  For the surface the mismatch is the least, over rotations R of the sheet about its
  node mean and over the surface's height h, of sum_k (z_k - q(x_k, y_k) - h)^2 with
  (x, y, z)_k = R (p_k - mean p): the vertical distance of every node to the surface.  h
  is eliminated in closed form (the mean residual), R fitted by an inner Levenberg-
  Marquardt from R = I, so the mismatch is invariant to every rigid motion of the sheet.
  That is needed, not a nicety: `barhinge.sensitivity` holds the rigid modes by supports
  chosen at the folded state and the fold from flat holds them by others, so with the
  sheet only centred (not rotated) the adjoint gradient was that of another function
  (opposite sign to central differences on 4 of 4 creases checked) and L-BFGS-B stopped
  at 0.30 while finite differences went on to 0.08.  Each fold target is kept within its
  assignment's range (valley 0..pi, mountain -pi..0) by L-BFGS-B's bounds; unbounded,
  the first line search folds creases past 180 deg.

SciPy's L-BFGS-B minimises the mismatch from the pattern's own targets twice with the
same options: once with the gradient of `barhinge.sensitivity` (one fold and one adjoint
per evaluation), once with its own forward-difference gradient (one fold per evaluation
and per crease).  Every evaluation folds from the flat sheet by Newton to 1e-11, so both
see the same function.  Defaults: ``perturbed`` maxiter 100, ftol 1e-15, gtol 1e-10 (the
original figures); surfaces maxiter 1000, ftol 1e-10, gtol 1e-6, so both runs stop on
convergence, not on the iteration limit.

Printed: equilibrium solves, CPU time, iterations, the mismatch reached, L-BFGS-B's
termination message, the targets left at a bound, the largest difference between the two
fitted target vectors and (``perturbed``) between each and the targets the shape was
made with.

Measured, ``--target perturbed`` (2026-12-25, shared 2-core machine, load 7, defaults):
adjoint 110 solves, 9.4 s CPU, mismatch 0.53 -> 4.60e-5; finite differences 6,588
solves, 412 s, 4.81e-5; ratio 59.9x; fitted targets within 0.02 rad of each other, both
stopped at 100 iterations (0.06 and 0.08 rad from the targets the shape was made with).

Measured, ``--target saddle`` (2026-12-25, this shared 2-core machine with a CI run on
the other core, load 2.0 by `os.getloadavg`, defaults): mismatch 6.104 at the start;
adjoint 251 solves, 14.8 s CPU, 231 iterations, 3.836e-2; finite differences 14,213
solves, 535.5 s, 212 iterations, 3.836e-2; ratio 56.6x.  Both stopped on convergence
("CONVERGENCE: RELATIVE REDUCTION OF F <= FACTR*EPSMCH"), 37 of 60 targets at a bound in
each.  The same optimum in value (equal to 4 digits), not in targets: the two fitted
vectors differ by up to 1.335 rad, so the saddle's optimum is a flat valley in which
some creases' targets barely move the folded shape.  A dome (a spherical cap, tried the
same day) is not offered: both L-BFGS-B runs ended "ABNORMAL" (line search failed), likely
because the inner rotation fit has a flat direction for a surface of revolution.

The problem and the fit are `studies.inverse_design.FoldTargetFit` and
`studies.inverse_design.fit_fold_targets` (the study ``inverse_design`` runs the saddle's two
fits as its points and checks them); this script prints them.

Run:  .venv/bin/python benchmarks/inverse_design.py [--target perturbed|saddle]
      [--cells 3] [--maxiter N] [--ftol F] [--gtol G]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

GOAL = 20.0


def run(cells: int, maxiter: int, target: str = "perturbed", ftol: float = 1e-15,
        gtol: float = 1e-10) -> dict:
    """Both fits, same options: {"adjoint": ..., "differences": ...} of
    `studies.inverse_design.fit_fold_targets`."""
    from studies.inverse_design import fit_fold_targets

    return {label: fit_fold_targets(cells, target, label, maxiter=maxiter, ftol=ftol, gtol=gtol)
            for label in ("adjoint", "differences")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=3)
    ap.add_argument("--target", choices=("perturbed", "saddle"), default="perturbed")
    ap.add_argument("--maxiter", type=int, default=None,
                    help="L-BFGS-B iteration limit (default 100 perturbed, 1000 surfaces)")
    ap.add_argument("--ftol", type=float, default=None,
                    help="L-BFGS-B ftol (default 1e-15 perturbed, 1e-10 surfaces)")
    ap.add_argument("--gtol", type=float, default=None,
                    help="L-BFGS-B gtol (default 1e-10 perturbed, 1e-6 surfaces)")
    args = ap.parse_args(argv)
    surf = args.target != "perturbed"
    maxiter = args.maxiter if args.maxiter is not None else (1000 if surf else 100)
    ftol = args.ftol if args.ftol is not None else (1e-10 if surf else 1e-15)
    gtol = args.gtol if args.gtol is not None else (1e-6 if surf else 1e-10)
    out = run(args.cells, maxiter, args.target, ftol, gtol)
    a, f = out["adjoint"], out["differences"]
    print(f"target {args.target}; L-BFGS-B maxiter {maxiter}, ftol {ftol:g}, gtol {gtol:g}")
    print(f"miura {args.cells}x{args.cells}: {a['n']} fold targets fitted, mismatch at the start "
          f"{a['start']:.4g}; shared machine, load {os.getloadavg()[0]:.1f}")
    print(f"{'gradient':12s} {'solves':>7s} {'CPU s':>8s} {'iterations':>10s} {'mismatch':>11s} "
          f"{'max |phi - phi_goal|':>21s}")
    for label, r in out.items():
        goal = f"{r['goal_error']:21.3e}" if not surf else f"{'(no such targets)':>21s}"
        print(f"{label:12s} {r['solves']:7d} {r['cpu']:8.1f} {r['nit']:10d} {r['fun']:11.3e} {goal}")
    for label, r in out.items():
        print(f"{label:12s} stopped: {r['message']}; {r['at_bounds']} targets at a bound")
    ratio = f["solves"] / a["solves"]
    print(f"\nsolves ratio {ratio:.1f}x ({'meets' if ratio >= GOAL else 'MISSES'} the {GOAL:g}x goal); "
          f"the two fitted targets differ by at most {np.abs(np.subtract(a['x'], f['x'])).max():.3e} rad")


if __name__ == "__main__":
    main()
