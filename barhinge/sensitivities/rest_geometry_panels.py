"""The continuum panels' rest shapes as functions of the flat sheet's nodes (``"vertices"``).

A membrane (`barhinge.terms.membranes`) depends on its rest corners ``X_a``, ``X_b``,
``X_c`` through its rest shape alone: the shape-function gradients ``N_i`` (the rows of
the inverse rest edge matrix ``Dm^-1``, `barhinge.terms.membranes.rest_shape`) and
``A0 h`` with the rest area ``A0``.  Its energy (1) and gradient (2) are written there in the
rest metric ``G = D^T D`` of the rest edges ``D = [X_b - X_a, X_c - X_a]``
(``Dm^-1 Dm^-T = G^-1``, ``A0 = sqrt(det G) / 2``), which does not depend on the rest
frame that `rest_shape` picks, and `barhinge.terms.membranes.rest_partials` differentiates
both with respect to the corners (its eqs. (4)-(7)).  The quantity's total derivative with
respect to them, ``dq/dX_i = dq/dX_i|x - lam . dg/dX_i`` (``"mem_rest"`` of
`barhinge.sensitivities.elements`, the energy's partial in the first term for the
``"energy"`` quantity), is gathered here onto the nodes; the plane-stress Lame constants
depend on the material alone.

The other terms of a ``PhysicalStiffness(panels="continuum")`` scene follow
`barhinge.sensitivities.rest_geometry`: its fold hinges ``k = L D / L*`` as in a
bar-and-hinge scene, and any bars, facet hinges and face springs the scene names, with
their own rules.  The plates' rest shapes (`barhinge.terms.plates.build_patches`) are not
differentiated here.
"""

from __future__ import annotations

import numpy as np


def membrane_pullback(model, d: dict, out: np.ndarray) -> None:
    """Add ``sum_m dq/dX_i`` of every membrane's rest corners (``d["mem_rest"]`` (nm, 3, 3),
    model units) onto the nodes of ``out`` (n, 3) (module doc)."""
    rest = np.asarray(d["mem_rest"], dtype=np.float64)
    for corner in range(3):
        np.add.at(out, model.mem_faces[:, corner], rest[:, corner])
