"""Constitutive laws: finite differences, continuity, closed forms of the peers.

Closed forms are written out here independently of barhinge.stiffness.laws: the table
of Liu & Paulino (Proc. R. Soc. A 473 (2017) 20170348) and python-merlin2's ``enhanced_linear`` energy
expression (src/util/enhanced_linear.py), AFEM's ``OriHinge.get_M``.
"""

import math

import numpy as np
import pytest

import _finite_differences as finite
from barhinge.stiffness import laws
from barhinge.errors import SceneError

T1, T2 = math.radians(45.0), math.radians(315.0)
K, L0 = 1.3e-3, 1.7


def _fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def _oracle_moment(theta, theta0, k, l0, t1, t2):
    """Liu & Paulino (2017): the enhanced-linear moment, branch by branch."""
    if theta < t1:
        psi = math.pi * (theta - t1) / (2 * t1)
        return l0 * k * ((t1 - theta0) + 2 * t1 / math.pi * math.tan(psi))
    if theta > t2:
        phi = math.pi * (theta - t2) / (2 * (2 * math.pi - t2))
        return l0 * k * ((t2 - theta0) + 2 * (2 * math.pi - t2) / math.pi * math.tan(phi))
    return l0 * k * (theta - theta0)


def _merlin2_energy(he, h0, k, l0, t1, t2):
    """python-merlin2 enhanced_linear ``espr`` (incl_espr=True), scalar form."""
    partl, partr = math.pi / t1, math.pi / (2 * math.pi - t2)
    if he < t1:
        e = (0.5 * k * (h0 - t1) ** 2 + k * (h0 - t1) * (t1 - he)
             - 4 * k / partl**2 * math.log(abs(math.cos(partl / 2 * (t1 - he)))))
    elif he > t2:
        e = (0.5 * k * (t2 - h0) ** 2 + k * (t2 - h0) * (he - t2)
             - 4 * k / partr**2 * math.log(abs(math.cos(partr / 2 * (he - t2)))))
    else:
        e = 0.5 * k * (he - h0) ** 2
    return l0 * e


THETAS = [0.05, 0.3, 0.7, 1.2, 2.0, math.pi, 4.0, 5.3, 5.6, 6.0, 6.25]


@pytest.mark.parametrize("theta0", [1.9, math.pi, 4.94])
@pytest.mark.parametrize("theta", THETAS)
def test_enhanced_linear_against_oracle_fd_and_merlin2(theta, theta0):
    e, m, t = laws.hinge_enhanced_linear(theta, theta0, K, L0, T1, T2)
    assert m == pytest.approx(_oracle_moment(theta, theta0, K, L0, T1, T2), rel=1e-12, abs=1e-15)
    assert e == pytest.approx(_merlin2_energy(theta, theta0, K, L0, T1, T2), rel=1e-12, abs=1e-15)
    f = lambda th: laws.hinge_enhanced_linear(th, theta0, K, L0, T1, T2)  # noqa: E731
    h = 1e-6 * min(theta, 2 * math.pi - theta, 1.0)
    assert _fd(lambda th: f(th)[0], theta, h) == pytest.approx(m, rel=1e-7, abs=1e-12)
    assert _fd(lambda th: f(th)[1], theta, h) == pytest.approx(t, rel=1e-7)


@pytest.mark.parametrize("law", ["enhanced", "afem"])
@pytest.mark.parametrize("lim", [T1, T2])
def test_enhanced_linear_continuity_at_limits(law, lim):
    fn = laws.hinge_enhanced_linear if law == "enhanced" else laws.hinge_enhanced_linear_afem
    theta0 = 2.5
    lo = fn(lim * (1 - 1e-12), theta0, K, L0, T1, T2)
    hi = fn(lim * (1 + 1e-12), theta0, K, L0, T1, T2)
    assert lo[0] == pytest.approx(hi[0], rel=1e-9)  # energy
    assert lo[1] == pytest.approx(hi[1], rel=1e-9)  # moment
    if law == "enhanced":
        assert lo[2] == pytest.approx(hi[2], rel=1e-9)  # MERLIN's tangent is continuous too
    else:
        # AFEM's tan part is not multiplied by L0: its tangent jumps by 1/L0
        outer, inner = (lo, hi) if lim == T1 else (hi, lo)
        assert outer[2] == pytest.approx(inner[2] / L0, rel=1e-9)


