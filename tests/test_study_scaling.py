"""The scaling study: quick run through the runner, verdicts and numbers from result.json."""

from __future__ import annotations

import json

import numpy as np

from studies import scaling
from studies.registry import load_study
from studies.runner import run_study_isolated


def test_exponent_fit_recovers_a_power_law():
    rows = [{"nodes": n, "t": 3e-6 * n**1.5} for n in (10, 100, 1000)]
    assert abs(scaling._exponent(rows, "t") - 1.5) < 1e-12
    assert np.isnan(scaling._exponent(rows[:1], "t"))


def test_quick_run(tmp_path):
    # in a process of its own, as the command line runs it: its record is then its own
    run_study_isolated(load_study("studies.scaling"), quick=True, out_dir=tmp_path, progress=False)
    doc = json.loads((tmp_path / "scaling" / "result.json").read_text())
    # the points compute in child interpreters; the code they ran reaches the record
    assert {"barhinge/solvers/explicit.py", "barhinge/model/bar_hinge.py"} <= set(doc["provenance"]["loaded"])
    claims = {c["name"]: c for c in doc["claims"]}
    assert claims["all_runs_end_cleanly"]["verdict"] == "pass"
    assert claims["all_runs_end_cleanly"]["outcomes"]["converged"] == len(doc["result"]["converge"])
    assert claims["faster_than_peer"]["verdict"] == "pass" and claims["faster_than_peer"]["kind"] == "performance"
    # decided by the full sweep only, but measured: finite numbers, shown as not checked
    for name in scaling.QUICK_UNDECIDABLE:
        assert claims[name]["verdict"] == "not checked" and np.isfinite(claims[name]["value"])
    for name in ("step_cost_10k_threads", "step_cost_10k_serial"):  # the quick sheets stay below 10k nodes
        assert claims[name]["verdict"] == "not checked"
    # every timing goal is judged the same way, on repeated runs: a missed one is never a limitation
    timed = ("faster_than_peer", "step_cost_10k_threads", "step_cost_10k_serial", "fold_serial_ns",
             "fold_threads_ns", "fold_check_share", "fold_build_steps")
    assert {claims[n]["kind"] for n in timed} == {"performance"}
    peer = claims["faster_than_peer"]
    assert len(peer["samples"]) == scaling.QUICK_CONFIG["repeats"] == 3
    assert peer["value"] == np.median(peer["samples"]) and min(peer["samples"]) >= 1.0
    assert peer["criterion"].startswith("every run >= 1 (min/median/max of 3 runs: ")
    for name in ("fold_serial_ns", "fold_threads_ns", "fold_check_share", "fold_build_steps"):
        assert len(claims[name]["samples"]) == 3 and all(np.isfinite(claims[name]["samples"]))
    assert doc["verdict"] == "pass"
    r = doc["result"]
    # at least two sizes per sweep, so every slope is a number
    assert len(r["steps"]) >= 2 and np.isfinite(r["step_exponent"])
    newton_rows = [(row["nodes"], row["memory_mb"], row["peak_rss_mb"]) for row in r["converge"]
                   if row["solver"] == "newton"]
    assert np.isfinite(r["time_exponents"]["newton"]), r["converge"]
    assert np.isfinite(r["memory_exponents"]["newton"]), newton_rows  # (nodes, MB above baseline, peak MB)
    # a Newton solve on 2,401 nodes holds its sparse factors: well above the import-only process
    big = max((row for row in r["converge"] if row["solver"] == "newton"), key=lambda row: row["nodes"])
    assert big["nodes"] == 2401 and big["memory_mb"] > 20
    # every converge row is self-consistent: a converged run reports its steps and a positive time
    for row in r["converge"]:
        assert row["wall_s"] > 0 and (not row["converged"] or row["steps"] > 0)
        assert row["nodes"] == (2 * row["cells"] + 1) ** 2  # a k x k Miura sheet
    # peak memory is measured per child process, above the import-only baseline
    assert r["baseline_rss_mb"] > 10
    # every child ran the same interpreter and imports as the baseline child
    assert all(row["peak_rss_mb"] >= 0.9 * r["baseline_rss_mb"] for row in r["converge"])
    assert all(row["memory_mb"] == row["peak_rss_mb"] - r["baseline_rss_mb"] for row in r["converge"])


def test_peer_step_rates_come_from_the_peer_runs_and_one_box_pleat_figure():
    rates = scaling.peer_step_rates()
    # the shipped runs of the peer agree with the rounded figures quoted for them (1,700 and 3,500 steps/s)
    bird = rates["origami-simulator/assets/Origami/flappingBird.svg"]["steps_per_s"]
    miura = rates["origami-simulator/assets/Tessellations/miura-ori.svg"]["steps_per_s"]
    assert abs(bird / 3500 - 1) < 0.05 and abs(miura / 1700 - 1) < 0.05
    # one figure for the group of 51x51 box pleats (the only study that compares step rates)
    box = {p: v["steps_per_s"] for p, v in rates.items() if "BoxPleat" in p}
    assert set(box.values()) == {190.0} and len(box) == 3
