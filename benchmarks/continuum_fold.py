"""Cost of a Newton fold with the continuum panels against today's PhysicalStiffness, same mesh.

Scene: a Miura sheet (`barhinge.patterns.miura`, cells x cells, a = b = 1,
alpha = 60 deg) meshed by gmsh conforming to its creases at size ``--h``
times the sheet's size (`barhinge.meshing.gmsh_mesh.mesh`), paper-like
material (E = 1e3, nu = 0.3, t = 0.01, L* = 1), folded to 50 % with
``solver="newton"`` (contact off), once per panel model:
``panels="filipov"`` (bars, fold hinges, facet hinges, face springs off) and
``"continuum"`` (fold hinges, membranes, panel bending).  Timed (wall clock,
best of ``--repeats``): building the Model (the plate patches are assembled in
Python, once), and the fold from that Model; printed with the Newton
iterations and the final residual.

Run:  .venv/bin/python benchmarks/continuum_fold.py [--cells 4] [--h 0.05] [--repeats 2]
"""

from __future__ import annotations

import argparse
import math
import time

from _continuum_sheet import PANELS, add_sheet_arguments, miura_mesh, paper


def main(argv=None) -> None:
    import barhinge as bh

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_sheet_arguments(ap)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    mesh, label = miura_mesh(args.cells, args.h)
    print(label)
    for panels in PANELS:
        stiffness = paper(panels)
        terms = ("bars", "fold_hinges", "facet_hinges") if panels == "filipov" else None
        build, solve = math.inf, math.inf
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            model = bh.Model(bh.Scene(mesh, stiffness=stiffness, terms=terms, percent=0.5))
            t1 = time.perf_counter()
            result = bh.fold(model, solver="newton")
            t2 = time.perf_counter()
            build, solve = min(build, t1 - t0), min(solve, t2 - t1)
        print(f"  {panels:9s} build {build:7.2f} s  fold {solve:7.2f} s  status {result.status}  "
              f"iterations {result.steps}  residual {result.certificate.residual:.1e}")


if __name__ == "__main__":
    main()
