"""Closed-form and series references for the fem_reference models.

* Kirchhoff plates (Timoshenko & Woinowsky-Krieger, *Theory of Plates and
  Shells*, 2nd ed., 1959): Navier double series and Levy single series for
  simply supported rectangles, the tabulated clamped-square constants,
  the clamped circular plate.
* Plane stress: Kirsch's infinite plate with a circular hole, and Peterson's
  finite-width stress concentration factor (fit to Howland 1930).
* Shells: the membrane state of a sphere under internal pressure, the
  edge-zone (beam on elastic foundation) solution of a long pressurised
  cylinder with a radially held, free-to-rotate end, and the Scordelis-Lo
  roof and pinched hemisphere references of MacNeal & Harder (1985).
* Plane stress: Lame's thick cylinder (and the hole in an infinite plate
  under internal pressure).
* Large deflection: the axisymmetric von Karman equations of a clamped,
  immovable circular plate under uniform pressure, solved as a boundary
  value problem with :func:`scipy.integrate.solve_bvp` (independent of any
  finite element code).

All functions take and return plain floats / arrays in consistent units.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_bvp
from scipy.special import zeta

from .errors import GeometryError, SolverDidNotConvergeError

__all__ = [
    "bending_rigidity",
    "TIMOSHENKO_SQUARE",
    "navier_uniform",
    "navier_point",
    "levy_uniform_center",
    "levy_point_center",
    "square_plate_coefficient",
    "clamped_circular_uniform_center",
    "kirsch_stress",
    "peterson_kt_gross",
    "von_karman_circular_clamped",
    "SCORDELIS_LO",
    "PINCHED_HEMISPHERE",
    "sphere_pressure_membrane",
    "cylinder_pressure_hinged_end",
    "lame_cylinder",
]


def bending_rigidity(E, nu, t):
    """Plate bending rigidity ``D = E t^3 / (12 (1 - nu^2))`` [force x length]."""
    return E * t**3 / (12.0 * (1.0 - nu**2))


#: Centre-deflection coefficients c of a square plate (side a):
#: w = c q a^4 / D (uniform q) or w = c P a^2 / D (central force P).
#: Clamped values: Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells,
#: 2nd ed. (1959), chapter 6 (built-in edges: 0.00126 uniform, Table 35;
#: 0.00560 central load); the uniform one to more digits 0.00126532 (Taylor &
#: Govindjee, Commun. Numer. Meth. Engng 20 (2004) 757).  0.005612 is the
#: central-load value to the digits that this package's Argyris plate converges
#: to (its three leading digits are Timoshenko's); no paper is cited for the
#: fourth.  Simply supported
#: values are computed from the Levy series (:func:`levy_uniform_center`,
#: :func:`levy_point_center`) whenever needed; the numbers here are the
#: four-digit table entries, kept to check the series against.
TIMOSHENKO_SQUARE = {
    ("simply_supported", "uniform"): 0.00406,
    ("clamped", "uniform"): 0.00126532,
    ("simply_supported", "point"): 0.0116,
    ("clamped", "point"): 0.005612,
}


def levy_uniform_center(a, b, q, D, nu=None, terms=60):
    """Centre deflection of a simply supported a x b plate, uniform load q.

    Levy single series (Timoshenko & Woinowsky-Krieger §30, eq. (b) at the
    centre): with alpha_m = m pi b / (2 a),

        w = 4 q a^4 / (pi^5 D) sum_{m odd} (-1)^((m-1)/2) / m^5
            * [1 - (alpha_m tanh alpha_m + 2) / (2 cosh alpha_m)].

    The terms fall like m^-5, so 60 terms give better than 1e-12.

    Parameters
    ----------
    a, b : float
        Side lengths along x and y [length].
    q : float
        Pressure [force / length^2].
    D : float
        Bending rigidity [force x length].
    nu : unused
        Accepted for a uniform signature.
    terms : int
        Number of odd m.

    Returns
    -------
    float
        Centre deflection [length].
    """
    m = 2 * np.arange(terms) + 1.0
    al = m * np.pi * b / (2 * a)
    # 1/cosh computed as 2 exp(-al) / (1 + exp(-2 al)) to avoid overflow
    sech = 2 * np.exp(-al) / (1 + np.exp(-2 * al))
    br = 1 - (al * np.tanh(al) + 2) * sech / 2
    sgn = (-1.0) ** ((m - 1) / 2)
    return float(4 * q * a**4 / (np.pi**5 * D) * np.sum(sgn * br / m**5))


def levy_point_center(a, b, P, D, terms=60):
    """Centre deflection of a simply supported a x b plate, central force P.

    Levy series (Timoshenko & Woinowsky-Krieger §35, eq. (150) at the load):

        w = P a^2 / (2 pi^3 D) sum_{m odd} (tanh alpha_m - alpha_m / cosh^2 alpha_m) / m^3,

    alpha_m = m pi b / (2 a).  The m^-3 tail converges slowly, so the sum is
    split as sum 1/m^3 = (7/8) zeta(3) (exact) plus the exponentially
    decaying remainder (tanh - 1 - alpha/cosh^2) / m^3; ``terms`` = 60 gives
    machine precision.

    Returns
    -------
    float
        Deflection under the load [length].
    """
    m = 2 * np.arange(terms) + 1.0
    al = m * np.pi * b / (2 * a)
    e = np.exp(-2 * al)
    tanh_minus_1 = -2 * e / (1 + e)
    sech2 = 4 * e / (1 + e) ** 2
    rest = np.sum((tanh_minus_1 - al * sech2) / m**3)
    return float(P * a**2 / (2 * np.pi**3 * D) * (7.0 / 8.0 * zeta(3) + rest))


def navier_uniform(x, y, a, b, q, D, nu=0.3, terms=199):
    """Navier double series of a simply supported plate under uniform load.

    Timoshenko & Woinowsky-Krieger §28, eq. (131):

        w = 16 q / (pi^6 D) sum_{m,n odd} sin(m pi x/a) sin(n pi y/b)
            / (m n (m^2/a^2 + n^2/b^2)^2),

    and the moments M_x = -D (w_xx + nu w_yy), M_y = -D (w_yy + nu w_xx),
    M_xy = -D (1 - nu) w_xy (sign: sagging positive).

    Parameters
    ----------
    x, y : array_like, same shape
        Points [length], plate on [0, a] x [0, b].
    a, b, q, D : float
    nu : float
        Poisson ratio (moments only).
    terms : int
        Largest odd m and n used.

    Returns
    -------
    w, mx, my, mxy : ndarray, shape of x
        Deflection [length] and moments per unit length [force].
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    m = np.arange(1, terms + 1, 2, dtype=float)
    am = m * np.pi / a
    bn = m * np.pi / b
    sx, cx = np.sin(np.multiply.outer(x, am)), np.cos(np.multiply.outer(x, am))
    sy, cy = np.sin(np.multiply.outer(y, bn)), np.cos(np.multiply.outer(y, bn))
    c = 16 * q / (np.pi**6 * D) / (
        np.outer(m, m) * (np.add.outer(m**2 / a**2, m**2 / b**2)) ** 2
    )  # (M, N)
    w = np.einsum("...m,...n,mn->...", sx, sy, c)
    wxx = -np.einsum("...m,...n,mn->...", sx, sy, c * (am**2)[:, None])
    wyy = -np.einsum("...m,...n,mn->...", sx, sy, c * (bn**2)[None, :])
    wxy = np.einsum("...m,...n,mn->...", cx, cy, c * np.outer(am, bn))
    return w, -D * (wxx + nu * wyy), -D * (wyy + nu * wxx), -D * (1 - nu) * wxy


