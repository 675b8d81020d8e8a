"""Explicit steps per second with and without the IPC barrier contact term, 10k-node stacked fold.

Scene: ``patterns.flat_sheet("right", n)`` (n = 100: 10,201 nodes, 20,000
triangles), the unit sheet laid out as an accordion of four layers (folded
at x = 0.25, 0.5, 0.75), each layer ``--gap`` thicknesses (default 1.5)
above the one below, so that every node is within the barrier's range
(dmin, dmin + dhat) = (t, 2 t) of the next layer; thickness t = 0.002.  The
cells across the folds stand upright (squeezed from a cell's width to the
layers' gap: the bars there start compressed).

Timed (wall clock, one thread for numba and for ipctk, best of
``--repeats``): ``--steps`` steps of `ExplicitState.advance` from that
state, at the barrier's time step (`BarrierTerm.stable_dt`), with the
``contact`` term and without it (same scene otherwise, same dt).  Also: one
broad-phase build, one collision-set build plus barrier gradient, and one CCD
call (`BarrierTerm.max_step`) on a step of the size the solver takes.

Run:  .venv/bin/python benchmarks/contact_barrier.py [--n 100] [--steps 20] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import barhinge as bh  # noqa: E402
from barhinge.scene import TERMS  # noqa: E402
from barhinge.solvers.explicit import ExplicitState  # noqa: E402


def stacked(n: int, layers: int, thickness: float, gap: float, contact: bool):
    """Model of the accordion stack (module doc) and its state (model units)."""
    mesh = bh.triangulate(bh.patterns.flat_sheet("right", n))
    kw = {"terms": TERMS + ("contact",), "thickness": thickness} if contact else {}
    m = bh.Model(bh.Scene(mesh, percent=0.0, loads={0: (0.0, 0.0, 1e-3)}, **kw))
    v = mesh.vertices_3d
    w = 1.0 / layers
    k = np.minimum((v[:, 0] / w).astype(int), layers - 1)
    u = v[:, 0] - k * w
    x = v.copy()
    # odd layers run back from one cell short of the fold, so that the cell across every fold
    # stands upright (a fold cell slanted across the gap brings its diagonal within half the
    # gap of the next layer's)
    x[:, 0] = np.where(k % 2 == 0, u, w - 1.0 / n - u)
    x[:, 2] = k * gap * thickness
    return m, m.from_pattern_units(x)


def wall(fn, repeats):
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--gap", type=float, default=1.5)
    a = ap.parse_args()
    try:
        import ipctk

        ipctk.set_num_threads(1)
    except (ImportError, AttributeError):
        pass
    t = 0.002
    mc, x = stacked(a.n, 4, t, a.gap, True)
    m0, _ = stacked(a.n, 4, t, a.gap, False)
    c = mc.contact
    dt = min(mc.dt, c.stable_dt(mc.masses, 0.9))
    gap0 = c.min_distance(x)
    print(f"stack: {mc.n_nodes} nodes, {len(mc.faces)} triangles, layers {a.gap} t apart; "
          f"smallest gap {gap0 / c.dmin:.3f} dmin; dt {dt:.3g} (bars alone {mc.dt:.3g})")
    if not gap0 > c.dmin:
        raise SystemExit("the stack starts with layers within the thickness (use n divisible by "
                         "4 and --gap > 1.4); nothing to time")

    def run(model, steps):
        def go():
            st = ExplicitState(model)
            st.x[:] = x
            st.xprev[:] = x
            st.advance(steps, dt, False)
            go.state = st
        return go

    run(m0, 2)()  # compile
    r1 = run(mc, 2)
    r1()
    t_none = wall(run(m0, a.steps), a.repeats) / a.steps
    go = run(mc, a.steps)
    t_contact = wall(go, a.repeats) / a.steps
    st = go.state
    print(f"explicit, without contact: {1.0 / t_none:10.1f} steps/s ({t_none * 1e3:.3f} ms/step)")
    print(f"explicit, with contact:    {1.0 / t_contact:10.1f} steps/s ({t_contact * 1e3:.3f} ms/step)"
          f"  overhead {(t_contact - t_none) / t_none:.1f} x the step without contact")
    print(f"  after the run: smallest gap {c.min_distance(st.x) / c.dmin:.4f} dmin, "
          f"{getattr(st, 'contact_cuts', 0)} steps cut by CCD, {c.rebuilds} broad-phase builds")
    t_build = wall(lambda: c.build(x), a.repeats)

    def coll_grad():
        c._cx = None
        c.gradient(x, np.zeros_like(x))
    t_grad = wall(coll_grad, a.repeats)
    xn = x + 1e-3 * c.dmin * np.random.default_rng(0).normal(size=x.shape)
    n_pairs = len(c.collisions(x))
    t_ccd = wall(lambda: c._ipc.compute_collision_free_stepsize(
        c.mesh, np.asfortranarray(x), np.asfortranarray(xn), min_distance=c.dmin,
        narrow_phase_ccd=c.ccd), a.repeats)
    print(f"  broad phase {t_build * 1e3:.1f} ms; collision set ({n_pairs} pairs) + gradient "
          f"{t_grad * 1e3:.1f} ms; one CCD call {t_ccd * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
