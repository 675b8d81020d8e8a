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

A model with the continuum panel terms steps by `run_steps_continuum`: the same
step with the terms' element gradients added to the forces, edge dampers and
its own stable step (`barhinge.solvers.explicit_continuum`), on one thread.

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

from .. import options
from ..errors import OptionError, SceneError, SolverDivergedError
from ..model.bar_hinge import Model
from ..result.result import build_result
from ..scene import Scene
from ..terms import bars as _bars
from ..terms import dihedral as _dihedral
from ..terms import faces as _faces
from ..terms import hinges as _hinges
from ..terms.dihedral import TWO_PI
from . import explicit_continuum as _ec

#: LLVM fast-math flags of the element loops: fused multiply-add only (no
#: reassociation, no finite-math assumptions, so NaN still reaches the divergence check)
_FASTMATH = {"contract"}
#: numba's error model of the step loops: IEEE division (x / 0 is inf or NaN, which
#: the divergence check reports) instead of a ZeroDivisionError test on every
#: division; that test alone made each arctangent about 9 ns instead of 1
_ERRORS = "numpy"
#: Origami Simulator's thetaCalc shader: a hinge angle that changes by more than
#: this (rad) in one step has crossed +-180 deg and is moved by 2 pi
_PEER_JUMP = 5.0


@njit(cache=True, inline="always")
def _bar(x, vel, bars, bar_k, bar_rest, bar_c, b, g, laws, law, lp1, lp2):
    """Add minus the force of bar b (spring and damper, `barhinge.terms.bars.add_damped`) into ``g`` (n, 3).

    ``laws``: some bar has a non-linear law (`barhinge.stiffness.laws`, codes ``law`` with
    parameters ``lp1``, ``lp2``); otherwise Hooke's law of the peer.
    """
    i, j = bars[b, 0], bars[b, 1]
    d0, d1, d2, ln = _bars.vector(x, i, j)
    if laws:
        f = _bars.law_force_over_length(law[b], ln, bar_rest[b], bar_k[b], lp1[b], lp2[b])
    else:
        f = _bars.hooke_over_length(ln, bar_k[b], bar_rest[b])
    _bars.add_damped(vel, i, j, f, d0, d1, d2, bar_c[b], g)


@njit(cache=True, inline="always")
def _hinge(x, hinges, hinge_k, hinge_target, theta, h, g, laws, law, lp1, lp2, peer):
    """Add the gradient of hinge h into ``g`` (n, 3) and update its tracked angle ``theta[h]``.

    The angle and gradient of `barhinge.terms.dihedral` (`frame`,
    `add_gradient`: Ghassaei's n/h form).  A hinge whose wing is collinear
    with its axis contributes nothing and keeps its angle.  ``laws``: some
    hinge has a non-linear law (`barhinge.terms.hinges.law_moment`); otherwise the
    peer's linear spring.  ``peer``: track the angle by Origami Simulator's
    rule (a jump d = raw - theta[h] below -5 rad gains 2 pi, above 5 rad loses
    2 pi, once); otherwise by the nearest branch (d reduced to [-pi, pi)).
    """
    u, v, wl, wr = hinges[h, 0], hinges[h, 1], hinges[h, 2], hinges[h, 3]
    fr = _dihedral.frame(x, u, v, wl, wr)
    if not fr[0]:
        return
    d = fr[1] - theta[h]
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
        moment = _hinges.law_moment(law[h], th, hinge_target[h], hinge_k[h], lp1[h], lp2[h])
    else:
        moment = hinge_k[h] * (th - hinge_target[h])
    _dihedral.add_gradient(g, u, v, wl, wr, moment, fr)


@njit(cache=True, inline="always")
def _face(x, faces, face_k, face_rest, t, g):
    """Add the gradient of the three corner springs of face t into ``g`` (n, 3).

    Energy `barhinge.terms.faces`: sum over corners of 1/2 k (alpha - alpha0)^2,
    through its `frame` and `add_gradient` (two arctangents, one square root
    and one division per face).  A collapsed face (s = 0) contributes nothing.
    """
    a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
    fr = _faces.frame(x, a, b, c)
    if not fr[0]:
        return
    kt = face_k[t]
    _faces.add_gradient(g, a, b, c, kt * (fr[1] - face_rest[t, 0]), kt * (fr[2] - face_rest[t, 1]),
                        kt * (fr[3] - face_rest[t, 2]), fr)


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


