"""Study runner: the command line and the run of one study.

A run of one study goes: configuration (full or quick, with ``--set``
overrides) -> ``study.run(config, map_points)`` where every ``map_points(fn,
points)`` call looks each point up in the per-point cache and sends the missing
ones to the executor (in-process, local processes or a Dask cluster), storing
each result atomically the moment it arrives, with the repository files its
process had loaded -> ``result.json`` (numbers, claims, verdict, provenance
with the hashed ``"loaded"`` record of every process's files) ->
``study.report`` (report.md, figures) -> ``index.md``.  The command line runs
each study in a process of its own (`run_study_isolated`), so that the loaded
record holds what that study ran; the executors live in `studies.executors`,
the staleness verdict of ``status`` in `studies.staleness`.  Killing a run loses
at most the points in flight; rerunning the same command resumes from the
cache and gives the same numbers.
"""

from __future__ import annotations

import argparse
import importlib
import json
import signal
import os
import sys
import threading
import time
import traceback
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Callable, Sequence

from tqdm import tqdm

from studies import provenance
from studies.cache import PointCache, roundtrip, to_jsonable
from studies.executors import make_executor
from studies.index_page import write_index
from studies.staleness import REPORT_DEPENDS, report_status
from studies.registry import Study, StudyError, discover, load_study, sources_digest
from studies.report import (
    FAIL,
    NOT_CHECKED,
    PASS,
    RESULT_FORMAT,
    Claim,
    claim_verdict,
    counts_text,
    read_result,
    verdict,
    write_json,
)

#: Root of the checkout holding the studies package (for the git provenance and the loaded record).
REPO_ROOT = provenance.REPO_ROOT

#: Default output folders of full and quick runs (relative to the working directory).
DEFAULT_OUT = Path("reports")
DEFAULT_QUICK_OUT = Path("build/reports-quick")

#: Name of the cache folder inside the output folder (holds a self-ignoring .gitignore).
CACHE_DIRNAME = ".cache"

# Exit codes of the command line.
EXIT_OK, EXIT_FAILED_VERDICT, EXIT_USAGE, EXIT_STUDY_ERROR = 0, 1, 2, 3


# --------------------------------------------------------------------------- point functions


def function_id(fn: Callable) -> tuple[str, str]:
    """Return ``(module, qualname)`` of a point function importable by name.

    Raises
    ------
    StudyError
        If ``fn`` is a lambda, a closure, a method or lives in ``__main__``:
        worker processes and Dask workers import point functions by name.
    """
    module, qualname = getattr(fn, "__module__", None), getattr(fn, "__qualname__", "")
    ok = module not in (None, "__main__", "__mp_main__") and "<" not in qualname and "." not in qualname
    if ok:
        try:
            ok = getattr(importlib.import_module(module), qualname, None) is fn
        except ImportError:
            ok = False
    if not ok:
        raise StudyError(
            f"point function {fn!r} must be defined at the top level of an importable "
            "module (workers import it by name); move it out of the function/class/__main__"
        )
    return module, qualname


def serial_map(fn: Callable[[dict], dict], points: Sequence[dict]) -> list[dict]:
    """``map_points`` without cache or workers: ``run(config, serial_map)`` is pure.

    Results go through the same JSON round trip as cached ones, so the study
    sees identical values either way.
    """
    return [roundtrip(fn(roundtrip(p))) for p in points]


# --------------------------------------------------------------------------- cached mapping


