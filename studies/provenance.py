"""Provenance of a study run: code revision, package versions, machine, seeds, loaded files.

The *loaded record* says which files of the repository a run actually used:
every process that computes points calls :func:`track_loads` (an audit hook
that notes each file opened for reading) and reports :func:`loaded_files`
(those files plus the sources of the repository's modules in ``sys.modules``);
:func:`loaded_record` hashes their union for ``result.json``, and
``python -m studies status`` calls the report stale when one of them differs
at HEAD.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable, Iterator

#: Distributions whose versions every result.json records.
PACKAGES = (
    "barhinge",
    "numpy",
    "scipy",
    "numba",
    "scikit-fem",
    "gmsh",
    "meshio",
    "matplotlib",
    "tqdm",
    "dask",
    "distributed",
)

#: Paths listed in ``git.dirty_paths`` at most (the count is always complete).
MAX_DIRTY_PATHS = 20

#: Root of the checkout holding the studies package: "a file of the repository" lies under it.
REPO_ROOT = Path(__file__).resolve().parents[1]

#: Files that every loaded record holds, whatever the run opened (repository-relative).
ALWAYS_LOADED = ("pyproject.toml",)

#: Absolute paths this process opened for reading since :func:`track_loads` (filtered on use).
_opened: set[str] = set()
_tracking = False
#: Nesting depth of :func:`not_inputs` blocks (files opened inside them are not noted).
_paused = 0
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_TRUNC
#: (root, path as seen) -> its repository-relative spelling or None (files do not move in a run).
_relative: dict[tuple[Path, str], str | None] = {}


def _note_open(event: str, args: tuple) -> None:
    """Audit hook: remember the path of every file opened for reading (never raises)."""
    if event != "open" or _paused:
        return
    try:
        path, _mode, flags = args
        if isinstance(path, int) or (flags or 0) & _WRITE_FLAGS:
            return  # a file descriptor, or a file the run writes (an output, not an input)
        _opened.add(os.path.abspath(os.fsdecode(path)))  # the working directory may change later
    except Exception:  # an audit hook that raises would make the open itself fail
        return


def track_loads() -> None:
    """Start noting the files this process opens for reading (once per process).

    Installs :func:`_note_open` with ``sys.addaudithook``; audit hooks cannot be
    removed, so the set of opened files only grows (a process-cumulative
    record, an over-approximation of what one point needs).  Files opened
    before the first call are not seen; modules imported before it are, by
    :func:`loaded_files`.
    """
    global _tracking
    if not _tracking:
        sys.addaudithook(_note_open)
        _tracking = True


@contextlib.contextmanager
def not_inputs() -> Iterator[None]:
    """Files opened inside this block are not noted as loaded (the runner's own bookkeeping).

    Hashing the sources of a study's ``CACHE_DEPENDS`` packages for its
    cache key reads every file of them; noted, they would put the whole of
    ``barhinge`` into every record, and every report would go stale when any
    of its files changes, whatever the study ran.
    """
    global _paused
    _paused += 1
    try:
        yield
    finally:
        _paused -= 1


def loaded_files(root: Path = REPO_ROOT) -> list[str]:
    """Repository files this process has loaded: module sources and files opened for reading.

    Parameters
    ----------
    root : Path
        The repository root; files outside it, inside the interpreter's
        environment (a ``.venv`` in the checkout) or in ``__pycache__`` are
        left out.

    Returns
    -------
    list of str
        Sorted POSIX paths relative to ``root``: the ``__file__`` of every
        module in ``sys.modules`` and every file opened since
        :func:`track_loads`.  Relative paths let a Dask worker in another
        checkout report what the caller's checkout holds.
    """
    root = Path(root).resolve()
    paths = set(_opened)
    for module in list(sys.modules.values()):
        file = getattr(module, "__file__", None)
        if isinstance(file, str):
            paths.add(file)
    out = set()
    for text in paths:
        key = (root, text)
        if key not in _relative:
            _relative[key] = _repository_path(root, text)
        if _relative[key] is not None:
            out.add(_relative[key])
    return sorted(out)


def note_loaded(paths: Iterable[str], root: Path = REPO_ROOT) -> None:
    """Count files another process loaded as loaded by this one.

    A study that computes in interpreters of its own (the scaling study, for
    each point's peak memory) gets their :func:`loaded_files` back and notes
    them here, so that its record holds the code those interpreters ran.

    Parameters
    ----------
    paths : iterable of str
        Paths relative to ``root``, as :func:`loaded_files` gives them.
    root : Path
        The repository root they are relative to.
    """
    if _paused:
        return
    for rel in paths:
        _opened.add(os.path.abspath(Path(root) / rel))


def _repository_path(root: Path, text: str) -> str | None:
    """``text`` relative to ``root`` (POSIX), or None outside it, in the environment, in
    ``__pycache__``, or not a file (an editable install's path-hook entry, a module
    ``__file__`` such as ``__editable__.barhinge-0.1.0.finder.__path_hook__``, names no file)."""
    path = Path(os.path.realpath(text))
    if not path.is_relative_to(root) or "__pycache__" in path.parts or not path.is_file():
        return None
    for env in (sys.prefix, sys.exec_prefix):  # a virtual environment inside the checkout
        if path.is_relative_to(Path(env).resolve()):
            return None
    return path.relative_to(root).as_posix()


def _git_visible(root: Path) -> set[str] | None:
    """Files git tracks or would track under ``root`` (relative to it); None without git."""
    try:
        listing = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=root, capture_output=True, check=True, timeout=60,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return {os.fsdecode(p) for p in listing.split(b"\0") if p}


def sha256_file(path: Path) -> str:
    """SHA-256 hex of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def loaded_record(paths: Iterable[str], root: Path = REPO_ROOT) -> dict[str, str | None]:
    """The ``"loaded"`` record of a run: repository-relative path -> SHA-256 of the file's bytes.

    Parameters
    ----------
    paths : iterable of str
        What the run's processes loaded (:func:`loaded_files` of each, and of
        the points read from the cache).
    root : Path
        The repository root the paths are relative to.

    Returns
    -------
    dict
        Sorted by path; :data:`ALWAYS_LOADED` included where it exists.  Only files git
        tracks or would track count as the repository's (ignored ones, such
        as the point cache and numba's caches, are not code or data of a
        commit); without git every path is kept.  A path that is no longer
        a file maps to None.
    """
    root = Path(root)
    wanted = set(paths)
    visible = _git_visible(root)
    if visible is not None:
        wanted &= visible
    wanted.update(p for p in ALWAYS_LOADED if (root / p).is_file())
    return {p: sha256_file(root / p) if (root / p).is_file() else None for p in sorted(wanted)}


def package_versions(names: tuple[str, ...] = PACKAGES) -> dict[str, str | None]:
    """Return ``{distribution: version}``; ``None`` for one not installed."""
    out: dict[str, str | None] = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_state(repo: Path, exclude: Path | None = None) -> dict[str, Any]:
    """Return the commit, branch and dirty flag of the git checkout at ``repo``.

    Parameters
    ----------
    repo : Path
        A folder inside the checkout.
    exclude : Path, optional
        A folder (the report output) whose changes do not make the tree dirty:
        regenerated reports are the product of the run, not an input.

    Returns
    -------
    dict
        ``commit`` (hex or None), ``branch``, ``dirty`` (bool or None),
        ``dirty_count``, ``dirty_paths`` (at most ``MAX_DIRTY_PATHS``) and,
        when git is unavailable, ``error``.
    """

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=repo, capture_output=True, text=True, check=True, timeout=30
        ).stdout.strip()

    try:
        top = Path(git("rev-parse", "--show-toplevel"))
        commit = git("rev-parse", "HEAD")
        branch = git("rev-parse", "--abbrev-ref", "HEAD")
        spec = ["--", "."]
        if exclude is not None:
            try:
                rel = Path(exclude).resolve().relative_to(top.resolve())
                spec.append(f":(exclude){rel.as_posix()}")
            except ValueError:
                pass  # the output lies outside the checkout: nothing to exclude
        status = subprocess.run(
            ["git", "status", "--porcelain", *spec],
            cwd=top,
            capture_output=True,
            text=True,
            check=True,
            timeout=60,
        ).stdout
    except (OSError, subprocess.SubprocessError) as exc:
        return {"commit": None, "branch": None, "dirty": None, "error": str(exc).strip()[:300]}
    lines = [ln[3:] for ln in status.splitlines() if ln.strip()]
    return {
        "commit": commit,
        "branch": branch,
        "dirty": bool(lines),
        "dirty_count": len(lines),
        "dirty_paths": lines[:MAX_DIRTY_PATHS],
    }


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def machine() -> dict[str, Any]:
    """Describe the machine: platform, processor, Python, CPU counts."""
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "cpu_count": os.cpu_count(),
        "cpu_usable": usable_cpus(),
    }


