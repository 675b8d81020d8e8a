"""Constitutive laws of bars and rotational springs (hinges).

Every law is a numba-compiled scalar function of plain floats that returns the
stored energy together with its first and second derivative with respect to the
law's own variable, so that the energy, the gradient and the exact Hessian of a
term follow from one call by the chain rule.

Hinge laws take the *dihedral* angle ``theta`` of MERLIN's convention
(``theta in (0, 2 pi)``, ``pi`` = flat; see data/implicit-reference/CONVENTIONS.md)
and return ``(energy, M, K)`` with ``M = dE/dtheta`` (moment) and
``K = d2E/dtheta2`` (tangent).  All hinge laws are multiplied by the hinge
length ``L0``: ``k`` is a stiffness per unit length (moment / rad / length).

Bar laws take the current bar length ``l`` and return ``(energy, dE/dl,
d2E/dl2)`` for the whole bar (reference volume ``A L``).

Codes (``HINGE_*`` / ``BAR_*``) select a law inside a kernel through
:func:`hinge_law` and :func:`bar_law`, so hot loops stay free of Python objects.

References
----------
Liu & Paulino, "Nonlinear mechanics of non-rigid origami: an efficient computational
approach", Proc. R. Soc. A 473 (2017) 20170348 (MERLIN: the enhanced-linear hinge and
the Ogden-type bar); python-merlin2's ``enhanced_linear``, ``ogden`` and
``super_linear_bend`` (the versions named in data/implicit-reference/README.md).
"""

from __future__ import annotations

import math

import numba

from ..errors import SceneError

# ----------------------------------------------------------------------------
# law codes (stored per hinge / per bar in the model's flat arrays)

#: Linear hinge, ``M = L0 k (theta - theta0)`` (Origami Simulator's crease).
HINGE_LINEAR = 0
#: MERLIN's enhanced-linear hinge with tan() stiffening below ``theta1`` and
#: above ``theta2`` (Liu & Paulino 2017, python-merlin2 ``enhanced_linear``).
HINGE_ENHANCED_LINEAR = 1
#: AFEM's ``OriHinge``: as :data:`HINGE_ENHANCED_LINEAR` but the tan() part of
#: the outer branches is *not* multiplied by ``L0`` (CONVENTIONS.md).
HINGE_ENHANCED_LINEAR_AFEM = 2
#: python-merlin2's ``super_linear_bend``: ``M = L0 k sign(d) |d|^(4/3)``.
HINGE_SUPER_LINEAR = 3

#: Linear spring on the engineering strain, ``N = (E A / L) (l - L)``.
BAR_LINEAR = 0
#: St-Venant-Kirchhoff: ``S = E * Egl`` on the Green-Lagrange strain (AFEM, Sim-FAST).
BAR_STVENANT = 1
#: Ogden-type hyperelastic bar of MERLIN (Liu & Paulino 2017), ``(alpha1, alpha2) = (5, 1)``.
BAR_OGDEN = 2

HINGE_LAWS = {
    "linear": HINGE_LINEAR,
    "enhanced_linear": HINGE_ENHANCED_LINEAR,
    "enhanced_linear_afem": HINGE_ENHANCED_LINEAR_AFEM,
    "super_linear": HINGE_SUPER_LINEAR,
}
BAR_LAWS = {"linear": BAR_LINEAR, "stvenant": BAR_STVENANT, "ogden": BAR_OGDEN}

TWO_PI = 2.0 * math.pi


def hinge_law_code(name: str) -> int:
    """Return the integer code of the hinge law ``name`` (a key of :data:`HINGE_LAWS`)."""
    try:
        return HINGE_LAWS[name]
    except KeyError:
        raise SceneError(
            f"unknown hinge law {name!r}; choose one of {sorted(HINGE_LAWS)}"
        ) from None


def bar_law_code(name: str) -> int:
    """Return the integer code of the bar law ``name`` (a key of :data:`BAR_LAWS`)."""
    try:
        return BAR_LAWS[name]
    except KeyError:
        raise SceneError(f"unknown bar law {name!r}; choose one of {sorted(BAR_LAWS)}") from None


# ----------------------------------------------------------------------------
# hinges


