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
    assert doc["verdict"] == "pass"
    # the closed-form anchor is checked even in the quick run
    for name in ("strip_shell_closed_form", "strip_shell_rotation", "strip_bh_rotation"):
        assert (claims[name]["kind"], claims[name]["verdict"]) == ("accuracy", "pass")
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
            # the quick shell levels cannot decide the convergence tolerance
            assert claims[f"{key}_shell_converged"]["verdict"] == "not checked"
    assert claims["time_few_thousand_facets"]["verdict"] == "not checked"
    assert (tmp_path / "cross_check" / "report.md").is_file()