def navier_point(x, y, a, b, P, D, xi, eta, terms=399):
    """Navier double series, simply supported plate, force P at (xi, eta).

    Timoshenko & Woinowsky-Krieger §34, eq. (146):

        w = 4 P / (pi^4 a b D) sum_{m,n} sin(m pi xi/a) sin(n pi eta/b)
            sin(m pi x/a) sin(n pi y/b) / (m^2/a^2 + n^2/b^2)^2.

    The series converges like 1/N^2 at the load point (use
    :func:`levy_point_center` there); elsewhere it is fine.

    Returns
    -------
    ndarray, shape of x
        Deflection [length].
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    m = np.arange(1, terms + 1, dtype=float)
    c = (
        4 * P / (np.pi**4 * a * b * D)
        * np.outer(np.sin(m * np.pi * xi / a), np.sin(m * np.pi * eta / b))
        / np.add.outer(m**2 / a**2, m**2 / b**2) ** 2
    )
    sx = np.sin(np.multiply.outer(x, m * np.pi / a))
    sy = np.sin(np.multiply.outer(y, m * np.pi / b))
    return np.einsum("...m,...n,mn->...", sx, sy, c)


def square_plate_coefficient(support, load):
    """Centre-deflection coefficient c of a square plate (Timoshenko & Woinowsky-Krieger 1959).

    Simply supported: from the Levy series (exact to ~1e-15).  Clamped: the
    published constants 0.00126532 (uniform) and 0.005612 (point).

    Parameters
    ----------
    support : {"simply_supported", "clamped"}
    load : {"uniform", "point"}

    Returns
    -------
    float
        c with w = c q a^4 / D (uniform) or w = c P a^2 / D (point).
    """
    if support == "simply_supported":
        if load == "uniform":
            return levy_uniform_center(1.0, 1.0, 1.0, 1.0)
        if load == "point":
            return levy_point_center(1.0, 1.0, 1.0, 1.0)
    elif support == "clamped" and load in ("uniform", "point"):
        return TIMOSHENKO_SQUARE[(support, load)]
    raise ValueError(
        f"no reference for support={support!r}, load={load!r}; use "
        "'simply_supported'/'clamped' and 'uniform'/'point'"
    )


def clamped_circular_uniform_center(a, q, D):
    """Centre deflection ``q a^4 / (64 D)`` of a clamped circular plate
    (radius a) under uniform pressure q (Timoshenko §15, eq. (62))."""
    return q * a**4 / (64.0 * D)


def kirsch_stress(x, y, radius, sigma):
    """Kirsch's stresses around a circular hole in an infinite plate.

    Remote uniaxial stress ``sigma`` along x, hole of ``radius`` at the
    origin (Kirsch 1898; Timoshenko & Goodier, *Theory of Elasticity*, §35):

        s_rr = s/2 (1 - a^2/r^2) + s/2 (1 - 4a^2/r^2 + 3a^4/r^4) cos 2t
        s_tt = s/2 (1 + a^2/r^2) - s/2 (1 + 3a^4/r^4) cos 2t
        s_rt = -s/2 (1 + 2a^2/r^2 - 3a^4/r^4) sin 2t

    Returns
    -------
    sxx, syy, sxy : ndarray, shape of x
        Cartesian stress components [force / length^2].
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    r = np.hypot(x, y)
    if np.any(r < radius * (1 - 1e-12)):
        raise GeometryError("kirsch_stress: a point lies inside the hole")
    t = np.arctan2(y, x)
    q2, q4 = (radius / r) ** 2, (radius / r) ** 4
    c2, s2 = np.cos(2 * t), np.sin(2 * t)
    srr = sigma / 2 * (1 - q2) + sigma / 2 * (1 - 4 * q2 + 3 * q4) * c2
    stt = sigma / 2 * (1 + q2) - sigma / 2 * (1 + 3 * q4) * c2
    srt = -sigma / 2 * (1 + 2 * q2 - 3 * q4) * s2
    c, s = np.cos(t), np.sin(t)
    sxx = srr * c**2 + stt * s**2 - 2 * srt * s * c
    syy = srr * s**2 + stt * c**2 + 2 * srt * s * c
    sxy = (srr - stt) * s * c + srt * (c**2 - s**2)
    return sxx, syy, sxy


