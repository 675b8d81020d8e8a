"""``barhinge sensitivity PATTERN``: fold a pattern and print how a fold angle (or the energy)
depends on the fold percent, the preset's constants and every crease's target.

The sheet is Origami Simulator's, or a physical one with the fold command's material options
(``--E``, ``--t``, ``--crease-length-scale``, ``--nu``, ``--panels``:
`barhinge.cli.fold.fold_stiffness`).
The fold is `barhinge.fold`'s default (``"auto"``, certified to ``--tol``); the derivatives are
`barhinge.sensitivity`'s (the adjoint method, one solve for all of them).  ``--html FILE``
also writes the viewer page (`barhinge.io.html`) of the folded sheet with one more colour
map: the norm, per vertex, of the derivative with respect to the flat sheet's coordinates of
that vertex (`vertex_sensitivity`).
"""

from __future__ import annotations

import os
import sys
import textwrap

import numpy as np

from ..errors import BarhingeError
from . import EXIT_CODES, EXIT_NOT_CONVERGED, EXIT_USAGE
from .fold import add_material_options, fold_stiffness
from .info import add_pattern_options, load_with_warnings
from .options import number

#: The preset's constants in the table (`barhinge.sensitivities.parameters`): Origami
#: Simulator's, or a physical sheet's.
CONSTANTS = {"OrigamiSimulator": ("axial", "crease", "facet", "face"),
             "PhysicalStiffness": ("E", "t", "nu", "crease_length_scale")}


