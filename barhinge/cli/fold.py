"""``barhinge fold PATTERN``: fold a pattern with a chosen solver, print the summary, write the result.

Every option and the output path are checked before the pattern is read, so a
typo costs no folding time.  The solvers' own options reach them through
`SOLVER_KEYWORDS`; an option the chosen solver does not use is refused rather
than ignored.  Ctrl-C (or a solver giving up) still writes the state reached,
kept by the solver's ``callback(x, info)``.
"""

from __future__ import annotations

import inspect
import os
import re
import sys
import time

import numpy as np

from ..errors import BarhingeError, SolverDidNotConvergeError, SolverDivergedError
from ..solvers.stages import STAGE_SOLVERS
from ..solvers import SOLVERS
from . import (EXIT_CODES, EXIT_DIVERGED, EXIT_INTERRUPTED, EXIT_NOT_CONVERGED, EXIT_USAGE,
               fold_exit_status)
from .info import add_pattern_options, load_with_warnings
from .options import number, subcommand

#: Per solver the CLI drives: option (argparse ``dest``) -> the solver's keyword.
#: Every solver here also takes ``callback(x, info)`` (progress bar, state on
#: Ctrl-C).  ``arclength`` follows a load path and the CLI's scene has no loads,
#: so it is not offered.  ``--stages N`` becomes ``first_step = 1 / N``: the
#: first fold-percent continuation increment (later ones adapt).
SOLVER_KEYWORDS = {
    "auto": {"tol": "tol", "max_steps": "max_steps", "no_contact": "contact"},
    "explicit": {"tol": "tol", "max_steps": "max_steps", "check_every": "check_every",
                 "parallel": "parallel"},
    "newton": {"tol": "tol", "stages": "first_step"},
    "relax": {"tol": "tol", "max_steps": "max_steps"},
}
#: Solvers that integrate in time with the preset's step: ``--dt-factor`` applies
#: (it sets `barhinge.stiffness.presets.OrigamiSimulator.dt_factor`).
TIME_STEPPING = ("auto", "explicit")
#: The CLI flag of each option ``dest``.
FLAGS = {"tol": "--tol", "max_steps": "--max-steps", "check_every": "--check-every",
         "parallel": "--parallel", "stages": "--stages", "dt_factor": "--dt-factor",
         "no_contact": "--no-contact"}
#: Value given to a solver keyword from the option's value.
_CONVERT = {"first_step": lambda stages: 1.0 / stages, "contact": lambda off: "off"}

#: Output formats that hold a fold sequence (`barhinge.solvers.sequence.fold_sequence`) and its default length.
SEQUENCE_FORMATS = (".fold", ".html", ".pvd")
DEFAULT_FRAMES = 11

CHOICES = tuple(s for s in SOLVERS if s in SOLVER_KEYWORDS)
#: ``--panels`` (`barhinge.stiffness.physical.PANEL_MODELS`).
PANEL_CHOICES = ("filipov", "continuum")
#: The material options (``dest``) and their flags: any of them makes the sheet physical.
MATERIAL_FLAGS = {"E": "--E", "nu": "--nu", "t": "--t", "crease_length_scale": "--crease-length-scale",
                  "panels": "--panels"}
DEFAULT_SOLVER = "auto"
DEFAULT_PERCENT = 0.6


def solver_parameters(name: str) -> dict:
    """Keyword parameters (name -> `inspect.Parameter`) of solver ``name``.

    A registry entry that forwards ``**options`` to the model-units iteration of its
    module (``newton.solve`` and ``relax.solve`` to their ``iterate``) is read through it.
    """
    fn = SOLVERS[name]
    params = dict(inspect.signature(fn).parameters)
    if any(p.kind is p.VAR_KEYWORD for p in params.values()):
        inner = getattr(inspect.getmodule(fn), "iterate", None)
        if inner is not None:
            params.update(inspect.signature(inner).parameters)
    return {k: p for k, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}


def _percent_hint(value: float):
    return f"did you mean {value / 100:g}? (the fold percent is a fraction)" if 1 < value <= 100 else None