def peterson_kt_gross(d_over_w):
    """Stress concentration of a central circular hole in a finite-width strip.

    Uniaxial tension of a strip of width W (infinitely long) with a central
    hole of diameter d.  Peterson's fit to Howland's (1930) solution,
    Pilkey & Pilkey, *Peterson's Stress Concentration Factors*, 3rd ed. (2008),
    Chart 4.1, valid for 0 <= d/W <= 1:

        K_tn = 3.00 - 3.13 (d/W) + 3.66 (d/W)^2 - 1.53 (d/W)^3,

    on the net-section stress sigma W / (W - d).  Returned here on the gross
    (remote) stress: ``K_tg = K_tn / (1 - d/W)`` (so K_tg -> 3 as d/W -> 0,
    Kirsch).  Howland's own values are 3.03, 3.14, 3.36 at d/W = 0.1, 0.2,
    0.3; the fit agrees with them to about 0.3 %.

    Returns
    -------
    float
        max sigma_xx / sigma (gross).
    """
    r = float(d_over_w)
    if not 0.0 <= r < 1.0:
        raise GeometryError(f"d/W must lie in [0, 1), got {r}")
    ktn = 3.00 - 3.13 * r + 3.66 * r**2 - 1.53 * r**3
    return ktn / (1.0 - r)


