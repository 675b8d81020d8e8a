"""The scalar quantities a sensitivity is taken of: value, gradient in x, partials in e.

A quantity ``q(x; e)`` of the positions ``x`` (n, 3, model units) and the element
parameters ``e`` (`barhinge.sensitivities.elements`) is given by :func:`resolve` as a
:class:`Quantity`:

``"energy"``
    The total potential ``Pi`` (`barhinge.Model.energy`, model units): ``dPi/dx = g``
    (zero on the free components at equilibrium) and ``dPi/de`` of
    `barhinge.sensitivities.elements.energy_partials`.
``"compliance"``
    The work of the scene's loads on the displacement, ``C = f . (x - x0)`` (model units,
    as `barhinge.Result.energies`' ``"external"`` with the sign turned): ``dC/dx = f``,
    ``dC/df = x - x0``, ``dC/dx0 = -f``.
``("fold_angle", edge)``
    The fold angle (radians, FOLD sign, on the state's branch) of a mesh edge that carries
    a fold or facet hinge: ``dtheta/dx`` of `barhinge.terms.dihedral`.
``("position", node, component)`` / ``("displacement", node, component)``
    A coordinate of a node (component 0/1/2 or ``"x"``/``"y"``/``"z"``) in the pattern's
    own length unit, or its displacement from the flat sheet: ``d/dx = 1 / scale`` of the
    model frame (`barhinge.Model.to_pattern_units`); a displacement also ``-1 / scale`` in
    the rest position ``x0``.
a callable ``quantity(positions) -> (value, gradient)``
    Of the (n, 3) positions in pattern units, its gradient (n, 3) in the same units:
    ``dq/dx = gradient / scale``.

Only the energy, the compliance and a displacement depend on the element parameters (the
rest positions among them) at fixed positions.  A position, a displacement and a callable are
measured in the pattern's unit (``Quantity.pattern_units``): at fixed model positions they
also depend on the model frame, ``x / scale + center``, which moves with the flat sheet's
extreme nodes under `barhinge.OrigamiSimulator`'s normalised frame
(`barhinge.sensitivities.rest_geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import SensitivityError
from ..scene import COMPONENTS
from ..terms import dihedral as _dihedral
from .elements import energy_partials

@dataclass
class Quantity:
    """A resolved quantity at one state.

    Attributes
    ----------
    name : str
        What it is, for messages.
    value : float
    dx : ndarray, shape (n, 3)
        ``dq/dx`` in model units.
    de : dict
        ``dq/de`` at fixed x for the element parameters it depends on (missing: 0).
    pattern_units : bool
        Whether it is a function of the positions in pattern units, ``x / scale + center``
        (module doc); else of the model's positions (or of neither unit: a fold angle).
    """

    name: str
    value: float
    dx: np.ndarray
    de: dict = field(default_factory=dict)
    pattern_units: bool = False


def _node_component(model, spec, what):
    """``(node, component)`` of a position/displacement quantity, checked."""
    if len(spec) != 3:
        raise SensitivityError(f"quantity {spec!r}: give ({what!r}, node, component)")
    node, comp = spec[1], spec[2]
    n = model.n_nodes
    if not isinstance(node, (int, np.integer)) or not 0 <= int(node) < n:
        raise SensitivityError(f"quantity {spec!r}: node {node!r} is not one of 0..{n - 1}")
    if comp not in COMPONENTS:
        raise SensitivityError(f"quantity {spec!r}: component {comp!r} unknown; use 0, 1, 2 or x, y, z")
    return int(node), COMPONENTS[comp]


def _fold_angle(model, x, spec) -> Quantity:
    if len(spec) != 2 or not isinstance(spec[1], (int, np.integer)):
        raise SensitivityError(f"quantity {spec!r}: give ('fold_angle', edge)")
    edge = int(spec[1])
    rows = np.flatnonzero(model.hinge_edges == edge)
    if rows.size == 0:
        raise SensitivityError(
            f"{model.source}: quantity {spec!r}: edge {edge} carries no hinge of the model (a border "
            "edge, or a term the scene does not name); use a crease or facet edge")
    h = int(rows[0])
    g = np.zeros((4, 3))
    _dihedral.fold_angle_gradient(x, *(int(i) for i in model.hinges[h]), g)
    dx = np.zeros_like(x)
    np.add.at(dx, model.hinges[h], g)
    return Quantity(f"fold angle of edge {edge}", float(model.fold_angles(x)[h]), dx)


def _callable(model, x, fn) -> Quantity:
    pos = model.to_pattern_units(x)
    try:
        value, grad = fn(pos)
    except (TypeError, ValueError) as exc:
        raise SensitivityError(f"quantity {fn!r}: calling it on the (n, 3) positions failed "
                               f"({exc}); it must return (value, gradient (n, 3))") from exc
    grad = np.asarray(grad, dtype=np.float64)
    if grad.shape != x.shape or not np.isfinite(grad).all() or not np.isfinite(value):
        raise SensitivityError(f"quantity {fn!r}: its gradient has shape {grad.shape} (expected "
                               f"{x.shape}, finite) or its value is not finite")
    return Quantity(getattr(fn, "__name__", "quantity"), float(value), grad / model.scale,
                    pattern_units=True)


def resolve(model, x: np.ndarray, spec) -> Quantity:
    """The :class:`Quantity` ``spec`` (module doc) at state ``x`` (n, 3, model units)."""
    if callable(spec):
        return _callable(model, x, spec)
    if isinstance(spec, str) and spec == "energy":
        return Quantity("energy", model.energy(x), model.gradient(x), energy_partials(model, x))
    if isinstance(spec, str) and spec == "compliance":
        f = np.asarray(model.loads, dtype=np.float64)
        return Quantity("compliance", float(np.sum(f * (x - model.x0))), f.copy(),
                        {"loads": x - model.x0, "x0": -f})
    if isinstance(spec, tuple) and spec and spec[0] == "fold_angle":
        return _fold_angle(model, x, spec)
    if isinstance(spec, tuple) and spec and spec[0] in ("position", "displacement"):
        node, comp = _node_component(model, spec, spec[0])
        pos = model.to_pattern_units(x)[node, comp]
        rest = model.to_pattern_units(model.x0)[node, comp]
        dx = np.zeros_like(x)
        dx[node, comp] = 1.0 / model.scale
        de = {"x0": -dx} if spec[0] == "displacement" else {}
        value = pos - rest if spec[0] == "displacement" else pos
        return Quantity(f"{spec[0]} of node {node}, component {comp}", float(value), dx, de,
                        pattern_units=True)
    raise SensitivityError(
        f"quantity {spec!r} unknown; use 'energy', 'compliance', ('fold_angle', edge), "
        "('position', node, component), ('displacement', node, component) or a callable "
        "positions -> (value, gradient)")
