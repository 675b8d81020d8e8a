"""Central differences that the tests check analytic gradients and Hessians against.

Each unknown ``x.flat[i]`` is moved by ``+h`` and by ``-h`` alone, the others
left bit for bit as they are, and the quotient ``(f(x + h e_i) - f(x - h e_i)) /
(2 h)`` is taken: its error is ``O(h^2)`` truncation plus ``O(eps |f| / h)``
round-off, which is why the tests compare with tolerances relative to the
largest entry rather than exactly.
"""

from __future__ import annotations

from typing import Callable

import numpy as np


def _shifted(x: np.ndarray, i: int, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Copies of ``x`` with ``x.flat[i]`` moved by ``+h`` and by ``-h``."""
    xp, xm = x.copy(), x.copy()
    xp.flat[i] += h
    xm.flat[i] -= h
    return xp, xm


def gradient(energy: Callable[[np.ndarray], float], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference gradient of a scalar function.

    Parameters
    ----------
    energy : callable
        ``energy(y) -> float`` for ``y`` of the shape of ``x``.
    x : ndarray, shape (n, 3) or any shape
        The point at which to differentiate; not modified.
    h : float
        The step, in the units of ``x``.

    Returns
    -------
    ndarray, the shape of ``x``
        ``d energy / d x`` by central differences.
    """
    out = np.zeros(x.shape)
    for i in range(x.size):
        xp, xm = _shifted(x, i, h)
        out.flat[i] = (energy(xp) - energy(xm)) / (2 * h)
    return out


def hessian(grad: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of a gradient: the dense Hessian of its energy.

    Parameters
    ----------
    grad : callable
        ``grad(y) -> ndarray`` of ``x.size`` entries (any shape) for ``y`` of the
        shape of ``x``.
    x, h
        As for `gradient`.

    Returns
    -------
    ndarray, shape (x.size, x.size)
        Column ``i`` is ``d grad(x).ravel() / d x.flat[i]`` by central differences
        (not symmetrised: its asymmetry is part of what a test may check).
    """
    out = np.zeros((x.size, x.size))
    for i in range(x.size):
        xp, xm = _shifted(x, i, h)
        out[:, i] = (grad(xp) - grad(xm)).ravel() / (2 * h)
    return out
