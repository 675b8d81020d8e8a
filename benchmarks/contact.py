"""Cost of the contact term per explicit step against the rest of the step, 10k-node stacked fold.

Scene: ``patterns.flat_sheet("right", 100)`` (10,201 nodes), the unit sheet
laid out as an accordion of four layers (folded at x = 0.25, 0.5, 0.75, each
layer ``0.8 thickness`` above the one below it), so every node is in contact
with the layer next to it.  Two stacks: ``aligned`` (the folds map nodes onto
nodes, as a flat fold does: every node sits over a vertex of the next layer
and is in contact with all the triangles around it, the worst case) and
``offset`` (every other layer shifted by a third of a cell, so that a node
sits over the interior of one or two triangles).  The model
has all four terms of the Origami Simulator preset plus ``contact``.

Timed on the same state, CPU time of this thread, minimum over ``--repeats``:

* ``rest``: one explicit step without contact (`run_steps`, 1 step, the
  kernel the contact pass calls);
* ``contact``: the contact pass of one step (`barhinge.contact.dynamics`:
  the skin-list check plus the node-to-triangle and edge-to-edge penalty
  forces);
* ``step``: `ExplicitState.advance` with contact, per step (both, with the
  per-step displacement check and the Python loop around them);
* ``rebuild``: one neighbour-list build (amortised over the steps between
  rebuilds, printed apart).

Overhead = (step with contact - rest) / rest; goal <= 50 %.

On a loaded machine the times are noisy; ``--only rest|contact|none`` runs
just that part ``--steps`` times after the set-up, so that instruction counts
of three runs under ``valgrind --tool=callgrind`` give the load-independent
ratio (contact - none) / (rest - none).

Run:  .venv/bin/python benchmarks/contact.py [--repeats 5] [--steps 50] [--only PART]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import barhinge as bh
from barhinge.contact import edges, penalty
from barhinge.scene import TERMS
from barhinge.solvers.explicit import ExplicitState, run_steps

GOAL = 0.5


def stacked(n: int = 100, layers: int = 4, thickness: float = 0.002, offset: bool = False):
    """Model of the accordion stack (module doc) and its state (model units)."""
    mesh = bh.triangulate(bh.patterns.flat_sheet("right", n))
    sc = bh.Scene(mesh, percent=0.0, terms=TERMS + ("contact",), thickness=thickness,
                  loads={0: (0.0, 0.0, 1e-3)})
    m = bh.Model(sc)
    v = mesh.vertices_3d
    w = 1.0 / layers
    k = np.minimum((v[:, 0] / w).astype(int), layers - 1)
    u = v[:, 0] - k * w
    x = v.copy()
    x[:, 0] = np.where(k % 2 == 0, u, w - u)
    x[:, 2] = k * 0.8 * thickness
    if offset:
        x[:, 1] += (k % 2) / (3.0 * n)
    return m, m.from_pattern_units(x)


def cpu(fn, repeats):
    best = np.inf
    for _ in range(repeats):
        t0 = time.thread_time()
        fn()
        best = min(best, time.thread_time() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--only", choices=("rest", "contact", "none"))
    a = ap.parse_args()
    for offset in (False, True):
        measure(a, offset)


def measure(a, offset):
    """Time the parts (module doc) on one stack and print them."""
    m, x = stacked(offset=offset)
    st = ExplicitState(m)
    st.x[:] = x
    dt = min(m.dt, m.contact.stable_dt(m.masses, 0.9)) * 1e-3  # tiny: the state stays put
    m.contact.build(st.x)
    n_active = len(m.contact.active(st.x))
    n_edge_active = len(m.contact.active_edges(st.x)[0])
    args = (1, st.x, st.v, st.xprev, st.theta, st.grad, m.loads, st.inv_m, st.free, m.bars, m.bar_k,
            m.bar_rest, m.bar_damping, m.hinges, m.hinge_k, m.hinge_target, m.faces, m.face_k,
            m.face_rest, dt, False, m._bar_laws, m.bar_law, st.bar_lp[0], st.bar_lp[1],
            m._hinge_laws, m.hinge_law, st.hinge_lp[0], st.hinge_lp[1], st.peer_branch)
    run_steps(*args)
    st.advance(1, dt, False)
    k = a.steps

    def rest():
        for _ in range(k):
            run_steps(*args)

    fext = np.empty_like(st.x)

    def contact():
        for _ in range(k):
            m.contact.update(st.x)
            penalty.forces_with(st.x, m.contact.pairs, m.contact.k, m.contact.delta, m.loads, fext)
            edges.subtract_gradient(st.x, m.contact.edge_pairs, m.contact.edge_prm, m.contact.k,
                                    m.contact.delta, fext)

    def step():
        st.advance(k, dt, False)

    if a.only is not None:
        {"rest": rest, "contact": contact, "none": lambda: None}[a.only]()
        return
    t_rest = cpu(rest, a.repeats) / k
    t_contact = cpu(contact, a.repeats) / k
    t_step = cpu(step, a.repeats) / k
    t_build = cpu(lambda: m.contact.build(st.x), a.repeats)
    over = (t_step - t_rest) / t_rest
    print(f"{'offset' if offset else 'aligned'} stacked fold: {m.n_nodes} nodes, {len(m.faces)} triangles, {len(m.contact.pairs)} "
          f"node-triangle candidate pairs, {n_active} in contact, {len(m.contact.edge_pairs)} edge "
          f"pairs, {n_edge_active} in contact; load {os.getloadavg()[0]:.2f}")
    print(f"rest of the step     {1e3 * t_rest:8.3f} ms")
    print(f"contact pass         {1e3 * t_contact:8.3f} ms  ({100 * t_contact / t_rest:.1f} % of the rest)")
    print(f"step with contact    {1e3 * t_step:8.3f} ms")
    print(f"list rebuild         {1e3 * t_build:8.3f} ms  (once per skin/2 of motion)")
    print(f"overhead             {100 * over:8.1f} %  (goal <= {100 * GOAL:.0f} %): "
          f"{'PASS' if over <= GOAL else 'FAIL'}")


if __name__ == "__main__":
    main()
