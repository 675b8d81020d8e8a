"""The IPC barrier contact term (barhinge.contact.barrier): closed forms of the barrier, its
derivatives against finite differences, rest-adjacent pairs, the CCD step bound, folds to 100 %
that keep their layers a thickness apart at every accepted state, and no change far from contact."""

import numpy as np
import pytest

import _finite_differences as finite
import barhinge as bh
from barhinge.contact import barrier
from barhinge.contact.barrier import BarrierTerm
from barhinge.errors import SceneError
from barhinge.scene import TERMS

CONTACT = TERMS + ("contact",)
DMIN, DHAT, KAPPA = 0.05, 0.05, 3.0


def _node_over_triangle(z):
    """Node 3 at height z over the interior of the flat triangle 0-1-2; its own triangle 3-4-5
    rises from it, so the only pair within dmin + dhat is (node 3, triangle 0)."""
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0],
                  [0.25, 0.25, z], [0.25, 0.25, z + 1], [0.6, 0.25, z + 1]], float)
    return x, np.array([[0, 1, 2], [3, 4, 5]])


def _edge_over_edge(z):
    """Edge 3-4 (along y) at height z over edge 0-1 (along x), both edges of upright
    triangles (0-1-2 in the plane y = 0 below, 3-4-5 in the plane x = 0.5 above): the only
    pair within dmin + dhat is the edge pair, closest points inside both edges."""
    x = np.array([[0, 0, 0], [1, 0, 0], [0.5, 0, -1],
                  [0.5, -1, z], [0.5, 1, z], [0.5, 0, z + 1]], float)
    return x, np.array([[0, 1, 2], [3, 4, 5]])


@pytest.mark.parametrize("config", [_node_over_triangle, _edge_over_edge])
def test_barrier_energy_is_ipc_eq6_on_squared_distances_offset_by_dmin(config):
    # ipctk's form (module doc): kappa b(d^2 - dmin^2, 2 dmin dhat + dhat^2),
    # b(s, sh) = -(s - sh)^2 ln(s / sh); active for d < dmin + dhat, +inf at d <= dmin
    x0, faces = config(0.2)
    term = BarrierTerm(faces, x0, DMIN, DHAT, KAPPA)
    sh = 2 * DMIN * DHAT + DHAT ** 2
    for z in (0.051, 0.06, 0.075, 0.099):
        x, _ = config(z)
        s = z * z - DMIN ** 2
        assert term.energy(x) == pytest.approx(-KAPPA * (s - sh) ** 2 * np.log(s / sh), rel=1e-12)
        assert term.energy(x) == pytest.approx(KAPPA * barrier.barrier(z, DMIN, DHAT), rel=1e-12)
        assert term.min_distance(x) == pytest.approx(z, rel=1e-12)
        c = term.collisions(x)
        assert len(c) == 1
    assert term.energy(config(0.101)[0]) == 0.0
    for z in (0.05, 0.03, 0.0, -0.02):  # at or within dmin, or through: +inf, never NaN
        assert term.energy(config(z)[0]) == np.inf


@pytest.mark.parametrize("config", [_node_over_triangle, _edge_over_edge])
@pytest.mark.parametrize("z", [0.055, 0.07, 0.09])
def test_barrier_gradient_and_exact_hessian_match_central_differences(config, z):
    rng = np.random.default_rng(int(z * 1000))
    x, faces = config(z)
    x = x + 1e-3 * rng.normal(size=x.shape)  # no symmetric special case
    term = BarrierTerm(faces, config(0.2)[0], DMIN, DHAT, KAPPA)
    assert DMIN < term.min_distance(x) < DMIN + DHAT
    g = np.zeros_like(x)
    term.gradient(x, g)
    h = term.hessian(x, len(x)).toarray()
    assert np.array_equal(h, h.T)
    step = 1e-7

    def gradient(y):
        out = np.zeros_like(y)
        term.gradient(y, out)
        return out

    gf = finite.gradient(term.energy, x, step)
    hf = finite.hessian(gradient, x, step)
    assert np.abs(g).max() > 0.0
    assert np.abs(gf - g).max() <= 1e-6 * np.abs(g).max()
    assert np.abs(hf - h).max() <= 1e-5 * np.abs(h).max()
    assert np.abs(g.sum(axis=0)).max() <= 1e-12 * np.abs(g).max()  # action and reaction


