"""Steps per second of the explicit solver: continuum panels against Filipov panels, same mesh.

Scene: a Miura sheet (`barhinge.patterns.miura`, cells x cells, a = b = 1,
alpha = 60 deg) meshed by gmsh conforming to its creases at size ``--h`` times
the sheet's size (`barhinge.meshing.gmsh_mesh.mesh`), paper-like material
(E = 1e3, nu = 0.3, t = 0.01, L* = 1), folding to 50 %.  For each panel model
(``panels="filipov"``: the preset's bars, fold and facet hinges;
``"continuum"``: fold hinges, membranes, panel bending, one damper per edge,
`barhinge.solvers.explicit_continuum`) one warm-up run (numba compilation),
then ``--steps`` explicit steps (``steps=``, checks every 100), best of
``--repeats``.  Printed: nodes, triangles, steps / s, and the time step each
model takes (its stable step; the continuum one from eq. 1-2 of
`explicit_continuum`), so steps per unit of simulated time follow too, and the
time of one call of each continuum term's gradient alone.

Run:  .venv/bin/python benchmarks/explicit_continuum.py [--cells 4] [--h 0.05] [--steps 5000]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from _continuum_sheet import PANELS, add_sheet_arguments, miura_mesh, paper


def main(argv=None) -> None:
    import barhinge as bh
    from barhinge.solvers import explicit

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_sheet_arguments(ap)
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    mesh, label = miura_mesh(args.cells, args.h)
    print(f"{label}, {args.steps} steps")
    for panels in PANELS:
        scene = bh.Scene(mesh, stiffness=paper(panels), percent=0.5)
        model = bh.Model(scene)
        explicit.solve(model, steps=200)  # compile
        best = math.inf
        for _ in range(args.repeats):
            model = bh.Model(scene)
            t0 = time.perf_counter()
            res = explicit.solve(model, steps=args.steps)
            best = min(best, time.perf_counter() - t0)
        if model.continuum_terms:
            _split(model)
        print(f"  {panels:9s} terms {','.join(model.terms):40s} {args.steps / best:10.0f} steps/s  "
              f"dt {res.info['dt']:.3e}  ({args.steps / best * res.info['dt']:.3g} time units / s)")


def _split(model, calls: int = 2000) -> None:
    """Time per call of the membrane and plate gradients alone (the terms' own kernels, warm)."""
    from barhinge.terms import membranes, plates

    x = model.x0.copy()
    g = np.zeros_like(x)
    for name, fn, args in (
            ("membranes", membranes.gradient, (model.mem_faces, model.mem_shape, model.mem_ah,
                                               model.mem_lam, model.mem_mu)),
            ("panel_bending", plates.gradient, model._plate_args())):
        fn(x, *args, g)
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(x, *args, g)
        print(f"    {name:13s} gradient {1e6 * (time.perf_counter() - t0) / calls:8.1f} us / call")


if __name__ == "__main__":
    main()