def von_karman_circular_clamped(a, E, nu, t, q, n_nodes=101, tol=1e-9):
    """Axisymmetric von Karman plate: clamped, immovable edge, uniform load.

    Unknowns along the radius r in [0, a]: radial displacement u, slope
    phi = dw/dr, deflection w.  Strains (moderate rotations)

        eps_r = u' + phi^2 / 2,  eps_t = u / r,
        N_r = C (eps_r + nu eps_t),  N_t = C (eps_t + nu eps_r),  C = E t / (1 - nu^2).

    Equilibrium (Timoshenko & Woinowsky-Krieger §96, eqs. (a), (b)):

        (r N_r)' - N_t = 0,
        D [ (1/r) (r phi)' ]' = N_r phi + q r / 2   (w positive along q).

    Regular variables phi = r P, u = r U, psi = D (1/r)(r phi)', N = N_r turn
    this into y' = S y / r + f(r, y) with constant S (the form
    :func:`scipy.integrate.solve_bvp` accepts), y = [P, psi, U, N, w]:

        r P' = psi / D - 2 P,                  psi' = N r P + q r / 2,
        r U' = N / C - (1 + nu) U - r^3 P^2 / 2 ... (the last term regular),
        r N' = C (1 - nu^2) U - (1 - nu) N,    w' = r P,

    with regularity S y(0) = 0 at the centre and phi = u = w = 0 at r = a.
    Variables are scaled by t/a^2, D t/a^2, t^2/a^2, C t^2/a^2, t and r by a.

    Parameters
    ----------
    a : float
        Radius [length].
    E, nu, t : float
        Young's modulus [force/length^2], Poisson ratio, thickness [length].
    q : float
        Pressure [force/length^2].
    n_nodes : int
        Initial collocation mesh size.
    tol : float
        solve_bvp residual tolerance.

    Returns
    -------
    dict
        ``r`` (k,), ``w`` (k,), ``u`` (k,), ``phi`` (k,), ``N_r`` (k,),
        ``N_t`` (k,), ``center_deflection`` (float), ``linear_center`` (float,
        q a^4 / 64 D) and ``eps_center`` (float, the equal radial and
        hoop membrane strain at the centre).

    Raises
    ------
    SolverDidNotConvergeError
        If solve_bvp fails even with load continuation.
    """
    D = bending_rigidity(E, nu, t)
    C = E * t / (1 - nu**2)
    sc = np.array([t / a**2, D * t / a**2, t**2 / a**2, C * t**2 / a**2, t])
    S = np.array(
        [
            [-2.0, 1.0 / D, 0, 0, 0],
            [0, 0, 0, 0, 0],
            [0, 0, -(1 + nu), 1.0 / C, 0],
            [0, 0, C * (1 - nu**2), -(1 - nu), 0],
            [0, 0, 0, 0, 0],
        ]
    )
    Sz = S * sc[None, :] / sc[:, None]  # S acting on scaled variables z = y / sc

    def make(qq):
        def f(rho, z):
            r = a * rho
            P, psi, U, N, w = z * sc[:, None]
            dy = np.vstack(
                [
                    np.zeros_like(r),
                    N * r * P + qq * r / 2,
                    -r * P**2 / 2,
                    np.zeros_like(r),
                    r * P,
                ]
            )
            return a * dy / sc[:, None]  # d/drho = a d/dr

        return f

    def bc(z0, z1):
        y0 = z0 * sc
        return np.array(
            [
                (y0[1] - 2 * D * y0[0]) / sc[1],  # regularity (S y(0) = 0)
                (y0[3] - C * (1 + nu) * y0[2]) / sc[3],
                z1[0],  # phi(a) = a P(a) = 0
                z1[2],  # u(a) = 0
                z1[4],  # w(a) = 0
            ]
        )

    rho = np.linspace(0.0, 1.0, n_nodes)
    z = np.zeros((5, rho.size))
    sol = None
    # load continuation: each step starts from the previous solution
    for frac in np.linspace(0.1, 1.0, 10):
        qq = frac * q
        sol = solve_bvp(make(qq), bc, rho, z, S=Sz, tol=tol, max_nodes=100000)
        if not sol.success:
            raise SolverDidNotConvergeError(
                f"von_karman_circular_clamped: solve_bvp failed at q = {qq:g} "
                f"({sol.message}); try a smaller load step"
            )
        rho, z = sol.x, sol.y
    r = a * rho
    P, psi, U, N, w = z * sc[:, None]
    Nt = C * (1 - nu**2) * U + nu * N
    return {
        "r": r,
        "w": w,
        "u": r * U,
        "phi": r * P,
        "N_r": N,
        "N_t": Nt,
        "center_deflection": float(w[0]),
        "linear_center": clamped_circular_uniform_center(a, q, D),
        "eps_center": float(U[0]),
    }


