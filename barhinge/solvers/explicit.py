"""Explicit damped dynamics: Origami Simulator's solver (Ghassaei et al. 2018).

One step, in the peer's order (its shaders normalCalc, thetaCalc,
updateCreaseGeo, velocityCalc, positionCalc):

1. hinge angles from the positions at the start of the step, tracked past
   +-180 deg: with the `OrigamiSimulator` preset by the peer's own rule (its
   thetaCalc shader adds or subtracts 2 pi only when the angle jumps by more
   than 5 rad in one step), with any other preset moved to the branch nearest
   the previous angle (the continuous rule of `barhinge.terms.dihedral`);
   the two part when a crease swings by 3.14-5 rad in one step;
2. nodal force F = f_ext - grad Pi(x) + sum_bars c (v_j - v_i)
   (bars, creases in the n/h form, face-angle springs; viscous damping on the
   full relative velocity of each bar's nodes);
3. semi-implicit Euler: v <- v + F dt / m, then x <- x + v dt;
   or position Verlet: x' = 2 x - x_prev + F dt^2 / m, v = (x' - x) / dt.

``k`` steps run inside one numba call with no allocation (`run_steps`); every
``check_every`` steps the driver checks divergence and convergence.

Stopping (relative to the scene's force scale F_s = `Model.force_scale`, the
largest nodal force at the start, and the model radius R):

* residual  r = max over free components |F_conservative| / F_s  < tol, and
* kinetic   K / (F_s R) < tol,

or ``max_steps``.  Divergence (non-finite positions, total energy above
``energy_limit`` times its start value, a bar stretched past ``max_strain``
while the total energy keeps rising, a triangle collapsed below ``min_area``
of its rest area; `_divergence`) raises `SolverDivergedError` naming the step
and the worst element.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import njit, prange

from .. import laws as _laws
from .. import options
from ..errors import OptionError, SceneError, SolverDivergedError
from ..model import Model
from ..scene import Scene
from ..result import build_result
from ..terms.dihedral import TWO_PI


# Cephes atan (S. L. Moshier): atan(t) = t + t z P(z) / Q(z), z = t^2, |t| <= 0.66,
# relative error below 2e-16; MOREBITS = pi/4 - fl(pi/4) restores the rounding of pi/4.
_AP0, _AP1, _AP2, _AP3, _AP4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1,
                                -7.500855792314704667340e1, -1.228866684490136173410e2,
                                -6.485021904942025371773e1)
_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = (2.485846490142306297962e1, 1.650270098316988542046e2,
                                4.328810604912902668951e2, 4.853903996359136964868e2,
                                1.945506571482613964425e2)
_MOREBITS = 6.123233995736765886130e-17
#: LLVM fast-math flags of the element loops: fused multiply-add only (no
#: reassociation, no finite-math assumptions, so NaN still reaches the divergence check)
_FASTMATH = {"contract"}
_PI = np.pi
_PIO2 = 0.5 * np.pi
_PIO4 = 0.25 * np.pi
#: Origami Simulator's thetaCalc shader: a hinge angle that changes by more than
#: this (rad) in one step has crossed +-180 deg and is moved by 2 pi
_PEER_JUMP = 5.0


@njit(cache=True, inline="always")
def _atan2(y, x):
    """``atan2(y, x)`` in (-pi, pi], within 2 ulp of libm's, about twice as fast here.

    Reduction: t = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; above 0.66 the
    identity atan t = pi/4 + atan((t - 1) / (t + 1)) (computed in one division
    from |x|, |y|); then pi/2 - . when |y| > |x|, pi - . when x < 0, the sign of
    y.  Returns 0 for y = x = 0.  The explicit step evaluates about seven of
    these per node (one per hinge, two per face), half its time with libm's.
    """
    ax = abs(x)
    ay = abs(y)
    swap = ay > ax
    lo = ax if swap else ay
    hi = ay if swap else ax
    if hi == 0.0:
        return 0.0
    big = lo > 0.66 * hi
    if big:
        t = (lo - hi) / (lo + hi)
    else:
        t = lo / hi
    z = t * t
    p = (((_AP0 * z + _AP1) * z + _AP2) * z + _AP3) * z + _AP4
    q = ((((z + _AQ0) * z + _AQ1) * z + _AQ2) * z + _AQ3) * z + _AQ4
    r = t + t * (z * p / q)
    if big:
        r = _PIO4 + (r + 0.5 * _MOREBITS)
    if swap:
        r = _PIO2 - r + _MOREBITS
    if x < 0.0:
        r = _PI - r + 2.0 * _MOREBITS
    if y < 0.0:
        r = -r
    return r


@njit(cache=True, inline="always")
def _bar(x, vel, bars, bar_k, bar_rest, bar_c, b, g, laws, law, lp1, lp2):
    """Add minus the force of bar b (spring and damper, `barhinge.terms.bars`) into ``g`` (n, 3).

    ``laws``: some bar has a non-linear law (`barhinge.laws`, codes ``law`` with
    parameters ``lp1``, ``lp2``); otherwise Hooke's law of the peer.
    """
    i, j = bars[b, 0], bars[b, 1]
    d0 = x[j, 0] - x[i, 0]
    d1 = x[j, 1] - x[i, 1]
    d2 = x[j, 2] - x[i, 2]
    ln = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if laws:
        f = _laws.bar_force_over_length(law[b], ln, bar_rest[b], bar_k[b], lp1[b], lp2[b])
    else:
        f = bar_k[b] * (ln - bar_rest[b]) / ln
    c = bar_c[b]
    g0 = f * d0 + c * (vel[j, 0] - vel[i, 0])
    g1 = f * d1 + c * (vel[j, 1] - vel[i, 1])
    g2 = f * d2 + c * (vel[j, 2] - vel[i, 2])
    g[j, 0] += g0
    g[j, 1] += g1
    g[j, 2] += g2
    g[i, 0] -= g0
    g[i, 1] -= g1
    g[i, 2] -= g2


@njit(cache=True, inline="always")
def _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, laws, law, lp1, lp2, peer):
    """Add the gradient of hinge h into ``g`` (n, 3) and update its tracked angle ``theta[h]``.

    The angle and gradient of `barhinge.terms.dihedral` (Ghassaei's n/h form),
    with ``atan2(y / |e|, x)`` written ``atan2(y, x |e|)`` (`_atan2`) and one
    reciprocal of ``|e|^2``.  A hinge whose wing is collinear with its axis contributes
    nothing and keeps its angle.  ``laws``: some hinge has a non-linear law
    (`barhinge.laws.fold_moment`); otherwise the peer's linear spring.
    ``peer``: track the angle by Origami Simulator's rule (a jump d = raw -
    theta[h] below -5 rad gains 2 pi, above 5 rad loses 2 pi, once); otherwise
    by the nearest branch (d reduced to [-pi, pi)).
    """
    u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
    e0 = x[v, 0] - x[u, 0]
    e1 = x[v, 1] - x[u, 1]
    e2 = x[v, 2] - x[u, 2]
    a0 = x[wr, 0] - x[u, 0]
    a1 = x[wr, 1] - x[u, 1]
    a2 = x[wr, 2] - x[u, 2]
    b0 = x[v, 0] - x[wl, 0]
    b1 = x[v, 1] - x[wl, 1]
    b2 = x[v, 2] - x[wl, 2]
    # m = r_ij x e (right face), n = e x r_kl (left face)
    m0 = a1 * e2 - a2 * e1
    m1 = a2 * e0 - a0 * e2
    m2 = a0 * e1 - a1 * e0
    n0 = e1 * b2 - e2 * b1
    n1 = e2 * b0 - e0 * b2
    n2 = e0 * b1 - e1 * b0
    ee = e0 * e0 + e1 * e1 + e2 * e2
    mm = m0 * m0 + m1 * m1 + m2 * m2
    nn = n0 * n0 + n1 * n1 + n2 * n2
    if ee <= 0.0 or mm <= 0.0 or nn <= 0.0:
        return
    le = np.sqrt(ee)
    # theta = atan2((n x m) . e_hat, -(n . m)), moved to the branch nearest theta[h]
    c0 = n1 * m2 - n2 * m1
    c1 = n2 * m0 - n0 * m2
    c2 = n0 * m1 - n1 * m0
    raw = _atan2(c0 * e0 + c1 * e1 + c2 * e2, -(n0 * m0 + n1 * m1 + n2 * m2) * le)
    d = raw - theta[h]
    if peer:
        if d < -_PEER_JUMP:
            d += TWO_PI
        elif d > _PEER_JUMP:
            d -= TWO_PI
    elif d >= np.pi or d < -np.pi:
        d -= TWO_PI * np.floor((d + np.pi) / TWO_PI)
    th = theta[h] + d
    theta[h] = th
    if laws:
        moment = _laws.fold_moment(law[h], th, hinge_target[h], hinge_k[h], lp1[h], lp2[h])
    else:
        moment = hinge_k[h] * (th - hinge_target[h])
    # one division for 1/|m|^2, 1/|n|^2 and 1/|e|^2 (model units keep the product in range)
    r = 1.0 / (mm * nn * ee)
    si = moment * le * (nn * ee * r)
    sl = -moment * le * (mm * ee * r)
    inv_ee = mm * nn * r
    t1 = (a0 * e0 + a1 * e1 + a2 * e2) * inv_ee
    t2 = (b0 * e0 + b1 * e1 + b2 * e2) * inv_ee
    gi0 = si * m0
    gi1 = si * m1
    gi2 = si * m2
    gl0 = sl * n0
    gl1 = sl * n1
    gl2 = sl * n2
    g[u, 0] += (t1 - 1.0) * gi0 - t2 * gl0
    g[u, 1] += (t1 - 1.0) * gi1 - t2 * gl1
    g[u, 2] += (t1 - 1.0) * gi2 - t2 * gl2
    g[v, 0] += (t2 - 1.0) * gl0 - t1 * gi0
    g[v, 1] += (t2 - 1.0) * gl1 - t1 * gi1
    g[v, 2] += (t2 - 1.0) * gl2 - t1 * gi2
    g[wl, 0] += gl0
    g[wl, 1] += gl1
    g[wl, 2] += gl2
    g[wr, 0] += gi0
    g[wr, 1] += gi1
    g[wr, 2] += gi2


@njit(cache=True, inline="always")
def _face(x, faces, face_k, face_rest, t, g):
    """Add the gradient of the three corner springs of face t into ``g`` (n, 3).

    Energy `barhinge.terms.faces`: sum over corners of 1/2 k (alpha - alpha0)^2.
    With the edge vectors p_ab = x_b - x_a, p_bc, p_ca and N = p_ca x p_ab
    (twice the area times the unit normal, the same cross product at every
    corner, s = |N|):

    * alpha_a = atan2(s, -p_ab . p_ca), alpha_b = atan2(s, -p_bc . p_ab),
      alpha_c = pi - alpha_a - alpha_b (a plane triangle);
    * the in-plane edge normal u_e = (N x p_e) / (s |p_e|^2) gives
      d alpha_a / d x_b = -u_ab, d alpha_a / d x_c = -u_ca (and cyclically), so
      with f = k (alpha - alpha0) at each corner

      dE/dx_a = u_ab (f_a - f_b) + u_ca (f_a - f_c),
      dE/dx_b = u_ab (f_b - f_a) + u_bc (f_b - f_c),
      dE/dx_c = u_ca (f_c - f_a) + u_bc (f_c - f_b).

    Two arctangents (`_atan2`), one square root and one division per face.  A
    collapsed face (s = 0) contributes nothing.
    """
    a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
    pab0 = x[b, 0] - x[a, 0]
    pab1 = x[b, 1] - x[a, 1]
    pab2 = x[b, 2] - x[a, 2]
    pbc0 = x[c, 0] - x[b, 0]
    pbc1 = x[c, 1] - x[b, 1]
    pbc2 = x[c, 2] - x[b, 2]
    pca0 = x[a, 0] - x[c, 0]
    pca1 = x[a, 1] - x[c, 1]
    pca2 = x[a, 2] - x[c, 2]
    w0 = pca1 * pab2 - pca2 * pab1
    w1 = pca2 * pab0 - pca0 * pab2
    w2 = pca0 * pab1 - pca1 * pab0
    s2 = w0 * w0 + w1 * w1 + w2 * w2
    if s2 <= 0.0:
        return
    s = np.sqrt(s2)
    ang_a = _atan2(s, -(pab0 * pca0 + pab1 * pca1 + pab2 * pca2))
    ang_b = _atan2(s, -(pbc0 * pab0 + pbc1 * pab1 + pbc2 * pab2))
    ang_c = np.pi - ang_a - ang_b
    kt = face_k[t]
    fa = kt * (ang_a - face_rest[t, 0])
    fb = kt * (ang_b - face_rest[t, 1])
    fc = kt * (ang_c - face_rest[t, 2])
    lab = pab0 * pab0 + pab1 * pab1 + pab2 * pab2
    lbc = pbc0 * pbc0 + pbc1 * pbc1 + pbc2 * pbc2
    lca = pca0 * pca0 + pca1 * pca1 + pca2 * pca2
    # one division for 1 / (s |p_e|^2) of the three edges
    r = 1.0 / (s * lab * lbc * lca)
    sab = r * lbc * lca
    sbc = r * lab * lca
    sca = r * lab * lbc
    uab0 = sab * (w1 * pab2 - w2 * pab1)
    uab1 = sab * (w2 * pab0 - w0 * pab2)
    uab2 = sab * (w0 * pab1 - w1 * pab0)
    ubc0 = sbc * (w1 * pbc2 - w2 * pbc1)
    ubc1 = sbc * (w2 * pbc0 - w0 * pbc2)
    ubc2 = sbc * (w0 * pbc1 - w1 * pbc0)
    uca0 = sca * (w1 * pca2 - w2 * pca1)
    uca1 = sca * (w2 * pca0 - w0 * pca2)
    uca2 = sca * (w0 * pca1 - w1 * pca0)
    dab = fa - fb
    dbc = fb - fc
    dca = fc - fa
    g[a, 0] += uab0 * dab - uca0 * dca
    g[a, 1] += uab1 * dab - uca1 * dca
    g[a, 2] += uab2 * dab - uca2 * dca
    g[b, 0] += ubc0 * dbc - uab0 * dab
    g[b, 1] += ubc1 * dbc - uab1 * dab
    g[b, 2] += ubc2 * dbc - uab2 * dab
    g[c, 0] += uca0 * dca - ubc0 * dbc
    g[c, 1] += uca1 * dca - ubc1 * dbc
    g[c, 2] += uca2 * dca - ubc2 * dbc


@njit(cache=True, inline="always")
def _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, verlet):
    """Move node i with ``grad`` (minus its force): semi-implicit Euler or position Verlet."""
    if verlet:
        s = dt * dt * inv_m[i]
        for c in range(3):
            if free[i, c] != 0.0:
                xn = 2.0 * x[i, c] - xprev[i, c] - grad[i, c] * s
                xprev[i, c] = x[i, c]
                v[i, c] = (xn - x[i, c]) / dt
                x[i, c] = xn
    else:
        s = dt * inv_m[i]
        for c in range(3):
            if free[i, c] != 0.0:
                v[i, c] -= grad[i, c] * s
                x[i, c] += v[i, c] * dt


@njit(cache=True, fastmath=_FASTMATH)
def _bars_range(x, vel, bars, bar_k, bar_rest, bar_c, g, lo, hi, laws, law, lp1, lp2):
    """`_bar` for bars ``lo <= b < hi``.

    The loops are separate compiled functions, not inlined into the step loop,
    and the law switch reaches `_bar` as a constant (one loop per case): both
    keep LLVM's optimisation of the linear path (a run-time switch inside the
    loop, or one large fused step function, ran 4 to 10 times slower).
    """
    if laws:
        for b in range(lo, hi):
            _bar(x, vel, bars, bar_k, bar_rest, bar_c, b, g, True, law, lp1, lp2)
    else:
        for b in range(lo, hi):
            _bar(x, vel, bars, bar_k, bar_rest, bar_c, b, g, False, law, lp1, lp2)


@njit(cache=True, fastmath=_FASTMATH)
def _hinges_range(x, hinges, hinge_k, hinge_target, theta, g, lo, hi, laws, law, lp1, lp2, peer):
    """`_hinge` for hinges ``lo <= h < hi`` (see `_bars_range`; ``peer`` likewise a constant)."""
    if peer:
        if laws:
            for h in range(lo, hi):
                _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, True, law, lp1, lp2, True)
        else:
            for h in range(lo, hi):
                _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, False, law, lp1, lp2, True)
    elif laws:
        for h in range(lo, hi):
            _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, True, law, lp1, lp2, False)
    else:
        for h in range(lo, hi):
            _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, False, law, lp1, lp2, False)


@njit(cache=True, fastmath=_FASTMATH)
def _faces_range(x, faces, face_k, face_rest, g, lo, hi):
    """`_face` for faces ``lo <= t < hi``."""
    for t in range(lo, hi):
        _face(x, faces, face_k, face_rest, t, g)


@njit(cache=True)
def _integrate_range(x, v, xprev, grad, inv_m, free, dt, verlet):
    """`_integrate_node` for every node."""
    if verlet:
        for i in range(x.shape[0]):
            _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, True)
    else:
        for i in range(x.shape[0]):
            _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, False)


@njit(cache=True)
def run_steps(nsteps, x, v, xprev, theta, grad, fext, inv_m, free, bars, bar_k, bar_rest, bar_c,
              hinges, hinge_k, hinge_target, faces, face_k, face_rest, dt, verlet,
              bar_laws, bar_law, bar_lp1, bar_lp2, hinge_laws, hinge_law, hinge_lp1, hinge_lp2,
              peer):
    """Advance ``nsteps`` explicit steps in place (no allocation).

    Parameters
    ----------
    x, v, xprev : (n, 3) positions, velocities, previous positions (Verlet only).
    theta : (nh,) hinge angles of the previous step (updated: the peer's u_lastTheta).
    grad : (n, 3) scratch, holds minus the total force of the last step on return.
    fext : (n, 3) external forces; inv_m : (n,) inverse masses;
    free : (n, 3) 1.0 for a free component, 0.0 for a fixed one.
    bars (nb, 2), bar_k, bar_rest, bar_c (nb,); hinges (nh, 4), hinge_k,
    hinge_target (nh,); faces (nt, 3), face_k (nt,), face_rest (nt, 3):
    the arrays of `barhinge.Model`.
    dt : float; verlet : bool.
    bar_laws, hinge_laws : bool
        Whether some bar / hinge has a non-linear law (`Model.bar_law`,
        `Model.hinge_law` codes with parameters ``*_lp1``, ``*_lp2``); when
        False the plain linear springs run, exactly as Origami Simulator.
    peer : bool
        Track hinge angles by Origami Simulator's 5 rad jump rule (`_hinge`).
    """
    n = x.shape[0]
    for _ in range(nsteps):
        for i in range(n):
            grad[i, 0] = -fext[i, 0]
            grad[i, 1] = -fext[i, 1]
            grad[i, 2] = -fext[i, 2]
        _bars_range(x, v, bars, bar_k, bar_rest, bar_c, grad, 0, bars.shape[0], bar_laws, bar_law,
                    bar_lp1, bar_lp2)
        _hinges_range(x, hinges, hinge_k, hinge_target, theta, grad, 0, hinges.shape[0], hinge_laws,
                      hinge_law, hinge_lp1, hinge_lp2, peer)
        _faces_range(x, faces, face_k, face_rest, grad, 0, faces.shape[0])
        _integrate_range(x, v, xprev, grad, inv_m, free, dt, verlet)


# ----------------------------------------------------------------- parallel
@njit(cache=True, parallel=True)
def run_steps_parallel(nsteps, x, v, xprev, theta, grad, fext, inv_m, free, bars, bar_k, bar_rest,
                       bar_c, hinges, hinge_k, hinge_target, faces, face_k, face_rest, dt, verlet,
                       bar_laws, bar_law, bar_lp1, bar_lp2, hinge_laws, hinge_law, hinge_lp1, hinge_lp2,
                       peer, acc):
    """`run_steps` with numba threads.

    The elements are cut into ``acc.shape[0]`` contiguous chunks (one per
    thread); chunk c adds its elements' gradients into its own accumulator
    ``acc[c]`` (n, 3), so no two threads write one array.  A node loop then
    sums the accumulators (zeroing them for the next step) and moves the node:
    it reads only its own node's forces, so positions update in the same loop.
    ``acc`` must be zero on entry (it is on return).
    """
    n = x.shape[0]
    nc = acc.shape[0]
    nb = bars.shape[0]
    nh = hinges.shape[0]
    nf = faces.shape[0]
    for _ in range(nsteps):
        for ch in prange(nc):
            g = acc[ch]
            _bars_range(x, v, bars, bar_k, bar_rest, bar_c, g, ch * nb // nc, (ch + 1) * nb // nc,
                        bar_laws, bar_law, bar_lp1, bar_lp2)
            _hinges_range(x, hinges, hinge_k, hinge_target, theta, g, ch * nh // nc,
                          (ch + 1) * nh // nc, hinge_laws, hinge_law, hinge_lp1, hinge_lp2, peer)
            _faces_range(x, faces, face_k, face_rest, g, ch * nf // nc, (ch + 1) * nf // nc)
        for i in prange(n):
            g0 = -fext[i, 0]
            g1 = -fext[i, 1]
            g2 = -fext[i, 2]
            for ch in range(nc):
                g0 += acc[ch, i, 0]
                g1 += acc[ch, i, 1]
                g2 += acc[ch, i, 2]
                acc[ch, i, 0] = 0.0
                acc[ch, i, 1] = 0.0
                acc[ch, i, 2] = 0.0
            grad[i, 0] = g0
            grad[i, 1] = g1
            grad[i, 2] = g2
            _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, verlet)


# ------------------------------------------------------------------- driver
class ExplicitState:
    """Arrays of a running explicit solve (model units), reusable between calls."""

    def __init__(self, model: Model, parallel: bool = False):
        self.model = model
        self.x = model.x0.copy()
        fixed = model.fixed_dofs
        self.x[fixed] += model.prescribed[fixed]
        self.v = np.zeros_like(self.x)
        self.xprev = self.x.copy()
        self.theta = model.hinge_state.copy()
        self.grad = np.zeros_like(self.x)
        self.free = (~fixed).astype(np.float64)
        self.inv_m = 1.0 / model.masses
        self.step = 0
        self.parallel = parallel
        #: Origami Simulator's hinge-angle tracking (`_hinge`) for its own preset
        self.peer_branch = bool(getattr(model.scene.stiffness, "peer_branch_rule", False))
        # law parameters as contiguous columns (`Model.bar_law_p`, `Model.hinge_law_p`)
        self.bar_lp = [np.ascontiguousarray(model.bar_law_p[:, c]) for c in (0, 1)]
        self.hinge_lp = [np.ascontiguousarray(model.hinge_law_p[:, c]) for c in (0, 1)]
        if parallel:
            # one gradient accumulator per numba thread (see run_steps_parallel)
            self.acc = np.zeros((numba.get_num_threads(), model.n_nodes, 3))

    def advance(self, k: int, dt: float, verlet: bool) -> None:
        m = self.model
        args = (k, self.x, self.v, self.xprev, self.theta, self.grad, m.loads, self.inv_m, self.free,
                m.bars, m.bar_k, m.bar_rest, m.bar_damping, m.hinges, m.hinge_k, m.hinge_target,
                m.faces, m.face_k, m.face_rest, float(dt), bool(verlet),
                m._bar_laws, m.bar_law, self.bar_lp[0], self.bar_lp[1],
                m._hinge_laws, m.hinge_law, self.hinge_lp[0], self.hinge_lp[1], self.peer_branch)
        if m.contact is not None:
            # ---- self-contact (barhinge.contact.dynamics): one step at a time with the
            # penalty force added to the loads (args[6]), dt args[19], the tunnelling check
            from ..contact import dynamics as _contact

            if self.parallel:
                _contact.advance(self, k, run_steps_parallel, args + (self.acc,), 6, 19)
            else:
                _contact.advance(self, k, run_steps, args, 6, 19)
        elif self.parallel:
            run_steps_parallel(*args, self.acc)
        else:
            run_steps(*args)
        self.step += k

    def kinetic(self) -> float:
        return float(0.5 * np.sum(self.model.masses[:, None] * self.v * self.v))


def _divergence(model, st, e_start, energy_limit, max_strain, min_area, tri_area0, rises,
                growth_checks):
    """Raise `SolverDivergedError` if the state is blowing up; return the potential and total energy.

    Blow-up is (a) a non-finite position, (b) a bar strained past
    ``max_strain`` *while* the total (potential + kinetic) energy has risen at
    each of the last ``growth_checks`` checks (``rises`` counts them), (c) a
    triangle collapsed below ``min_area`` of its rest area, or (d) a total
    energy above ``energy_limit`` times its start value.  Damped dynamics only
    loses energy, so a rise is the mark of a numerical instability; a large
    strain alone is not: violent folds of Origami Simulator's own runs pass
    through 50-64 % bar strain in their first few hundred steps and recover.
    """
    x = st.x
    hint = ("try a smaller time step (dt_factor), a lower fold percent, stiffer faces "
            "or fold in stages (percent continuation)")
    bad = np.flatnonzero(~np.isfinite(x).all(axis=1))
    if bad.size:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: node {int(bad[0])} has non-finite position; {hint}"
        )
    edges = model.scene.mesh.edges
    strain = model.bar_strain(x)
    worst = int(np.argmax(np.abs(strain)))
    if abs(strain[worst]) > max_strain and rises >= growth_checks:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: edge {worst} (nodes {edges[worst].tolist()}) "
            f"strained {100 * strain[worst]:.1f} % (limit {100 * max_strain:.0f} %) while the total "
            f"energy rose at each of the last {rises} checks; {hint}"
        )
    tri = np.asarray(model.scene.mesh.faces).reshape(-1, 3)
    area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]), axis=1)
    ratio = area / tri_area0
    t = int(np.argmin(ratio))
    if ratio[t] < min_area:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: triangle {t} (nodes {tri[t].tolist()}) "
            f"collapsed to {ratio[t]:.2e} of its rest area; {hint}"
        )
    ep = _on_branch(model, st.theta, model.energy, x)
    total = ep + st.kinetic()
    if not np.isfinite(total) or total > energy_limit * e_start:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: total energy {total:.3e} grew past "
            f"{energy_limit:g} x its start value {e_start:.3e} (worst edge {worst}); {hint}"
        )
    return ep, total


def solve(scene_or_model, *, max_steps=100_000, tol=1e-6, steps=None, check_every=100,
          record_at=None, progress=False, parallel=False, dt=None, integration=None,
          max_strain=0.5, min_area=1e-3, energy_limit=10.0, growth_checks=3, callback=None):
    """Fold a scene with explicit damped dynamics; return a `Result`.

    Parameters
    ----------
    scene_or_model : Scene or Model
    max_steps : int
        Step limit (``converged=False`` when reached).
    tol : float
        Relative tolerance of the residual force and kinetic energy (module doc).
    steps : int, optional
        Run exactly this many steps, ignoring ``tol`` (as the peer runs).
    check_every : int
        Steps per numba call; checks and history happen in between.
    record_at : iterable of int, optional
        Step counts at which to store positions (pattern units) in ``snapshots``.
    progress : bool or callable
        ``True`` shows a tqdm bar with the residual; a callable gets
        ``(step, residual)`` after every check.
    parallel : bool
        Use numba threads (`run_steps_parallel`).
    dt, integration : optional
        Override the preset's time step / scheme (``"euler"`` or ``"verlet"``).
    max_strain, min_area, energy_limit : float
        Divergence limits: bar strain, triangle area ratio, total energy over
        its start value.  The strain counts only while the total energy grows
        (`growth_checks`; `_divergence`).
    growth_checks : int
        Consecutive checks at which the total energy must have risen (by more
        than 1e-9 of its size, above round-off) before a strain past
        ``max_strain`` is a divergence.
    callback : callable, optional
        ``callback(x, info)`` after every check: ``x`` the live (n, 3) positions
        (model units; copy to keep), ``info`` with ``step``, ``residual``,
        ``kinetic`` (energy, model units) and ``hinge_state`` (the tracked hinge
        angles, live).  Its time counts in ``wall_time``.
    """
    tol = options.real("explicit", "tol", tol, 0.0, open_low=True)
    max_steps = options.integer("explicit", "max_steps", max_steps, 1)
    if steps is not None:
        steps = options.integer("explicit", "steps", steps, 1)
    check_every = options.integer("explicit", "check_every", check_every, 1)
    if dt is not None:
        dt = options.real("explicit", "dt", dt, 0.0, open_low=True)
    if integration not in (None, "euler", "verlet"):
        raise OptionError(f"explicit: integration must be 'euler' or 'verlet', got {integration!r}")
    max_strain = options.real("explicit", "max_strain", max_strain, 0.0, open_low=True, allow_inf=True)
    min_area = options.real("explicit", "min_area", min_area, 0.0, 1.0, open_high=True)
    energy_limit = options.real("explicit", "energy_limit", energy_limit, 1.0, open_low=True,
                                allow_inf=True)
    growth_checks = options.integer("explicit", "growth_checks", growth_checks, 1)
    model = _explicit_model(scene_or_model)
    dt = model.dt if dt is None else dt
    if model.contact is not None:
        # ---- self-contact: the penalty's stiffness bounds the step too (ContactTerm.stable_dt)
        dt = min(dt, model.contact.stable_dt(model.masses,
                                             getattr(model.scene.stiffness, "dt_factor", 0.9)))
    integration = integration or model.integration
    verlet = integration == "verlet"
    limit = steps if steps is not None else max_steps
    record = sorted({int(s) for s in (record_at or []) if 0 < int(s) <= limit})
    st = ExplicitState(model, parallel=parallel)
    fs = model.force_scale()
    if not (np.isfinite(fs) and fs > 0.0):
        raise SceneError(
            f"{model.scene.mesh.source or 'scene'}: the scene exerts no force (force scale {fs:g}: no "
            "stiff fold target, load or prescribed displacement), so there is nothing to fold"
        )
    radius = max(model.radius, 1e-300)
    e_start = model.energy(st.x)
    e_floor = 1e-9 * fs * radius
    hist = {"step": [], "residual": [], "kinetic": [], "energy": [], "avg_vertex_error": []}
    snaps = {}
    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=limit, unit="step", leave=False)
    t0 = time.perf_counter()
    converged = False
    residual = np.inf
    rises, e_last = 0, e_start + st.kinetic()
    while st.step < limit:
        nxt = min(limit, st.step + check_every)
        for r in record:
            if st.step < r < nxt:
                nxt = r
                break
        st.advance(nxt - st.step, dt, verlet)
        ep, total = _divergence(model, st, max(abs(e_start), e_floor), energy_limit, max_strain,
                                min_area, model.face_areas, rises, growth_checks)
        # consecutive checks at which the total energy rose above round-off
        rises = rises + 1 if total - e_last > 1e-9 * max(abs(total), e_floor) else 0
        e_last = total
        g = _on_branch(model, st.theta, model.gradient, st.x)
        g[model.fixed_dofs] = 0.0
        residual = float(np.abs(g).max(initial=0.0)) / fs
        ke = st.kinetic() / (fs * radius)
        hist["step"].append(st.step)
        hist["residual"].append(residual)
        hist["kinetic"].append(ke)
        hist["energy"].append(ep)
        hist["avg_vertex_error"].append(float(model.vertex_strain(st.x).mean()))
        if st.step in record:
            snaps[st.step] = model.to_pattern_units(st.x)
        if bar is not None:
            bar.update(nxt - bar.n)
            bar.set_postfix(residual=f"{residual:.2e}")
        elif callable(progress):
            progress(st.step, residual)
        if callback is not None:
            callback(st.x, {"step": st.step, "residual": residual, "kinetic": st.kinetic(),
                            "hinge_state": st.theta})
        if steps is None and residual < tol and ke < tol:
            converged = True
            break
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    model.hinge_state = st.theta.copy()
    return build_result(
        model, st.x, history=hist, steps=st.step, wall_time=wall, converged=converged,
        solver="explicit", kinetic=st.kinetic(), snapshots=snaps,
        info={"dt": dt, "integration": integration, "force_scale": fs, "tol": tol,
              "radius": radius, "parallel": parallel, "final_residual": residual},
    )


def _explicit_model(scene_or_model) -> Model:
    """The `Model` an explicit solve runs: a Scene's, or the Model itself.

    Explicit dynamics steps Origami Simulator's elements (linear or law-based
    bars with per-bar dampers, n/h hinges, face springs), which only a
    `barhinge.Model` of a `Scene` has; anything else is refused by name.
    """
    if isinstance(scene_or_model, Model):
        return scene_or_model
    if isinstance(scene_or_model, Scene):
        return Model(scene_or_model)
    raise SceneError(
        f"explicit: cannot run a {type(scene_or_model).__name__}; explicit dynamics needs a Scene or "
        "Model (Origami Simulator's bars, dampers, hinges and faces). A MerlinModel runs with "
        "solver='newton', 'relax' or 'arclength'"
    )


def _on_branch(model, theta, fn, x):
    """``fn(x)`` evaluated with the hinge branches of a running solve (``theta``)."""
    saved = model.hinge_state
    model.hinge_state = theta
    try:
        return fn(x)
    finally:
        model.hinge_state = saved
