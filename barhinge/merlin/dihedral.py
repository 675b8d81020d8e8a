"""MERLIN's dihedral angle of a hinge, on the shared hinge element.

Angles follow MERLIN (data/implicit-reference/CONVENTIONS.md): the dihedral
``theta in [0, 2 pi)``, ``pi`` flat, of the hinge ``(j, k, i, l)`` (axis
``j -> k``, wing ``i`` on the first panel, ``l`` on the second).  It is
``pi - rho``, with ``rho`` the fold angle of `barhinge.terms.dihedral` on the
same nodes as ``(u, v, wl, wr) = (j, k, i, l)``: the measure the shared hinge
term hands to a law (`barhinge.terms.hinges.law_terms`), which is how the
MERLIN model evaluates its hinges.
"""

from __future__ import annotations

import math

import numba

from ..terms import dihedral


@numba.njit(cache=True)
def dihedral_angle(x, j, k, i, l):
    """Dihedral angle of the hinge ``(j, k, i, l)`` in MERLIN's convention, ``[0, 2 pi)``.

    MERLIN's ``theta = atan2(|r_kj| (m . r_kl), m . n)`` (``r_ij = x_i - x_j``,
    ``r_kj = x_k - x_j``, ``r_kl = x_k - x_l``, ``m = r_ij x r_kj``,
    ``n = r_kj x r_kl``; Liu & Paulino, Proc. R. Soc. A 473 (2017) 20170348)
    is ``pi - rho`` with ``rho`` the fold angle of `barhinge.terms.dihedral` on
    ``(u, v, wl, wr) = (j, k, i, l)``: that element's
    ``atan2((n' x m') . e_hat, -(n' . m'))`` has ``e = r_kj``,
    ``m' = r_lj x e = n`` and ``n' = e x r_ki = m``, and
    ``(m x n) . e_hat = |r_kj| (m . r_kl)`` (``m`` is normal to ``e``), so its
    first argument is MERLIN's and its second MERLIN's negated:
    ``rho = pi - theta`` (``rho`` in ``(-pi, pi]``, ``theta`` in ``[0, 2 pi)``).

    Parameters
    ----------
    x : ndarray, shape (n, 3)
        Node positions.
    j, k, i, l : int
        The hinge's nodes (axis j -> k, wings i and l).

    Returns
    -------
    float
        ``theta`` in ``[0, 2 pi)`` (rad).

    Raises
    ------
    ZeroDivisionError
        When a wing is collinear with the axis (a face of zero area).
    """
    ok, raw = dihedral.frame(x, j, k, i, l)[:2]
    if not ok:
        raise ZeroDivisionError("MERLIN hinge: a wing is collinear with its axis (a face of zero area)")
    return math.pi - raw
