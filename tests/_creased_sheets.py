"""The clamped, creased union-jack sheets of the continuum sensitivity tests."""

from __future__ import annotations

import numpy as np

from barhinge.pattern import generators as patterns


def creased_union_jack(cells: int, crease_x: float):
    """A union-jack sheet of ``cells`` x ``cells`` whose edges on x = ``crease_x`` are a
    mountain crease with target -90 deg.

    Returns
    -------
    sheet : barhinge.CreasePattern
    crease : ndarray of bool, shape (n_edges,)
        The crease's edges.
    """
    sheet = patterns.flat_sheet("union_jack", cells)
    on = np.isclose(sheet.vertices[sheet.edges, 0], crease_x).all(axis=1)
    assign = sheet.assignments.copy()
    assign[on] = "M"
    angles = sheet.fold_angles.copy()
    angles[on] = -np.pi / 2
    return sheet.copy(assignments=assign, fold_angles=angles), on
