"""The inverse_design study: quick run through the runner, verdicts from result.json.

The quick configuration fits the saddle on a 1 x 1 sheet (4 fold targets); the Miura
design and the calibration are those of the full run.  The study's numbers are re-derived
here from what it stores, not from its claims: the solve ratio, the cost of L-BFGS-B's
forward differences (n + 1 folds per evaluation), the gradient errors against the stored
refolded differences, and the shell's compliance against the strip's closed form.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from barhinge.errors import OptionError
from studies import inverse_design as inv
from studies.registry import STUDY_MODULES, load_study
from studies.runner import run_study

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def doc(tmp_path_factory):
    out = tmp_path_factory.mktemp("inverse_design")
    run_study(load_study("studies.inverse_design"), quick=True, out_dir=out, progress=False)
    document = json.loads((out / "inverse_design" / "result.json").read_text())
    document["_out"] = out
    return document


def test_registered_after_sensitivity_check():
    assert STUDY_MODULES.index("studies.inverse_design") == STUDY_MODULES.index("studies.sensitivity_check") + 1


def test_quick_run_passes_with_its_claims(doc):
    claims = {c["name"]: c for c in doc["claims"]}
    kinds = {
        "miura_design_recovered": "verification", "miura_targets_met": "verification",
        "miura_two_targets_underdetermined": "limitation", "miura_jacobian_vs_refold": "verification",
        "saddle_fits_converge": "verification", "saddle_solve_ratio": "performance",
        "saddle_same_mismatch": "performance", "saddle_gradient_vs_refold": "verification",
        "calibration_matches_shell": "validation", "calibration_shell_vs_closed_form": "verification",
        "calibration_gap_before_fit": "limitation", "calibration_derivative_vs_refold": "verification",
    }
    assert {n: c["kind"] for n, c in claims.items()} == kinds
    judged = {n: c["verdict"] for n, c in claims.items() if c["kind"] != "limitation"}
    # the quick sheet has 4 fold targets: the >= 50-target ratio goal is not decided by it
    assert judged.pop("saddle_solve_ratio") == "not checked"
    assert set(judged.values()) == {"pass"}, judged
    assert doc["verdict"] == "pass"
    assert (doc["_out"] / "inverse_design" / "saddle_solves.png").exists()
    text = (doc["_out"] / "inverse_design" / "report.md").read_text()
    assert "## Fold targets fitted to a saddle" in text and "## Settings chosen after seeing a result" in text


def test_saddle_counts_and_optimum(doc):
    s = doc["result"]["saddle"]
    adj, dif = s["adjoint"], s["differences"]
    assert adj["n"] == dif["n"] == 4 and adj["cells"] == 1
    # L-BFGS-B's forward differences: one fold at x and one per target, per evaluation
    assert dif["solves"] % (dif["n"] + 1) == 0
    assert doc["result"]["solve_ratio"] == pytest.approx(dif["solves"] / adj["solves"])
    assert all(x["message"].startswith("CONVERGENCE") for x in (adj, dif))
    assert abs(dif["fun"] - adj["fun"]) <= 1e-6 * adj["fun"]  # measured 4e-12 relative
    assert adj["fun"] < 1e-2 * adj["start"]
    # targets within their assignment's range (the bounds)
    assert all(-math.pi - 1e-12 <= x <= math.pi + 1e-12 for x in adj["x"])


def test_gradients_against_the_stored_refolds(doc):
    r = doc["result"]
    g = r["saddle_gradient"]
    assert len(g["rows"]) == 1 + doc["config"]["saddle_check"]["directions"]
    # the first direction is the gradient's own: a . v = ||a||
    assert g["rows"][0]["adjoint"] == pytest.approx(g["norm"], rel=1e-12)
    err = max(abs(x["adjoint"] - x["richardson"]) for x in g["rows"]) / g["norm"]
    assert err == pytest.approx(g["error"], rel=1e-9) and err < 1e-5
    for x in g["rows"]:  # the step study: h and h/2 agree well below the derivative
        assert x["step"] < 1e-3 * g["norm"]
    j = r["miura"]["jacobian"]
    a, rich = np.array(j["adjoint"]), np.array(j["richardson"])
    assert np.linalg.norm(a - rich) / np.linalg.norm(rich) < 1e-5
    assert np.max(np.array(j["step"])) < 1e-3 * np.linalg.norm(rich)
    c = r["calibration"]
    assert abs(c["adjoint"] - c["richardson"]) < 1e-5 * abs(c["richardson"])


def test_miura_design_recovered_with_three_targets_not_two(doc):
    m = doc["result"]["miura"]
    goal_z = np.array([math.radians(65.0), 1.5, 0.5])
    assert np.abs(np.array(m["fits"]["3"]["z"]) - goal_z).max() < 1e-8
    two = m["fits"]["2"]
    assert np.abs(two["miss"][:2]).max() < 1e-9 and abs(two["miss"][2]) > 1e-2
    assert abs(math.degrees(two["z"][0]) - 65.0) > 1.0  # on the curve of solutions, elsewhere


def test_calibration_against_the_closed_form(doc):
    """The strip's closed form, written out here from E, t and L* (nu = 0)."""
    c = doc["result"]["calibration"]
    D = 1e3 * 0.01**3 / 12.0
    P, L, W, k = 1e-6, 1.0, 0.25, D / 0.25
    exact = P * (P * L**3 / (48 * D * W) + P * L**2 / (16 * k * W))
    assert c["compliance_shell"] == pytest.approx(exact, rel=1e-6)
    assert -0.2 < c["error_start"] < -0.1 and abs(c["error_fitted"]) < 1e-9
    assert c["crease_length_scale"] == pytest.approx(0.347, rel=1e-3)


def test_points_are_cached_and_separate(doc):
    """A second run is served from the per-point cache; the two saddle fits are separate
    points (so --jobs 2 runs them side by side) and are not timed claims."""
    assert [p["gradient"] for p in inv.points(inv.QUICK_CONFIG)] == ["adjoint", "differences"]
    assert not getattr(inv, "TIMED", None)
    cache = doc["_out"] / ".cache" / "inverse_design"
    before = sorted(p.name for p in cache.glob("*.json"))
    assert len(before) == 5  # miura, calibration, two saddle fits, the gradient check
    run_study(load_study("studies.inverse_design"), quick=True, out_dir=doc["_out"], progress=False)
    assert sorted(p.name for p in cache.glob("*.json")) == before
    again = json.loads((doc["_out"] / "inverse_design" / "result.json").read_text())
    assert again["result"]["saddle"] == doc["result"]["saddle"]


def test_benchmark_runs_on_the_shared_fit():
    spec = importlib.util.spec_from_file_location("bench_inverse_design", ROOT / "benchmarks" / "inverse_design.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    out = bench.run(1, 2, "saddle", 1e-10, 1e-6)
    assert set(out) == {"adjoint", "differences"}
    assert out["differences"]["solves"] % (out["differences"]["n"] + 1) == 0


def test_unsupported_choices_are_refused():
    with pytest.raises(OptionError, match="'perturbed' or 'saddle'"):
        inv.FoldTargetFit(1, target="dome")
    with pytest.raises(OptionError, match="'adjoint'.*or 'differences'"):
        inv.fit_fold_targets(1, "saddle", "complex-step", maxiter=1, ftol=1e-10, gtol=1e-6)
