"""The sheet that the continuum-panel benchmarks (``continuum_fold.py``,
``explicit_continuum.py``) time, written once so that both measure the same scene.

A Miura sheet (`barhinge.patterns.miura`, cells x cells, a = b = 1, alpha = 60 deg)
meshed by gmsh conforming to its creases at size ``h`` times the sheet's size
(`barhinge.meshing.gmsh_mesh.mesh`), with paper-like material (E = 1e3, nu = 0.3,
t = 0.01, L* = 1) in each panel model of `barhinge.PhysicalStiffness`.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

#: the panel models compared, the one in use today first
PANELS = ("filipov", "continuum")


def add_sheet_arguments(ap: argparse.ArgumentParser) -> None:
    """Add ``--cells`` (Miura cells per side, default 4) and ``--h`` (gmsh size as a fraction
    of the sheet's size, default 0.05) to ``ap``."""
    ap.add_argument("--cells", type=int, default=4)
    ap.add_argument("--h", type=float, default=0.05)


def miura_mesh(cells: int, h: float):
    """The gmsh mesh of the Miura sheet of the module doc.

    Parameters
    ----------
    cells : int
        Unit cells per side.
    h : float
        Target element size as a fraction of the sheet's largest extent.

    Returns
    -------
    mesh : barhinge.CreasePattern
        The triangulated sheet (``n_vertices`` nodes, ``faces`` (m, 3)).
    label : str
        One line naming the sheet and its size, for the benchmark's header.
    """
    import barhinge as bh
    from barhinge.meshing.gmsh_mesh import mesh as gmsh_mesh

    pattern = bh.patterns.miura(cells, cells, 1.0, 1.0, math.radians(60.0))
    mesh = gmsh_mesh(pattern, h * float(np.ptp(pattern.vertices, axis=0).max()))
    return mesh, f"miura {cells} x {cells}, gmsh h = {h}: {mesh.n_vertices} nodes, {len(mesh.faces)} triangles"


def paper(panels: str):
    """The sheet's `barhinge.PhysicalStiffness` (module doc) with the panel model ``panels``."""
    import barhinge as bh

    return bh.PhysicalStiffness(E=1e3, nu=0.3, t=0.01, crease_length_scale=1.0, panels=panels)