@njit(cache=True, fastmath=_FASTMATH, error_model=_ERRORS)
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


@njit(cache=True, fastmath=_FASTMATH, error_model=_ERRORS)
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


@njit(cache=True, fastmath=_FASTMATH, error_model=_ERRORS)
def _faces_range(x, faces, face_k, face_rest, g, lo, hi):
    """`_face` for faces ``lo <= t < hi``."""
    for t in range(lo, hi):
        _face(x, faces, face_k, face_rest, t, g)


@njit(cache=True, error_model=_ERRORS)
def _integrate_range(x, v, xprev, grad, inv_m, free, dt, verlet):
    """`_integrate_node` for every node."""
    if verlet:
        for i in range(x.shape[0]):
            _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, True)
    else:
        for i in range(x.shape[0]):
            _integrate_node(i, x, v, xprev, grad, inv_m, free, dt, False)


@njit(cache=True, error_model=_ERRORS)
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


@njit(cache=True)
def run_steps_continuum(nsteps, x, v, xprev, theta, grad, fext, inv_m, free, bars, bar_k, bar_rest,
                        bar_c, hinges, hinge_k, hinge_target, faces, face_k, face_rest, dt, verlet,
                        bar_laws, bar_law, bar_lp1, bar_lp2, hinge_laws, hinge_law, hinge_lp1,
                        hinge_lp2, peer, mem_faces, mem_shape, mem_ah, mem_lam, mem_mu, stencil, coef,
                        const, moduli, area, k0, cgrad, loads):
    """`run_steps` with the continuum terms: ``nsteps`` steps in place.

    Parameters
    ----------
    nsteps .. peer
        As `barhinge.solvers.explicit.run_steps` (``fext`` (n, 3) the external forces).
    mem_faces (nt, 3), mem_shape (nt, 3, 2), mem_ah, mem_lam, mem_mu (nt,)
        The membrane arrays of `barhinge.Model` (`barhinge.terms.membranes`).
    stencil (np, ns), coef (np, 3, ns), const (np, 3, 3), moduli (np, 3, 3), area (np,), k0 (np, 3)
        The plate arrays (`barhinge.terms.plates`).
    cgrad, loads : (n, 3) scratch
        grad W_c and the effective loads ``fext - grad W_c`` of the last step.
    """
    n = x.shape[0]
    for _ in range(nsteps):
        _ec.continuum_gradient(x, mem_faces, mem_shape, mem_ah, mem_lam, mem_mu, stencil, coef, const,
                           moduli, area, k0, cgrad)
        for i in range(n):
            for k in range(3):
                loads[i, k] = fext[i, k] - cgrad[i, k]
        run_steps(1, x, v, xprev, theta, grad, loads, inv_m, free, bars, bar_k, bar_rest, bar_c,
                  hinges, hinge_k, hinge_target, faces, face_k, face_rest, dt, verlet, bar_laws,
                  bar_law, bar_lp1, bar_lp2, hinge_laws, hinge_law, hinge_lp1, hinge_lp2, peer)