def test_hessian_is_the_exact_one_not_its_psd_projection():
    # along the pair's tangent the barrier's Hessian has the negative curvature b'(d) / d
    # terms of an unsigned distance near a closed form's saddle: the projected one would not
    import ipctk

    x, faces = _edge_over_edge(0.09)
    term = BarrierTerm(faces, _edge_over_edge(0.2)[0], DMIN, DHAT, KAPPA)
    c = term.collisions(x)
    exact = term.hessian(x, len(x)).toarray()
    proj = (term.potential.hessian(c, term.mesh, np.asfortranarray(x),
                                   ipctk.PSDProjectionMethod.CLAMP)).toarray()
    assert np.linalg.eigvalsh(exact).min() < -1e-6 * np.abs(exact).max()
    assert np.linalg.eigvalsh(proj).min() >= -1e-9 * np.abs(proj).max()
    assert np.abs(exact - proj).max() > 1e-3 * np.abs(exact).max()


def _diagonal_crease():
    """Unit square creased (valley, 180 deg) along its diagonal 0-2: two rigid triangles."""
    v = [(0, 0), (1, 0), (1, 1), (0, 1)]
    edges = [(0, 1), (0, 2), (0, 3), (1, 2), (2, 3)]
    asg = ["B", "V", "B", "B", "B"]
    ang = [0, np.pi, 0, 0, 0]
    return bh.CreasePattern(np.array(v, float), np.array(edges), np.array(asg), np.array(ang),
                            [[0, 1, 2], [0, 2, 3]], source="diagonal").validate()


def test_pairs_that_share_a_vertex_are_not_pairs():
    # the diagonal crease opened to a small angle: node 0 and 2 lie in both triangles, edges
    # 0-1 and 0-3 meet at node 0 (distance 0); only node 1 / triangle (0, 2, 3) and node 3 /
    # triangle (0, 1, 2) are pairs, w sin(opening) apart
    pat = _diagonal_crease()
    v = np.c_[pat.vertices, np.zeros(4)]
    term = BarrierTerm(pat.faces, v, DMIN, DHAT, KAPPA)
    w = np.sqrt(0.5)
    opening = np.arcsin(0.07 / w)
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
    mid = 0.5 * (v[0] + v[2])
    arm = v[1] - mid
    x = v.copy()
    phi = np.pi - opening
    x[1] = mid + np.cos(phi) * arm + np.sin(phi) * np.cross(axis, arm)
    assert term.min_distance(x) == pytest.approx(0.07, rel=1e-9)
    assert np.isfinite(term.energy(x)) and term.energy(x) > 0.0
    c = term.collisions(x)
    assert len(c.fv_collisions) == 2  # nodes 1 and 3, each over the other flap
    for fv in c.fv_collisions:
        assert fv.vertex_id not in term.faces[fv.face_id]
    for ee in c.ee_collisions:  # the outer edges over each other (0-1 / 2-3, 0-3 / 1-2)
        assert not set(term.edges[ee.edge0_id]) & set(term.edges[ee.edge1_id])


def test_pairs_that_touch_at_rest_are_kept_out_and_the_others_stay():
    """A cut drawn as one line: two unit squares side by side, each of two triangles, whose
    shared side has its own vertices in each square (x = 1).  At rest their primitives touch;
    without the filter the barrier would be infinite before any fold.  A fifth triangle
    hovering over the left square, 1.5 dmin above it, is not at rest in touch and keeps its
    barrier."""
    left = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    right = [[1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0]]
    h = 1.5 * DMIN
    hover = [[0.2, 0.2, h], [0.6, 0.2, h], [0.2, 0.6, h]]
    v = np.array(left + right + hover, dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [8, 9, 10]])
    term = BarrierTerm(faces, v, DMIN, DHAT, KAPPA)
    assert {(1, 4), (2, 7)} <= term.touching  # the coincident corners of the cut
    assert not any(8 <= i or 8 <= j for i, j in term.touching)  # the hovering triangle is not
    assert term.min_distance(v) == pytest.approx(h, rel=1e-9)  # the touching pairs do not count
    assert np.isfinite(term.energy(v)) and term.energy(v) > 0.0  # the hover pushes
    far = v.copy()
    far[8:, 2] = 10.0
    assert term.energy(far) == 0.0  # and only the hover does
    # the right square pushed through the left one along the cut meets no barrier there
    assert term.max_step(v, v + np.r_[[[0, 0, 0]] * 4, [[-0.5, 0, 0]] * 4, [[0, 0, 0]] * 3]) == 1.0


