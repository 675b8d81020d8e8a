"""Self-contact (barhinge.contact): the contact term against finite differences, detection
of crossing layers, the certificate's judgment, and no change without the term.

The scene's ``contact`` term is the IPC barrier (`barhinge.contact.barrier`); its closed forms
and its solvers' behaviour are tested in test_contact_barrier.py."""

import numpy as np
import pytest

import _finite_differences as finite
import barhinge as bh
from barhinge.contact import detect
from barhinge.errors import SceneError
from barhinge.scene import TERMS

CONTACT = TERMS + ("contact",)


def test_model_contact_gradient_and_hessian_match_finite_differences():
    # (the barrier: the penalty's version of this test had thickness 0.3, more than the gaps)
    sc = bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi)), percent=1.0,
                  terms=CONTACT, thickness=0.045)
    m = bh.Model(sc)
    rng = np.random.default_rng(1)
    x = m.x0.copy()
    # fold the right half over the left, 0.1 above it: every far node in contact
    right = x[:, 0] > 1e-9
    x[right, 0] *= -1.0
    x[right, 2] += 0.1 * m.scale
    x += 1e-3 * rng.normal(size=x.shape)
    assert len(m.contact.distances(x)) + len(m.contact.edge_distances(x)) >= 1
    assert np.isfinite(m.energy(x))
    assert m.contact.dmin < m.contact.min_distance(x) < m.contact.dmin + m.contact.dhat
    g = m.gradient(x)
    h = m.hessian(x).toarray()
    assert np.array_equal(h, h.T)
    assert np.abs(finite.gradient(m.energy, x) - g).max() <= 1e-6 * np.abs(g).max()
    assert np.abs(finite.hessian(m.gradient, x) - h).max() <= 1e-5 * np.abs(h).max()


def _diagonal_crease():
    """Unit square creased (valley, 180 deg) along its diagonal 0-2: two rigid triangles."""
    v = [(0, 0), (1, 0), (1, 1), (0, 1)]
    edges = [(0, 1), (0, 2), (0, 3), (1, 2), (2, 3)]
    asg = ["B", "V", "B", "B", "B"]
    ang = [0, np.pi, 0, 0, 0]
    return bh.CreasePattern(np.array(v, float), np.array(edges), np.array(asg), np.array(ang),
                            [[0, 1, 2], [0, 2, 3]], source="diagonal").validate()


def _stacked_flaps(opening):
    """`_diagonal_crease` with triangle (0, 1, 2) turned about the crease to ``opening`` rad
    above triangle (0, 2, 3) (node 1 at height sin(opening) / sqrt 2 over the other flap)."""
    pat = _diagonal_crease()
    v = np.c_[pat.vertices, np.zeros(4)]
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
    mid = 0.5 * (v[0] + v[2])
    arm = v[1] - mid  # perpendicular to the axis, length 1 / sqrt 2
    phi = np.pi - opening
    v[1] = mid + np.cos(phi) * arm + np.sin(phi) * np.cross(axis, arm)
    return bh.CreasePattern(v, pat.edges, pat.assignments, pat.fold_angles, pat.faces,
                            source="stacked flaps")


def test_detection_finds_a_constructed_crossing_with_its_depth():
    x = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0],
                  [0.5, 0.2, -0.1], [0.5, 0.8, -0.1], [0.5, 0.5, 0.3]], float)
    found = detect.find(x, [[0, 1, 2], [3, 4, 5]])
    assert found.pairs.tolist() == [[0, 1]]
    # T2's vertices lie -0.1, -0.1, +0.3 from T1's plane; T1's -0.5, 1.5, -0.5 from T2's
    assert found.max_depth == pytest.approx(0.1)
    x[5, 2] = -0.05  # T2 wholly below T1: no crossing
    assert detect.find(x, [[0, 1, 2], [3, 4, 5]]).count == 0


def test_detection_matches_all_pairs_brute_force_on_a_crumpled_sheet():
    mesh = bh.triangulate(bh.patterns.flat_sheet("right", 8))
    tri = np.asarray(mesh.faces)
    rng = np.random.default_rng(3)
    x = mesh.vertices_3d.copy()
    x[:, 2] = 0.3 * rng.normal(size=len(x))
    x[:, :2] += 0.05 * rng.normal(size=(len(x), 2))
    found = detect.find(x, tri, eps=1e-9)
    brute, around = set(), set()
    for s in range(len(tri)):
        for t in range(s + 1, len(tri)):
            shared = set(tri[s]) & set(tri[t])
            if not shared:
                if detect.pair_depth(x, tri, s, t, 1e-9) >= 0:
                    brute.add((s, t))
            elif len(shared) == 1:  # the shared-vertex kind, on its own kernel
                (v,) = shared
                a, b = (i for i in tri[s] if i != v)
                c, d = (i for i in tri[t] if i != v)
                if detect.shared_vertex_depth(x, v, a, b, c, d, 1e-9) >= 0:
                    around.add((s, t))
    pairs = dict(zip(map(tuple, found.pairs.tolist()), found.kinds.tolist()))
    assert brute and {p for p, k in pairs.items() if k == detect.DISJOINT} == brute
    assert {p for p, k in pairs.items() if k == detect.SHARED_VERTEX} == around