@numba.njit(cache=True)
def hinge_linear(theta, theta0, k, L0):
    """Linear rotational spring.

    Parameters
    ----------
    theta, theta0 : float
        Current and rest dihedral angle (rad).
    k : float
        Stiffness per unit hinge length (moment / rad / length).
    L0 : float
        Hinge length.

    Returns
    -------
    energy, moment, tangent : float
        ``1/2 L0 k (theta - theta0)^2``, ``L0 k (theta - theta0)``, ``L0 k``.
    """
    d = theta - theta0
    return 0.5 * L0 * k * d * d, L0 * k * d, L0 * k


@numba.njit(cache=True, inline="always")
def _outer_branch(theta, theta1, theta2):
    """Where ``theta`` lies for the enhanced-linear laws: ``(outer, lim, c, psi, cos psi)``,
    ``outer`` False in the linear range ``theta1 <= theta <= theta2``; beyond, the limit
    ``lim`` passed, ``c = 2 theta1 / pi`` (below) or ``2 (2 pi - theta2) / pi`` (above) and
    ``psi = (theta - lim) / c`` (Liu & Paulino 2017)."""
    if theta < theta1:
        lim = theta1
        c = 2.0 * theta1 / math.pi
    elif theta > theta2:
        lim = theta2
        c = 2.0 * (TWO_PI - theta2) / math.pi
    else:
        return False, 0.0, 1.0, 0.0, 1.0
    psi = (theta - lim) / c
    return True, lim, c, psi, math.cos(psi)


@numba.njit(cache=True, inline="always")
def _linear_or_locked(theta, theta0, k, L0, theta1, theta2):
    """The branches the enhanced-linear laws share: linear inside, locked at a flat fold.

    Returns ``(closed, energy, moment, tangent, lim, c, psi, cos psi)``:
    ``closed`` True with the linear law's ``L0 k`` values for
    ``theta1 <= theta <= theta2``, or infinite ones once ``|psi| >= pi / 2``
    (at or beyond a folded-flat state: infinitely stiff); otherwise False with
    the outer branch of `_outer_branch` for the law to evaluate.
    """
    outer, lim, c, psi, cp = _outer_branch(theta, theta1, theta2)
    if not outer:
        e, m, K = hinge_linear(theta, theta0, k, L0)
        return True, e, m, K, lim, c, psi, cp
    if abs(psi) >= 0.5 * math.pi:
        return True, math.inf, math.copysign(math.inf, theta - lim), math.inf, lim, c, psi, cp
    return False, 0.0, 0.0, 0.0, lim, c, psi, cp


@numba.njit(cache=True)
def hinge_enhanced_linear(theta, theta0, k, L0, theta1, theta2):
    """MERLIN's enhanced-linear hinge (Liu & Paulino, Proc. R. Soc. A 473 (2017) 20170348).

    Linear, ``M = L0 k (theta - theta0)``, for ``theta1 <= theta <= theta2``;
    beyond, ``M = L0 k [(theta1 - theta0) + (2 theta1 / pi) tan psi]`` with
    ``psi = pi (theta - theta1) / (2 theta1)`` below ``theta1`` and the mirror
    image above ``theta2``.  The energy is the integral of ``M`` in closed form
    (``int tan = -log cos``), so energy, moment and tangent are exact and
    continuous at ``theta1`` and ``theta2``; ``M -> -inf`` as ``theta -> 0``
    and ``+inf`` as ``theta -> 2 pi``.

    Parameters
    ----------
    theta, theta0 : float
        Current and rest dihedral angle (rad, ``pi`` flat).
    k : float
        Stiffness per unit length.
    L0 : float
        Hinge length.
    theta1, theta2 : float
        Limits of the linear range (rad), ``0 < theta1 < theta2 < 2 pi``.

    Returns
    -------
    energy, moment, tangent : float
    """
    closed, e, m, K, lim, c, psi, cp = _linear_or_locked(theta, theta0, k, L0, theta1, theta2)
    if closed:
        return e, m, K
    # outer branch (Liu & Paulino 2017): psi = (theta - lim) / c reaches -+pi/2 at
    # theta = 0 and 2 pi; E = L0 k [1/2 (lim - theta0)^2 + (lim - theta0)(theta - lim)
    # - c^2 log cos psi] (integral of M), M = L0 k [(lim - theta0) + c tan psi],
    # K = L0 k sec^2 psi.
    e = 0.5 * (lim - theta0) ** 2 + (lim - theta0) * (theta - lim) - c * c * math.log(cp)
    m = (lim - theta0) + c * math.tan(psi)
    return L0 * k * e, L0 * k * m, L0 * k / (cp * cp)