@pytest.mark.parametrize("law", [laws.hinge_enhanced_linear, laws.hinge_enhanced_linear_afem])
def test_moment_unbounded_towards_flat_folded(law):
    theta0 = 4.0
    near0 = [law(10.0**-p, theta0, K, L0, T1, T2)[1] for p in range(1, 9)]
    near2pi = [law(2 * math.pi - 10.0**-p, theta0, K, L0, T1, T2)[1] for p in range(1, 9)]
    assert np.all(np.diff(near0) < 0) and near0[-1] < -1e5 * K * L0
    assert np.all(np.diff(near2pi) > 0) and near2pi[-1] > 1e5 * K * L0
    # M ~ -(2 theta1/pi)^2 k L0 / theta as theta -> 0 (tan(psi) with psi -> -pi/2)
    th = 1e-8  # the last sample of near0
    assert law is laws.hinge_enhanced_linear_afem or near0[-1] == pytest.approx(
        -(2 * T1 / math.pi) ** 2 * K * L0 / th, rel=1e-5)
    # at (or beyond) a folded-flat state the law answers inf, never NaN
    e, m, t = law(0.0, theta0, K, L0, T1, T2)
    assert e == math.inf and m == -math.inf and t == math.inf


@pytest.mark.parametrize("theta", THETAS)
def test_afem_hinge_against_afem_get_m_and_fd(theta):
    theta0 = 4.94
    e, m, t = laws.hinge_enhanced_linear_afem(theta, theta0, K, L0, T1, T2)
    # AFEM OriHinge.get_M
    if theta < T1:
        ref = L0 * K * (T1 - theta0) + (2 * K * T1 / math.pi) * math.tan(math.pi * (theta - T1) / (2 * T1))
    elif theta <= T2:
        ref = L0 * K * (theta - theta0)
    else:
        ref = L0 * K * (T2 - theta0) + (2 * K * (2 * math.pi - T2) / math.pi) * math.tan(
            math.pi * (theta - T2) / (4 * math.pi - 2 * T2))
    assert m == pytest.approx(ref, rel=1e-12, abs=1e-15)
    f = lambda th: laws.hinge_enhanced_linear_afem(th, theta0, K, L0, T1, T2)  # noqa: E731
    h = 1e-6 * min(theta, 2 * math.pi - theta, 1.0)
    assert _fd(lambda th: f(th)[0], theta, h) == pytest.approx(m, rel=1e-7, abs=1e-12)
    assert _fd(lambda th: f(th)[1], theta, h) == pytest.approx(t, rel=1e-7)


@pytest.mark.parametrize("theta", [2.0, 3.0, 3.3, 4.5])
def test_linear_and_super_linear_hinges(theta):
    e, m, t = laws.hinge_linear(theta, 3.0, K, L0)
    assert (e, m, t) == pytest.approx((0.5 * L0 * K * (theta - 3) ** 2, L0 * K * (theta - 3), L0 * K))
    f = lambda th: laws.hinge_super_linear(th, math.pi, K, L0, 1e-3)  # noqa: E731
    e, m, t = f(theta)
    d = theta - math.pi
    assert m == pytest.approx(L0 * K * np.sign(d) * abs(d) ** (4 / 3), rel=1e-12)
    assert _fd(lambda th: f(th)[0], theta, 1e-6) == pytest.approx(m, rel=1e-8)
    assert _fd(lambda th: f(th)[1], theta, 1e-6) == pytest.approx(t, rel=1e-7)
    # python-merlin2's tangent floor at the rest angle
    assert f(math.pi)[2] == pytest.approx(1e-3 * K * L0)


def test_hinge_law_dispatch_and_codes():
    for name, code in laws.HINGE_LAWS.items():
        assert laws.hinge_law_code(name) == code
    args = (5.9, 4.9, K, L0, T1, T2)
    assert laws.hinge_law(laws.HINGE_ENHANCED_LINEAR, *args) == laws.hinge_enhanced_linear(*args)
    assert laws.hinge_law(laws.HINGE_ENHANCED_LINEAR_AFEM, *args) == laws.hinge_enhanced_linear_afem(*args)
    assert laws.hinge_law(laws.HINGE_LINEAR, *args) == laws.hinge_linear(*args[:4])
    with pytest.raises(SceneError, match="unknown hinge law 'tanh'"):
        laws.hinge_law_code("tanh")
    with pytest.raises(SceneError, match="unknown bar law"):
        laws.bar_law_code("neo-hookean")