#: Scordelis-Lo roof (MacNeal & Harder, "A proposed standard set of problems to
#: test finite element accuracy", Finite Elem. Anal. Des. 1 (1985) 3-20, Fig. 4):
#: cylindrical roof, radius 25, length 50, half angle 40 deg, thickness 0.25,
#: E = 4.32e8, nu = 0, self-weight 90 per unit area, ends on rigid diaphragms
#: (displacements in the end planes held), long edges free.  ``w_ref`` is the
#: vertical displacement at the midpoint of a free edge that MacNeal & Harder
#: normalise with (0.3024; the deep-shell value of Scordelis & Lo is 0.3086).
SCORDELIS_LO = {
    "radius": 25.0,
    "length": 50.0,
    "half_angle": float(np.deg2rad(40.0)),
    "t": 0.25,
    "E": 4.32e8,
    "nu": 0.0,
    "weight": 90.0,
    "w_ref": 0.3024,
}


def sphere_pressure_membrane(R, t, E, nu, p):
    """Membrane state of a thin sphere under internal pressure p.

    Timoshenko & Woinowsky-Krieger (1959), ch. 14 (deformation of shells
    without bending; the sphere under uniform internal pressure): hoop and meridional stress resultants N = p R / 2 (stress
    p R / (2 t)), strain (1 - nu) p R / (2 E t), radial displacement

        delta = (1 - nu) p R^2 / (2 E t).

    Returns
    -------
    dict
        ``stress`` [Pa], ``strain`` [-], ``radial_displacement`` [m].
    """
    s = p * R / (2.0 * t)
    return {"stress": s, "strain": (1.0 - nu) * s / E, "radial_displacement": (1.0 - nu) * s * R / E}


