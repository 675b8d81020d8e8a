"""The contact force pass of the explicit solver (`barhinge.solvers.explicit`).

Each step adds the penalty force at the positions of the start of the step
(`barhinge.contact.penalty.forces_with` and
`barhinge.contact.edges.subtract_gradient`, on the skin lists of
`barhinge.contact.term`) to the external loads and takes one step of the
solver's own kernel, so the contact force enters the semi-implicit Euler (or
Verlet) update like every other force.

No tunnelling in one step
-------------------------
After every step the largest nodal displacement (``max |v| dt``: the step
moves every node by v dt in both schemes) is compared with a quarter of the
contact distance delta. The distance from a node to a triangle (or between two
edges) changes by at most the sum of the largest displacements of its four
nodes, so below that bound it changes by at most delta / 2 per step: a node
(an edge) cannot pass from outside the contact zone (d >= delta) through the
triangle (the edge, d = 0) in one step without ending some step inside the
zone, where the penalty pushes it back. A step that moves some node further
(Origami Simulator's dynamics moves nodes fast while a fold starts) is checked
instead by the crossing tests of `barhinge.contact.crossing` between the
states before and after it; a crossing raises `SolverDivergedError` naming the
node and the triangle, or the two edges (reduce the time step). The time step
is bounded by the penalty's stiffness as well
(`barhinge.contact.term.ContactTerm.stable_dt`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import SolverDivergedError
from . import crossing, edges, penalty

#: Largest displacement of a node in one step, as a fraction of the contact distance,
#: below which no crossing test is needed (module doc).
STEP_FRACTION = 0.25


def advance(state, k: int, run, args: tuple, fext_index: int, dt_index: int) -> None:
    """Take ``k`` explicit steps of ``state`` (an `ExplicitState`) with the contact force.

    Parameters
    ----------
    state : barhinge.solvers.explicit.ExplicitState
    k : int
    run : callable
        The solver's step kernel (``run_steps`` or ``run_steps_parallel``),
        called with ``args`` for one step at a time.
    args : tuple
        Its arguments; ``args[0]`` (the step count) is replaced by 1 and
        ``args[fext_index]`` (the external forces) by loads plus contact force.
    fext_index, dt_index : int
        Positions in ``args`` of the external forces and of the time step (the
        Verlet switch follows it).
    """
    term = state.model.contact
    term.accept(None)  # dynamics has its own guard (module doc), not the static one
    loads = state.model.loads
    fext = np.empty_like(loads)
    limit = STEP_FRACTION * term.delta
    call = list(args)
    call[0] = 1
    call[fext_index] = fext
    x, v, dt, verlet = state.x, state.v, float(args[dt_index]), bool(args[dt_index + 1])
    for _ in range(k):
        term.update(x)
        penalty.forces_with(x, term.pairs, term.k, term.delta, loads, fext)
        edges.subtract_gradient(x, term.edge_pairs, term.edge_prm, term.k, term.delta, fext)
        run(*call)
        # the step's displacement: v dt in both schemes (Verlet sets v = (x' - x) / dt)
        if max_speed(v) * dt > limit:
            before = state.xprev if verlet else x - v * dt
            node, tri = crossing.first_crossing(before, x, term.faces)
            if node >= 0:
                raise SolverDivergedError(
                    f"explicit solver: node {node} passed through triangle {tri} in one step (it "
                    f"moved {np.linalg.norm(x[node] - before[node]):.3g}, contact distance "
                    f"{term.delta:.3g}); use a smaller time step (dt)")
            e, f = crossing.first_edge_crossing(before, x, term.edges)
            if e >= 0:
                a, b = term.edges[e], term.edges[f]
                raise SolverDivergedError(
                    f"explicit solver: edge ({a[0]}, {a[1]}) passed through edge ({b[0]}, {b[1]}) "
                    f"in one step (contact distance {term.delta:.3g}); use a smaller time step (dt)")


@njit(cache=True)
def max_speed(v):
    """Largest |v_i| over the nodes."""
    m = 0.0
    for i in range(v.shape[0]):
        s = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
        if s > m:
            m = s
    return np.sqrt(m)