def test_a_sheet_with_cuts_gets_contact():
    """box.fold's net (duplicated vertices along its cuts) and cuts.svg were refused a contact
    term: their flat sheets touch themselves along the cuts."""
    from barhinge.examples import PATTERNS

    for path in (PATTERNS / "fold-examples" / "box.fold", PATTERNS / "origami-simulator" / "assets" / "doc" / "cuts.svg"):
        with pytest.warns(bh.errors.PatternWarning):  # what each reader says of its cuts
            mesh = bh.triangulate(bh.load(path))
        scene = bh.Scene(mesh, terms=CONTACT, thickness=bh.solvers.auto.default_thickness(bh.Scene(mesh)))
        model = bh.Model(scene)
        assert model.contact.touching and model.contact.min_distance(model.x0) > model.contact.dmin


def test_a_step_through_a_triangle_is_cut_before_it_crosses():
    x, faces = _node_over_triangle(0.2)
    term = BarrierTerm(faces, x, DMIN, DHAT, KAPPA)
    through = x.copy()
    through[3:, 2] -= 0.4  # node 3 from 0.2 above the triangle to 0.2 below it, in one step
    assert term.min_distance(through) > DMIN + DHAT * 0.99  # the end state alone looks fine
    alpha = term.max_step(x, through)
    # the distance reaches dmin at the fraction (0.2 - dmin) / 0.4: CCD stops short of it
    assert 0.0 < alpha < (0.2 - DMIN) / 0.4
    assert alpha > 0.5 * (0.2 - DMIN) / 0.4
    at = x + alpha * (through - x)
    assert term.min_distance(at) > DMIN and np.isfinite(term.energy(at))
    for a in np.linspace(0.0, alpha, 17):
        assert term.min_distance(x + a * (through - x)) > DMIN
    # the path test: after accept, the straight path to the end state is a crossing; the energy
    # is the state's own (the solvers cut every step by max_step before they take it)
    term.accept(x)
    assert term.crossed(through) and np.isfinite(term.energy(through))
    assert not term.crossed(at)
    # and the model's one entry point
    sc = bh.Scene(_diagonal_crease(), terms=CONTACT, thickness=0.01)
    m = bh.Model(sc)
    assert m.collision_free_fraction(m.x0, m.x0 + 0.01) == 1.0
    assert bh.Model(bh.Scene(_diagonal_crease())).collision_free_fraction(m.x0, m.x0 * 3) == 1.0


def test_far_steps_skip_ccd_and_bad_input_is_refused():
    x, faces = _node_over_triangle(0.5)
    term = BarrierTerm(faces, x, DMIN, DHAT, KAPPA)
    assert term.max_step(x, x + 1e-3) == 1.0
    bad = x.copy()
    bad[0, 0] = np.nan
    assert term.max_step(x, bad) == 0.0
    assert np.isnan(term.energy(bad))
    with pytest.raises(SceneError, match="dmin"):
        BarrierTerm(faces, x, 0.0, DHAT, KAPPA)
    with pytest.raises(SceneError, match="kappa"):
        BarrierTerm(faces, x, DMIN, DHAT, np.inf)
    # a rest state whose layers are closer than the thickness cannot start
    with pytest.raises(SceneError, match="thickness"):
        bh.Model(bh.Scene(_diagonal_crease(), terms=CONTACT, thickness=0.8))


def _recorded(model):
    """Patch ``model.track`` to record the smallest gap (pattern units) of every accepted state."""
    gaps = []
    track = model.track

    def record(x):
        gaps.append(model.contact.min_distance(np.asarray(x, float)) / model.scale)
        track(x)

    model.track = record
    return gaps