def _uses(solver: str, dest: str) -> bool:
    """Whether ``solver`` uses the CLI option ``dest`` (a solver keyword, or the preset's dt)."""
    return dest in SOLVER_KEYWORDS[solver] or (dest == "dt_factor" and solver in TIME_STEPPING)


def _used_by(dest: str) -> str:
    """The solvers on offer that use option ``dest``, for its help text."""
    return ", ".join(s for s in CHOICES if _uses(s, dest))


def add_material_options(p) -> None:
    """The material options of a physical sheet (`MATERIAL_FLAGS`, read by `fold_stiffness`)."""
    m = p.add_argument_group("material (a physical sheet: barhinge.PhysicalStiffness instead of "
                             "Origami Simulator's preset; give --E, --t and --crease-length-scale)")
    m.add_argument("--E", type=number(float, 0.0, lo_open=True), default=None, metavar="E",
                   help="Young's modulus (force / length^2, the pattern's length unit)")
    m.add_argument("--nu", type=number(float, 0.0, 0.5, hi_open=True), default=None, metavar="NU",
                   help="Poisson ratio, 0 <= NU < 0.5 (default 0.3)")
    m.add_argument("--t", type=number(float, 0.0, lo_open=True), default=None, metavar="T",
                   help="sheet thickness (length)")
    m.add_argument("--crease-length-scale", type=number(float, 0.0, lo_open=True), default=None,
                   metavar="L", help="L*: a crease of length l gets the hinge stiffness l D / L*")
    m.add_argument("--panels", choices=PANEL_CHOICES, default=None,
                   help="panel model of the physical sheet: filipov (bars and facet hinges, the "
                        "default) or continuum (constant-strain membranes and plate bending)")


