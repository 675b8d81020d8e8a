"""studies.calibration: the crease length scale L* fitted so that the bar-and-hinge compliance of
the cross-check's hinged strip (`studies.crosscheck.hinged_strip`, three-point bending across its
crease) matches the facet shell's, with adjoint gradients checked against refolded equilibria."""

from __future__ import annotations

import pytest

import barhinge as bh
from barhinge.sensitivities import refold
from studies.calibration import fit_crease_length_scale
from studies.crosscheck import hinged_strip


@pytest.fixture(scope="module")
def strip():
    """The cross-check study's quick strip: 8 x 2 cells, 1 x 0.25, E = 1e3, t = 0.01, L* = W."""
    scene, f, paper = hinged_strip(1.0, 0.25, (8, 2), E=1e3, t=0.01, crease_length_scale=0.25, force=1e-6)
    return scene, f, paper


@pytest.fixture(scope="module")
def calibration(strip):
    scene, f, _ = strip
    return fit_crease_length_scale(scene, f, levels=(1, 2, 4))


def test_fitted_compliance_matches_the_shell(strip, calibration):
    scene, f, paper = strip
    cal = calibration
    # the shell is the closed form (beam + crease spring at the paper's L*) to its Richardson error
    exact = 1e-6 * (1e-6 / (48 * paper.D * 0.25) + 1e-6 / (16 * (paper.D / 0.25) * 0.25))
    assert cal.compliance_shell == pytest.approx(exact, rel=1e-6)
    # before: the coarse bar-and-hinge plate is stiffer than Kirchhoff's (measured -16.6 %)
    assert -0.2 < cal.error_start < -0.1
    # after: the fit matches to the least-squares tolerance (measured 2e-16)
    assert abs(cal.error_fitted) < 1e-9
    # a softer crease makes up for the stiffer facets (measured L* = 0.3470)
    assert cal.crease_length_scale == pytest.approx(0.347, rel=1e-3)
    assert cal.solves <= 10
    assert cal.result.scene.stiffness.crease_length_scale == cal.crease_length_scale


def test_adjoint_derivative_agrees_with_refolded_differences(calibration):
    """d compliance / d L* at the fit: adjoint against Richardson-extrapolated central differences
    of Newton refolds (to the fold's own tolerance, 1e-8: the strip's round-off floor is 1.6e-9)."""
    res = calibration.result
    adjoint = bh.sensitivity(res, "compliance", "crease_length_scale")["crease_length_scale"]
    fd, step = refold.difference(res, "compliance", "crease_length_scale", 0.025, tol=1e-8)
    assert abs(adjoint - fd) <= 1e-5 * abs(fd)  # measured 9e-9 at L* = 0.25
    assert step <= 1e-5 * abs(fd)


def test_only_flat_physical_load_cases(strip):
    import dataclasses

    scene, f, _ = strip
    with pytest.raises(bh.SceneError, match="percent=0"):
        fit_crease_length_scale(dataclasses.replace(scene, percent=0.5), f)
    with pytest.raises(bh.SceneError, match="PhysicalStiffness"):
        fit_crease_length_scale(dataclasses.replace(scene, stiffness=bh.OrigamiSimulator()), f)
    with pytest.raises(bh.SceneError, match="loads="):
        fit_crease_length_scale(dataclasses.replace(scene, loads=f), f)