@pytest.mark.parametrize("solver", ["newton", "relax", "explicit"])
def test_single_crease_folded_to_100_percent_keeps_its_flaps_a_thickness_apart(solver):
    t = 0.02
    sc = bh.Scene(_diagonal_crease(), percent=1.0, terms=CONTACT, thickness=t)
    m = bh.Model(sc)
    gaps = _recorded(m)
    kw = {} if solver == "explicit" else {"tol": 1e-9}
    r = bh.fold(m, solver=solver, **kw)
    assert r.status == "converged" and r.self_intersections.count == 0
    x = m.from_pattern_units(r.positions)
    end = m.contact.min_distance(x) / m.scale
    assert t < end < 2 * t  # in the barrier's range (dmin, dmin + dhat)
    if solver != "explicit":
        assert gaps and min(gaps) >= t * (1 - 1e-9)
    # equilibrium of the rigid flaps: the hinge moment k_h alpha (alpha = pi - fold angle)
    # balances the barrier's moment -dE_c/dalpha, the barrier's energy differenced along a
    # rigid turn of the wing node 1 about the crease 0-2 (the flaps give by ~1e-4)
    alpha = np.pi - r.fold_angles[1]
    axis = (x[2] - x[0]) / np.linalg.norm(x[2] - x[0])

    def turned(h):
        y = x.copy()
        p = y[1] - x[0]
        y[1] = x[0] + p * np.cos(h) + np.cross(axis, p) * np.sin(h) + axis * (axis @ p) * (1 - np.cos(h))
        return y

    h = 1e-6
    sgn = np.sign(m.contact.min_distance(turned(1e-4)) - m.contact.min_distance(turned(-1e-4)))
    moment = -(m.contact.energy(turned(h)) - m.contact.energy(turned(-h))) / (2 * h) * sgn
    assert moment > 0.0
    assert m.hinge_k[0] * alpha == pytest.approx(moment, rel=2e-3 if solver != "explicit" else 2e-2)


def test_explicit_dynamics_never_brings_layers_within_the_thickness():
    from barhinge.solvers.explicit import ExplicitState

    t = 0.02
    m = bh.Model(bh.Scene(_diagonal_crease(), percent=1.0, terms=CONTACT, thickness=t))
    st = ExplicitState(m)
    dt = min(m.dt, m.contact.stable_dt(m.masses, 0.9))
    # a hard throw: the wing node straight at the other flap, 20 times the fold's own speed
    gaps = []
    for i in range(200):
        st.advance(5, dt, False)
        gaps.append(m.contact.min_distance(st.x))
        if i == 20:
            st.v[1] += 20 * np.abs(st.v).max() * np.array([0, 0, -np.sign(st.x[1, 2] or 1.0)])
    assert np.all(np.isfinite(st.x))
    assert min(gaps) > m.contact.dmin


def _z_fold():
    """A strip of three panels, valley at x = 1/3 and mountain at x = 2/3 (each 180 deg):
    folded flat it is a stack of three layers."""
    v = [(0, 0), (1 / 3, 0), (2 / 3, 0), (1, 0), (0, 1), (1 / 3, 1), (2 / 3, 1), (1, 1)]
    edges = [(0, 1), (1, 2), (2, 3), (4, 5), (5, 6), (6, 7), (0, 4), (1, 5), (2, 6), (3, 7),
             (0, 5), (1, 6), (2, 7)]
    asg = ["B"] * 6 + ["B", "V", "M", "B"] + ["F"] * 3
    ang = [0.0] * 7 + [np.pi, -np.pi] + [0.0] * 4
    faces = [[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6]]
    return bh.CreasePattern(np.array(v, float), np.array(edges), np.array(asg), np.array(ang),
                            faces, source="z-fold").validate()


def test_three_layer_stack_folded_to_100_percent_keeps_every_layer_a_thickness_apart():
    t = 0.01
    sc = bh.Scene(_z_fold(), percent=1.0, terms=CONTACT, thickness=t)
    m = bh.Model(sc)
    gaps = _recorded(m)
    r = bh.fold(m, solver="newton", tol=1e-8)
    assert r.status == "converged" and r.self_intersections.count == 0
    assert gaps and min(gaps) >= t * (1 - 1e-9)
    # folded (nearly) flat: both creases past 0.9 pi, the three panels a stack over a third of
    # the strip's width
    assert np.ptp(r.positions[:, 0]) < 1 / 3 + 0.05
    assert np.abs(r.fold_angles[7]) > 0.9 * np.pi and np.abs(r.fold_angles[8]) > 0.9 * np.pi