class CachedMapper:
    """The ``map_points(fn, points)`` a study's ``run`` receives.

    Looks every point up in the cache, computes the missing ones with the
    executor, stores each result atomically as it arrives and returns all
    results in the order of ``points``.  ``loaded`` collects the files every
    point's process had loaded, computed now or read from the cache.
    """

    def __init__(self, study: Study, cache: PointCache, executor, *, fresh: bool = False,
                 progress: bool = True):
        self.study = study
        self.cache = cache
        self.executor = executor
        self.fresh = fresh
        self.progress = progress
        self.n_points = 0
        #: points served from the cache (their wall time is not this run's)
        self.hits = 0
        #: repository-relative paths loaded by the processes of this run's points
        self.loaded: set[str] = set()
        self._digests: dict[str, str] = {}

    def _function_name(self, module: str, qualname: str) -> str:
        # A point function outside the study module versions its cache by its own source.
        if module == self.study.module_name:
            return f"{module}:{qualname}"
        if module not in self._digests:
            self._digests[module] = sources_digest([module])[:16]
        return f"{module}:{qualname}@{self._digests[module]}"

    def __call__(self, fn: Callable[[dict], dict], points: Sequence[dict]) -> list[dict]:
        module, qualname = function_id(fn)
        fname = self._function_name(module, qualname)
        try:
            normal = [roundtrip(p) for p in points]
        except TypeError as exc:
            raise StudyError(f"study {self.study.name!r}: a point is not JSON-serialisable: {exc}") from exc
        results: list[Any] = [None] * len(normal)
        todo: dict[str, list[int]] = {}  # key -> indices (equal points are computed once)
        for i, p in enumerate(normal):
            cached = None if self.fresh else self.cache.load(fname, p)
            if cached is not None:
                results[i] = cached.result
                self.loaded.update(cached.loaded)
                self.hits += 1
            else:
                todo.setdefault(self.cache.key(fname, p), []).append(i)
        self.n_points += len(normal)
        items = [(idx[0], normal[idx[0]]) for idx in todo.values()]
        duplicates = {idx[0]: idx[1:] for idx in todo.values()}
        n_done = len(normal) - sum(len(v) for v in todo.values())
        bar = tqdm(total=len(normal), initial=n_done, desc=f"{self.study.name}:{qualname}",
                   unit="pt", disable=not self.progress, file=sys.stderr, dynamic_ncols=True)
        with bar:
            stream = self.executor.run(module, qualname, items)
            while True:
                try:
                    i, result, elapsed, loaded = next(stream)
                except StopIteration:
                    break
                except Exception as exc:
                    raise StudyError(
                        f"study {self.study.name!r}: {qualname}(point) failed on {self.executor.label} "
                        f"({type(exc).__name__}: {exc}); the points finished before it are "
                        f"cached in {self.cache.root}; fix the cause and rerun to resume"
                    ) from exc
                stored = self.cache.store(fname, normal[i], result, elapsed, loaded)
                self.loaded.update(stored.loaded)
                for j in [i, *duplicates[i]]:
                    results[j] = stored.result
                bar.update(1 + len(duplicates[i]))
        return results


# --------------------------------------------------------------------------- one study


def quick_undecidable(study: Study) -> dict[str, str]:
    """The study's ``QUICK_UNDECIDABLE``: claim name -> why the quick configuration cannot decide it.

    Raises
    ------
    StudyError
        If the attribute is not a dict of strings to strings.
    """
    table = getattr(study.module, "QUICK_UNDECIDABLE", {})
    if not isinstance(table, dict) or not all(isinstance(k, str) and isinstance(v, str) and v
                                              for k, v in table.items()):
        raise StudyError(
            f"study {study.name!r}: QUICK_UNDECIDABLE must be a dict of claim name -> reason "
            "(a non-empty string saying what the quick configuration lacks)"
        )
    return table


def _split_claims(study: Study, raw: Any, quick: bool = False) -> tuple[dict, list[dict]]:
    if not isinstance(raw, dict):
        raise StudyError(f"study {study.name!r}: run() returned a {type(raw).__name__}, not a dict")
    claims = raw.get("claims")
    if not isinstance(claims, (list, tuple)) or not claims or not all(isinstance(c, Claim) for c in claims):
        raise StudyError(
            f"study {study.name!r}: run() must return 'claims', a non-empty list of "
            "studies.report.Claim (a study without a checked claim has no verdict)"
        )
    names = [c.name for c in claims]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise StudyError(f"study {study.name!r}: claim names repeat: {', '.join(dup)}")
    if quick:  # criteria fixed before the run: listed claims are not judged, whatever they measured
        undecidable = quick_undecidable(study)
        claims = [c.not_checked(undecidable[c.name]) if c.name in undecidable and c.checked else c
                  for c in claims]
    result = {k: v for k, v in raw.items() if k != "claims"}
    try:
        result = to_jsonable(result)
    except TypeError as exc:
        raise StudyError(f"study {study.name!r}: run() result is not JSON-serialisable: {exc}") from exc
    return result, [c.to_dict() for c in claims]


def _clear_outputs(study_dir: Path) -> None:
    """Remove the previous run's rendered files so that no stale figure survives."""
    for path in [*study_dir.glob("*.png"), study_dir / "report.md"]:
        path.unlink(missing_ok=True)


