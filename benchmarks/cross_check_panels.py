"""k_bh / k_shell - 1 of the cross-check study's patterns with both panel models of PhysicalStiffness.

For every pattern and load case of `studies.cross_check_study.CONFIG` (Miura
4 x 4 stretch and bend, waterbomb stretch and bend, Kresling compress and
twist; the same material, crease length scales, fold percents, forces and
shell levels), the pattern is folded (`studies.cross_check_study.pattern_scene`:
`barhinge.fold`, contact off) and cross-checked (`studies.crosscheck.cross_check`)
twice: with today's ``panels="filipov"`` (bars, fold hinges and facet hinges, the
study's terms) and with ``panels="continuum"`` (fold hinges, constant-strain
membranes and the plate triangle; the preset's default terms).  Printed per case: the
stiffness ratio minus one against the shell's Richardson-extrapolated
compliance, the shell's own error estimate, and the seconds of the check.
Each model is compared at its own folded state.

Run:  .venv/bin/python benchmarks/cross_check_panels.py [--quick] [--h H] [--levels 1 2 4]
(--quick: the study's QUICK_CONFIG, coarser patterns and shell levels 1, 2, 4;
--h: the flat patterns meshed by gmsh to size H times the pattern's size)
"""

from __future__ import annotations

import argparse
import time


def main(argv=None) -> None:
    from studies.cross_check_study import CONFIG, QUICK_CONFIG, pattern_scene
    from studies.crosscheck import cross_check, natural_load_case

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--patterns", nargs="*", default=None, help="names to run (default all)")
    ap.add_argument("--h", type=float, default=None,
                    help="gmsh mesh size as a fraction of the pattern's size (default: one "
                         "triangulated panel per face, as the study)")
    ap.add_argument("--levels", type=int, nargs="*", default=None, help="shell levels (default the study's)")
    ap.add_argument("--panels", nargs="*", default=["filipov", "continuum"])
    args = ap.parse_args(argv)
    config = QUICK_CONFIG if args.quick else CONFIG
    print(f"{'pattern':10s} {'case':10s} {'panels':9s} {'k_bh/k_shell-1':>14s} {'shell err':>9s} "
          f"{'check s':>8s}")
    for spec in config["patterns"]:
        if args.patterns and spec["name"] not in args.patterns:
            continue
        levels = args.levels or spec.get("levels", config["levels"])
        for panels in args.panels:
            t0 = time.perf_counter()
            scene, result, X, size = pattern_scene(spec, config["material"], panels, args.h)
            if result is not None and not result.equilibrium:
                print(f"{spec['name']:10s} {'-':10s} {panels:9s} fold: {result.status} "
                      f"({time.perf_counter() - t0:.1f} s)", flush=True)
                continue
            for case, force in spec["cases"]:
                f, supports = natural_load_case(scene.mesh, X, case, force * size)
                state = scene if result is None else result
                check = cross_check(state, {case: f}, scene=None if result is None else scene,
                                    supports=supports, levels=levels)
                c = check.cases[case]
                print(f"{spec['name']:10s} {case:10s} {panels:9s} {c.stiffness_ratio - 1:+14.3f} "
                      f"{c.shell_error:9.3f} {check.wall_time:8.1f}", flush=True)


if __name__ == "__main__":
    main()