# ---------------------------------------------------------------- bars


@pytest.mark.parametrize("Egl", [-0.3, -0.05, 0.0, 0.02, 0.4])
def test_ogden_strain_law_fd_and_oracle(Egl):
    C0, a1, a2 = 5e3, 5.0, 1.0
    W, S, Et = laws.ogden_strain(Egl, C0, a1, a2)
    lam = math.sqrt(2 * Egl + 1)
    assert S == pytest.approx(C0 / (a1 - a2) * (lam ** (a1 - 2) - lam ** (a2 - 2)), rel=1e-12, abs=1e-9)
    h = 1e-6
    assert _fd(lambda e: laws.ogden_strain(e, C0, a1, a2)[0], Egl, h) == pytest.approx(S, rel=1e-7, abs=1e-6)
    assert _fd(lambda e: laws.ogden_strain(e, C0, a1, a2)[1], Egl, h) == pytest.approx(Et, rel=1e-7)


def test_ogden_small_strain_limit_is_st_venant():
    C0 = 5e3
    W, S, Et = laws.ogden_strain(0.0, C0, 5.0, 1.0)
    assert (W, S) == (0.0, 0.0) and Et == pytest.approx(C0)
    e = 1e-5
    assert laws.ogden_strain(e, C0, 5.0, 1.0)[1] == pytest.approx(laws.stvenant_strain(e, C0)[1], rel=1e-4)
    # compression to zero length: infinite energy, no NaN
    assert laws.ogden_strain(-0.5, C0, 5.0, 1.0)[0] == math.inf


@pytest.mark.parametrize("law", ["linear", "stvenant", "ogden"])
@pytest.mark.parametrize("l", [0.6, 0.97, 1.0, 1.05, 1.6])
def test_bar_laws_fd_in_length(law, l):
    L, A, E = 1.0, 0.1, 5e3
    code = laws.bar_law_code(law)
    f = lambda x: laws.bar_law(code, x, L, A, E, 5.0, 1.0)  # noqa: E731
    U, d1, d2 = f(l)
    assert _fd(lambda x: f(x)[0], l, 1e-6) == pytest.approx(d1, rel=1e-7, abs=1e-6)
    assert _fd(lambda x: f(x)[1], l, 1e-6) == pytest.approx(d2, rel=1e-7)
    assert f(L)[2] == pytest.approx(E * A / L)  # every law has E A / L at rest
    if law == "stvenant":  # axial force N = S A l / L with S = E Egl
        assert d1 == pytest.approx(E * (l * l - L * L) / (2 * L * L) * A * l / L, rel=1e-12)


# ---------------------------------------------------------------- laws on a barhinge Scene / Model


def _single_crease_scene(percent, laws, fold=math.pi):
    from barhinge import Scene, triangulate
    from barhinge.pattern import generators as patterns

    cp = triangulate(patterns.single_crease(1.0, fold))
    # the left panel (nodes 0, 1, 4, 5; crease 1-4) held: the right one turns about the crease
    return Scene(cp, percent=percent, laws=laws, supports=[0, 1, 4, 5])


def _zero_moment_angle(theta0, t1, t2):
    """Dihedral where the Liu & Paulino (2017) moment vanishes (closed form, outer branches)."""
    if theta0 < t1:  # M = k [(t1 - theta0) + c tan psi], theta = t1 + c psi
        c = 2 * t1 / math.pi
        return t1 + c * math.atan(-(t1 - theta0) / c)
    if theta0 > t2:
        c = 2 * (2 * math.pi - t2) / math.pi
        return t2 + c * math.atan(-(t2 - theta0) / c)
    return theta0


