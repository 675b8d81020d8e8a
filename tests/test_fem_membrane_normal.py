"""Membrane tractions that use the edge normal (fem_reference.membrane).

- a pressure on a rectangle's edges (``pressures``, traction -p n) and the
  same load written as a normal-dependent callback give the exact uniform
  state of stress; the old two-argument callbacks are unchanged;
- a hole under internal pressure in a (large) plate: pressure on the hole,
  the exact Lame tractions sigma . n on the outer edges (they need the
  normal), symmetry supports; the displacement converges to Lame's
  u_r = (1 + nu) p a^2 / (E r) (Timoshenko & Goodier 1970, §28) at order 2.
"""

import numpy as np
import pytest

from fem_reference import closed_forms as cf
from fem_reference.errors import BoundaryConditionError
from fem_reference.membrane import solve_membrane
from fem_reference.meshing import mesh_rectangle, mesh_sheet

E, NU, T = 210.0, 0.3, 0.2


@pytest.mark.parametrize("element", ["p2", "p1"])
def test_edge_pressure_and_normal_callback_give_the_uniform_state(element):
    sm = mesh_rectangle(2.0, 1.0, 0.25, points=[[0.0, 0.0], [2.0, 0.0]])
    o, a = sm.point_nodes
    px, py = 3.0, -1.5  # pressure on the x = const and y = const edges
    supp = [(o, 0, 0.0), (o, 1, 0.0), (a, 1, 0.0)]
    by_pressure = solve_membrane(
        sm, E, NU, T, element=element, node_displacements=supp,
        pressures={"outline1": px, "outline3": px, "outline0": py, "outline2": lambda x, y: py + 0 * x},
    )
    s_ref = np.array([-px, -py, 0.0])
    err = np.abs(by_pressure.stress() - s_ref).max() / abs(px)
    assert err < 1e-11, f"{element}: pressure state off by {err:.2e}"

    def sigma_n(x, y, n):  # sigma . n for sigma = diag(-px, -py)
        return -px * n[0], -py * n[1]

    by_normal = solve_membrane(
        sm, E, NU, T, element=element, node_displacements=supp,
        tractions={k: sigma_n for k in ("outline0", "outline1", "outline2", "outline3")},
    )
    np.testing.assert_allclose(by_normal.dofs, by_pressure.dofs, rtol=0, atol=1e-13 * np.abs(by_pressure.dofs).max())
    # the two-argument form still means (x, y)
    old = solve_membrane(
        sm, E, NU, T, element=element, node_displacements=supp,
        tractions={"outline1": lambda x, y: (-px + 0 * x, 0 * y), "outline3": lambda x, y: (px + 0 * x, 0 * y),
                   "outline0": (0.0, py), "outline2": (0.0, -py)},
    )
    np.testing.assert_allclose(old.dofs, by_pressure.dofs, rtol=0, atol=1e-13 * np.abs(by_pressure.dofs).max())
    with pytest.raises(BoundaryConditionError, match=r"\(x, y\) or \(x, y, normal\)"):
        solve_membrane(sm, E, NU, T, node_displacements=supp, tractions={"outline1": lambda x: (x, x)})


def _lame_quarter(h, element, a=1.0, W=4.0, p=1.0):
    def stress(x, y):
        th = np.arctan2(y, x)
        sr, st, _ = cf.lame_cylinder(np.hypot(x, y), a, np.inf, E, NU, p)
        c, s = np.cos(th), np.sin(th)
        return sr * c * c + st * s * s, sr * s * s + st * c * c, (sr - st) * s * c

    def traction(x, y, n):
        sxx, syy, sxy = stress(x, y)
        return sxx * n[0] + sxy * n[1], sxy * n[0] + syy * n[1]

    sm = mesh_sheet([[0, 0], [W, 0], [W, W], [0, W]], h, circles=[(0.0, 0.0, a)])
    r = solve_membrane(
        sm, E, NU, T, element=element,
        displacements={"outline0": {"y": 0.0}, "outline3": {"x": 0.0}},  # symmetry
        tractions={"outline1": traction, "outline2": traction}, pressures={"hole0": p},
    )
    x, y = r.mesh.p
    rr = np.hypot(x, y)
    ur = (r.displacement[:, 0] * x + r.displacement[:, 1] * y) / rr
    exact = cf.lame_cylinder(rr, a, np.inf, E, NU, p)[2]
    return np.abs(ur - exact).max() / cf.lame_cylinder(a, a, np.inf, E, NU, p)[2]


@pytest.mark.parametrize("element", ["p2", "p1"])
def test_pressurised_hole_converges_to_lame(element):
    hs = [0.4, 0.2, 0.1]
    errs = [_lame_quarter(h, element) for h in hs]
    order = float(np.polyfit(np.log(hs), np.log(errs), 1)[0])
    assert errs[-1] < (0.003 if element == "p2" else 0.007), f"{element}: errors {errs}"
    assert 1.7 < order < 2.5, f"{element}: observed order {order:.2f}, errors {errs}"
