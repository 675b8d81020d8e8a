"""Only what a run loaded makes its report stale.

Each test builds a throw-away git repository holding a copy of the working
tree's ``barhinge/``, ``studies/`` and ``fem_reference/``, one crease pattern
under ``data/`` and a probe study whose point function imports a helper
module and reads that pattern, commits it and runs ``python -m studies`` in
it (a subprocess, so that what the run loads is not mixed with what this
test process has imported).  The loaded record in result.json is then
checked against the files' bytes, against the modules a fresh interpreter
loads for the same work, and against ``status`` after commits that change
a loaded file, an unloaded one, or remove a loaded one.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from studies.runner import main  # noqa: E402
from studies.staleness import report_status  # noqa: E402

PATTERN = "barhinge/examples/patterns/origami-simulator/assets/SimpleFolds/simpleVertex.svg"
#: A module no part of the probe run imports (a CLI subcommand, loaded by name only by the CLI).
UNLOADED = "barhinge/cli/info.py"
N_POINTS = 3

PROBE_STUDY = f'''"""Probe study: each point loads a helper module and reads a crease pattern."""

import sys
from pathlib import Path

from studies.report import Claim, write_report_md

NAME = "probe"
CACHE_DEPENDS = ("barhinge",)  # its cache key reads every source of barhinge; its record must not
CONFIG = {{"n": {N_POINTS}}}
QUICK_CONFIG = CONFIG
PATTERN = Path(__file__).resolve().parent / "{PATTERN}"


def count_point(point):
    import probe_helper  # only where a point is computed

    import barhinge as bh

    pattern = bh.load(PATTERN)
    return {{"k": point["k"], "vertices": pattern.n_vertices, "scaled": probe_helper.SCALE * point["k"]}}


def run(config, map_points):
    rows = map_points(count_point, [{{"k": k}} for k in range(config["n"])])
    return {{
        "rows": rows,
        "helper_in_main": "probe_helper" in sys.modules,
        "claims": [Claim.holds("same_pattern", 0.0, len({{r["vertices"] for r in rows}}) == 1,
                               text="every point read the same pattern", kind="identity")],
    }}


def report(doc, out_dir):
    write_report_md(out_dir, doc, "probe", [])
'''

#: A second study, discovered beside the probe but not run: nothing of it may reach the probe's record.
OTHER_STUDY = PROBE_STUDY.replace('NAME = "probe"', 'NAME = "other"').replace("probe_helper", "other_helper")

GIT_ENV = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t", "PATH": os.environ.get("PATH", "/usr/bin:/bin")}


def git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, text=True,
                          env=GIT_ENV).stdout.strip()


def commit_change(repo: Path, rel: str, text: str | None) -> None:
    """Commit a new content of ``rel`` (None: remove it)."""
    if text is None:
        git(repo, "rm", "-q", rel)
    else:
        (repo / rel).write_text(text)
        git(repo, "add", rel)
    git(repo, "commit", "-q", "-m", f"change {rel}")


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def repo(tmp_path) -> Path:
    repo = tmp_path / "repo"
    skip = shutil.ignore_patterns("__pycache__", "*.pyc")
    for folder in ("barhinge", "studies", "fem_reference"):
        shutil.copytree(ROOT / folder, repo / folder, ignore=skip)
    for rel in ("pyproject.toml", ".gitignore", PATTERN):
        (repo / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / rel, repo / rel)
    (repo / "probe_study.py").write_text(PROBE_STUDY)
    (repo / "probe_helper.py").write_text("SCALE = 2.0\n")
    (repo / "other_study.py").write_text(OTHER_STUDY)
    (repo / "other_helper.py").write_text("SCALE = 3.0\n")
    git(repo, "init", "-q")
    git(repo, "add", ".")
    git(repo, "commit", "-q", "-m", "probe repository")
    return repo


def run_probe(repo: Path, out: str, *extra: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the copy, not this checkout
    cmd = [sys.executable, "-m", "studies", "run", "probe", "--module", "probe_study",
           "--module", "other_study", "--out", out, "--no-progress", *extra]
    done = subprocess.run(cmd, cwd=repo, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads((repo / out / "probe" / "result.json").read_text())


def fresh_interpreter_modules(repo: Path) -> set[str]:
    """Repository files in ``sys.modules`` of a fresh interpreter that does the probe run's work."""
    code = (
        "import sys, json\nfrom pathlib import Path\n"
        "import studies.runner\nimport probe_study\nprobe_study.count_point({'k': 1})\n"
        "root = Path.cwd().resolve()\n"
        "files = {Path(m.__file__).resolve() for m in list(sys.modules.values())"
        " if isinstance(getattr(m, '__file__', None), str)}\n"
        "print(json.dumps(sorted(f.relative_to(root).as_posix() for f in files"
        " if f.is_relative_to(root))))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", code], cwd=repo, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stdout))