@numba.njit(cache=True)
def hinge_enhanced_linear_afem(theta, theta0, k, L0, theta1, theta2):
    """AFEM's ``OriHinge`` law (ZibraMax/FEM, commit a80bcab).

    Same as :func:`hinge_enhanced_linear` except that the tan() part of the
    outer-branch moment is not multiplied by ``L0``:
    ``M = L0 k (theta1 - theta0) + k (2 theta1 / pi) tan psi`` below ``theta1``
    (mirror image above ``theta2``).  The moment is then continuous at the
    limits but its tangent jumps by the factor ``1 / L0``; energy and tangent
    returned here are the exact integral and derivative of that moment (AFEM
    itself assembles ``L0 k sec^2 psi`` as tangent, which changes only its
    Newton iterates, not its equilibria).

    Parameters are those of :func:`hinge_enhanced_linear`.

    Returns
    -------
    energy, moment, tangent : float
        The energy, ``M`` above and ``dM / dtheta`` (rad, force x length units of ``k L0``).
    """
    closed, e, m, K, lim, c, psi, cp = _linear_or_locked(theta, theta0, k, L0, theta1, theta2)
    if closed:
        return e, m, K
    e = L0 * k * (0.5 * (lim - theta0) ** 2 + (lim - theta0) * (theta - lim)) - k * c * c * math.log(cp)
    m = L0 * k * (lim - theta0) + k * c * math.tan(psi)
    return e, m, k / (cp * cp)


@numba.njit(cache=True)
def hinge_super_linear(theta, theta0, k, L0, floor):
    """python-merlin2's ``super_linear_bend`` law for N5B8 panel-bending hinges.

    ``E = 3/7 L0 k |d|^(7/3)``, ``M = L0 k sign(d) |d|^(4/3)``, ``d = theta - theta0``.
    The exact tangent ``4/3 L0 k |d|^(1/3)`` vanishes at ``d = 0``; like
    python-merlin2 the returned tangent is ``L0 k max(4/3 |d|^(1/3), floor)``
    (``floor = 1e-3`` there), a regularisation that only affects Newton
    iterates, not equilibria.

    Returns
    -------
    energy, moment, tangent : float
    """
    d = theta - theta0
    a = abs(d)
    e = 3.0 / 7.0 * L0 * k * a ** (7.0 / 3.0)
    m = math.copysign(L0 * k * a ** (4.0 / 3.0), d)
    t = L0 * k * max(4.0 / 3.0 * a ** (1.0 / 3.0), floor)
    return e, m, t


@numba.njit(cache=True)
def hinge_law(code, theta, theta0, k, L0, p1, p2):
    """Dispatch to the hinge law ``code`` (``HINGE_*``).

    ``p1, p2`` are ``theta1, theta2`` for the enhanced-linear laws and
    ``floor`` (p1) for the super-linear law; unused otherwise.

    Returns
    -------
    energy, moment, tangent : float
    """
    if code == HINGE_ENHANCED_LINEAR:
        return hinge_enhanced_linear(theta, theta0, k, L0, p1, p2)
    if code == HINGE_ENHANCED_LINEAR_AFEM:
        return hinge_enhanced_linear_afem(theta, theta0, k, L0, p1, p2)
    if code == HINGE_SUPER_LINEAR:
        return hinge_super_linear(theta, theta0, k, L0, p1)
    return hinge_linear(theta, theta0, k, L0)