def _folded_model(laws, fold_deg, seed=0):
    """Model of the single crease, right panel turned by ``fold_deg``, positions perturbed."""
    from barhinge import Model

    m = Model(_single_crease_scene(1.0, laws, fold=math.copysign(math.pi, fold_deg)))
    x = m.x0.copy()
    a, b = m.x0[1], m.x0[4]  # the crease axis
    ax = (b - a) / np.linalg.norm(b - a)
    right = np.array([i not in (0, 1, 4, 5) for i in range(m.n_nodes)])
    r0 = x[right] - a
    rng = np.random.default_rng(seed)
    noise = 1e-3 * rng.normal(size=x.shape)
    for t in (math.radians(fold_deg), -math.radians(fold_deg)):  # the sense that folds to fold_deg
        # Rodrigues rotation about the crease
        r = r0 * math.cos(t) + np.cross(ax, r0) * math.sin(t) + np.outer(r0 @ ax, ax) * (1 - math.cos(t))
        x[right] = a + r
        rho = m.fold_angles(x, previous=np.zeros(len(m.hinges)))[0]
        if abs(rho - math.radians(fold_deg)) < 1e-6:
            break
    x += noise
    m.hinge_state = m.fold_angles(x, previous=np.zeros(len(m.hinges)))
    assert abs(m.hinge_state[0] - math.radians(fold_deg)) < 0.01
    return m, x


SCENE_LAWS = {"fold_hinges": ("enhanced_linear", {"theta1": math.radians(50), "theta2": math.radians(300)}),
              "facet_hinges": "super_linear", "bars": ("ogden", {"alpha": (5.0, 1.0)})}


@pytest.mark.parametrize("fold_deg", [150.0, -160.0])
def test_model_with_laws_gradient_and_hessian_against_fd(fold_deg):
    m, x = _folded_model(SCENE_LAWS, fold_deg)
    rho = m.hinge_state[m.hinge_is_fold][0]
    theta = math.pi - rho
    assert theta < math.radians(50) or theta > math.radians(300)  # in a tan() branch
    assert list(m.hinge_law) == [laws.HINGE_ENHANCED_LINEAR] + [laws.HINGE_SUPER_LINEAR] * 2
    assert np.all(m.bar_law == laws.BAR_OGDEN)
    # the fold hinge's energy is Liu & Paulino's law of theta = pi - rho, theta0 = pi - target
    e = m.energy_terms(x)
    ref = _merlin2_energy(theta, math.pi - m.hinge_target[0], m.hinge_k[0], 1.0,
                          math.radians(50), math.radians(300))
    assert e["fold_hinges"] == pytest.approx(ref, rel=1e-12)
    g = m.gradient(x)
    gn = finite.gradient(m.energy, x)
    assert np.abs(g - gn).max() < 1e-7 * np.abs(g).max()
    H = m.hessian(x).toarray()
    Hn = finite.hessian(m.gradient, x)
    assert np.abs(H - Hn).max() < 1e-6 * np.abs(H).max()
    assert np.abs(H - H.T).max() < 1e-12 * np.abs(H).max()


def test_linear_law_kernels_are_the_models_own_terms():
    """theta = pi - rho, L0 = 1, A = 1, E = k L: the law kernels with linear codes
    reproduce the plain Origami Simulator kernels."""
    m, x = _folded_model(None, 150.0)
    e0, g0, h0 = m.energy_terms(x), m.gradient(x), m.hessian(x).toarray()
    m._bar_laws = m._hinge_laws = True  # force the law kernels
    e1, g1, h1 = m.energy_terms(x), m.gradient(x), m.hessian(x).toarray()
    for term in e0:
        assert e1[term] == pytest.approx(e0[term], rel=1e-12, abs=1e-15)
    assert np.abs(g1 - g0).max() < 1e-12 * np.abs(g0).max()
    assert np.abs(h1 - h0).max() < 1e-12 * np.abs(h0).max()