def add_parser(sub):
    p = subcommand(
        sub, "fold", "fold a crease pattern and write the folded shape",
        ("Triangulate a crease pattern (.fold or Origami Simulator .svg), fold it with "
         "Origami Simulator's parameters, print a one-screen summary and optionally write "
         "the result (.fold with its folded frames, .html a page that shows the fold in "
         "the browser, .pvd a ParaView time series, .vtu/.xdmf with strain and fold-angle "
         "fields, .obj, .stl). Every option and the output path are checked before the "
         "pattern is read; an option the chosen solver does not use is refused. Ctrl-C "
         "stops the fold and writes the state reached."),
        EXIT_CODES)
    p.add_argument("pattern", help="crease pattern file (.fold or .svg)")
    p.add_argument("--percent", type=number(float, 0.0, 1.0, hint=_percent_hint), default=None,
                   metavar="P", help="fold percent, 0 <= P <= 1: creases are driven to this "
                                     f"fraction of their full angle (default {DEFAULT_PERCENT})")
    p.add_argument("--order", metavar="SPEC",
                   help="fold in stages (barhinge.schedule): SPEC is a .fold file with one frame "
                        "per stage in file_frames (each stage's edges_foldAngle over the crease's "
                        "full angle is its percent) or a .json schedule ({\"stages\": [{\"V\": 1}, "
                        "{\"M\": 1}], \"groups\": {NAME: [edge, ...]}}); each stage folds from "
                        "the state before; --solver " + ", ".join(STAGE_SOLVERS) + "; not with "
                        "--percent; .fold/.html/.pvd output: one frame per stage")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="write the result here (.fold, .html, .pvd, .vtu, .xdmf, .obj, .stl); the folder "
                        "must exist")
    p.add_argument("--frames", type=number(int, 1, 1000), default=None, metavar="N",
                   help=f"{', '.join(SEQUENCE_FORMATS)} output: the fold sequence, equilibria at N fold "
                        "percents from 0 to P (Newton from the folded state), 1 <= N <= 1000; 1: the "
                        f"final state only (default {DEFAULT_FRAMES})")
    described = {"explicit": "Origami Simulator's damped dynamics",
                 "newton": "exact Hessians with fold-percent continuation",
                 "relax": "FIRE relaxation to the static state",
                 "auto": "the default path for hard patterns"}
    p.add_argument("--solver", choices=CHOICES, default=DEFAULT_SOLVER,
                   help="; ".join(f"{s}: {described[s]}" for s in CHOICES) + f" (default {DEFAULT_SOLVER})")
    p.add_argument("--tol", type=number(float, 0.0, 1.0, lo_open=True, hi_open=True), default=None,
                   help=f"{_used_by('tol')}: relative residual tolerance, 0 < TOL < 1 (explicit: "
                        "also the relative kinetic energy); default the solver's (explicit 1e-6, "
                        "newton and relax 1e-10)")
    p.add_argument("--max-steps", type=number(int, 1, 10**9), default=None, metavar="N",
                   help=f"{_used_by('max_steps')}: step limit, 1 <= N <= 1e9; default the "
                        "solver's (explicit 100000, relax 200000)")
    p.add_argument("--check-every", type=number(int, 1, 10**6), default=None, metavar="K",
                   help=f"{_used_by('check_every')}: steps between convergence checks, "
                        "1 <= K <= 1e6 (default 100)")
    p.add_argument("--dt-factor", type=number(float, 0.0, 10.0, lo_open=True), default=None,
                   metavar="F",
                   help=f"{_used_by('dt_factor')}: time step factor of the preset, 0 < F <= 10 "
                        "(dt = F / (2 pi f_max); default 0.9); lower it if the fold diverges")
    p.add_argument("--stages", type=number(int, 1, 1000), default=None, metavar="N",
                   help=f"{_used_by('stages')}: first fold-percent continuation step 1/N of the "
                        "way, 1 <= N <= 1000 (later steps adapt); default 1")
    p.add_argument("--parallel", action="store_true", help=f"{_used_by('parallel')}: numba threads")
    p.add_argument("--no-contact", action="store_true",
                   help=f"{_used_by('no_contact')}: no contact added by need (where the fold's "
                        "layers cross, return that equilibrium, exit 4, as Origami Simulator "
                        "shows it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_material_options(p)
    add_pattern_options(p)
    p.set_defaults(run=run, parser=p)
    return p


def solver_options(args) -> dict:
    """The solver keywords from ``args``; refuse (exit 2) options the solver does not use."""
    table = SOLVER_KEYWORDS[args.solver]
    given = {dest: getattr(args, dest) for dest in FLAGS if getattr(args, dest) not in (None, False)}
    unused = [FLAGS[d] for d in given if not _uses(args.solver, d)]
    if unused:
        usable = [FLAGS[d] for d in FLAGS if _uses(args.solver, d)]
        args.parser.error(f"{', '.join(unused)}: not used by --solver {args.solver} "
                          f"(its options: {', '.join(usable)})")
    out = {}
    for dest, value in given.items():
        if dest in table:
            key = table[dest]
            out[key] = _CONVERT.get(key, lambda v: v)(value)
    return out


class StateKeeper:
    """A solver's ``callback(x, info)``: keeps the latest state and draws the progress bar.

    Parameters
    ----------
    model : barhinge.Model
        The model being solved; its rest positions are the state before the
        first callback.
    progress : bool
        Draw a tqdm bar on stderr with the residual.
    total : int or None
        Step limit shown by the bar.
    """

    def __init__(self, model, progress: bool, total: int | None):
        self.model = model
        self.x = model.x0.copy()
        self.step = 0
        self.t = None  # continuation factor of the latest state (None: at the target)
        self.hinge_state = None
        self.kinetic = 0.0
        self.history = {"step": [], "residual": []}
        self.t0 = time.perf_counter()
        self.bar = None
        if progress:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="step", leave=False)

    def __call__(self, x, info):
        self.x = np.array(x, dtype=np.float64)
        self.step = int(info.get("step", info.get("iteration", self.step)))
        self.t = info.get("t")
        hs = info.get("hinge_state")
        self.hinge_state = None if hs is None else np.array(hs, dtype=np.float64)
        self.kinetic = float(info.get("kinetic", 0.0))
        residual = float(info.get("residual", np.nan))
        self.history["step"].append(self.step)
        self.history["residual"].append(residual)
        if self.bar is not None:  # tqdm redraws at most every 0.1 s; the first state at once
            self.bar.set_postfix(residual=f"{residual:.2e}", refresh=len(self.history["step"]) == 1)
            self.bar.update(max(0, self.step - self.bar.n))

    def close(self):
        if self.bar is not None:
            self.bar.close()

    def result(self, solver: str, reason: str, tol: float | None = None):
        """A `Result` of the latest state, ``info["stopped"] = reason``.

        Its fold percent is the one reached: ``t`` times the target for a
        continuation solver stopped at factor ``t``.  Its certificate is judged
        at ``tol`` (the ``--tol`` given, else the certificate's default): an
        interrupted state that is an equilibrium to ``tol`` is certified.
        """
        from ..result.result import build_result

        m = self.model
        if self.t is not None:
            m.set_percent(float(self.t) * m.percent)
        if self.hinge_state is not None:
            m.hinge_state = self.hinge_state
        else:
            m.track(self.x)
        return build_result(m, self.x, history=self.history, steps=self.step,
                            wall_time=time.perf_counter() - self.t0, converged=False, solver=solver,
                            kinetic=self.kinetic, info={"stopped": reason}, tol=tol)