def add_parser(sub):
    import argparse

    p = sub.add_parser(
        "sensitivity", help="print the derivatives of a fold angle of the folded pattern",
        description=textwrap.fill(
            "Triangulate and fold a crease pattern (.fold or .svg) with Origami Simulator's "
            "parameters (or a physical sheet's: --E, --t, --crease-length-scale, --panels), "
            "then print the derivative of one crease's fold angle (or of the energy) with "
            "respect to the fold percent, the preset's constants and the target of every "
            "crease (the largest first), by the adjoint method. Exit status 1 when the fold "
            "is not a certified stable equilibrium (nothing to differentiate). --html also "
            "writes the viewer page of the folded sheet coloured by |d quantity / d vertex|; "
            "exit status 2 when the fold has no such derivative (panel meshes, the continuum "
            "panels, a contact term whose median bar ties).", 78),
        epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("pattern", help="crease pattern file (.fold or .svg) or a shipped example's name")
    p.add_argument("--percent", type=number(float, 0.0, 1.0), default=0.6, metavar="P",
                   help="fold percent, 0 <= P <= 1 (default 0.6)")
    p.add_argument("--edge", type=number(int, 0), default=None, metavar="E",
                   help="the crease (edge index) whose fold angle is differentiated; default the "
                        "crease nearest the sheet's centre")
    p.add_argument("--energy", action="store_true", help="differentiate the energy instead")
    p.add_argument("--top", type=number(int, 0, 10**6), default=10, metavar="N",
                   help="creases listed, the largest |derivative| first (default 10)")
    p.add_argument("--html", default=None, metavar="FILE",
                   help="also write the viewer page (.html) of the folded sheet, coloured by "
                        "|d quantity / d vertex| (the flat sheet's coordinates of each vertex)")
    p.add_argument("--tol", type=number(float, 0.0, 1.0, lo_open=True, hi_open=True), default=1e-8,
                   metavar="TOL", help="relative residual of the fold (default 1e-8)")
    add_material_options(p)
    add_pattern_options(p)
    p.set_defaults(run=run, parser=p, dt_factor=None)


def _central_crease(mesh, creases) -> int:
    v = mesh.vertices_3d
    mid = 0.5 * (v[mesh.edges[creases, 0]] + v[mesh.edges[creases, 1]])
    return int(creases[np.argmin(np.linalg.norm(mid - 0.5 * (v.min(0) + v.max(0)), axis=1))])


def vertex_sensitivity(result, quantity) -> np.ndarray:
    """``|d quantity / d vertex|`` of every vertex: the 2-norm over the vertex's flat-sheet
    coordinates of ``barhinge.sensitivity(result, quantity, "vertices", frame="held")``.

    Under Origami Simulator's normalised frame the frame (centre and radius of the bounding
    sphere) is held at the result's: a rectangular sheet has several nodes at each extreme,
    where the frame that follows them has only one-sided derivatives
    (`barhinge.sensitivities.rest_geometry`); at a vertex that sets no extreme the held
    frame's derivative is the full one.  Other presets have no such frame.

    Parameters
    ----------
    result : barhinge.Result
        A certified stable equilibrium that knows its scene.
    quantity
        As `barhinge.sensitivity`'s.

    Returns
    -------
    ndarray, shape (n_vertices,)
        In the quantity's unit per the pattern's length unit.

    Raises
    ------
    barhinge.SensitivityError
        ``"vertices"`` is not supported for the scene (panel meshes, the continuum panels,
        laws; the contact term where its median bar ties), or the state is not a certified
        stable equilibrium.
    """
    import barhinge as bh

    d = bh.sensitivity(result, quantity, "vertices", frame="held")["vertices"]
    return np.linalg.norm(d.reshape(len(d), -1), axis=1)


def _write_page(path, result, norms, label: str, unit: str) -> None:
    """The viewer page of the folded state alone, with the ``d_vertex`` colour map."""
    from ..io.html import write_html
    from ..result.frames import Frames

    mesh = result.mesh
    frames = Frames("percent", [result.percent], np.asarray(result.positions)[None], [result.percent],
                    [result.certificate])
    write_html(mesh, frames, path, os.path.basename(mesh.source) if mesh.source else "barhinge sensitivity",
               f"{label} ({unit}), by the adjoint; {mesh.n_vertices} vertices at fold percent "
               f"{100 * result.percent:g} %", maps={"d_vertex": (label, unit, norms[None])})


def run(args) -> int:
    import barhinge as bh

    try:
        pattern, caught = load_with_warnings(args, args.pattern)
        mesh = bh.triangulate(pattern)
        creases = np.flatnonzero(np.isin(np.asarray(mesh.assignments), ["M", "V"]))
        if creases.size == 0:
            raise bh.SceneError(f"{args.pattern}: the pattern has no mountain or valley crease")
        edge = _central_crease(mesh, creases) if args.edge is None else int(args.edge)
        if not args.energy and edge not in set(creases.tolist()):
            raise bh.SceneError(f"{args.pattern}: edge {edge} is not a crease (M or V); creases "
                                f"are {creases.min()}..{creases.max()} (not all of them)")
        if args.html is not None and os.path.splitext(args.html)[1].lower() != ".html":
            raise bh.SceneError(f"{args.html}: --html writes the viewer page; name it NAME.html")
        stiffness = fold_stiffness(args)
        constants = CONSTANTS[type(stiffness).__name__]
    except BarhingeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    for msg in caught:
        print(f"warning: {msg}", file=sys.stderr)
    result = bh.fold(bh.Scene(mesh, stiffness=stiffness, percent=args.percent), tol=args.tol)
    quantity = "energy" if args.energy else ("fold_angle", edge)
    try:
        d = bh.sensitivity(result, quantity, ("percent", "fold_targets") + constants)
    except bh.SensitivityError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    cert = result.certificate
    print(f"{args.pattern} at {100 * args.percent:g} %: {cert.status}, {cert.stability}, "
          f"residual {cert.residual:.2e}")
    if args.energy:
        unit = "energy"
        print(f"d energy / d parameter (model units); the energy is "
              f"{sum(v for k, v in result.energies.items() if k != 'kinetic'):.6e}")
    else:
        unit = "rad"
        print(f"d fold angle of edge {edge} (rad) / d parameter; the angle is "
              f"{np.degrees(result.fold_angles[edge]):.4f} deg")
    print(f"  {'percent':24s} {d['percent']: .6e}")
    for name in constants:
        print(f"  {name:24s} {d[name]: .6e}")
    order = creases[np.argsort(-np.abs(d["fold_targets"][creases]), kind="stable")][:args.top]
    if order.size:
        print(f"  fold target of crease ({unit} per rad), the {order.size} largest of {creases.size}:")
    for e in order:
        print(f"    edge {e:<6d} {mesh.assignments[e]}  target {np.degrees(mesh.fold_angles[e]):8.2f} deg"
              f"  {d['fold_targets'][e]: .6e}")
    if args.html is None:
        return 0
    try:
        norms = vertex_sensitivity(result, quantity)
        label = "|d energy / d vertex|" if args.energy else f"|d fold angle of edge {edge} / d vertex|"
        _write_page(args.html, result, norms, label, f"{unit}/{mesh.frame_unit}")
    except BarhingeError as exc:
        print(f"error: {args.html}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    print(f"{args.html} written: the folded sheet coloured by {label}, largest {norms.max():.6e} "
          f"{unit}/{mesh.frame_unit} at vertex {int(np.argmax(norms))}")
    return 0