@pytest.mark.parametrize("solver", ["newton", "relax"])
@pytest.mark.parametrize("percent, fold, t1_deg, t2_deg", [
    (1.0, math.pi, 45.0, 315.0),   # valley to flat: stops where M = 0 inside theta < theta1
    (0.8, math.pi, 60.0, 315.0),   # target 144 deg, beyond the 120 deg where stiffening starts
    (1.0, -math.pi, 45.0, 300.0),  # mountain: the theta2 branch (asymmetric limits)
    (0.5, math.pi, 45.0, 315.0),   # target inside the linear range: reached exactly
])
def test_scene_with_enhanced_linear_hinge_solved_by_static_solvers(solver, percent, fold, t1_deg, t2_deg):
    from barhinge import Model
    from barhinge import fold as fold_scene

    t1, t2 = math.radians(t1_deg), math.radians(t2_deg)
    law = {"fold_hinges": ("enhanced_linear", {"theta1": t1, "theta2": t2})}
    scene = _single_crease_scene(percent, law, fold)
    res = fold_scene(scene, solver=solver)
    m = Model(scene)
    rho = res.fold_angles[m.hinge_edges[m.hinge_is_fold]][0]
    theta0 = math.pi - percent * fold
    expected = math.pi - _zero_moment_angle(theta0, t1, t2)
    assert res.converged
    assert rho == pytest.approx(expected, abs=1e-8)
    assert abs(rho) < math.pi - 0.1  # the panels never close
    # the same scene with the default (linear) law goes to the target itself
    lin = fold_scene(_single_crease_scene(percent, None, fold), solver=solver)
    rho_lin = lin.fold_angles[m.hinge_edges[m.hinge_is_fold]][0]
    assert abs(math.remainder(rho_lin - percent * fold, 2 * math.pi)) < 1e-8  # +-pi: the same flat fold


def test_scene_laws_validation():
    from barhinge import Model

    with pytest.raises(SceneError, match="unknown hinge law 'tanh' for fold_hinges"):
        _single_crease_scene(0.5, {"fold_hinges": "tanh"})
    with pytest.raises(SceneError, match="only bars, facet_hinges, fold_hinges, hinges take a law"):
        _single_crease_scene(0.5, {"faces": "linear"})
    with pytest.raises(SceneError, match="has no parameter 'theta3'"):
        _single_crease_scene(0.5, {"hinges": ("enhanced_linear", {"theta3": 1.0})})
    with pytest.raises(SceneError, match="0 < theta1 < pi < theta2 < 2 pi"):
        _single_crease_scene(0.5, {"hinges": ("enhanced_linear", {"theta1": 4.0})})
    with pytest.raises(SceneError, match="unknown bar law 'neo'"):
        _single_crease_scene(0.5, {"bars": "neo"})
    # a name applies to both hinge terms; a named term overrides "hinges"
    m = Model(_single_crease_scene(0.5, {"hinges": "enhanced_linear", "facet_hinges": "linear"}))
    assert list(m.hinge_law[m.hinge_is_fold]) == [laws.HINGE_ENHANCED_LINEAR]
    assert np.all(m.hinge_law[~m.hinge_is_fold] == laws.HINGE_LINEAR)
    m = Model(_single_crease_scene(0.5, "enhanced_linear"))
    assert np.all(m.hinge_law == laws.HINGE_ENHANCED_LINEAR) and np.all(m.bar_law == laws.BAR_LINEAR)


def test_explicit_solver_uses_scene_laws():
    """Explicit dynamics settle where Newton does under the same laws (an enhanced-linear
    crease folded to flat, Ogden bars stretched by a load); the threaded kernel takes the
    same steps as the serial one."""
    from barhinge import Model, Scene, fold, triangulate
    from barhinge.pattern import generators as patterns

    cp = triangulate(patterns.single_crease(1.0, math.pi))
    kw = dict(percent=1.0, supports=[0, 1, 4, 5], loads={3: (0.3, 0.3, 0.0)})
    scene = Scene(cp, laws={"hinges": "enhanced_linear", "bars": "ogden"}, **kw)
    ref = fold(scene, solver="newton")
    res = fold(scene, solver="explicit", tol=1e-9)
    assert res.converged
    assert np.abs(res.positions - ref.positions).max() < 1e-7
    m = Model(scene)
    rho = res.fold_angles[m.hinge_edges[m.hinge_is_fold]][0]
    assert 2.7 < rho < math.pi - 0.2  # stiffened short of flat (the load adds a moment)
    # the laws matter here: linear bars and hinge end elsewhere
    lin = fold(Scene(cp, **kw), solver="newton")
    assert np.abs(lin.positions - ref.positions).max() > 1e-3
    assert np.abs(lin.bar_strain - ref.bar_strain).max() > 1e-4
    # numba-threaded kernel: the same 300 steps (mid-fold, hinge in its tan() branch)
    a = fold(scene, solver="explicit", steps=300)
    b = fold(scene, solver="explicit", steps=300, parallel=True)
    assert np.abs(a.positions - b.positions).max() < 1e-12
    assert np.abs(a.positions - ref.positions).max() > 1e-3  # not yet settled: a real comparison
