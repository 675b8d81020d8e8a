"""The sensitivity_check study: quick run through the runner, verdicts from result.json.

The study's own numbers are re-derived here from the refolded values it stores (the
central differences at h, h/2, h/4 and the refolded finite changes), not from its claims:
the Richardson extrapolation, the adjoint's relative error against it, and the O(Delta^2)
remainder of the first-order prediction.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from barhinge.sensitivities.parameters import NAMES
from studies import sensitivity_check as sc
from studies.registry import STUDY_MODULES, load_study
from studies.runner import run_study


@pytest.fixture(scope="module")
def doc(tmp_path_factory):
    out = tmp_path_factory.mktemp("sensitivity_check")
    run_study(load_study("studies.sensitivity_check"), quick=True, out_dir=out, progress=False)
    document = json.loads((out / "sensitivity_check" / "result.json").read_text())
    document["_out"] = out / "sensitivity_check"
    return document


def test_registered():
    assert "studies.sensitivity_check" in STUDY_MODULES


def test_quick_run_passes_with_verification_claims(doc):
    claims = {c["name"]: c for c in doc["claims"]}
    assert set(claims) == {"adjoint_vs_refold", "step_study_order", "first_order_remainder_order"}
    assert all(c["verdict"] == "pass" for c in claims.values()), [c for c in claims.values() if not c["passed"]]
    # adjoint and refold share the model's energy: verification, not validation (module doc)
    assert {claims[n]["kind"] for n in ("adjoint_vs_refold", "step_study_order",
                                        "first_order_remainder_order")} == {"verification"}
    # the CPU seconds are a figure, not a claim (it could hardly fail: disclosed)
    assert doc["result"]["cpu_s"] > 0 and any("cpu_time" in d["setting"] for d in doc["result"]["disclosures"])
    assert (doc["_out"] / "step_study.png").exists()
    text = (doc["_out"] / "report.md").read_text()
    assert "| parameter kind |" in text and "## Settings chosen after seeing a result" in text


def test_every_parameter_kind_is_checked(doc):
    """Every wrt name the package supports appears, on at least one of three patterns."""
    rows = doc["result"]["rows"]
    assert {r["parameter"] for r in rows} == set(NAMES)
    assert {r["case"] for r in rows} == set(sc.CASES) and len(sc.CASES) >= 3


def test_stored_refolds_reproduce_the_error_and_the_order(doc):
    """From the stored central differences: Richardson, the adjoint's error, order 2."""
    worst = 0.0
    for r in doc["result"]["rows"]:
        d = np.array(r["steps"])  # (directions, 3): D(h), D(h/2), D(h/4)
        rich = (4.0 * d[:, 2] - d[:, 1]) / 3.0
        err = np.linalg.norm(np.array(r["adjoint"]) - rich) / np.linalg.norm(rich)
        assert err == pytest.approx(r["error"], rel=1e-6, abs=1e-15)
        worst = max(worst, err)
        for row, a, rel in zip(d, r["adjoint"], r["step_rel"]):
            if rel > doc["config"]["order_floor"]:
                # the truncation error of a central difference quarters as h halves
                ratio = abs(row[0] - row[1]) / abs(row[1] - row[2])
                assert 4.0 / 1.3 < ratio < 4.0 * 1.3, (r["case"], r["parameter"], ratio)
            # every step's difference lies within 1 % of the adjoint, closer as h falls
            gaps = np.abs(row - a)
            assert gaps[0] < 1e-2 * abs(a) and gaps[2] <= gaps[0] + 1e-9 * abs(a)
    assert worst <= 1e-5


def test_finite_change_remainder_is_second_order(doc):
    """The refolded change minus the adjoint's prediction quarters when Delta halves."""
    for c in doc["result"]["changes"]:
        for x in c["results"]:
            big, small = x["rows"]
            assert small["delta"] == pytest.approx(big["delta"] / 2)
            slope = big["predicted"] / big["delta"]
            assert small["predicted"] == pytest.approx(slope * small["delta"], rel=1e-12)
            r_big = abs(big["change"] - big["predicted"])
            r_small = abs(small["change"] - small["predicted"])
            assert 4.0 / 1.3 < r_big / r_small < 4.0 * 1.3
            # the prediction captures the change to first order: the miss is smaller than it
            assert r_big < 0.5 * abs(big["change"])