def cli_message(text: str) -> str:
    """A solver's message in the CLI's terms: option names as flags, solvers as ``--solver``.

    Keywords with a flag become the flag (``dt_factor`` -> ``--dt-factor``,
    ``first_step`` -> ``--stages``); other solver keywords are marked as
    options of the Python API only, so the message never suggests a flag the
    command line does not have.
    """
    def solver(m):
        names = [n for n in (m.group(1), m.group(2)) if n]
        if all(n in CHOICES for n in names):
            return " or ".join(f"--solver {n}" for n in names)
        return m.group(0)

    text = re.sub(r"\bthe (\w+)(?: or (\w+))? solvers?\b", solver, text)
    text = re.sub(r"\b(?:a )?smaller first_step\b", "more --stages", text)
    stages = " or ".join(f"--solver {s}" for s in CHOICES if _uses(s, "stages"))
    text = text.replace("(percent continuation)", f"({stages} with --stages N)")
    flags = {"tol": "--tol", "max_steps": "--max-steps", "check_every": "--check-every",
             "first_step": "--stages", "dt_factor": "--dt-factor"}
    python_only = set().union(*(solver_parameters(s) for s in CHOICES)) - set(flags)

    def word(m):
        name = m.group(0)
        if name in flags:
            return flags[name]
        return f"{name} (Python API only)" if name in python_only else name

    return re.sub(r"(?<![-\w/.])(?:tol|[a-z]+(?:_[a-z]+)+)\b(?![./])", word, text)


def sequence_frames(args) -> int:
    """Frames of the fold sequence to write: ``--frames`` (default `DEFAULT_FRAMES`) for
    `SEQUENCE_FORMATS`, else 1; refuse (exit 2) ``--frames`` for another output or with
    ``--order`` (whose frames are its stages)."""
    ext = os.path.splitext(args.output or "")[1].lower()
    if args.order is not None:
        if args.frames is not None:
            args.parser.error("--frames: with --order the frames are the stages (one per stage)")
        return 1
    if ext in SEQUENCE_FORMATS:
        return DEFAULT_FRAMES if args.frames is None else args.frames
    if args.frames is not None:
        args.parser.error(f"--frames: only {', '.join(SEQUENCE_FORMATS)} outputs hold a fold sequence"
                          + (f", not {ext}" if ext else " (give -o OUT)"))
    return 1


def fold_stiffness(args):
    """The preset of the CLI's scene: `barhinge.PhysicalStiffness` when any material option is
    given (then --E, --t and --crease-length-scale are required; --nu defaults to 0.3,
    --panels to filipov), else Origami Simulator's; --dt-factor goes to either."""
    from ..stiffness.physical import PhysicalStiffness
    from ..stiffness.presets import OrigamiSimulator

    extra = {} if args.dt_factor is None else {"dt_factor": args.dt_factor}
    given = [f for d, f in MATERIAL_FLAGS.items() if getattr(args, d) is not None]
    if not given:
        return OrigamiSimulator(**extra)
    missing = [MATERIAL_FLAGS[d] for d in ("E", "t", "crease_length_scale") if getattr(args, d) is None]
    if missing:
        args.parser.error(f"{given[0]}: a physical sheet also needs {', '.join(missing)}")
    return PhysicalStiffness(E=args.E, nu=0.3 if args.nu is None else args.nu, t=args.t,
                             crease_length_scale=args.crease_length_scale,
                             panels=args.panels or "filipov", **extra)