def test_the_record_holds_what_the_run_loaded_and_only_that_stales_it(repo, capsys):
    doc = run_probe(repo, "reports")
    assert doc["verdict"] == "pass" and doc["result"]["helper_in_main"] is True  # serial: points ran here
    loaded = doc["provenance"]["loaded"]
    assert doc["provenance"]["git"]["dirty"] is False

    # (a) the study module, the modules it imported, the data file it opened, pyproject.toml,
    # each with the SHA-256 of its bytes
    for rel in ("probe_study.py", "probe_helper.py", "barhinge/__init__.py", "barhinge/io/svg.py",
                "studies/report.py", "studies/runner.py", PATTERN, "pyproject.toml"):
        assert rel in loaded, rel
    assert all(digest == sha256(repo / rel) for rel, digest in loaded.items())
    # every module a fresh interpreter loads for the same work is there
    modules = fresh_interpreter_modules(repo)
    assert "probe_helper.py" in modules and UNLOADED not in modules
    assert modules <= set(loaded), sorted(modules - set(loaded))
    # only files of the commit: nothing from the point cache, __pycache__ or the report folder
    tracked = set(git(repo, "ls-files").splitlines())
    assert set(loaded) <= tracked

    # nothing of what the command line's process imported for other work: the shipped
    # studies and the second study module (imported by discovery), the second study's
    # helper, the `check` subcommand's parser (barhinge's command line and its writers)
    for rel in ("other_study.py", "other_helper.py", "studies/corpus.py", "studies/crosscheck/cli.py",
                "barhinge/cli/__init__.py", "barhinge/io/html.py"):
        assert rel not in loaded, rel

    # (b) a module the run did not load is not recorded, and changing it leaves the report current
    assert UNLOADED not in loaded
    commit_change(repo, UNLOADED, (repo / UNLOADED).read_text() + "\n# edited\n")
    commit_change(repo, "README.md", "a file outside the record\n")
    [row] = report_status(repo / "reports")
    assert (row["rule"], row["stale"], row["dirty"], row["changed"]) == ("loaded", False, False, [])
    assert main(["status", "--out", str(repo / "reports")]) == 0
    assert "probe: commit " in capsys.readouterr().out

    # changing a recorded file makes it stale, and status names the file
    commit_change(repo, PATTERN, (repo / PATTERN).read_text().replace("<svg", "<svg data-edited='1'", 1))
    [row] = report_status(repo / "reports")
    assert (row["stale"], row["changed"], row["n_changed"]) == (True, [PATTERN], 1)
    assert main(["status", "--out", str(repo / "reports")]) == 1
    assert f"STALE: 1 loaded file(s) differ at HEAD: {PATTERN}" in capsys.readouterr().out
    # a recorded file gone at HEAD is a change too; the working tree does not count, HEAD does
    commit_change(repo, "probe_helper.py", None)
    (repo / "probe_helper.py").write_text("SCALE = 2.0\n")
    [row] = report_status(repo / "reports")
    assert row["changed"] == sorted([PATTERN, "probe_helper.py"])


def test_worker_points_and_cached_points_contribute_their_loaded_files(repo):
    # (c) with --jobs 2 the points run in spawned workers only: the helper and the pattern
    # are loaded there, never in the runner's process, and still reach the record
    jobs = run_probe(repo, "reports", "--jobs", "2")
    assert jobs["provenance"]["executor"].startswith("processes(2")
    assert jobs["result"]["helper_in_main"] is False
    record = jobs["provenance"]["loaded"]
    for rel in ("probe_helper.py", PATTERN, "probe_study.py", "barhinge/io/svg.py"):
        assert record[rel] == sha256(repo / rel), rel
    points = [json.loads(p.read_text()) for p in (repo / "reports" / ".cache" / "probe").glob("*.json")]
    assert len(points) == N_POINTS
    assert all({"probe_helper.py", PATTERN} <= set(p["payload"]["loaded"]) for p in points)

    # (d) a rerun served by the cache computes nothing, loads neither file, keeps the record
    cached = run_probe(repo, "reports")
    assert cached["provenance"]["cache"]["hits"] == N_POINTS and cached["provenance"]["cache"]["computed"] == 0
    assert cached["result"]["helper_in_main"] is False
    assert cached["provenance"]["loaded"] == record


def test_loaded_files_names_only_files_and_takes_what_another_process_noted(tmp_path, monkeypatch):
    """A module ``__file__`` that names no file is left out (an editable install's path-hook
    entry, as a fresh clone's install has it), and `note_loaded` adds another process's list."""
    import types

    from studies import provenance

    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "real.py").write_text("x = 1\n")
    monkeypatch.chdir(tmp_path)  # a relative __file__ resolves against the working directory
    hook = types.ModuleType("__editable___fake_finder")
    hook.__file__ = "__editable__.fake-0.1.0.finder.__path_hook__"
    monkeypatch.setitem(sys.modules, hook.__name__, hook)
    assert hook.__file__ not in provenance.loaded_files(tmp_path)
    provenance.note_loaded(["pkg/real.py"], tmp_path)
    assert "pkg/real.py" in provenance.loaded_files(tmp_path)
