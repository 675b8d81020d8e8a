"""Where studies are found: the shipped list plus modules named at run time.

A study is a module following the interface described in :mod:`studies`; the
registry imports it, checks the interface once and wraps it in :class:`Study`.
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import inspect
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Iterable

from studies import provenance

#: Dotted module names of the shipped studies, in the order ``run all`` runs them.
#: Adding a study = adding its module and one line here, e.g. "studies.name",
STUDY_MODULES: tuple[str, ...] = (
    # part 1: the flat sheet against the continuum
    "studies.membrane_convergence",
    "studies.bending_convergence",
    "studies.large_deflection",
    # part 2: folding, folded stiffness, solvers, robustness, scale, the corpus
    "studies.fold_kinematics",
    "studies.folded_stiffness",
    "studies.cross_check_study",
    "studies.speed_vs_error",
    "studies.stability",
    "studies.scaling",
    "studies.corpus",
    "studies.contact",
    "studies.sensitivity_check",
    "studies.inverse_design",
)

#: Sources that version a study's point cache unless it sets ``CACHE_DEPENDS``.
DEFAULT_CACHE_DEPENDS: tuple[str, ...] = ("barhinge", "fem_reference")

#: Attributes every study module must define, with what each is for.
REQUIRED = {
    "CONFIG": "the full configuration (a dict)",
    "QUICK_CONFIG": "the coarse configuration used by --quick (a dict)",
    "run": "run(config, map_points) -> dict with the numbers and 'claims'",
    "report": "report(document, out_dir) writing report.md and figures",
}


class StudyError(ValueError):
    """A study is missing, malformed, misconfigured or returned bad data."""


@dataclass(frozen=True)
class Study:
    """One study module, checked against the study interface.

    Attributes
    ----------
    name : str
        Name used on the command line and as the report folder.
    module_name : str
        Dotted module name; workers import the module by this name.
    module : ModuleType
        The imported module.
    """

    name: str
    module_name: str
    module: ModuleType

    @property
    def title(self) -> str:
        """One-line title: ``TITLE`` or the first line of the docstring."""
        title = getattr(self.module, "TITLE", None)
        if title:
            return str(title)
        doc = inspect.getdoc(self.module) or self.name
        return doc.strip().splitlines()[0]

    def config(self, quick: bool = False, overrides: dict[str, Any] | None = None) -> dict:
        """Return a deep copy of ``CONFIG`` or ``QUICK_CONFIG`` with overrides.

        Parameters
        ----------
        quick : bool
            Use ``QUICK_CONFIG``.
        overrides : dict, optional
            Top-level keys to replace; each must already exist in the config.

        Raises
        ------
        StudyError
            If an override names a key the configuration does not have.
        """
        base = copy.deepcopy(self.module.QUICK_CONFIG if quick else self.module.CONFIG)
        for key, value in (overrides or {}).items():
            if key not in base:
                raise StudyError(
                    f"study {self.name!r}: --set {key}=...: no such config key; "
                    f"known keys: {', '.join(sorted(base))}"
                )
            base[key] = value
        return base

    def points(self, config: dict) -> list[dict] | None:
        """Return the study's main sweep ``points(config)``, or None if it has none."""
        if not hasattr(self.module, "points"):
            return None
        pts = list(self.module.points(config))
        for i, p in enumerate(pts):
            if not isinstance(p, dict):
                raise StudyError(
                    f"study {self.name!r}: points(config)[{i}] is a {type(p).__name__}; "
                    "each point must be a dict of JSON-serialisable parameters"
                )
        return pts

    def run(self, config: dict, map_points: Callable[[Callable, list[dict]], list[dict]]) -> dict:
        """Call the module's ``run(config, map_points)``."""
        return self.module.run(config, map_points)

    def report(self, document: dict, out_dir: Path) -> None:
        """Call the module's ``report(document, out_dir)``."""
        self.module.report(document, Path(out_dir))

    @property
    def timed(self) -> str | None:
        """Why the study's points must run one at a time (module attribute ``TIMED``), or None."""
        reason = getattr(self.module, "TIMED", None)
        return str(reason) if reason else None

    @property
    def code_version(self) -> str:
        """SHA-256 over the study module's source and its ``CACHE_DEPENDS``.

        ``CACHE_DEPENDS`` defaults to :data:`DEFAULT_CACHE_DEPENDS`.  Any edit
        of these sources changes the version and so every cache key of the
        study: cached points are never reused across code changes.
        """
        depends = getattr(self.module, "CACHE_DEPENDS", DEFAULT_CACHE_DEPENDS)
        return sources_digest([self.module_name, *depends])


def sources_digest(names: Iterable[str]) -> str:
    """SHA-256 hex over the ``.py`` sources of the named modules or packages."""
    h = hashlib.sha256()
    for name in names:
        with provenance.not_inputs():  # reading a source to version the cache is not running it
            sources = _module_sources(name)
        for rel, data in sources:
            h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
    return h.hexdigest()


def _module_sources(name: str) -> list[tuple[str, bytes]]:
    """Return ``(relative path, bytes)`` of a module's or package's ``.py`` files."""
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        raise StudyError(f"CACHE_DEPENDS names {name!r}, which cannot be imported: {exc}") from exc
    file = getattr(module, "__file__", None)
    if file is None:
        raise StudyError(f"module {name!r} has no source file to version the cache with")
    path = Path(file)
    if path.name == "__init__.py":
        root = path.parent
        files = sorted(root.rglob("*.py"))
        return [(f"{name}/{f.relative_to(root).as_posix()}", f.read_bytes()) for f in files]
    return [(name, path.read_bytes())]


def load_study(module_name: str) -> Study:
    """Import a study module by dotted name and check its interface.

    Raises
    ------
    StudyError
        If the module cannot be imported or lacks part of the interface.
    """
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise StudyError(
            f"study module {module_name!r} cannot be imported ({exc}); give a dotted "
            "name importable from the current directory, e.g. tests.studies_fixture"
        ) from exc
    missing = [f"{attr} ({what})" for attr, what in REQUIRED.items() if not hasattr(module, attr)]
    if missing:
        raise StudyError(f"study module {module_name!r} lacks: {'; '.join(missing)}")
    for attr in ("CONFIG", "QUICK_CONFIG"):
        if not isinstance(getattr(module, attr), dict):
            raise StudyError(f"study module {module_name!r}: {attr} must be a dict")
    name = getattr(module, "NAME", module_name.rsplit(".", 1)[-1])
    return Study(name=str(name), module_name=module_name, module=module)


def discover(extra_modules: Iterable[str] = ()) -> dict[str, Study]:
    """Return the shipped studies plus ``extra_modules``, keyed by name, in order.

    Raises
    ------
    StudyError
        If a module is malformed or two modules claim the same name.
    """
    studies: dict[str, Study] = {}
    for module_name in (*STUDY_MODULES, *extra_modules):
        study = load_study(module_name)
        other = studies.get(study.name)
        if other is not None and other.module_name != module_name:
            raise StudyError(
                f"studies {other.module_name!r} and {module_name!r} both have the name "
                f"{study.name!r}; set NAME in one of them"
            )
        studies[study.name] = study
    return studies