@numba.njit(cache=True)
def hinge_law_partials(code, theta, theta0, k, L0, p1, p2):
    """Derivatives of the hinge law ``code`` in its stiffness ``k`` and rest angle ``theta0``.

    Every hinge law is linear in ``k`` (each branch of :func:`hinge_linear`,
    :func:`hinge_enhanced_linear`, :func:`hinge_enhanced_linear_afem` and
    :func:`hinge_super_linear` is ``k`` times a function of the angles and
    ``L0``), so ``dE/dk`` and ``dM/dk`` are the law at ``k = 1``.  In ``theta0``:

    * linear: ``dE/dtheta0 = -L0 k (theta - theta0) = -M``, ``dM/dtheta0 = -L0 k``;
    * enhanced-linear (MERLIN and AFEM) on the outer branches: the limits ``theta1``,
      ``theta2`` are absolute, so ``lim``, ``c`` and ``psi`` do not move with
      ``theta0``; from ``E = L0 k [1/2 (lim - theta0)^2 + (lim - theta0)(theta - lim)] + ...``
      and ``M = L0 k (lim - theta0) + ...`` (the tan / log cos parts free of ``theta0``):
      ``dE/dtheta0 = -L0 k (theta - theta0)``, ``dM/dtheta0 = -L0 k`` (not ``-K``, which
      is ``L0 k sec^2 psi`` there); inside the limits, the linear law's;
    * super-linear: ``dE/dtheta0 = -M = -L0 k sign(d) |d|^(4/3)`` and the exact
      ``dM/dtheta0 = -4/3 L0 k |d|^(1/3)`` (without the tangent's floor).

    At or beyond the lock of an enhanced-linear law (``|psi| >= pi/2``) the derivatives
    are returned infinite, as the law is.

    Returns
    -------
    dE/dk, dM/dk, dE/dtheta0, dM/dtheta0 : float
    """
    e1, m1, _ = hinge_law(code, theta, theta0, 1.0, L0, p1, p2)
    d = theta - theta0
    if code == HINGE_SUPER_LINEAR:
        a = abs(d)
        return e1, m1, -k * m1, -4.0 / 3.0 * L0 * k * a ** (1.0 / 3.0)
    if code == HINGE_ENHANCED_LINEAR or code == HINGE_ENHANCED_LINEAR_AFEM:
        outer, lim, c, psi, cp = _outer_branch(theta, p1, p2)
        if outer and abs(psi) >= 0.5 * math.pi:
            return e1, m1, math.inf, math.inf
    return e1, m1, -L0 * k * d, -L0 * k


# ----------------------------------------------------------------------------
# bars: strain-level laws


@numba.njit(cache=True)
def ogden_strain(Egl, C0, alpha1, alpha2):
    """Ogden-type law on the Green-Lagrange strain (Liu & Paulino 2017, python-merlin2 ``ogden``).

    Stretch ``lam = sqrt(2 Egl + 1)``;
    ``W = C0/(a1-a2) [(lam^a1 - 1)/a1 - (lam^a2 - 1)/a2]`` per unit reference volume,
    ``S = dW/dEgl = C0/(a1-a2) (lam^(a1-2) - lam^(a2-2))``,
    ``Et = dS/dEgl = C0/(a1-a2) [(a1-2) lam^(a1-4) - (a2-2) lam^(a2-4)]`` (``= C0`` at ``lam = 1``).

    Returns
    -------
    W, S, Et : float
    """
    if 2.0 * Egl + 1.0 <= 0.0:
        return math.inf, -math.inf, math.inf
    lam = math.sqrt(2.0 * Egl + 1.0)
    c = C0 / (alpha1 - alpha2)
    W = c * ((lam**alpha1 - 1.0) / alpha1 - (lam**alpha2 - 1.0) / alpha2)
    S = c * (lam ** (alpha1 - 2.0) - lam ** (alpha2 - 2.0))
    Et = c * ((alpha1 - 2.0) * lam ** (alpha1 - 4.0) - (alpha2 - 2.0) * lam ** (alpha2 - 4.0))
    return W, S, Et


@numba.njit(cache=True)
def stvenant_strain(Egl, E):
    """St-Venant-Kirchhoff bar: ``W = 1/2 E Egl^2``, ``S = E Egl``, ``Et = E``."""
    return 0.5 * E * Egl * Egl, E * Egl, E


# ----------------------------------------------------------------------------
# bars: length-level laws (energy of the whole bar and its derivatives in l)


@numba.njit(cache=True)
def bar_linear(l, L, A, E):
    """Linear bar, ``U = 1/2 (E A / L) (l - L)^2``.

    Parameters
    ----------
    l, L : float
        Current and rest length.
    A, E : float
        Area and modulus (so ``E A / L`` is the axial spring constant).

    Returns
    -------
    U, dU/dl, d2U/dl2 : float
    """
    kb = E * A / L
    d = l - L
    return 0.5 * kb * d * d, kb * d, kb


@numba.njit(cache=True)
def _green_lagrange_bar(W, S, Et, l, L, A):
    """Chain rule from a strain-level law to the bar length.

    ``Egl = (l^2 - L^2) / (2 L^2)``, ``dEgl/dl = l / L^2``, energy ``U = A L W``:
    ``dU/dl = A S l / L``, ``d2U/dl2 = A / L (S + Et l^2 / L^2)``.
    """
    return A * L * W, A * S * l / L, A / L * (S + Et * l * l / (L * L))