def test_without_contact_newton_is_deterministic_and_far_contact_changes_nothing():
    pat = bh.triangulate(bh.patterns.miura(2, 2))
    a = bh.fold(bh.Scene(pat, percent=0.5), solver="newton").positions
    b = bh.fold(bh.Scene(pat, percent=0.5), solver="newton").positions
    assert np.array_equal(a, b)
    # contact named, the sheet never near it (thickness 1e-5 of the sheet): the barrier is
    # zero and every CCD cut is 1, so the fold is that without contact
    size = float(np.ptp(pat.vertices_3d, axis=0).max())
    sc = bh.Scene(pat, percent=0.5, terms=CONTACT, thickness=1e-5 * size)
    c = bh.fold(sc, solver="newton").positions
    assert np.abs(c - a).max() <= 1e-12 * size
    m = bh.Model(sc)
    assert m.contact.min_distance(m.from_pattern_units(c)) > m.contact.dmin + m.contact.dhat - 1e-15


def test_relaxation_and_explicit_far_from_contact_equal_the_runs_without_it():
    pat = bh.triangulate(bh.patterns.miura(2, 2))
    size = float(np.ptp(pat.vertices_3d, axis=0).max())
    probe = bh.Model(bh.Scene(pat, percent=0.5, terms=CONTACT, thickness=1e-5 * size))
    # the explicit step with contact is the barrier's (stable_dt): give both runs that one
    dt = min(probe.dt, probe.contact.stable_dt(probe.masses, 0.9))
    for solver, kw in (("relax", {"tol": 1e-8}), ("explicit", {"steps": 300, "dt": dt})):
        a = bh.fold(bh.Scene(pat, percent=0.5), solver=solver, **kw).positions
        c = bh.fold(bh.Scene(pat, percent=0.5, terms=CONTACT, thickness=1e-5 * size),
                    solver=solver, **kw).positions
        if solver == "explicit":  # the contact path takes the same steps one at a time
            assert np.abs(c - a).max() <= 1e-12 * size, solver
        else:  # relax: without contact its compiled kernel, with it the Python loop
            assert np.abs(c - a).max() <= 1e-6 * size, solver


def test_newton_with_contact_cuts_its_secant_predictor_too():
    """brochurefold at 50 % (a paper-like sheet, contact at its thickness): Newton's secant
    predictor between continuation stages was not cut by CCD and carried a layer through
    another (one crossing pair at the end, the same as without contact); cut, it folds valid."""
    import warnings

    from barhinge.examples import PATTERNS

    path = PATTERNS / "origami-simulator" / "assets" / "SimpleFolds" / "brochurefold.svg"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = bh.triangulate(bh.load(path))
    size = float(np.ptp(mesh.vertices, axis=0).max())
    paper = bh.PhysicalStiffness(E=1e3, nu=0.3, t=0.01 * size, crease_length_scale=0.1 * size)
    terms = ("bars", "fold_hinges", "facet_hinges")
    free = bh.fold(bh.Scene(mesh, stiffness=paper, terms=terms, percent=0.5), solver="newton")
    assert free.status == "self-intersecting" and free.self_intersections.count >= 1
    scene = bh.Scene(mesh, stiffness=paper, terms=terms + ("contact",), thickness=0.01 * size,
                     percent=0.5)
    r = bh.fold(scene, solver="newton")
    assert r.status == "converged" and r.self_intersections.count == 0
    m = bh.Model(scene)
    assert m.contact.min_distance(m.from_pattern_units(r.positions)) > m.contact.dmin


def test_a_fold_with_contact_is_reproducible_to_the_bit():
    """Three Newton folds of the bird base at 100 % with contact in one process give the same
    positions to the bit (ipctk's parallel loops, run on several threads, differed by 2e-11 and
    made a staged fold certify in one run and stop short in another)."""
    import warnings

    from barhinge.solvers import auto
    from barhinge.examples import PATTERNS

    path = PATTERNS / "origami-simulator" / "assets" / "Bases" / "birdBase.svg"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = bh.triangulate(bh.load(path))
    scene = bh.Scene(mesh, terms=CONTACT, thickness=auto.default_thickness(bh.Scene(mesh)),
                     percent=1.0)
    runs = [bh.fold(scene, solver="newton") for _ in range(3)]
    assert all(r.status == "converged" for r in runs)
    for r in runs[1:]:
        np.testing.assert_array_equal(r.positions, runs[0].positions)
