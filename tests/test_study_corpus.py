"""The corpus study: quick run through the runner, outcomes, certificates and diagnoses from result.json."""

from __future__ import annotations

import base64
import json
import struct

import pytest

from studies import corpus
from studies.registry import load_study
from studies.runner import run_study


def test_quick_corpus_run_certifies_and_reports_every_fold(tmp_path):
    run_study(load_study("studies.corpus"), quick=True, out_dir=tmp_path, progress=False)
    doc = json.loads((tmp_path / "corpus" / "result.json").read_text())
    claims = {c["name"]: c for c in doc["claims"]}
    cfg = corpus.QUICK_CONFIG
    assert set(claims) == {"valid_fraction", "every_failure_diagnosed", "no_crash", "study_time",
                           "self_intersecting_equilibria"} | {
                               f"valid_fraction_at_{100 * p:g}" for p in cfg["percents"]}
    assert doc["verdict"] == "pass", [c for c in doc["claims"] if not c["passed"]]
    assert claims["study_time"]["verdict"] == "not checked"  # the goal is for the whole corpus
    rows = doc["result"]["rows"]
    assert [r["pattern"] for r in rows] == cfg["patterns"]
    n_folds = sum(len(r["folds"]) for r in rows)
    assert sum(claims["no_crash"]["outcomes"].values()) == n_folds
    for r in rows:
        assert r["load"] == "ok" and [f["percent"] for f in r["folds"]] == cfg["percents"]
        for f in r["folds"]:
            # the outcome is the certificate's: certified means converged to tol on the free
            # components with no layer through another
            assert (f["outcome"] == "certified") == (f["status"] == "converged" and f["residual"] <= cfg["tol"])
            assert (f["outcome"] == "self_intersecting") == (f["status"] == "self-intersecting")
            if f["outcome"] == "certified":
                assert f["self_intersections"] == 0
                assert f["winner"] is not None and f["reaction"] <= cfg["tol"]
                assert f["stability"].split()[0] in ("stable", "unstable", "mechanism", "not")
            else:
                assert corpus.diagnosis(f)
        thumb = base64.b64decode(r["folds"][-1]["thumbnail_png_b64"])
        assert thumb[:8] == b"\x89PNG\r\n\x1a\n"
    # every fold has its crossings counted; the limitation counts the equilibria whose layers cross
    crossing = [f for r in rows for f in r["folds"] if f["outcome"] == "self_intersecting"]
    assert all(isinstance(f["self_intersections"], int) for r in rows for f in r["folds"])
    assert all(f["self_intersections"] > 0 for f in crossing)
    lim = claims["self_intersecting_equilibria"]
    assert lim["kind"] == "limitation" and lim["value"] == len(crossing)
    frac = claims["valid_fraction"]
    assert frac["value"] == pytest.approx(frac["outcomes"]["certified"] / n_folds)
    for p in cfg["percents"]:
        at = [f for r in rows for f in r["folds"] if f["percent"] == p]
        assert claims[f"valid_fraction_at_{100 * p:g}"]["value"] == pytest.approx(
            sum(f["outcome"] == "certified" for f in at) / len(at))
    # the gallery: one tile per 100 % shape, five per row, at most ~1600 px wide
    png = (tmp_path / "corpus" / "gallery_1.png").read_bytes()
    width, height = struct.unpack(">II", png[16:24])
    tile_w, tile_h = (round(x * 120) for x in corpus.GALLERY_TILE_IN)
    assert (width, height) == (min(5, len(rows)) * tile_w, -(-len(rows) // 5) * tile_h) and width <= 1600


def _fold(**kw):
    return {"status": "converged", "finite": True, "residual": 1e-12, "reason": "", "wall_s": 0.1, **kw}


def test_outcomes_diagnoses_and_claims_count_each_case_apart():
    tol = 1e-8
    cases = [
        _fold(),                                                           # certified
        _fold(residual=1e-6, status="not converged", reason="residual 1e-06 > tol 1e-08"),
        _fold(status="converged", residual=1e-7),                          # converged at a looser tol
        _fold(status="self-intersecting", reason="its layers cross: 3 pairs of triangles"),
        _fold(status="diverged", residual=float("nan"), reason="non-finite forces"),
        {"status": "error", "error": "SolverDivergedError: explicit solver diverged at step 800", "wall_s": 0},
        {"status": "error", "error": "SceneError: zero-area face 3", "wall_s": 0},
        _fold(finite=False),                                               # a non-finite state
        {"status": "crashed", "error": "IndexError: ...", "wall_s": 0},
    ]
    outs = [corpus.fold_outcome(f, tol) for f in cases]
    assert outs == ["certified", "not_converged", "not_converged", "self_intersecting", "diverged", "diverged",
                    "project_error",
                    "crash", "crash"]
    rows = [{"pattern": "a.svg", "load": "ok", "vertices": 4, "load_s": 0.0,
             "folds": [{**f, "percent": p} for f, p in zip(cases[:2], (0.5, 1.0))]},
            {"pattern": "b.svg", "load": "refused", "error": "PatternError: ...", "load_s": 0.0}]
    cfg = {**corpus.QUICK_CONFIG, "percents": [0.5, 1.0], "patterns": ["a.svg", "b.svg"]}
    claims = {c.name: c for c in corpus.run(cfg, lambda fn, pts: rows)["claims"]}
    assert claims["valid_fraction"].value == pytest.approx(1 / 3) and claims["valid_fraction"].verdict == "fail"
    assert claims["valid_fraction"].outcomes["load_refused"] == 1
    assert claims["valid_fraction_at_50"].value == 1.0 and claims["valid_fraction_at_100"].value == 0.0
    assert claims["every_failure_diagnosed"].verdict == "pass" and claims["no_crash"].verdict == "pass"
    rows[0]["folds"][1]["reason"] = ""  # a failure with nothing to say breaks the diagnosis claim
    claims = {c.name: c for c in corpus.run(cfg, lambda fn, pts: rows)["claims"]}
    assert claims["every_failure_diagnosed"].verdict == "fail" and claims["every_failure_diagnosed"].value == 1
    rows[0]["folds"][0] = {**cases[7], "percent": 0.5}  # a non-finite state is a crash, not a clean stop
    claims = {c.name: c for c in corpus.run(cfg, lambda fn, pts: rows)["claims"]}
    assert claims["no_crash"].verdict == "fail" and claims["no_crash"].outcomes["crash"] == 1


def test_failure_classes_follow_the_measured_diagnosis():
    near = _fold(status="not converged", residual=2e-8,
                 reason="best state of all attempts; last: time limit of 10 s spent during newton")
    far = {**near, "residual": 0.3}
    saddle = {**near, "residual": 9e-5, "reason": near["reason"] + "; the state is unstable: 4 negative "
              "mode(s) of the free Hessian, lowest -0.102, so it is near a saddle of the energy, not a minimum"}
    free = {**far, "reason": far["reason"] + "; the sheet has 1977 interior edge(s) without a hinge spring"}
    stalled = {**far, "reason": "best state of all attempts; last: newton: Newton continuation stalled"}
    error = {"status": "error", "error": "SceneError: zero-area face 3", "wall_s": 0}
    both = {**saddle, "reason": free["reason"] + saddle["reason"][len(near["reason"]):]}
    crossed = {**_fold(status="self-intersecting", reason="its layers cross: 3 pairs of triangles"),
               "outcome": "self_intersecting"}
    cases = [near, far, saddle, free, stalled, error, crossed]
    assert [corpus.failure_class(f) for f in cases + [both]] == [
        "time_limit_near", "time_limit_far", "saddle", "free_hinges", "stalled", "error",
        "self_intersecting", "saddle"]
    rows = [{"pattern": "a.svg", "load": "ok", "vertices": 4, "load_s": 0.0,
             "folds": [{**f, "percent": 0.5} for f in cases + [_fold()]]},
            {"pattern": "b.svg", "load": "refused", "error": "PatternError: ...", "load_s": 0.0}]
    out = corpus.run({**corpus.QUICK_CONFIG, "percents": [0.5], "patterns": ["a.svg", "b.svg"]},
                     lambda fn, pts: rows)
    assert out["failure_classes"] == {"free_hinges": 1, "saddle": 1, "time_limit_near": 1,
                                      "time_limit_far": 1, "stalled": 1, "error": 2,
                                      "self_intersecting": 1}
    assert sum(out["failure_classes"].values()) == sum(out["outcomes"].values()) - out["outcomes"]["certified"]


def test_points_go_to_the_workers_largest_sheet_first():
    """`corpus.largest_first` orders by the vertices of each pattern as read; an unreadable one last."""
    import barhinge as bh

    cfg = corpus.QUICK_CONFIG
    pts = corpus.points(cfg) + [{"pattern": "no/such/file.svg"}]
    order = corpus.largest_first(pts)
    assert sorted(order) == list(range(len(pts))) and order[-1] == len(pts) - 1
    sizes = [bh.load(corpus._root() / pts[i]["pattern"]).n_vertices for i in order[:-1]]
    assert sizes == sorted(sizes, reverse=True) and sizes[0] > sizes[-1]