def run_study(
    study: Study,
    *,
    quick: bool = False,
    overrides: dict[str, Any] | None = None,
    out_dir: Path | str | None = None,
    cache_dir: Path | str | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    fresh: bool = False,
    progress: bool = True,
    command: list[str] | None = None,
) -> dict:
    """Run one study end to end and write its report folder.

    Parameters
    ----------
    study : Study
        From :func:`studies.registry.discover` or :func:`~studies.registry.load_study`.
    quick : bool
        Use ``QUICK_CONFIG``.
    overrides : dict, optional
        Top-level config entries to replace (``--set``).
    out_dir : path, optional
        Output folder; the study writes ``out_dir/<name>/``.  Defaults to
        ``reports`` (full) or ``build/reports-quick`` (quick).
    cache_dir : path, optional
        Cache root; defaults to ``out_dir/.cache``.  Points live in
        ``cache_dir/<name>/``.
    jobs : int
        Local processes (1 = in this process).
    scheduler : str, optional
        Address of a Dask distributed scheduler.
    fresh : bool
        Ignore cached points (they are recomputed and overwritten).
    progress : bool
        Show the tqdm progress bars on stderr.
    command : list of str, optional
        Command line recorded in the provenance.

    Returns
    -------
    dict
        The document written to ``out_dir/<name>/result.json``; its
        ``provenance.loaded`` maps every repository file that this process
        or a worker loaded for the run (or that a cached point's process had
        loaded), plus ``pyproject.toml``, to the SHA-256 of its bytes.

    Raises
    ------
    StudyError
        On a malformed study, a bad configuration or a failed point.
    """
    provenance.track_loads()
    out = Path(out_dir) if out_dir is not None else (DEFAULT_QUICK_OUT if quick else DEFAULT_OUT)
    config = study.config(quick=quick, overrides=overrides)
    try:
        config = roundtrip(config)
    except TypeError as exc:
        raise StudyError(f"study {study.name!r}: config is not JSON-serialisable: {exc}") from exc
    cache = PointCache(Path(cache_dir or out / CACHE_DIRNAME) / study.name, study.name, study.code_version)
    prov = provenance.collect(REPO_ROOT, out, config, command=command)
    prov["started_utc"] = provenance.utc_now()
    if study.timed and (jobs > 1 or scheduler is not None):
        # a timed study's figures are wall times of single points: workers
        # sharing the cores would measure each other (module doc, TIMED)
        print(f"{study.name}: timed study ({study.timed}): its points run one at a time in this "
              f"process, not with --jobs {jobs}" + (" / --scheduler" if scheduler else ""), file=sys.stderr)
        prov["parallelism_requested"] = {"jobs": jobs, "scheduler": scheduler}
        jobs, scheduler = 1, None
    t0 = time.perf_counter()
    with make_executor(jobs, scheduler) as executor:
        mapper = CachedMapper(study, cache, executor, fresh=fresh, progress=progress)
        raw = study.run(config, mapper)
    prov["wall_time_s"] = time.perf_counter() - t0
    prov["finished_utc"] = provenance.utc_now()
    prov["executor"] = executor.label
    prov["cache"] = {"dir": str(cache.root), "points": mapper.n_points, **cache.stats.to_dict()}
    prov["loaded"] = provenance.loaded_record(mapper.loaded.union(provenance.loaded_files(REPO_ROOT)), REPO_ROOT)
    result, claims = _split_claims(study, raw, quick=quick)
    doc = {
        "format": RESULT_FORMAT,
        "study": study.name,
        "module": study.module_name,
        "title": study.title,
        "quick": quick,
        "config": config,
        "result": result,
        "claims": claims,
        "verdict": verdict(claims),
        "provenance": prov,
    }
    study_dir = out / study.name
    study_dir.mkdir(parents=True, exist_ok=True)
    _clear_outputs(study_dir)
    write_json(study_dir / "result.json", doc)
    render(study, study_dir)
    return doc


#: Seconds an interrupted study's process gets to stop its workers before it is killed.
CHILD_STOP_TIMEOUT_S = 30.0


class ChildTraceback(Exception):
    """The traceback of an exception raised in a study's own process (its ``__cause__``)."""


def _exit_with_parent(parent_pid: int) -> None:
    """Send this process SIGTERM when its parent is gone (polled; a SIGKILLed runner runs no cleanup)."""
    while os.getppid() == parent_pid:
        time.sleep(0.5)
    os.kill(os.getpid(), signal.SIGTERM)


