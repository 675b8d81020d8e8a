"""barhinge.sensitivity of continuum panel scenes (PhysicalStiffness(panels="continuum"):
fold hinges, membranes, panel bending) against re-folded equilibria.

The reference is `barhinge.sensitivities.refold.difference`, as in tests/test_sensitivity.py
(Newton refolds from the base state at +-h and +-h/2, Richardson), here to a relative
residual of 1e-11: on the clamped strip Newton's floor is about 1e-12 (measured 1.03e-12 at
one refold), so 1e-12 is not always reached; the error this allows in a derivative, about
1e-11 / h, stays far below the tolerance.  The quantities are a fold angle, the compliance
and the energy; the parameters E, t, nu, L* move the membranes' Lame constants and the
plates' condensed moduli (nu through the condensation, `barhinge.sensitivities.parameters`),
and fold_targets, percent and loads only what they move in a bar-and-hinge scene.
"""

from __future__ import annotations

import numpy as np
import pytest

import barhinge as bh
from _creased_sheets import creased_union_jack
from barhinge.errors import SensitivityError
from barhinge.sensitivities import refold

#: Relative error of the adjoint against the extrapolated differences (the sensitivity goal).
RTOL = 1e-5
#: The refolds' relative residual (module doc).
REFOLD_TOL = 1e-11
MATERIAL = bh.PhysicalStiffness(E=10.0, nu=0.3, t=0.05, crease_length_scale=1.0, panels="continuum")
PHYSICAL = ("E", "t", "nu", "crease_length_scale")


@pytest.fixture(scope="module")
def strip():
    """A union-jack 3 x 3 sheet with a mountain crease at x = 2/3 folded to 40 % of -90 deg, the
    two left columns of nodes held and the right edge loaded out of plane: no rigid motion
    left, plates condensed at the border and the crease (14 of 18), membranes strained."""
    sheet, on = creased_union_jack(3, 2.0 / 3.0)
    v = sheet.vertices
    right = np.flatnonzero(np.isclose(v[:, 0], 1.0))
    held = [int(i) for i in np.flatnonzero(v[:, 0] < 0.5)]
    scene = bh.Scene(sheet, stiffness=MATERIAL, percent=0.4, supports=held,
                     loads={int(i): (0.0, 0.0, 2e-5) for i in right})
    assert scene.terms == ("fold_hinges", "membranes", "panel_bending")
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    assert res.certificate.n_auto_supports == 0
    return scene, res, np.flatnonzero(on)


@pytest.fixture(scope="module")
def miura():
    """A triangulated Miura-ori 2 x 2 (two-triangle panels: the plates' ghost patches) with
    no supports (the automatic ones) and no loads, 40 %."""
    scene = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0)), stiffness=MATERIAL,
                     percent=0.4)
    res = bh.fold(scene, solver="newton", tol=1e-12)
    assert res.converged and res.certificate.stability == "stable"
    return scene, res


def _fd(res, q, name, h, direction=1.0):
    return refold.difference(res, q, name, h, direction, tol=REFOLD_TOL)[0]


def _check(adjoint, reference, what):
    adjoint, reference = np.atleast_1d(adjoint), np.atleast_1d(reference)
    err = np.linalg.norm(adjoint - reference) / np.linalg.norm(reference)
    assert err <= RTOL, f"{what}: relative error {err:.3g} (adjoint {adjoint}, refold {reference})"


@pytest.mark.parametrize("name", PHYSICAL)
def test_material_parameters_match_refolds(strip, name):
    """Measured (relative): fold angle 5e-12 (E), 7e-13 (t), 2e-11 (nu), 6e-13 (L*);
    compliance 3e-12, 8e-13, 1e-11, 1e-12; energy 6e-13, 1e-12, 8e-12, 4e-13."""
    scene, res, crease = strip
    h = 1e-3 * getattr(scene.stiffness, name)
    for q in (("fold_angle", int(crease[0])), "compliance", "energy"):
        d = bh.sensitivity(res, q, name)
        _check(d[name], _fd(res, q, name, h), f"{q} wrt {name}")


def test_fold_targets_percent_and_loads_match_refolds(strip):
    scene, res, crease = strip
    d = bh.sensitivity(res, "compliance", ["fold_targets", "percent", "loads"])
    fd = []
    for e in crease:
        unit = np.zeros(scene.mesh.n_edges)
        unit[e] = 1.0
        fd.append(_fd(res, "compliance", "fold_targets", 1e-3, unit))
    _check(d["fold_targets"][crease], fd, "fold_targets")
    _check(d["percent"], _fd(res, "compliance", "percent", 1e-3), "percent")
    direction = np.zeros_like(d["loads"])
    direction[13, 2] = direction[9, 0] = 1.0
    _check(np.sum(d["loads"] * direction), _fd(res, "compliance", "loads", 1e-6, direction), "loads")


@pytest.mark.parametrize("q, name", [(("fold_angle", "crease"), "t"), (("fold_angle", "crease"), "nu"),
                                     (("fold_angle", "crease"), "crease_length_scale"),
                                     (("fold_angle", "crease"), "percent"), ("energy", "E")])
def test_free_miura_matches_refolds(miura, q, name):
    """Under the automatic supports (fold angles and the energy do not depend on the gauge);
    without loads a fold angle does not depend on E (every stiffness scales with it)."""
    scene, res = miura
    if q[0] == "fold_angle":
        q = ("fold_angle", int(np.flatnonzero(np.isin(scene.mesh.assignments, ["M", "V"]))[3]))
    h = 1e-3 * (getattr(scene.stiffness, name) if name in PHYSICAL else 1.0)
    _check(bh.sensitivity(res, q, name)[name], _fd(res, q, name, h), f"{q} wrt {name}")


@pytest.mark.parametrize("name", ["t", "nu"])
def test_panel_mesh_thickness_and_poisson_ratio_match_refolds(name):
    """On an N5B8 panel mesh the continuum panels stand in for the panel bars and spokes, so
    t and nu are not refused there (they are with bars and facet hinges).  The stiffness
    contrast of the centre-node panels puts Newton's floor near 1e-11 (measured 2.3e-12 at
    1e-12), so this scene folds to 1e-10.  Measured: 8e-13 (t), 7e-12 (nu)."""
    scene = bh.Scene(bh.triangulate(bh.patterns.miura(2, 2, 1.0, 1.0, 1.0), panels="n5b8"),
                     stiffness=MATERIAL, percent=0.4)
    res = bh.fold(scene, solver="newton", tol=1e-10)
    assert res.converged and res.certificate.stability == "stable"
    ref = refold.difference(res, "energy", name, 1e-3 * getattr(MATERIAL, name), tol=1e-10)[0]
    _check(bh.sensitivity(res, "energy", name)[name], ref, f"energy wrt {name}")


def test_vertices_are_refused_where_the_plate_patch_switches(strip):
    # the strip's one-cell-wide panels put a pair quadratic on build_patches' conditioning
    # switch: the plate energy jumps under a small move of a node, so no derivative exists
    scene, res, _ = strip
    with pytest.raises(SensitivityError, match="ghost patch.*no derivative exists"):
        bh.sensitivity(res, "energy", "vertices")
