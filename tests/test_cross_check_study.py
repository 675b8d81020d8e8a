"""The cross_check study: quick run through the runner, verdicts and kinds from result.json."""

from __future__ import annotations

import json

import pytest

from studies.registry import load_study
from studies.runner import run_study


def test_quick_run_reports_gaps_as_limitations(tmp_path):
    run_study(load_study("studies.cross_check_study"), quick=True, out_dir=tmp_path, progress=False)
    doc = json.loads((tmp_path / "cross_check" / "result.json").read_text())
    claims = {c["name"]: c for c in doc["claims"]}
    # every pattern is a valid fold of the contact-free model the shell shares (the waterbomb at
    # 20 %: at 30 % its layers crossed, test_waterbomb_at_thirty_percent_crosses_itself)
    folds = {p["name"]: p["fold_status"] for p in doc["result"]["patterns"]}
    assert folds == {"miura": "converged", "waterbomb": "converged", "kresling": "at rest"}
    # the closed-form anchor is checked even in the quick run
    # (the shell's anchor verifies the reference; the bar-and-hinge rotation holds by statics)
    for name, kind in (("strip_shell_closed_form", "verification"), ("strip_shell_rotation", "verification"),
                       ("strip_bh_rotation", "identity")):
        assert (claims[name]["kind"], claims[name]["verdict"]) == (kind, "pass")
    # every pattern folded and every load case gave a gap, reported as a limitation with its figure
    names = {p["name"] for p in doc["result"]["patterns"]}
    assert names == {"miura", "waterbomb", "kresling"}
    for p in doc["result"]["patterns"]:
        assert claims[f"{p['name']}_folds"]["verdict"] == "pass"
        assert p["cases"]
        for c in p["cases"]:
            key = f"{p['name']}_{c['name'].replace('-', '_')}"
            gap = claims[f"{key}_gap"]
            assert (gap["kind"], gap["verdict"]) == ("limitation", "limitation")
            assert gap["value"] == pytest.approx(c["stiffness_ratio"] - 1.0, rel=1e-12)
            # the quick shell levels cannot decide the convergence tolerance, nor the validation band
            assert claims[f"{key}_shell_converged"]["verdict"] == "not checked"
            agrees = claims[f"{key}_agrees"]
            assert (agrees["kind"], agrees["verdict"]) == ("validation", "not checked")
            assert agrees["value"] == pytest.approx(abs(c["stiffness_ratio"] - 1.0), rel=1e-12)
            assert agrees["upper"] == pytest.approx(c["shell_error"] + c["load_sensitivity"], rel=1e-12)
    assert claims["time_few_thousand_facets"]["verdict"] == "not checked"
    assert len(claims["time_few_thousand_facets"]["samples"]) == 3
    assert [d["setting"] for d in doc["result"]["disclosures"][:2]] == ["waterbomb fold percent",
                                                                        "waterbomb shell levels"]
    assert (tmp_path / "cross_check" / "report.md").is_file()


@pytest.mark.slow
def test_waterbomb_shell_is_pre_asymptotic_to_eight_subdivisions_and_converges_beyond():
    """The study's waterbomb (20 %, t = 1 % of the sheet, every triangle edge a hinged crease): the
    shell's compliance on 2, 4, 8, 16 subdivisions.  On (2, 4, 8) the differences shrink far
    slower than on finer levels (observed order below 1, against 1.3 to 1.7 there; measured 0.85 and
    0.12, errors 7.6 % and 3.5 %; at 30 % 0.52 and 0.41), on (4, 8, 16) the order is that of a
    converging Morley/CST shell (measured 1.53 and 1.29) and the Richardson error of the finest
    level is within the study's 5 % (1.2 % and 1.0 %)."""
    import math

    from studies.cross_check_study import CONFIG, MATERIAL, pattern_scene
    from studies.crosscheck import cross_check, natural_load_case, richardson

    spec = CONFIG["patterns"][1]
    assert spec["name"] == "waterbomb" and spec["levels"] == [4, 8, 16]
    scene, result, X, size = pattern_scene(spec, MATERIAL)
    assert result.certificate.status == "converged"  # a valid fold of the contact-free model
    for case, force in spec["cases"]:
        f, sup = natural_load_case(scene.mesh, X, case, force * size)
        c = cross_check(result, {case: f}, scene=scene, supports=sup, levels=(2, 4, 8, 16)).cases[case]
        cs = c.compliance_shell
        p_old, _, err_old = richardson([1 / 2, 1 / 4, 1 / 8], cs[:3])
        p_new, _, err_new = richardson([1 / 4, 1 / 8, 1 / 16], cs[1:])
        assert math.isnan(p_old) or p_old < 1.0
        assert 1.2 < p_new < 2.2
        assert err_new < CONFIG["tolerances"]["shell_converged"]
        assert (p_new, err_new) == (c.observed_order, c.shell_error)


def test_verdict_says_when_the_shell_is_not_in_its_asymptotic_range():
    """The waterbomb on levels 1, 2, 4: the shell's compliance falls from 1 to 2 subdivisions and rises
    from 2 to 4 (no observed order), so the verdict must not pass its last difference off as the error."""
    from studies.cross_check_study import CONFIG, MATERIAL, pattern_scene
    from studies.crosscheck import cross_check, natural_load_case

    spec = CONFIG["patterns"][1]
    scene, result, X, size = pattern_scene(spec, MATERIAL)
    case, force = spec["cases"][0]
    f, sup = natural_load_case(scene.mesh, X, case, force * size)
    check = cross_check(result, {case: f}, scene=scene, supports=sup, levels=(1, 2, 4))
    c = check.cases[case].compliance_shell
    assert (c[0] - c[1]) * (c[1] - c[2]) < 0
    assert "not in its asymptotic range" in check.verdict and "(2, 4, 8)" in check.verdict


def test_waterbomb_at_thirty_percent_crosses_itself():
    """Why the study folds the waterbomb to 20 %: at 30 % (the study's first setting) the
    equilibrium of the contact-free model, which the shell shares, has layers through each other."""
    from studies.cross_check_study import CONFIG, MATERIAL, pattern_scene

    for percent, status in ((0.3, "self-intersecting"), (0.2, "converged")):
        _, result, _, _ = pattern_scene({**CONFIG["patterns"][1], "percent": percent}, MATERIAL)
        assert result.certificate.status == status, percent