def run(args) -> int:
    from ..solvers.sequence import fold_sequence
    from ..io.html import frames_note
    from ..io import check_save_path, save
    from ..meshing import triangulate
    from ..model.bar_hinge import Model
    from ..result.result import Result
    from ..scene import Scene
    from ..schedule import Schedule
    from ..solve import fold

    options = solver_options(args)  # exits 2 on an option the solver does not use
    n_frames = sequence_frames(args)
    if args.order is not None:
        if args.percent is not None:
            args.parser.error("--percent: with --order each stage gives its own percents")
        if args.solver not in STAGE_SOLVERS:
            args.parser.error(f"--order: --solver {args.solver} cannot start a stage from the state "
                              f"before; use --solver {' or '.join(STAGE_SOLVERS)}")
    percent = DEFAULT_PERCENT if args.percent is None else args.percent
    try:
        if args.output:
            check_save_path(args.output, Result)
        pattern, warns = load_with_warnings(args, args.pattern)
        for w in warns:
            print(f"warning: {w}", file=sys.stderr)
        mesh = pattern if pattern.is_triangulated else triangulate(pattern)
        stiffness = fold_stiffness(args)
        schedule = None if args.order is None else Schedule.read(args.order, pattern)
        model = Model(Scene(mesh, stiffness=stiffness, percent=percent, schedule=schedule))
        params = solver_parameters(args.solver)
        total = options.get("max_steps", getattr(params.get("max_steps"), "default", None))
        print(f"folding {args.pattern} with --solver {args.solver} (Ctrl-C stops and writes the "
              "state reached)", file=sys.stderr, flush=True)
        keeper = StateKeeper(model, not args.no_progress, total if isinstance(total, int) else None)
        status = None
        try:
            result = fold(model, solver=args.solver, callback=keeper, **options)
        except KeyboardInterrupt:
            status = EXIT_INTERRUPTED
            result = keeper.result(args.solver, f"interrupted by Ctrl-C at step {keeper.step}",
                                   options.get("tol"))
        except SolverDivergedError as exc:
            print(f"error: {cli_message(str(exc))}", file=sys.stderr)
            if args.output:
                print(f"nothing written to {args.output}", file=sys.stderr)
            return EXIT_DIVERGED
        except SolverDidNotConvergeError as exc:
            status = EXIT_NOT_CONVERGED
            print(f"not converged: {cli_message(str(exc))}", file=sys.stderr)
            result = keeper.result(args.solver, f"the solver gave up at step {keeper.step}",
                                   options.get("tol"))
        finally:
            keeper.close()
        print(f"pattern           {args.pattern}")
        print(result.summary())
        if "stopped" in result.info:
            print(f"stopped           {result.info['stopped']}")
        for k, stage in enumerate(result.info.get("stages", ()), start=1):
            print(f"stage {k} of {len(schedule)}".ljust(18) + f"{stage['label']}: "
                  f"{stage['certificate'].status}, residual {stage['residual']:.2e}, "
                  f"{stage['time_s']:.2f} s")
        if args.output:
            if status is None and n_frames > 1:
                fold_sequence(model, result, n_frames)
                result.info["frames_asked"] = n_frames  # the page tells asked and written apart
                if frames_note(result.frames, n_frames):
                    print(f"frames            {frames_note(result.frames, n_frames)}")
            save(result, args.output)
            print(f"written           {args.output}" + (" (the state reached)" if status else ""))
        elif status is not None:
            print("written           nothing (no -o OUT)")
    except BarhingeError as exc:
        print(f"error: {cli_message(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    if status is not None:
        return status
    return fold_exit_status(result)
