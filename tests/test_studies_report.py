"""Claim kinds, verdicts and their rendering; quick mode; ``python -m studies status``.

The rendered tables are read back cell by cell, so a verdict printed for the
wrong kind, an outcome count left out or an old result.json that no longer
renders fails here.  ``status`` runs on a throw-away git repository whose
commits are made by the test.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # the fixture is imported as tests.studies_fixture
    sys.path.insert(0, str(ROOT))

from studies.registry import load_study  # noqa: E402
from studies.report import (  # noqa: E402
    RESULT_FORMAT,
    Claim,
    claims_table,
    counts_text,
    kind_counts,
    verdict,
)
from studies.index_page import write_index  # noqa: E402
from studies.runner import main, report_status, run_study  # noqa: E402
from tests import studies_fixture as fx  # noqa: E402


def _rows(table: str) -> dict[str, list[str]]:
    """Cells of a claims table, keyed by claim name (header and rule dropped)."""
    out = {}
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split(" | ")]
        out[cells[0].strip("`")] = cells
    return out


def _claims() -> list[Claim]:
    return [
        Claim.within("acc_ok", 1.001, 1.0, rtol=1e-2, text="a", kind="validation"),
        Claim.at_most("acc_bad", 2.0, 1.0, text="b", kind="verification"),
        Claim.robustness("rob", {"converged": 3, "project_error": 1, "out_of_budget": 2, "crash": 0},
                         acceptable=("converged", "project_error"), text="c"),
        Claim.limitation("gap", 0.31, text="d", reference=1.0),
        Claim.holds("ident", 0.0, True, text="e", kind="identity"),
        Claim.at_least("quick_only", 0.0, 1.0, text="f", kind="validation").not_checked("too coarse"),
    ]


def test_verdicts_per_kind_and_robustness_value_counts_bad_outcomes():
    c = {x.name: x for x in _claims()}
    assert [c[n].verdict for n in c] == ["pass", "fail", "fail", "limitation", "pass", "not checked"]
    assert c["rob"].value == 2.0  # the two out-of-budget runs are not acceptable
    assert Claim.robustness("r", {"converged": 2, "project_error": 1}, acceptable=("converged", "project_error"),
                            text="t").verdict == "pass"
    # a limitation never passes, a not-checked claim is left out of the verdict
    assert verdict([c["acc_ok"], c["gap"], c["quick_only"]]) == "pass"
    assert verdict([c["gap"]]) == "fail"
    assert verdict([c["quick_only"], c["gap"]]) == "not checked"
    assert verdict([c["acc_ok"], c["rob"]]) == "fail"
    counts = kind_counts(_claims())
    assert counts["validation"] == {"pass": 1, "not checked": 1} and counts["verification"] == {"fail": 1}
    assert counts["robustness"] == {"fail": 1} and counts["limitation"] == {"limitation": 1}
    # the former single kind is gone: a claim says whether it validates the model or verifies the method
    with pytest.raises(ValueError, match="kind 'accuracy'"):
        Claim.holds("x", 1.0, True, text="t", kind="accuracy")


def test_claims_table_shows_kind_verdict_outcomes_and_why_not_checked():
    rows = _rows(claims_table([c.to_dict() for c in _claims()]))
    assert rows["acc_ok"][1:2] + rows["acc_ok"][4:5] == ["validation", "PASS"]
    assert rows["acc_bad"][1] == "verification" and rows["acc_bad"][4] == "**FAIL**"
    assert rows["rob"][1] == "robustness" and rows["rob"][4] == "**FAIL**"
    assert rows["rob"][2] == "2 (converged 3, project_error 1, out_of_budget 2, crash 0)"
    assert rows["gap"][1:3] == ["limitation", "0.31"] and rows["gap"][4] == "LIMITATION"
    assert rows["ident"][1] == "identity" and rows["ident"][4] == "PASS"
    assert rows["quick_only"][4] == "not checked" and "too coarse" in rows["quick_only"][5]
    assert counts_text(_claims()) == ("validation 1/1, verification 0/1, robustness 0/1, limitations 1, "
                                      "identities 1/1, not checked 1")


def _old_doc(study: str, passed: bool) -> dict:
    """A result.json written before claims had kinds (studies.result/1 as committed then)."""
    return {"format": RESULT_FORMAT, "study": study, "title": study, "quick": False, "verdict": "pass",
            "claims": [{"name": "x", "value": 1.0, "passed": passed, "text": "t", "relation": "holds",
                        "criterion": "see text"}],
            "provenance": {"git": {"commit": "0" * 40, "dirty": False}, "started_utc": "2026-12-01"}}


def test_index_counts_kinds_and_renders_old_results_without_kind(tmp_path):
    for name, passed in (("old_ok", True), ("old_bad", False)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "result.json").write_text(json.dumps(_old_doc(name, passed)))
    new = _old_doc("new", True)
    new["claims"] = [c.to_dict() for c in _claims() if c.name != "acc_bad"]
    (tmp_path / "new").mkdir()
    (tmp_path / "new" / "result.json").write_text(json.dumps(new))
    index = write_index(tmp_path).read_text()
    # study | verdict | validation | verification | robustness | limitations | identities | performance |
    # unclassified (the old documents' claims of no current kind) | inside noise | not checked | disclosed
    assert "| [old_ok](old_ok/report.md) | PASS | - | - | - | 0 | - | - | 1/1 | 0 | 0 | 0 | full |" in index
    assert "| [old_bad](old_bad/report.md) | **FAIL** | - | - | - | 0 | - | - | 0/1 | 0 | 0 | 0 | full |" in index
    assert "| [new](new/report.md) | **FAIL** | 1/1 | - | 0/1 | 1 | 1/1 | - | - | 0 | 1 | 0 | full |" in index
    # the robustness outcomes, per claim, in the study's table of the index
    assert _rows(index.split("## new")[1].strip().split("\n", 1)[1])["rob"][2] == \
        "2 (converged 3, project_error 1, out_of_budget 2, crash 0)"
    assert _rows(index.split("## old_bad")[1].strip().split("\n", 1)[1])["x"][1] == "unclassified"


def test_quick_undecidable_claims_are_not_checked_in_quick_mode_only(tmp_path, monkeypatch):
    why = "five levels are pre-asymptotic"
    monkeypatch.setattr(fx, "QUICK_UNDECIDABLE", {"order_trapezoid": why, "order_midpoint": why},
                        raising=False)
    study = load_study("tests.studies_fixture")
    planted = {"order_atol": 1e-9}  # both order claims fail at this tolerance
    # the listed claims fail but are not judged in quick mode; the unlisted one is
    quick = run_study(study, quick=True, overrides=planted, out_dir=tmp_path / "q", progress=False)
    by = {c["name"]: c for c in quick["claims"]}
    assert not by["order_trapezoid"]["passed"] and by["order_trapezoid"]["verdict"] == "not checked"
    assert by["order_midpoint"]["why_not_checked"] == why and by["error_ratio"]["verdict"] == "pass"
    assert quick["verdict"] == "pass"
    assert "not checked" in (tmp_path / "q" / "quadrature" / "report.md").read_text()
    # the full configuration judges them
    full = run_study(study, quick=False, overrides=planted, out_dir=tmp_path / "f", progress=False)
    assert full["verdict"] == "fail" and {c["verdict"] for c in full["claims"]} == {"pass", "fail"}
    monkeypatch.setattr(fx, "QUICK_UNDECIDABLE", ["order_trapezoid"])
    with pytest.raises(Exception, match="QUICK_UNDECIDABLE must be a dict"):
        run_study(study, quick=True, out_dir=tmp_path / "x", progress=False)


def test_run_ends_with_a_one_line_summary(tmp_path, capsys):
    args = ["run", "quadrature", "--module", "tests.studies_fixture", "--out", str(tmp_path), "--no-progress",
            "--quick"]
    assert main(args + ["--set", "order_atol=1e-9"]) == 1
    assert capsys.readouterr().out.splitlines()[-1] == (
        "summary: 1 studies: 1 fail; claims: verification 1/3; exit 1")


# --------------------------------------------------------------------------- status


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, text=True,
                          env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
                               "GIT_COMMITTER_EMAIL": "t@t", "PATH": "/usr/bin:/bin"}).stdout.strip()


def _report(repo: Path, study: str, commit: str, dirty: bool) -> None:
    doc = _old_doc(study, True)
    doc["provenance"]["git"] = {"commit": commit, "dirty": dirty}
    (repo / "reports" / study).mkdir(parents=True, exist_ok=True)
    (repo / "reports" / study / "result.json").write_text(json.dumps(doc))


def test_status_flags_dirty_and_stale_reports_from_git_history(tmp_path, capsys):
    repo = tmp_path / "repo"
    (repo / "barhinge").mkdir(parents=True)
    (repo / "barhinge" / "model.py").write_text("x = 1\n")
    (repo / "README.md").write_text("readme\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "code")
    first = _git(repo, "rev-parse", "HEAD")
    _report(repo, "clean_one", first, dirty=False)
    _report(repo, "dirty_one", first, dirty=True)
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "reports")  # committing reports does not make them stale
    (repo / "README.md").write_text("edited\n")  # nor does a change outside the code they depend on
    _git(repo, "commit", "-q", "-am", "docs")
    rows = {r["study"]: r for r in report_status(repo / "reports")}
    assert (rows["clean_one"]["dirty"], rows["clean_one"]["stale"]) == (False, False)
    assert (rows["dirty_one"]["dirty"], rows["dirty_one"]["stale"]) == (True, False)
    assert main(["status", "--out", str(repo / "reports")]) == 1
    out = capsys.readouterr().out
    assert "clean_one: commit " in out and "clean tree, current" in out and "dirty_one" in out
    # reports without a loaded record say which rule judged them
    assert out.count("(no loaded record: any change under barhinge, fem_reference, studies, data, "
                     "pyproject.toml counts)") == 2
    assert rows["clean_one"]["rule"] == "depends"
    _report(repo, "dirty_one", first, dirty=False)
    assert main(["status", "--out", str(repo / "reports")]) == 0
    # a change of the physics code after the run makes both stale
    (repo / "barhinge" / "model.py").write_text("x = 2\n")
    _git(repo, "commit", "-q", "-am", "physics")
    rows = {r["study"]: r for r in report_status(repo / "reports")}
    assert rows["clean_one"]["stale"] and rows["clean_one"]["changed"] == ["barhinge/model.py"]
    assert main(["status", "--out", str(repo / "reports")]) == 1
    assert "STALE: 1 file(s) changed since: barhinge/model.py" in capsys.readouterr().out
    # a commit that is not in the repository is stale, not an error
    _report(repo, "alien", "f" * 40, dirty=False)
    rows = {r["study"]: r for r in report_status(repo / "reports")}
    assert rows["alien"]["stale"] and "not in this repository" in rows["alien"]["problem"]


def test_timing_claims_judge_the_spread_of_repeated_runs():
    # scaling's threaded 10k step over six runs against its 150 ns goal: the spread straddles it
    six = [112.0, 104.0, 130.0, 152.0, 105.0, 98.0]
    c = Claim.timing("step", six, 150.0, text="t")
    assert c.verdict == "inside noise" and c.value == pytest.approx(108.5) and c.kind == "performance"
    assert c.criterion() == "every run <= 150 (min/median/max of 6 runs: 98 / 108.5 / 152)"
    assert Claim.timing("step", six, 160.0, text="t").verdict == "pass"
    assert Claim.timing("step", six, 90.0, text="t").verdict == "fail"
    # a rate: higher is better; a run without a finite figure missed the goal
    assert Claim.timing("rate", [2.0, 3.0, 4.0], 1.0, text="t", higher_is_better=True).verdict == "pass"
    assert Claim.timing("rate", [2.0, float("nan"), 4.0], 1.0, text="t",
                        higher_is_better=True).verdict == "inside noise"
    assert Claim.timing("rate", [0.5, 0.7, 0.9], 1.0, text="t", higher_is_better=True).verdict == "fail"
    # fewer than three runs are not judged; a noisy claim is left out of the study's verdict
    assert Claim.timing("one", [10.0], 150.0, text="t").verdict == "not checked"
    ok = Claim.holds("ok", 0.0, True, text="t", kind="validation")
    assert verdict([ok, c]) == "pass" and verdict([c]) == "not checked"
    # stored and read back, the verdict and the spread survive
    d = json.loads(json.dumps(c.to_dict()))
    assert _rows(claims_table([d]))["step"][4] == "inside noise" and Claim.from_dict(d) == c
    assert counts_text([ok, c]) == "validation 1/1, inside noise 1"
    with pytest.raises(ValueError, match="no runs"):
        Claim.timing("none", [], 1.0, text="t")


def test_disclosures_render_in_the_report_and_count_in_the_index(tmp_path):
    from studies.report import disclosure, write_report_md

    d = disclosure("time_limit_s", "40 s", "10 s: 250 folds; 30 s: 284 folds", "the share of valid folds")
    doc = _old_doc("tuned", True)
    doc["claims"] = [c.to_dict() for c in _claims()]
    doc["result"] = {"disclosures": [d]}
    (tmp_path / "tuned").mkdir()
    (tmp_path / "tuned" / "result.json").write_text(json.dumps(doc))
    text = write_report_md(tmp_path / "tuned", doc, "body").read_text()
    assert "## Settings chosen after seeing a result" in text
    assert "| `time_limit_s` | 40 s | 10 s: 250 folds; 30 s: 284 folds | the share of valid folds |" in text
    assert text.index("## Settings chosen") < text.index("body")
    index = write_index(tmp_path).read_text()
    assert "| - | 0 | 1 | 1 | full |" in index  # performance -, inside noise 0, not checked 1, disclosed 1
    with pytest.raises(ValueError, match="history is empty"):
        disclosure("x", "1", " ", "e")


def test_index_leads_with_every_limitation_largest_first(tmp_path):
    claims = [Claim.limitation("small", -0.02, text="two percent softer", reference=1.0),
              Claim.limitation("large", -1.5, text="one and a half", reference=1.0),
              Claim.limitation("unmeasured", 0.0, text="n").not_checked("quick"),
              Claim.holds("ok", 0.0, True, text="t", kind="validation")]
    other = [Claim.limitation("middle", 0.31, text="a third stiffer"),
             Claim.limitation("count", 50.0, text="folds that cross", reference=300.0, relative=False)]
    for name, cs in (("a", claims), ("b", other)):
        doc = _old_doc(name, True)
        doc["claims"] = [c.to_dict() for c in cs]
        (tmp_path / name).mkdir()
        (tmp_path / name / "result.json").write_text(json.dumps(doc))
    index = write_index(tmp_path).read_text()
    head = index.split("## Claims per study")[0]
    assert index.index("## Where the bar-and-hinge model is off") < index.index("## Claims per study")
    order = [line.split(" | ")[1].strip("`") for line in head.splitlines() if line.startswith("| [")]
    # relative gaps largest first, the unmeasured one left out (no figure), then the other measures
    assert order == ["large", "middle", "small", "count"]
    assert "| [b](b/report.md) | `middle` | 31 % above | 0.31 | - | a third stiffer |" in head
    assert "| [a](a/report.md) | `large` | 150 % below | -1.5 | 1 | one and a half |" in head
    assert "| [b](b/report.md) | `count` | 50 | 300 | folds that cross |" in head.split("Other measured")[1]


def test_no_study_cites_an_issue_number():
    """Reports are rendered from the studies' text: a goal or a reason cites the literature or the
    measurement, never an issue of the project's tracker, which is not in the repository."""
    import re

    pattern = re.compile(r"\bissues?[ -]#?\d+", re.IGNORECASE)
    hits = [f"{p.name}:{i}: {line.strip()}" for p in sorted((ROOT / "studies").glob("*.py"))
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if pattern.search(line)]
    assert not hits, hits


def test_status_names_registered_studies_without_a_shipped_report(tmp_path, capsys, monkeypatch):
    """The shipped folder (reports/ of the working directory, the default) holds one report per
    registered study: a study registered without one is listed and fails the status; another
    folder is judged by what it holds."""
    from studies.registry import discover

    repo = tmp_path / "repo"
    (repo / "barhinge").mkdir(parents=True)
    (repo / "barhinge" / "model.py").write_text("x = 1\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "code")
    names = list(discover())
    for name in names[1:]:
        _report(repo, name, _git(repo, "rev-parse", "HEAD"), dirty=False)
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "reports")
    monkeypatch.chdir(repo)
    assert main(["status"]) == 1
    out = capsys.readouterr().out
    assert f"{names[0]}: registered, NO REPORT" in out
    assert f"1 registered without a report ({names[0]})" in out
    monkeypatch.chdir(tmp_path)  # the same folder, now not the shipped one of the working directory
    assert main(["status", "--out", str(repo / "reports")]) == 0
    assert "NO REPORT" not in capsys.readouterr().out