# ----------------------------------------------------------------- parallel
@njit(cache=True, error_model=_ERRORS, parallel=True)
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
        self.peer_branch = bool(model.scene.stiffness.peer_branch_rule)
        # law parameters as contiguous columns (`Model.bar_law_p`, `Model.hinge_law_p`)
        self.bar_lp = [np.ascontiguousarray(model.bar_law_p[:, c]) for c in (0, 1)]
        self.hinge_lp = [np.ascontiguousarray(model.hinge_law_p[:, c]) for c in (0, 1)]
        # what `_state_checks` reads: pattern edges, their rest lengths, vertex degrees, triangles
        mesh = model.scene.mesh
        self.edges = np.ascontiguousarray(mesh.edges, dtype=np.int64)
        self.edge_l0 = np.linalg.norm(model.x0[self.edges[:, 1]] - model.x0[self.edges[:, 0]], axis=1)
        degree = np.bincount(self.edges.reshape(-1), minlength=model.n_nodes).astype(np.float64)
        self.inv_degree = np.divide(1.0, degree, out=np.zeros_like(degree), where=degree > 0)
        self.tri = np.ascontiguousarray(np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3))
        self.check_grad = np.zeros_like(self.x)
        if parallel:
            # one gradient accumulator per numba thread (see run_steps_parallel)
            self.acc = np.zeros((numba.get_num_threads(), model.n_nodes, 3))
        #: the continuum panel terms' arrays (`run_steps_continuum`), or None
        self.continuum = _ec.step_arrays(model) if model.continuum_terms else None

    def advance(self, k: int, dt: float, verlet: bool) -> None:
        m = self.model
        if self.continuum is not None:
            c = self.continuum
            run_steps_continuum(
                k, self.x, self.v, self.xprev, self.theta, self.grad, m.loads, self.inv_m, self.free,
                *c["bars"], m.hinges, m.hinge_k, m.hinge_target, m.faces, m.face_k, m.face_rest,
                float(dt), bool(verlet), m._bar_laws and c["own_bars"], m.bar_law, self.bar_lp[0],
                self.bar_lp[1], m._hinge_laws, m.hinge_law, self.hinge_lp[0], self.hinge_lp[1],
                self.peer_branch, m.mem_faces, m.mem_shape, m.mem_ah, m.mem_lam, m.mem_mu,
                *m._plate_args(), c["cgrad"], c["loads"])
            self.step += k
            return
        args = (k, self.x, self.v, self.xprev, self.theta, self.grad, m.loads, self.inv_m, self.free,
                m.bars, m.bar_k, m.bar_rest, m.bar_damping, m.hinges, m.hinge_k, m.hinge_target,
                m.faces, m.face_k, m.face_rest, float(dt), bool(verlet),
                m._bar_laws, m.bar_law, self.bar_lp[0], self.bar_lp[1],
                m._hinge_laws, m.hinge_law, self.hinge_lp[0], self.hinge_lp[1], self.peer_branch)
        if m.contact is not None:
            # ---- self-contact (barhinge.contact.dynamics): one step at a time with the
            # barrier force added to the loads (args[6]), dt args[19], each step cut by CCD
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

    def checks(self) -> tuple:
        """`_state_checks` at the current state; ``check_grad`` holds the conservative gradient after."""
        m = self.model
        _on_branch(m, self.theta, lambda x: m.gradient(x, out=self.check_grad), self.x)
        return _state_checks(self.x, self.v, m.masses, self.edges, self.edge_l0, self.inv_degree, self.tri,
                             m.face_areas, self.check_grad, self.free)


