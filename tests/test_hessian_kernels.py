"""The allocation-free Hessian kernels and the cached CSR assembly of Model.hessian.

References: a dense central-difference Jacobian of `Model.gradient` (which the
kernels do not use) on genuinely folded, randomly perturbed states, and exact
(bitwise) symmetry of the assembled matrix.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import _finite_differences as finite
import barhinge as bh
from barhinge.pattern import generators as patterns
from barhinge.meshing import triangulate
from barhinge.model.bar_hinge import Model
from barhinge.solvers import newton
from barhinge.terms import assembly, hinges


def _folded_states(model, rng, count):
    """Newton equilibrium of ``model`` at its percent, then ``count`` seeded perturbations of it."""
    x_eq = newton.iterate(model).x
    return [x_eq + 0.03 * model.radius * rng.normal(size=x_eq.shape) for _ in range(count)]


@pytest.mark.parametrize("make, percent", [
    (lambda: triangulate(patterns.miura(2, 2)), 0.9),
    (lambda: triangulate(patterns.waterbomb(1, 1)), 0.6),
])
def test_assembled_hessian_is_fd_jacobian_of_gradient_and_exactly_symmetric(make, percent):
    model = Model(bh.Scene(make(), percent=percent))
    rng = np.random.default_rng(11)
    for x in _folded_states(model, rng, 2):
        model.track(x)
        # targets away from the current angles: every hinge carries a moment, so
        # the d^2 theta part of the hinge Hessian is exercised, not only g g^T
        model.hinge_target[:] = model.fold_angles(x) + rng.uniform(-0.5, 0.5, len(model.hinges))
        h = model.hessian(x)
        assert isinstance(h, sp.csr_matrix) and h.shape == (x.size, x.size)
        hd = h.toarray()
        hfd = finite.hessian(model.gradient, x)  # hinge branches fixed
        scale = np.abs(hd).max()
        assert np.abs(hd - hfd).max() < 1e-8 * scale  # FD error here ~3e-11
        # symmetric to the bit: symmetric element blocks summed in element order
        assert np.array_equal(hd, hd.T)
        assert h.has_sorted_indices and np.all(np.diff(h.indptr) > 0)


def test_cached_pattern_gives_fresh_values_every_call():
    """Two states in turn, then the first again: the reused pattern carries no stale values."""
    model = Model(bh.Scene(triangulate(patterns.miura(2, 2)), percent=0.5))
    rng = np.random.default_rng(2)
    xa = model.x0 + 0.05 * rng.normal(size=model.x0.shape)
    xb = model.x0 + 0.05 * rng.normal(size=model.x0.shape)
    ha = model.hessian(xa).toarray()
    hb = model.hessian(xb).toarray()
    assert np.abs(ha - hb).max() > 1e-3 * np.abs(ha).max()
    assert np.array_equal(model.hessian(xa).toarray(), ha)
    # the returned matrix owns its structure: editing it leaves the next call intact
    h = model.hessian(xa)
    h.indices[:] = 0
    h.data[:] = 0.0
    assert np.array_equal(model.hessian(xa).toarray(), ha)
    hfd = finite.hessian(model.gradient, xb)
    assert np.abs(hb - hfd).max() < 1e-6 * np.abs(hb).max()


def test_csr_pattern_merges_duplicates_like_scipy():
    rng = np.random.default_rng(5)
    rows = rng.integers(0, 7, size=200)
    cols = rng.integers(0, 7, size=200)
    vals = rng.normal(size=200)
    indptr, indices, slot = assembly.csr_pattern(rows, cols, 7)
    data = np.empty(indices.size)
    assembly.scatter_add(vals, slot, data)
    ours = sp.csr_matrix((data, indices, indptr), shape=(7, 7)).toarray()
    ref = sp.coo_matrix((vals, (rows, cols)), shape=(7, 7)).toarray()
    assert np.abs(ours - ref).max() < 1e-13
    assert indices.size == len(set(zip(rows.tolist(), cols.tolist())))


@pytest.mark.parametrize("n", [1, 6, 300])
def test_stencil_pattern_is_csr_pattern_of_its_dof_pairs(n):
    """The block-wise build (node pairs, then 3 x 3 blocks) gives the structure and COO slots
    that `csr_pattern` gives for every dof pair: terms of 2, 4 and 3 nodes, nodes repeated
    within a stencil and across elements, an empty term."""
    rng = np.random.default_rng(n)
    stencils = [rng.integers(0, n, (2 * n, 2)), np.zeros((0, 4), np.int64),
                rng.integers(0, n, (3 * n, 4)), rng.integers(0, n, (n, 3))]
    rows, cols = [], []
    for st in stencils:
        m = (3 * st.shape[1]) ** 2 * len(st)
        r, c = np.empty(m, np.int64), np.empty(m, np.int64)
        assembly.stencil_pattern(st.astype(np.int64), r, c)
        rows.append(r)
        cols.append(c)
    ref = assembly.csr_pattern(np.concatenate(rows), np.concatenate(cols), 3 * n)
    pat = assembly.StencilPattern(n, stencils)
    for ours, theirs, name in zip((pat.indptr, pat.indices, pat.slot), ref, ("indptr", "indices", "slot")):
        assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs), name


def test_degenerate_hinge_writes_zero_block():
    """A wing on the hinge axis has no fold angle: its block is zero, as its gradient."""
    x = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 0, 0], [0.5, -1, 0.2]])
    H = np.array([[0, 1, 2, 3]])
    rows, cols, vals = np.zeros(144, np.int64), np.zeros(144, np.int64), np.full(144, np.nan)
    hinges.hessian(x, H, np.array([1.0]), np.array([0.3]), np.array([0.0]), rows, cols, vals)
    assert np.all(vals == 0.0)
    assert sorted(set(rows.tolist())) == list(range(12))