@numba.njit(cache=True)
def bar_stvenant(l, L, A, E):
    """St-Venant-Kirchhoff bar (linear in the Green-Lagrange strain, as AFEM).

    Returns
    -------
    U, dU/dl, d2U/dl2 : float
    """
    Egl = (l * l - L * L) / (2.0 * L * L)
    W, S, Et = stvenant_strain(Egl, E)
    return _green_lagrange_bar(W, S, Et, l, L, A)


@numba.njit(cache=True)
def bar_ogden(l, L, A, C0, alpha1, alpha2):
    """Ogden-type bar of MERLIN (python-merlin2), see :func:`ogden_strain`.

    Returns
    -------
    U, dU/dl, d2U/dl2 : float
    """
    Egl = (l * l - L * L) / (2.0 * L * L)
    W, S, Et = ogden_strain(Egl, C0, alpha1, alpha2)
    return _green_lagrange_bar(W, S, Et, l, L, A)


@numba.njit(cache=True)
def bar_law_partials(code, l, L, A, E, p1, p2):
    """Derivatives of the bar law ``code`` in its rest length ``L`` and modulus ``E``.

    Every bar law is linear in its modulus (``E`` of :func:`bar_linear` and
    :func:`stvenant_strain`, ``C0`` of :func:`ogden_strain`), so ``dU/dE`` and
    ``dU'/dE`` are the law at ``E = 1``.  In ``L`` (``A``, ``E`` fixed):

    * linear, ``U = E A (l - L)^2 / (2 L)``: ``dU/dL = -E A (l - L)(l + L) / (2 L^2)``,
      ``dU'/dL = -E A l / L^2``;
    * Green-Lagrange laws (St-Venant, Ogden), ``U = A L W(Egl)``,
      ``Egl = (l^2 - L^2) / (2 L^2)``, ``dEgl/dL = -l^2 / L^3``
      (`_green_lagrange_bar`): ``dU/dL = A (W - S l^2 / L^2)`` and, from
      ``U' = A S l / L``, ``dU'/dL = -A l / L^2 (S + Et l^2 / L^2)``.

    Returns
    -------
    dU/dL, dU'/dL, dU/dE, dU'/dE : float
        ``U' = dU/dl``.
    """
    u1, du1, _ = bar_law(code, l, L, A, 1.0, p1, p2)
    if code == BAR_LINEAR:
        return -E * A * (l - L) * (l + L) / (2.0 * L * L), -E * A * l / (L * L), u1, du1
    Egl = (l * l - L * L) / (2.0 * L * L)
    if code == BAR_OGDEN:
        W, S, Et = ogden_strain(Egl, E, p1, p2)
    else:
        W, S, Et = stvenant_strain(Egl, E)
    r = l * l / (L * L)
    return A * (W - S * r), -A * l / (L * L) * (S + Et * r), u1, du1


@numba.njit(cache=True)
def bar_law(code, l, L, A, E, p1, p2):
    """Dispatch to the bar law ``code`` (``BAR_*``); ``p1, p2 = alpha1, alpha2`` for Ogden.

    Returns
    -------
    U, dU/dl, d2U/dl2 : float
    """
    if code == BAR_OGDEN:
        return bar_ogden(l, L, A, E, p1, p2)
    if code == BAR_STVENANT:
        return bar_stvenant(l, L, A, E)
    return bar_linear(l, L, A, E)


# ----------------------------------------------------------------------------
# laws of a barhinge Scene / Model (per term)
#
# The `Model` of a `Scene` measures hinges by the FOLD fold angle ``rho``
# (valley positive, 0 flat, tracked continuously past +-pi) and stores a
# *total* torsional stiffness ``k`` per hinge (moment / rad).  A hinge law is
# applied to the MERLIN dihedral ``theta = pi - rho`` (``pi`` flat; a valley
# folding flat, ``rho -> +pi``, is ``theta -> 0``; a mountain, ``rho -> -pi``,
# is ``theta -> 2 pi``) with ``theta0 = pi - target`` and ``L0 = 1``, so the
# linear law is exactly the Model's ``1/2 k (rho - target)^2``.  With
# ``E(rho) = E_law(pi - rho)``: ``dE/drho = -M`` and ``d2E/drho2 = K``.
# Bars store ``k = E A / L``; a bar law is evaluated with ``A = 1`` and
# ``E = k L``, so every law has the Model's axial stiffness at rest.