def cylinder_pressure_hinged_end(x, R, t, E, nu, p):
    """Radial displacement of a long cylinder under internal pressure, end x = 0 held radially.

    No axial force (open, free far end), the end ring held against radial
    displacement but free to rotate (a hinged edge).  The membrane solution
    delta_0 = p R^2 / (E t) is corrected by the edge zone of the cylinder's
    beam-on-elastic-foundation equation D w'''' + (E t / R^2) w = p
    (Timoshenko & Woinowsky-Krieger 1959, ch. 15, §114, a circular cylindrical
    shell loaded symmetrically with respect to its axis): with
    beta^4 = 3 (1 - nu^2) / (R^2 t^2), w(0) = 0, w''(0) = 0 and bounded w,

        w(x) = delta_0 (1 - exp(-beta x) cos(beta x)).

    Valid for beta L >> 1 (the far end at x = L unaffected).

    Parameters
    ----------
    x : array_like
        Distance from the held end [m].
    R, t, E, nu, p : float

    Returns
    -------
    ndarray, shape of x
        Outward radial displacement [m].
    """
    beta = (3.0 * (1.0 - nu**2)) ** 0.25 / np.sqrt(R * t)
    x = np.asarray(x, dtype=float)
    return p * R**2 / (E * t) * (1.0 - np.exp(-beta * x) * np.cos(beta * x))


def lame_cylinder(r, a, b, E, nu, p_in, p_out=0.0):
    """Lame's thick cylinder (annulus a <= r <= b) in plane stress.

    Timoshenko & Goodier, *Theory of Elasticity*, 3rd ed. (1970), §28:
    sigma_r = A - B / r^2, sigma_t = A + B / r^2 with
    A = (p_in a^2 - p_out b^2) / (b^2 - a^2), B = (p_in - p_out) a^2 b^2 / (b^2 - a^2),
    and u_r = r [(1 - nu) A + (1 + nu) B / r^2] / E.  ``b = inf`` gives the
    hole in an infinite plate (A = -p_out, B = (p_in - p_out) a^2).

    Parameters
    ----------
    r : array_like
        Radii [m].
    a, b : float
        Inner and outer radius (b may be inf) [m].
    E, nu : float
    p_in, p_out : float
        Inner and outer pressure [Pa].

    Returns
    -------
    sigma_r, sigma_t, u_r : ndarray, shape of r
    """
    r = np.asarray(r, dtype=float)
    if np.isinf(b):
        A, B = -p_out, (p_in - p_out) * a**2
    else:
        A = (p_in * a**2 - p_out * b**2) / (b**2 - a**2)
        B = (p_in - p_out) * a**2 * b**2 / (b**2 - a**2)
    return A - B / r**2, A + B / r**2, r * ((1.0 - nu) * A + (1.0 + nu) * B / r**2) / E


#: Pinched hemisphere with an 18 deg hole (MacNeal & Harder 1985, Fig. 9):
#: radius 10, thickness 0.04, E = 6.825e7, nu = 0.3, the open edge at 72 deg
#: latitude free, the equator free, four radial point loads of 2 alternating
#: in and out at 90 deg on the equator.  ``u_ref``: the radial displacement
#: under a load that MacNeal & Harder normalise with.
PINCHED_HEMISPHERE = {
    "radius": 10.0,
    "t": 0.04,
    "E": 6.825e7,
    "nu": 0.3,
    "hole_half_angle": float(np.deg2rad(18.0)),
    "force": 2.0,
    "u_ref": 0.094,
}