def find_seeds(config: Any, prefix: str = "") -> dict[str, Any]:
    """Collect every config entry named ``seed`` or ``*_seed`` (dotted paths).

    Examples
    --------
    >>> find_seeds({"seed": 3, "mesh": {"jitter_seed": 7}, "n": 4})
    {'seed': 3, 'mesh.jitter_seed': 7}
    """
    out: dict[str, Any] = {}
    if isinstance(config, dict):
        for key, value in config.items():
            path = f"{prefix}{key}"
            if key == "seed" or str(key).endswith("_seed"):
                out[path] = value
            out.update(find_seeds(value, prefix=f"{path}."))
    elif isinstance(config, (list, tuple)):
        for i, value in enumerate(config):
            out.update(find_seeds(value, prefix=f"{prefix}{i}."))
    return out


def utc_now() -> str:
    """Current UTC time, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def collect(repo: Path, out_dir: Path, config: dict, command: list[str] | None = None) -> dict[str, Any]:
    """Provenance known before the run.

    The runner adds the times, the executor, the cache counts and, once every
    point is in, the ``"loaded"`` record (:func:`loaded_record`).

    Parameters
    ----------
    repo : Path
        A folder inside the git checkout of the code.
    out_dir : Path
        The report output folder (excluded from the dirty check).
    config : dict
        The effective study configuration (searched for seeds).
    command : list of str, optional
        The command line that started the run.
    """
    return {
        "git": git_state(repo, exclude=out_dir),
        "packages": package_versions(),
        "machine": machine(),
        "seeds": find_seeds(config),
        "command": command,
    }