@njit(cache=True)
def _state_checks(x, v, masses, edges, edge_l0, inv_degree, tri, tri_area0, g, free):
    """The per-check measures of a running solve, in one compiled pass (no allocation but ``n``).

    Parameters
    ----------
    x, v : (n, 3) positions and velocities; masses : (n,)
    edges : (ne, 2) pattern edges, edge_l0 : (ne,) their rest lengths;
    inv_degree : (n,) 1 / (edges at the vertex), 0 at a vertex on no edge;
    tri : (nt, 3) triangles, tri_area0 : (nt,) their rest areas;
    g : (n, 3) the conservative gradient at ``x``; free : (n, 3) 1.0 where free.

    Returns
    -------
    tuple
        ``(bad, worst, strain, tmin, ratio, vertex_strain, kinetic, gmax)``:
        the first node with a non-finite position (-1 if none); the edge of
        largest |l / L0 - 1| (the first such) and its signed strain; the
        triangle of smallest area over rest area (the first such) and that
        ratio; the mean over vertices of Origami Simulator's vertex strain
        (`barhinge.model.vertex_mean` of |l / L0 - 1|); the kinetic energy
        1/2 sum m |v|^2; the largest |g| over free components.
    """
    n = x.shape[0]
    bad = -1
    for i in range(n):
        if not (np.isfinite(x[i, 0]) and np.isfinite(x[i, 1]) and np.isfinite(x[i, 2])):
            bad = i
            break
    acc = np.zeros(n)
    worst, strain, big = 0, 0.0, -1.0
    for e in range(edges.shape[0]):
        i, j = edges[e, 0], edges[e, 1]
        se = _bars.vector(x, i, j)[3] / edge_l0[e] - 1.0
        a = abs(se)
        if a > big:
            worst, strain, big = e, se, a
        acc[i] += a
        acc[j] += a
    vs = 0.0
    for i in range(n):
        vs += acc[i] * inv_degree[i]
    tmin, ratio = 0, np.inf
    for t in range(tri.shape[0]):
        p, q, r = tri[t, 0], tri[t, 1], tri[t, 2]
        u0, u1, u2 = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1], x[q, 2] - x[p, 2]
        w0, w1, w2 = x[r, 0] - x[p, 0], x[r, 1] - x[p, 1], x[r, 2] - x[p, 2]
        c0, c1, c2 = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
        rt = 0.5 * np.sqrt(c0 * c0 + c1 * c1 + c2 * c2) / tri_area0[t]
        if rt < ratio:
            tmin, ratio = t, rt
    ke = 0.0
    gmax = 0.0
    for i in range(n):
        ke += masses[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
        for c in range(3):
            if free[i, c] != 0.0 and abs(g[i, c]) > gmax:
                gmax = abs(g[i, c])
    return bad, worst, strain, tmin, ratio, vs / max(n, 1), 0.5 * ke, gmax


def _divergence(model, st, checks, ep, e_start, energy_limit, max_strain, min_area, rises, growth_checks):
    """Raise `SolverDivergedError` if the state is blowing up; return the total energy.

    ``checks`` is `_state_checks` at the state, ``ep`` its potential energy.
    Blow-up is (a) a non-finite position, (b) a bar strained past
    ``max_strain`` *while* the total (potential + kinetic) energy has risen at
    each of the last ``growth_checks`` checks (``rises`` counts them), (c) a
    triangle collapsed below ``min_area`` of its rest area, or (d) a total
    energy above ``energy_limit`` times its start value.  Damped dynamics only
    loses energy, so a rise is the mark of a numerical instability; a large
    strain alone is not: violent folds of Origami Simulator's own runs pass
    through 50-64 % bar strain in their first few hundred steps and recover.
    """
    bad, worst, strain, t, ratio, _, ke, _ = checks
    hint = ("try a smaller time step (dt_factor), a lower fold percent, stiffer faces "
            "or fold in stages (percent continuation)")
    if bad >= 0:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: node {bad} has non-finite position; {hint}"
        )
    if abs(strain) > max_strain and rises >= growth_checks:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: edge {worst} (nodes "
            f"{model.scene.mesh.edges[worst].tolist()}) strained {100 * strain:.1f} % (limit "
            f"{100 * max_strain:.0f} %) while the total energy rose at each of the last {rises} checks; {hint}"
        )
    if ratio < min_area:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: triangle {t} (nodes {st.tri[t].tolist()}) "
            f"collapsed to {ratio:.2e} of its rest area; {hint}"
        )
    total = ep + ke
    if not np.isfinite(total) or total > energy_limit * e_start:
        raise SolverDivergedError(
            f"explicit solver diverged at step {st.step}: total energy {total:.3e} grew past "
            f"{energy_limit:g} x its start value {e_start:.3e} (worst edge {worst}); {hint}"
        )
    return total


