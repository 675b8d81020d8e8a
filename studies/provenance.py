"""Provenance of a study run: code revision, package versions, machine, seeds."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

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
    """Provenance known before the run (the runner adds times and cache counts).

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