def test_no_intersection_on_valid_folds_and_the_certificate_refuses_one_as_a_fold():
    # flat fold of zero thickness: coincident layers touch, they do not cross
    r = bh.fold(bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi)), percent=1.0),
                solver="newton")
    assert r.self_intersections.count == 0 and r.status == "converged"
    assert r.certificate.self_intersections == 0
    # a state pushed through itself is not a valid fold, whatever its residual
    from barhinge.result.certificate import certify

    m = bh.Model(bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi)), percent=1.0))
    x = m.from_pattern_units(r.positions)
    # the fold is flat (180 deg): a fresh model cannot tell +180 from -180 deg, so it
    # takes the branches the solve ended on, as any state certified after a solve does
    m.hinge_state = np.array(r.fold_angles[m.hinge_edges])
    inter = detect.Intersections(np.array([[0, 2]]), np.array([0.1]), 1e-9)
    cert = certify(m, x, tol=1e-6, intersections=inter)
    # an equilibrium (residual within tol) whose layers cross is never "converged"
    assert cert.status == "self-intersecting" and not cert.valid_fold and cert.equilibrium
    assert cert.self_intersections == 1 and "not a valid fold" in "\n".join(cert.lines())


def test_scene_refuses_contact_without_thickness_and_thickness_without_contact():
    mesh = bh.triangulate(bh.patterns.single_crease())
    with pytest.raises(SceneError, match="thickness"):
        bh.Scene(mesh, terms=CONTACT)
    with pytest.raises(SceneError, match="contact"):
        bh.Scene(mesh, thickness=0.01)
    with pytest.raises(SceneError, match="thickness"):
        bh.Scene(mesh, terms=CONTACT, thickness=-1.0)
    assert bh.Model(bh.Scene(mesh)).contact is None  # nothing of it built without the term


def test_without_contact_no_contact_code_runs_and_results_are_bit_identical(monkeypatch):
    """Without the term no contact kernel is built or called (each one patched to fail), so
    the solvers' results are those of the code without the contact path; and a second run
    with the contact kernels restored gives the same bits (no hidden state)."""
    import hashlib

    from barhinge.contact import barrier, dynamics

    def sha(a):
        return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()

    def scene():
        return bh.Scene(bh.triangulate(bh.patterns.miura(2, 2)), percent=0.9)

    def outputs():
        m = bh.Model(scene())
        x = m.x0 + 0.01 * np.sin(np.arange(m.x0.size)).reshape(-1, 3)
        return [sha(bh.fold(scene(), solver=s, **kw).positions) for s, kw in
                (("explicit", {"steps": 300}), ("newton", {}), ("relax", {}))] + \
            [sha(np.r_[m.energy(x), m.gradient(x).ravel(), m.hessian(x).data])]

    reference = outputs()

    def refuse(*args, **kwargs):
        raise AssertionError("a contact kernel ran for a scene without the contact term")

    with monkeypatch.context() as mp:
        mp.setattr(barrier, "BarrierTerm", refuse)
        mp.setattr(dynamics, "advance", refuse)
        assert outputs() == reference


def test_explicit_free_contact_event_conserves_momentum_and_energy():
    from barhinge.solvers.explicit import ExplicitState

    t = 0.02
    pat = _stacked_flaps(np.arcsin(2.5 * t * np.sqrt(2.0)))  # node 1 2.5 t above the other flap
    sc = bh.Scene(pat, terms=("bars", "faces", "contact"), thickness=t)
    m = bh.Model(sc)
    m.bar_damping[:] = 0.0  # a free, undamped event
    st = ExplicitState(m)
    normal = np.array([0.0, 0.0, -np.sign(pat.vertices[1, 2])])
    dt = min(m.dt, m.contact.stable_dt(m.masses, 0.9))
    st.v[1] = 0.02 * m.scale * normal / (dt * 50)  # reaches the layer in about 100 steps

    def energy():
        return m.energy(st.x) + st.kinetic()

    p0 = (m.masses[:, None] * st.v).sum(axis=0)
    e0 = energy()
    touched, closest = 0.0, np.inf
    for _ in range(60):
        st.advance(10, dt, False)
        touched = max(touched, m.energy_terms(st.x)["contact"])
        closest = min(closest, m.contact.min_distance(st.x))
    p1 = (m.masses[:, None] * st.v).sum(axis=0)
    assert touched > 0.0  # the node met the layer ...
    assert (st.v[1] - st.v[[0, 2, 3]].mean(axis=0)) @ normal < 0.0  # ... and bounced off it
    assert np.abs(p1 - p0).max() <= 1e-12 * np.abs(m.masses[1] * st.v).max() + 1e-15
    assert energy() == pytest.approx(e0, rel=1e-2)  # symplectic Euler: bounded error O(dt)
    # inside the barrier's range (dmin, dmin + dhat), never within the thickness
    assert m.contact.dmin < closest < m.contact.dmin + m.contact.dhat


def test_result_valid_fold_follows_the_intersections():
    # a converged flat fold is a valid fold; the same result with a crossing pair is not
    r = bh.fold(bh.Scene(bh.triangulate(bh.patterns.single_crease(1.0, np.pi)), percent=1.0),
                solver="newton")
    assert r.valid_fold
    r.self_intersections = detect.Intersections(np.array([[0, 2]]), np.array([0.1]), 1e-9)
    assert r.status == "converged" and not r.valid_fold
