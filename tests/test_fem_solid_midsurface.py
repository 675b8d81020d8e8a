"""Mid-surface supports of the thin solid (fem_reference.solid, ``fixed_mid``).

A flat strip (nu = 0, so plate = beam) pinned on the mid-surface lines of
both ends, with x held there too (immovable pins on the neutral axis), under
a central line load P: linear theory gives P L^3 / (48 E I) whatever the
axial restraint, because the pins sit on the neutral axis (Timoshenko & Gere,
*Mechanics of Materials* (1972), simply supported beam, central load).
Holding the same components through the whole thickness clamps the ends
instead: P L^3 / (192 E I), a quarter of it.
"""

import numpy as np
import pytest

from fem_reference.errors import BoundaryConditionError
from fem_reference.shell import v_section_strip
from fem_reference.solid import ThinSolid

L, B, T, E = 2.0, 0.25, 0.02, 1.0
I = B * T**3 / 12


def _strip(n_length):
    X, Q, tri, _ = v_section_strip(L, B / 2, np.pi / 2, n_length, 1)
    X[:, 2] = 0.0
    solid = ThinSolid(X, tri, E, 0.0, T)
    n = len(X)
    ends = np.isclose(Q[:, 0], 0.0) | np.isclose(Q[:, 0], L)
    mask = np.zeros((n, 3), dtype=bool)
    mask[ends, 0] = mask[ends, 2] = True
    mask[np.flatnonzero(ends)[0], 1] = True
    mid = np.flatnonzero(np.isclose(Q[:, 0], L / 2))
    loads = np.zeros((n, 3))
    loads[mid, 2] = np.where(np.isclose(Q[mid, 1], 0.0), -0.5, -0.25)  # uniform across, total -1
    return solid, mask, loads, mid, ends


def test_mid_surface_pins_give_the_simply_supported_beam():
    ref = L**3 / (48 * E * I)
    errs = []
    for nl in (10, 20, 40):
        solid, mask, loads, mid, ends = _strip(nl)
        res = solid.solve(loads, fixed_mid=mask)
        errs.append(-res.mid_displacements[mid, 2].mean() / ref - 1)
        # the mid-surface points hold, the thickness edges rotate about them
        assert np.abs(res.mid_displacements[ends][:, [0, 2]]).max() == 0.0
        rot = res.top_displacements[ends, 0] - res.bottom_displacements[ends, 0]
        assert np.abs(rot).max() > 1e-3 * ref * T / L
    assert abs(errs[1]) < 0.003 and abs(errs[2]) < 0.001, f"errors {errs}"
    assert abs(errs[2]) < abs(errs[0]) / 10, f"no convergence: {errs}"
    # the same components held through the thickness clamp the ends: P L^3 / (192 E I)
    solid, mask, loads, mid, ends = _strip(20)
    clamped = -solid.solve(loads, fixed=mask).mid_displacements[mid, 2].mean()
    assert clamped / ref == pytest.approx(0.25, rel=0.01)


def test_mid_surface_prescribed_values_and_errors():
    solid, mask, loads, _, _ = _strip(4)
    n = solid.n_nodes
    V = np.zeros((n, 3))
    V[:, 2] = 1e-3  # a rigid lift of both supports
    res = solid.solve(np.zeros((n, 3)), fixed_mid=mask, prescribed_mid=V)
    np.testing.assert_allclose(res.mid_displacements[:, 2], 1e-3, rtol=1e-7)  # round-off of cond(K) ~ (L / t)^2
    with pytest.raises(BoundaryConditionError, match="fixed_mid"):
        solid.solve(loads, fixed_mid=np.zeros((2, 3), dtype=bool))
    with pytest.raises(BoundaryConditionError, match="without a fixed_mid"):
        solid.solve(loads, fixed_mid=None, prescribed_mid=V)