def _run_study_child(module_name: str, options: dict, send, parent_pid: int) -> None:
    """`run_study_isolated`'s child: load the one study module, run it, send the outcome.

    SIGINT is left to the parent, which turns any interruption into a SIGTERM
    of this process; SIGTERM stops the run as in the parent (finished points
    stay cached, workers are stopped).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()
    provenance.track_loads()  # before the study module is imported: its data files count too
    try:
        send.send(("ok", run_study(load_study(module_name), **options), None))
    except KeyboardInterrupt:
        send.send(("interrupted", None, None))
    except Exception as exc:
        send.send(("error", exc, traceback.format_exc()))
    finally:
        send.close()


def run_study_isolated(study: Study, **options: Any) -> dict:
    """`run_study` in a process of its own, so that its loaded record is its own.

    The loaded record (`studies.provenance.loaded_files`) is a union over a
    process's life: every module in ``sys.modules`` and every file opened
    since `studies.provenance.track_loads`.  In the command line's process it
    would hold what every study module imports (``discover`` imports them
    all), what the studies run before this one loaded, their reports read
    back to render them, and the ``check`` subcommand's parser; a report would
    then go stale when code it never ran changes.  A spawned child imports
    only the runner and this study's module, so its record (and that of the
    workers it spawns for ``jobs > 1``) holds the code this study ran.

    An interruption of this process (SIGINT, SIGTERM) is passed to the child
    as SIGTERM and waited for (it stops its workers and keeps the finished
    points), then raised here; a child whose parent is killed stops itself.

    Parameters
    ----------
    study : Study
        The study; its module is imported again, by name, in the child.
    **options
        Keyword arguments of `run_study`.

    Returns
    -------
    dict
        The document `run_study` wrote.

    Raises
    ------
    StudyError
        As `run_study` does (the child's exception is raised here, its
        traceback as the ``__cause__``), or when the child ends without an
        outcome (killed, out of memory).
    """
    ctx = get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_run_study_child, args=(study.module_name, options, send, os.getpid()),
                        name=f"study-{study.name}")
    child.start()
    send.close()  # the child holds the only writing end: its death ends receive.recv()
    try:
        outcome, payload, text = receive.recv()
    except EOFError:
        child.join()
        raise StudyError(f"study {study.name!r}: its process ended without a result (exit code "
                         f"{child.exitcode}; a negative code is the signal that ended it); finished "
                         "points are cached, rerun to resume") from None
    except BaseException:  # interrupted: let the child stop its workers, then stop here
        if child.is_alive():
            child.terminate()
        child.join(CHILD_STOP_TIMEOUT_S)
        if child.is_alive():
            child.kill()
        raise
    finally:
        receive.close()
    child.join()
    if outcome == "error":
        raise payload from ChildTraceback(text)
    if outcome == "interrupted":
        raise Interrupted(signal.SIGTERM)
    return payload


def render(study: Study, study_dir: Path) -> None:
    """Call ``study.report`` on the stored result.json and rebuild the index.

    Raises
    ------
    StudyError
        If there is no result.json or the report writes no report.md.
    """
    path = study_dir / "result.json"
    try:
        doc = read_result(path)
    except FileNotFoundError as exc:
        raise StudyError(f"{path}: no result; run `python -m studies run {study.name}` first") from exc
    except (ValueError, json.JSONDecodeError) as exc:
        raise StudyError(f"{path}: unreadable result ({exc}); rerun the study") from exc
    study.report(doc, study_dir)
    if not (study_dir / "report.md").is_file():
        raise StudyError(f"study {study.name!r}: report() wrote no {study_dir / 'report.md'}")
    write_index(study_dir.parent)


# --------------------------------------------------------------------------- command line


def _parse_set(items: list[str]) -> dict[str, Any]:
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise StudyError(f"--set {item!r}: write KEY=VALUE (VALUE in JSON, e.g. 0.5, [1,2], true)")
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = text  # a bare word is a string
    return out


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m studies`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="python -m studies",
        description="Run the barhinge validation studies and write their reports.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--module", action="append", default=[], metavar="DOTTED",
                       help="also load this study module (e.g. tests.studies_fixture); repeatable")

    p_list = sub.add_parser("list", help="list the studies and their number of points")
    common(p_list)

    p_run = sub.add_parser("run", help="run one study or all of them")
    common(p_run)
    p_run.add_argument("name", help="study name, or 'all'")
    p_run.add_argument("--quick", action="store_true", help="coarse configuration (minutes)")
    p_run.add_argument("--jobs", type=int, default=1, metavar="N", help="local processes (default 1)")
    p_run.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    p_run.add_argument("--out", type=Path, metavar="DIR",
                       help=f"output folder (default {DEFAULT_OUT}/, or {DEFAULT_QUICK_OUT}/ with --quick)")
    p_run.add_argument("--cache-dir", type=Path, metavar="DIR", help="point cache root (default OUT/.cache)")
    p_run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a top-level config entry (VALUE is JSON); one study only")
    p_run.add_argument("--fresh", action="store_true", help="recompute every point, ignoring the cache")
    p_run.add_argument("--no-progress", action="store_true", help="hide the progress bars")

    for name, text in (("report", "re-render report.md and figures from result.json"),
                       ("index", "rebuild OUT/index.md from the result.json files"),
                       ("status", "say which reports are dirty or stale against HEAD (exit 1 if any)")):
        p = sub.add_parser(name, help=text)
        common(p)
        if name == "report":
            p.add_argument("name", help="study name, or 'all'")
        p.add_argument("--quick", action="store_true", help=f"default --out {DEFAULT_QUICK_OUT}/")
        p.add_argument("--out", type=Path, metavar="DIR",
                       help=f"output folder (default {DEFAULT_OUT}/, or {DEFAULT_QUICK_OUT}/ with --quick)")
    from studies.crosscheck.cli import add_check_parser

    add_check_parser(sub)
    return parser


def _out(args: argparse.Namespace) -> Path:
    """The output folder of a command: ``--out`` or the default of its mode."""
    if args.out is not None:
        return Path(args.out)
    return DEFAULT_QUICK_OUT if args.quick else DEFAULT_OUT


def _select(studies: dict[str, Study], name: str) -> list[Study]:
    if name == "all":
        if not studies:
            raise StudyError("no studies are registered (studies.registry.STUDY_MODULES is empty)")
        return list(studies.values())
    if name not in studies:
        known = ", ".join(studies) or "none registered"
        raise StudyError(f"unknown study {name!r}; known: {known} (or pass --module DOTTED)")
    return [studies[name]]


def _cmd_list(studies: dict[str, Study]) -> int:
    if not studies:
        print("no studies registered; add modules to studies.registry.STUDY_MODULES")
        return EXIT_OK
    print(f"{'name':<24} {'points full/quick':>18}  title")
    for s in studies.values():
        full, quick = s.points(s.config()), s.points(s.config(quick=True))
        counts = "-" if full is None else f"{len(full)}/{len(quick)}"
        print(f"{s.name:<24} {counts:>18}  {s.title}")
    return EXIT_OK


def _cmd_run(args: argparse.Namespace, studies: dict[str, Study], argv: list[str]) -> int:
    selected = _select(studies, args.name)
    overrides = _parse_set(args.set)
    if overrides and len(selected) > 1:
        raise StudyError("--set applies to one study; name it instead of 'all'")
    make_executor(args.jobs, args.scheduler)  # validate the combination before any work
    for study in selected:
        study.config(quick=args.quick, overrides=overrides)  # unknown --set keys are usage errors
    status = EXIT_OK
    done: list[dict] = []
    errors: list[str] = []
    for study in selected:
        try:
            doc = run_study_isolated(
                study, quick=args.quick, overrides=overrides, out_dir=_out(args),
                cache_dir=args.cache_dir, jobs=args.jobs, scheduler=args.scheduler,
                fresh=args.fresh, progress=not args.no_progress,
                command=["python", "-m", "studies", *argv],
            )
        except Exception as exc:  # one broken study must not stop 'all'
            print(f"{study.name}: ERROR: {exc}", file=sys.stderr)
            if not isinstance(exc, StudyError):
                traceback.print_exc()
            status = EXIT_STUDY_ERROR
            errors.append(study.name)
            continue
        done.append(doc)
        c = doc["provenance"]["cache"]
        print(
            f"{study.name}: {doc['verdict'].upper()} ({counts_text(doc['claims'])}) -> "
            f"{_out(args) / study.name / 'report.md'}  [{doc['provenance']['wall_time_s']:.1f} s, "
            f"{c['points']} points: {c['hits']} cached, {c['computed']} computed"
            + (f", {c['invalid_recomputed']} invalid files recomputed" if c["invalid_recomputed"] else "")
            + "]"
        )
        for claim in doc["claims"]:
            if claim_verdict(claim) == FAIL:
                print(f"  FAIL {claim['name']} ({claim.get('kind', 'unclassified')}): value {claim['value']!r}, "
                      f"{claim['criterion']}: {claim['text']}")
        if doc["verdict"] == FAIL and status == EXIT_OK:
            status = EXIT_FAILED_VERDICT
    print(run_summary(done, errors, status))
    return status


def run_summary(docs: Sequence[dict], errors: Sequence[str], status: int) -> str:
    """The one-line summary that ends ``run``: studies, claims by kind and verdict, exit status.

    Parameters
    ----------
    docs : sequence of dict
        The result documents of the studies that ran.
    errors : sequence of str
        Names of the studies that could not be run.
    status : int
        The exit status the command returns.
    """
    verdicts = [d["verdict"] for d in docs]
    by = ", ".join(f"{verdicts.count(v)} {v}" for v in (PASS, FAIL, NOT_CHECKED) if verdicts.count(v))
    studies = f"{len(docs) + len(errors)} studies: " + ", ".join(
        x for x in (by, f"{len(errors)} could not run ({', '.join(errors)})" if errors else "") if x)
    claims = counts_text([c for d in docs for c in d["claims"]])
    return f"summary: {studies}; claims: {claims}; exit {status}"


def _cmd_status(args: argparse.Namespace, studies: dict[str, Study]) -> int:
    out = _out(args)
    if not out.is_dir():
        raise StudyError(f"{out}: no such folder; pass --out DIR")
    rows = report_status(out)
    # the shipped folder holds a report per registered study (another, what its runs wrote)
    shipped = out.resolve() == Path(DEFAULT_QUICK_OUT if args.quick else DEFAULT_OUT).resolve()
    missing = [name for name in studies if shipped and name not in {r["study"] for r in rows}]
    for name in missing:
        print(f"{name}: registered, NO REPORT under {out} (run: python -m studies run {name})")
    if not rows and not missing:
        print(f"{out}: no result.json under it")
        return EXIT_OK
    old_rule = f"no loaded record: any change under {', '.join(REPORT_DEPENDS)} counts"
    for r in rows:
        tree = "DIRTY tree" if r["dirty"] else "clean tree"
        where = f"commit {r['commit'][:10]}" if r["commit"] else "no commit"
        shown = ", ".join(r["changed"][:5]) + (", ..." if r["n_changed"] > 5 else "")
        if r["problem"]:
            state = f"STALE: {r['problem']}"
        elif r["rule"] == "loaded":
            state = f"STALE: {r['n_changed']} loaded file(s) differ at HEAD: {shown}" if r["stale"] else "current"
        else:
            state = (f"STALE: {r['n_changed']} file(s) changed since: {shown}" if r["stale"] else "current")
            state += f" ({old_rule})"
        print(f"{r['study']}: {where}, {tree}, {state}")
    bad = [r["study"] for r in rows if r["dirty"] or r["stale"]]
    print(f"status: {len(rows)} reports, {len(bad)} dirty or stale" + (f" ({', '.join(bad)})" if bad else "")
          + (f", {len(missing)} registered without a report ({', '.join(missing)})" if missing else ""))
    return EXIT_FAILED_VERDICT if bad or missing else EXIT_OK


class Interrupted(KeyboardInterrupt):
    """Raised in the runner when it receives SIGTERM (like Ctrl-C for SIGINT)."""

    def __init__(self, signum: int):
        super().__init__(f"signal {signum}")
        self.signum = signum


def _raise_interrupt(signum, frame):
    raise Interrupted(signum)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m studies``; returns the exit code.

    Exit codes: 0 every verdict passed (or was not checked), 1 some claim
    failed (``status``: some report is dirty or stale), 2 bad usage or
    configuration, 3 a study run failed (a point raised, the Dask scheduler
    was unreachable, ...; the other studies of ``all`` still run), 128+N
    interrupted by signal N.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    provenance.track_loads()  # before the studies are imported: their data files count too
    args = build_parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    if args.command == "check":
        from studies.crosscheck.cli import main_check

        return main_check(args)
    try:
        studies = discover(args.module)
        if args.command == "list":
            return _cmd_list(studies)
        if args.command == "run":
            return _cmd_run(args, studies, argv)
        if args.command == "status":
            return _cmd_status(args, studies)
        if args.command == "report":
            for study in _select(studies, args.name):
                render(study, _out(args) / study.name)
            return EXIT_OK
        if not _out(args).is_dir():
            raise StudyError(f"{_out(args)}: no such folder; run a study first or pass --out DIR")
        print(write_index(_out(args)))
        return EXIT_OK
    except StudyError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)
        print("interrupted: finished points are cached; rerun the same command to resume",
              file=sys.stderr)
        return 128 + signum
    finally:
        signal.signal(signal.SIGTERM, previous)