def _checked_options(tol, max_steps, steps, check_every, dt, integration, max_strain, min_area,
                     energy_limit, growth_checks):
    """`solve`'s options checked (`barhinge.options`: the project's `OptionError` naming the
    option and its range), in order."""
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
    return (tol, max_steps, steps, check_every, dt, integration, max_strain, min_area, energy_limit,
            growth_checks)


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
        Use numba threads (`run_steps_parallel`); ignored by a model with the
        continuum panel terms (`run_steps_continuum`, one thread).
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
    (tol, max_steps, steps, check_every, dt, integration, max_strain, min_area, energy_limit,
     growth_checks) = _checked_options(tol, max_steps, steps, check_every, dt, integration,
                                       max_strain, min_area, energy_limit, growth_checks)
    model = _explicit_model(scene_or_model)
    st = ExplicitState(model, parallel=parallel)
    if dt is None:
        # the continuum terms bound the step themselves (explicit_continuum, eq. 2)
        dt = model.dt if st.continuum is None else st.continuum["dt"]
    if model.contact is not None:
        # ---- self-contact: the barrier's stiffness bounds the step too (BarrierTerm.stable_dt)
        dt = min(dt, model.contact.stable_dt(model.masses,
                                             model.scene.stiffness.dt_factor))
    integration = integration or model.integration
    verlet = integration == "verlet"
    limit = steps if steps is not None else max_steps
    record = sorted({int(s) for s in (record_at or []) if 0 < int(s) <= limit})
    fs = _force_scale(model)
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
        checks = st.checks()
        kinetic = checks[6]
        ep = _on_branch(model, st.theta, model.energy, st.x) if checks[0] < 0 else np.nan
        total = _divergence(model, st, checks, ep, max(abs(e_start), e_floor), energy_limit, max_strain,
                            min_area, rises, growth_checks)
        # consecutive checks at which the total energy rose above round-off
        rises = rises + 1 if total - e_last > 1e-9 * max(abs(total), e_floor) else 0
        e_last = total
        residual = float(checks[7]) / fs
        ke = kinetic / (fs * radius)
        for key, value in (("step", st.step), ("residual", residual), ("kinetic", ke), ("energy", ep),
                           ("avg_vertex_error", float(checks[5]))):
            hist[key].append(value)
        if st.step in record:
            snaps[st.step] = model.to_pattern_units(st.x)
        if bar is not None:
            bar.update(nxt - bar.n)
            bar.set_postfix(residual=f"{residual:.2e}")
        elif callable(progress):
            progress(st.step, residual)
        if callback is not None:
            callback(st.x, {"step": st.step, "residual": residual, "kinetic": kinetic,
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


def _force_scale(model) -> float:
    """The model's force scale (`Model.force_scale`, model units), refused when it is not positive.

    Raises
    ------
    SceneError
        When the scene exerts no force: nothing would fold.
    """
    fs = model.force_scale()
    if not (np.isfinite(fs) and fs > 0.0):
        raise SceneError(
            f"{model.scene.mesh.source or 'scene'}: the scene exerts no force (force scale {fs:g}: no "
            "stiff fold target, load or prescribed displacement), so there is nothing to fold"
        )
    return fs


def _explicit_model(scene_or_model) -> Model:
    """The `Model` an explicit solve runs: a Scene's, or the Model itself.

    Explicit dynamics steps Origami Simulator's elements (linear or law-based
    bars with per-bar dampers, n/h hinges, face springs), which only a
    `barhinge.Model` of a `Scene` has, plus the continuum panel terms
    (`barhinge.solvers.explicit_continuum`); anything else, and a continuum
    Model with self-contact or non-linear laws, is refused by name.
    """
    model = scene_or_model
    if isinstance(model, Scene):
        model = Model(model)
    if isinstance(model, Model):
        if model.continuum_terms and model.contact is not None:
            raise SceneError(
                f"explicit: self-contact with the {model.continuum_terms[0]!r} term is not stepped "
                "(barhinge.solvers.explicit_continuum has no contact cut); run this scene with "
                "solver='newton', or with PhysicalStiffness(panels='filipov')")
        if model.continuum_terms and (model._bar_laws or model._hinge_laws):
            raise SceneError(
                f"explicit: the stable step of the {model.continuum_terms[0]!r} term is bounded "
                "for linear bars and hinges only; run this scene with solver='newton'")
        return model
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