#: Terms of a Scene that take a law, and the laws each accepts.
SCENE_LAW_TERMS = {"bars": BAR_LAWS, "fold_hinges": HINGE_LAWS, "facet_hinges": HINGE_LAWS}

_HINGE_PARAMS = {"linear": (), "enhanced_linear": ("theta1", "theta2"),
                 "enhanced_linear_afem": ("theta1", "theta2"), "super_linear": ("floor",)}
_BAR_PARAMS = {"linear": (), "stvenant": (), "ogden": ("alpha",)}
_DEFAULTS = {"theta1": math.radians(45.0), "theta2": math.radians(315.0), "floor": 1e-3,
             "alpha": (5.0, 1.0)}


def scene_laws(spec) -> dict:
    """Normalise a Scene's ``laws`` to ``{term: (code, p1, p2)}`` for every law-taking term.

    Parameters
    ----------
    spec : None, str or dict
        ``None``: every term linear (Origami Simulator).  A hinge-law name
        (``"enhanced_linear"``, ...): that law for fold and facet hinges.
        A dict ``term -> law`` with terms ``"bars"``, ``"fold_hinges"``,
        ``"facet_hinges"`` or ``"hinges"`` (both hinge terms; a named hinge
        term overrides it), and ``law`` a name or ``(name, {parameter: value})``.
        Parameters: ``theta1``, ``theta2`` (rad, MERLIN dihedral, ``pi`` flat;
        default 45 and 315 degrees, i.e. stiffening beyond a fold angle of
        +-135 degrees) for the enhanced-linear laws; ``floor`` (tangent floor,
        default 1e-3) for ``"super_linear"``; ``alpha`` (default ``(5, 1)``)
        for the ``"ogden"`` bar.

    Returns
    -------
    dict
        ``term -> (code, p1, p2)`` for ``"bars"``, ``"fold_hinges"`` and
        ``"facet_hinges"`` (``p1, p2``: ``theta1, theta2``, ``floor, 0``,
        ``alpha1, alpha2`` or ``0, 0``).

    Raises
    ------
    SceneError
        Unknown term, law or parameter, or limits outside ``0 < theta1 < pi < theta2 < 2 pi``.
    """
    if spec is None:
        spec = {}
    elif isinstance(spec, str):
        spec = {"hinges": spec}
    elif not isinstance(spec, dict):
        raise SceneError(f"Scene: laws must be None, a hinge-law name or a dict term -> law, got {spec!r}")
    allowed = set(SCENE_LAW_TERMS) | {"hinges"}
    for term in spec:
        if term not in allowed:
            raise SceneError(f"Scene: laws given for {term!r}; only {', '.join(sorted(allowed))} take a law")
    out = {}
    for term, table in SCENE_LAW_TERMS.items():
        law = spec.get(term, spec.get("hinges") if term != "bars" else None)
        law = "linear" if law is None else law
        name, params = (law, {}) if isinstance(law, str) else tuple(law)
        if name not in table:
            raise SceneError(f"Scene: unknown {'bar' if term == 'bars' else 'hinge'} law {name!r} for "
                             f"{term}; choose one of {sorted(table)}")
        names = (_BAR_PARAMS if term == "bars" else _HINGE_PARAMS)[name]
        bad = [p for p in params if p not in names]
        if bad:
            raise SceneError(f"Scene: law {name!r} of {term} has no parameter {bad[0]!r}"
                             + (f"; it takes {', '.join(names)}" if names else ""))
        val = {p: params.get(p, _DEFAULTS[p]) for p in names}
        if "theta1" in val:
            t1, t2 = float(val["theta1"]), float(val["theta2"])
            if not 0.0 < t1 < math.pi < t2 < TWO_PI:
                raise SceneError(f"Scene: {term} law {name!r} needs 0 < theta1 < pi < theta2 < 2 pi "
                                 f"(rad, pi = flat), got theta1={t1}, theta2={t2}")
            p = (t1, t2)
        elif "floor" in val:
            p = (float(val["floor"]), 0.0)
        elif "alpha" in val:
            a1, a2 = map(float, val["alpha"])
            if a1 == a2:
                raise SceneError(f"Scene: ogden law of {term} needs alpha1 != alpha2, got {a1}, {a2}")
            p = (a1, a2)
        else:
            p = (0.0, 0.0)
        out[term] = (table[name], p[0], p[1])
    return out
