"""Assembly of element Hessian blocks into one fixed CSR sparsity pattern, for every term.

An element of a term acts on a stencil of k nodes (a bar 2, a hinge 4, a face
3, a MERLIN hinge 4); its Hessian block is (3k x 3k), written row-major with
dof ``3 a + c`` of the block being component c of stencil node a
(`stencil_pattern`, the one layout of every term kernel's ``hessian_values``).
`StencilPattern` lays the terms' blocks one after the other (term by term,
element by element), sorts the (row, col) pairs once (`csr_pattern`), and
`scatter_add` sums each call's values into the CSR data array in that COO
order, so entries (i, j) and (j, i) receive the same summands in the same
order: symmetric element blocks give a matrix symmetric to the bit.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit


def csr_pattern(rows: np.ndarray, cols: np.ndarray, n: int):
    """CSR structure of the COO pairs ``(rows, cols)`` of an (n, n) matrix, duplicates merged.

    Returns
    -------
    indptr : ndarray (n + 1,)
    indices : ndarray (nnz,)
        Column indices, sorted within each row.
    slot : ndarray (len(rows),) int64
        CSR data index of every COO entry (for `scatter_add`).
    """
    key = rows.astype(np.int64) * n + cols
    uniq, slot = np.unique(key, return_inverse=True)
    idx = np.int32 if max(n, uniq.size) < np.iinfo(np.int32).max else np.int64
    indices = (uniq % n).astype(idx)
    indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(idx)
    return indptr, indices, slot.astype(np.int64).reshape(-1)


@njit(cache=True)
def stencil_pattern(stencils, rows, cols):
    """Row and column dofs of the (3k)^2 COO entries per element on ``stencils`` (ne, k) int.

    Element e's (3k x 3k) block is row-major from ``(3k)^2 e``; block row
    ``3 a + c`` is dof ``3 stencils[e, a] + c``.  ``rows``, ``cols``: (ne (3k)^2,).
    """
    m = 3 * stencils.shape[1]
    p = 0
    for e in range(stencils.shape[0]):
        for r in range(m):
            for s in range(m):
                rows[p] = 3 * stencils[e, r // 3] + r % 3
                cols[p] = 3 * stencils[e, s // 3] + s % 3
                p += 1


class StencilPattern:
    """The CSR pattern of a model's Hessian from its terms' stencils, built once.

    Parameters
    ----------
    n_nodes : int
    stencils : sequence of ndarray of int, shape (ne_t, k_t)
        One array per term, in the order the values are laid out.

    Attributes
    ----------
    offsets : ndarray of int, shape (n_terms + 1,)
        COO offset of every term's values (term t's in ``offsets[t]:offsets[t + 1]``).
    indptr, indices : ndarray
        The CSR structure of the (3n x 3n) matrix.
    slot : ndarray of int64
        CSR data index of every COO entry.
    """

    def __init__(self, n_nodes: int, stencils):
        stencils = [np.ascontiguousarray(st, dtype=np.int64) for st in stencils]
        sizes = [len(st) * (3 * st.shape[1]) ** 2 for st in stencils]
        self.n = 3 * int(n_nodes)
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.indptr, self.indices, self.slot = _block_pattern(int(n_nodes), stencils, self.offsets)

    def matrix(self, vals: np.ndarray) -> sp.csr_matrix:
        """The (3n x 3n) csr_matrix of the COO values ``vals`` (every term's, in order)."""
        data = np.empty(self.indices.shape[0])
        scatter_add(vals, self.slot, data)
        h = sp.csr_matrix((data, self.indices.copy(), self.indptr.copy()), shape=(self.n, self.n))
        h.has_sorted_indices = True
        return h


def _block_pattern(n_nodes: int, stencils, offsets: np.ndarray):
    """`csr_pattern` of the terms' COO pairs, built from the node pairs the stencils couple.

    Every element couples the nodes of its stencil with full 3 x 3 blocks, so the dof
    pattern is the node pattern with each entry a 3 x 3 block: row ``3 a + c`` holds, for
    each node b coupled to a (sorted), the columns ``3 b, 3 b + 1, 3 b + 2``.  With the node
    pattern's row pointer ``p`` and row lengths ``m``, entry ``(3 a + c, 3 b + d)`` is CSR slot
    ``9 p_a + 3 m_a c + 3 j + d``, j the place of b in row a.  The node pairs are 9 times fewer
    than the dof pairs, so their sort is that much cheaper; indptr, indices and slot are the
    ones `csr_pattern` gives for the dof pairs (tests/test_hessian_kernels.py).
    """
    pair_sizes = [len(st) * st.shape[1] ** 2 for st in stencils]
    key = np.empty(int(sum(pair_sizes)), dtype=np.int64)
    at = 0
    for st, size in zip(stencils, pair_sizes):
        k = st.shape[1]
        key[at:at + size] = (st[:, :, None] * n_nodes + st[:, None, :]).reshape(-1) if k else key[:0]
        at += size
    uniq, node_slot = np.unique(key, return_inverse=True)
    node_slot = node_slot.astype(np.int64).reshape(-1)
    rows, cols = uniq // n_nodes, uniq % n_nodes
    ptr = np.searchsorted(rows, np.arange(n_nodes + 1)).astype(np.int64)
    length = np.diff(ptr)
    n = 3 * n_nodes
    idx = np.int32 if max(n, 9 * uniq.size) < np.iinfo(np.int32).max else np.int64
    indptr = np.empty(n + 1, dtype=np.int64)
    indptr[:-1] = (9 * ptr[:-1, None] + 3 * length[:, None] * np.arange(3)).reshape(-1)
    indptr[-1] = 9 * uniq.size
    # row 3 a + c: for each coupled node b, in order, columns 3 b + (0, 1, 2)
    block_cols = (3 * cols[:, None] + np.arange(3)).reshape(-1)  # (3 nnz_nodes,), row by row
    indices = np.empty(9 * uniq.size, dtype=np.int64)
    _fill_block_indices(ptr, block_cols, indices)
    slot = np.empty(int(offsets[-1]), dtype=np.int64)
    at = 0
    for t, st in enumerate(stencils):
        _block_slots(st, node_slot[at:at + pair_sizes[t]], ptr, length, slot[offsets[t]:offsets[t + 1]])
        at += pair_sizes[t]
    return indptr.astype(idx), indices.astype(idx), slot


@njit(cache=True)
def _fill_block_indices(ptr, block_cols, indices):
    """Columns of the dof rows: node row a's 3 m_a block columns, once per component c."""
    out = 0
    for a in range(ptr.shape[0] - 1):
        for c in range(3):
            for j in range(3 * ptr[a], 3 * ptr[a + 1]):
                indices[out] = block_cols[j]
                out += 1


@njit(cache=True)
def _block_slots(stencils, node_slot, ptr, length, slot):
    """CSR slot of every COO entry of the elements on ``stencils`` (ne, k), in
    `stencil_pattern`'s order, from the node-pair slots ``node_slot`` (ne k^2,)."""
    k = stencils.shape[1]
    m = 3 * k
    p = 0
    for e in range(stencils.shape[0]):
        for r in range(m):
            a = stencils[e, r // 3]
            c = r % 3
            for s in range(m):
                j = node_slot[(e * k + r // 3) * k + s // 3] - ptr[a]
                slot[p] = 9 * ptr[a] + 3 * length[a] * c + 3 * j + s % 3
                p += 1


@njit(cache=True)
def scatter_add(vals, slot, data):
    """``data[:] = 0``, then ``data[slot[p]] += vals[p]`` for p in order."""
    data[:] = 0.0
    for p in range(vals.shape[0]):
        data[slot[p]] += vals[p]
