"""The contact force pass of the explicit solver (`barhinge.solvers.explicit`).

Each step adds the penalty force at the positions of the start of the step
(`barhinge.contact.penalty.gradient`, on the skin list of
`barhinge.contact.term`) to the external loads and takes one step of the
solver's own kernel, so the contact force enters the semi-implicit Euler (or
Verlet) update like every other force.

No tunnelling in one step
-------------------------
After every step the largest nodal displacement is checked against a quarter
of the contact distance delta.  The distance from a node to a triangle
changes by at most the sum of the largest displacements of the node and of
the triangle's vertices, so it changes by at most delta / 2 per step: a node
cannot pass from outside the contact zone (d >= delta) through the triangle
(d = 0) in one step without being inside the zone, where the penalty pushes
it back, at the end of some step.  A step that moves a node further raises
`SolverDivergedError` naming the node (reduce the time step).  The time step
is bounded by the penalty's stiffness as well
(`barhinge.contact.term.ContactTerm.stable_dt`).
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverDivergedError
from .term import max_displacement

#: Largest displacement of a node in one step, as a fraction of the contact distance.
STEP_FRACTION = 0.25


def advance(state, k: int, run, args: tuple, fext_index: int) -> None:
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
    fext_index : int
    """
    term = state.model.contact
    term.accept(None)  # dynamics has its own guard (module doc), not the static one
    loads = state.model.loads
    fext = np.empty_like(loads)
    gc = np.empty_like(loads)
    before = np.empty_like(state.x)
    limit = STEP_FRACTION * term.delta
    call = list(args)
    call[0] = 1
    call[fext_index] = fext
    for _ in range(k):
        gc[:] = 0.0
        term.gradient(state.x, gc)
        np.subtract(loads, gc, out=fext)
        before[:] = state.x
        run(*call)
        moved = max_displacement(state.x, before)
        if moved > limit:
            node = int(np.argmax(np.linalg.norm(state.x - before, axis=1)))
            raise SolverDivergedError(
                f"explicit solver: node {node} moved {moved:.3g} in one step, more than "
                f"{STEP_FRACTION:g} of the contact distance {term.delta:.3g}, so it could pass "
                "through a layer; use a smaller time step (dt)")
