"""Fold order: crease groups folded in stages (`Schedule`).

Origami Simulator drives every crease at once; a folder folds in order.  A
`Schedule` is a sequence of stages, each a target fold percent per crease
group; ``barhinge.Scene(mesh, schedule=...)`` folded with `barhinge.fold`
runs them one after the other (`barhinge.solvers.stages.fold_stages`):

* a **group** is a set of creases (mountain or valley pattern edges): a list
  of pattern edge indices, an assignment (``"M"``, ``"V"``: every crease of it)
  or ``"*"`` (every crease in no other group).  A crease in several groups
  belongs to the most specific one: an index list before an assignment before
  ``"*"``; two index lists may not share a crease, and every crease must be in
  some group.  ``"M"``, ``"V"`` and ``"*"`` are groups of their own name
  without being declared.
* a **stage** maps group names to a fold percent in [0, 1]; a group the
  stage does not name keeps its percent of the stage before (0 before the
  first stage).  The target of a crease in a stage is its group's percent
  times its full angle.
* A FOLD file with one frame in ``file_frames`` per stage gives the
  percents crease by crease: a stage's percent of a crease is that frame's
  ``edges_foldAngle`` over the crease's full angle (`Schedule.from_fold`).

Folding a scene with a schedule: `barhinge.solvers.stages`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np

from .errors import PatternError, SceneError, where

#: Group names that need no declaration: the assignments and "every other crease".
BUILTIN = ("M", "V", "*")
#: Tolerance on a FOLD stage angle beyond 0 or the full angle (fraction of the full angle).
_SLACK = 1e-9


def _group_selector(name, sel):
    """A group's selector normalised: ``"M"``, ``"V"``, ``"*"`` or a sorted tuple of edge indices."""
    if isinstance(sel, str):
        if sel not in BUILTIN:
            raise SceneError(f"Schedule: group {name!r} is {sel!r}; a group is a list of crease "
                             "(pattern edge) indices, 'M', 'V' or '*' (every other crease)")
        return sel
    try:
        items = list(sel)
    except TypeError:
        raise SceneError(f"Schedule: group {name!r} must be a list of crease (pattern edge) indices, "
                         f"'M', 'V' or '*', got {sel!r}") from None
    if not items:
        raise SceneError(f"Schedule: group {name!r} has no crease; give it at least one edge index")
    out = []
    for e in items:
        if isinstance(e, bool) or not isinstance(e, (int, np.integer)) or int(e) < 0:
            raise SceneError(f"Schedule: group {name!r}: crease index {e!r} is not an edge index "
                             "(an integer >= 0)")
        out.append(int(e))
    if len(set(out)) != len(out):
        dup = next(e for e in out if out.count(e) > 1)
        raise SceneError(f"Schedule: group {name!r} lists crease {dup} twice; list it once")
    return tuple(sorted(out))


def _pairs(value, what):
    """``value`` (a mapping or a sequence of pairs) as a tuple of pairs; SceneError naming ``what``."""
    items = value.items() if isinstance(value, dict) else value
    try:
        return tuple((a, b) for a, b in items)
    except (TypeError, ValueError):
        raise SceneError(f"Schedule: {what} must be a mapping, got {value!r}") from None


@dataclass(frozen=True)
class Schedule:
    """A fold order: stages, each a fold percent per crease group (module doc).

    Parameters
    ----------
    stages : sequence of mapping
        One mapping per stage, group name -> fold percent (a fraction in
        [0, 1]); a group a stage leaves out keeps its previous percent (0
        before the first stage).  Stored as a tuple of ``(name, percent)``
        tuples per stage.
    groups : mapping, optional
        Group name -> a list of crease (pattern edge) indices, ``"M"``,
        ``"V"`` or ``"*"``.  ``"M"``, ``"V"`` and ``"*"`` need no entry.
        Stored as a tuple of ``(name, selector)`` pairs.
    labels : sequence of str, optional
        A name per stage (frame titles, ``result.info["stages"]``); default
        ``"stage k"``.

    Examples
    --------
    Valleys first, then the mountains:

    >>> Schedule(stages=[{"V": 1.0}, {"M": 1.0}])  # doctest: +SKIP

    Two creases of a flap, then everything else:

    >>> Schedule(stages=[{"flap": 1.0}, {"*": 1.0}], groups={"flap": [3, 7]})  # doctest: +SKIP
    """

    stages: tuple
    groups: tuple = ()
    labels: tuple = ()

    def __post_init__(self):
        norm = []
        for name, sel in _pairs(self.groups, "groups (name -> crease indices, 'M', 'V' or '*')"):
            if not isinstance(name, str) or not name:
                raise SceneError(f"Schedule: group name {name!r} must be a non-empty string")
            if name in BUILTIN and sel != name:
                raise SceneError(f"Schedule: group {name!r} is built in (its own creases); give "
                                 "your group another name")
            if any(name == n for n, _ in norm):
                raise SceneError(f"Schedule: group {name!r} is given twice")
            norm.append((name, _group_selector(name, sel)))
        object.__setattr__(self, "groups", tuple(norm))
        known = {n for n, _ in norm} | set(BUILTIN)
        if isinstance(self.stages, (str, bytes, dict)):
            raise SceneError("Schedule: stages must be a list of mappings group -> percent, e.g. "
                             "[{'V': 1.0}, {'M': 1.0}]")
        stages = []
        for k, stage in enumerate(self.stages, start=1):
            items = _pairs(stage, f"stage {k} (group -> percent)")
            if not items:
                raise SceneError(f"Schedule: stage {k} names no group; give it at least one "
                                 "group -> percent")
            out = []
            for g, p in items:
                if g not in known:
                    raise SceneError(
                        f"Schedule: stage {k} names group {g!r}, which is not defined; add it to "
                        f"groups= or use one of {', '.join(sorted(known))}")
                if any(g == h for h, _ in out):
                    raise SceneError(f"Schedule: stage {k} names group {g!r} twice")
                if isinstance(p, bool) or not isinstance(p, (int, float, np.integer, np.floating)) \
                        or not 0.0 <= float(p) <= 1.0:
                    raise SceneError(
                        f"Schedule: stage {k}: group {g!r} has percent {p!r}; a percent is a fraction "
                        "of the full angle in [0, 1] (1 folds the group fully, 0.5 half way)")
                out.append((g, float(p)))
            stages.append(tuple(out))
        if not stages:
            raise SceneError("Schedule: no stage; give at least one, e.g. [{'V': 1.0}, {'M': 1.0}]")
        object.__setattr__(self, "stages", tuple(stages))
        labels = self.labels
        if isinstance(labels, str) or not all(isinstance(s, str) for s in labels):
            raise SceneError("Schedule: labels must be a list of strings, one per stage")
        labels = tuple(labels)
        if labels and len(labels) != len(stages):
            raise SceneError(f"Schedule: {len(labels)} labels for {len(stages)} stages; give one per "
                             "stage or none")
        object.__setattr__(self, "labels", labels)

    def __len__(self) -> int:
        return len(self.stages)

    def label(self, k: int) -> str:
        """The name of stage ``k`` (0-based): its label, else ``"stage k+1"``."""
        return self.labels[k] if self.labels else f"stage {k + 1}"

    # ---------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        """JSON-ready form: ``{"groups": {...}, "stages": [{group: percent}, ...], "labels": [...]}``."""
        out = {"groups": {n: (s if isinstance(s, str) else list(s)) for n, s in self.groups},
               "stages": [dict(stage) for stage in self.stages]}
        if self.labels:
            out["labels"] = list(self.labels)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Schedule":
        """The schedule of a `to_dict` mapping (``groups`` and ``labels`` optional)."""
        if not isinstance(data, dict) or "stages" not in data:
            raise SceneError("Schedule: a schedule is a mapping with 'stages' (and optionally "
                             "'groups', 'labels'), e.g. {\"stages\": [{\"V\": 1.0}, {\"M\": 1.0}]}")
        unknown = sorted(set(data) - {"stages", "groups", "labels"})
        if unknown:
            raise SceneError(f"Schedule: unknown key {unknown[0]!r}; a schedule has stages, groups "
                             "and labels")
        return cls(stages=data["stages"], groups=data.get("groups", ()), labels=data.get("labels", ()))

    def to_json(self, indent: int | None = 2) -> str:
        """`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> "Schedule":
        """The schedule of `to_json` text."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SceneError(f"Schedule: not JSON ({exc})") from None
        return cls.from_dict(data)

    @classmethod
    def read(cls, path, pattern) -> "Schedule":
        """A schedule from a file: ``.json`` (`to_json`) or ``.fold`` (`from_fold`).

        Parameters
        ----------
        path : str or path-like
        pattern : barhinge.CreasePattern
            The pattern the schedule folds (a FOLD file's angles are fractions
            of its full angles).
        """
        src = os.fspath(path)
        ext = os.path.splitext(src)[1].lower()
        if ext == ".fold":
            return cls.from_fold(src, pattern)
        if ext != ".json":
            raise SceneError(f"{src}: a fold order is a .fold file (one frame per stage) or a .json "
                             f"schedule, not {ext or 'a file without extension'}")
        try:
            with open(src, encoding="utf-8") as fh:
                text = fh.read()
        except OSError as exc:
            raise SceneError(f"{src}: cannot read the schedule ({exc.strerror})") from None
        try:
            return cls.from_json(text)
        except SceneError as exc:
            raise SceneError(f"{src}: {exc}") from None

    @classmethod
    def from_fold(cls, path, pattern) -> "Schedule":
        """The schedule of a FOLD file with one frame per stage in ``file_frames``.

        A stage's percent of crease ``e`` is ``edges_foldAngle[e]`` of that
        frame (degrees; ``frame_inherit`` resolved) over the crease's full
        angle (``pattern.fold_angles[e]``); creases with equal percents in
        every stage share a group (``"g1"``, ``"g2"``, ... of their edge
        indices).  Frame titles become the labels (``"stage k"`` for a frame
        without one, none if no frame has a title).

        Parameters
        ----------
        path : str or path-like
        pattern : barhinge.CreasePattern
            Its edges are the frames' edges (same count, same order); only
            its mountain and valley creases are scheduled.

        Raises
        ------
        PatternError
            No ``file_frames``, a frame without ``edges_foldAngle`` or with
            another edge count, or an angle beyond the crease's full angle or
            of the other sign.
        """
        from .io.fold import MAX_BYTES, load_json, resolve_frame

        src = os.fspath(path)
        data = load_json(src, MAX_BYTES)
        frames = data.get("file_frames") if isinstance(data, dict) else None
        if not isinstance(frames, list) or not frames:
            raise PatternError(f"{where(src)}a fold order needs one frame per stage in file_frames, "
                               "each with edges_foldAngle (degrees); the file has none")
        full = np.asarray(pattern.fold_angles, dtype=np.float64)
        creases = np.flatnonzero(np.isin(np.asarray(pattern.assignments), ("M", "V")))
        rows, labels = [], []
        for k in range(1, len(frames) + 1):
            tag = f"file_frames[{k - 1}] (stage {k})"
            f = resolve_frame(data, k, src)
            deg = f.get("edges_foldAngle")
            if not isinstance(deg, list):
                raise PatternError(f"{where(src, tag)}has no edges_foldAngle; every stage frame "
                                   "gives the fold angle of every edge, in degrees")
            try:
                deg = np.asarray(deg, dtype=np.float64)
            except (TypeError, ValueError):
                raise PatternError(f"{where(src, tag)}edges_foldAngle must be numbers (degrees)") from None
            if deg.shape != (len(full),):
                raise PatternError(
                    f"{where(src, tag)}edges_foldAngle has {deg.size} edges, the pattern "
                    f"{len(full)}; a fold order's frames list the edges of the pattern it folds, "
                    "in its order")
            if not np.isfinite(deg).all():
                raise PatternError(f"{where(src, tag)}edges_foldAngle must be finite")
            pct = np.radians(deg[creases]) / full[creases]
            bad = np.flatnonzero((pct < -_SLACK) | (pct > 1.0 + _SLACK))
            if bad.size:
                e = int(creases[bad[0]])
                raise PatternError(
                    f"{where(src, tag)}crease {e} has fold angle {deg[e]:g} deg, {pct[bad[0]]:.4g} "
                    f"of its full angle {np.degrees(full[e]):g} deg; a stage's angle lies between 0 "
                    "and the full angle, of the same sign")
            rows.append(np.clip(pct, 0.0, 1.0))
            title = f.get("frame_title")
            labels.append(title if isinstance(title, str) and title else "")
        table = np.array(rows).T  # (n_creases, n_stages)
        by_percents = {}
        for i, e in enumerate(creases.tolist()):
            by_percents.setdefault(tuple(table[i].tolist()), []).append(e)
        groups, stages = {}, [{} for _ in rows]
        for j, (vec, edges) in enumerate(by_percents.items(), start=1):
            groups[f"g{j}"] = edges
            for k, p in enumerate(vec):
                stages[k][f"g{j}"] = p
        if any(labels):
            labels = [t or f"stage {k}" for k, t in enumerate(labels, start=1)]
        return cls(stages=stages, groups=groups, labels=labels if any(labels) else ())

    # ------------------------------------------------------- crease percents
    def crease_percents(self, mesh) -> np.ndarray:
        """Fold percent of every edge in every stage, shape (n_stages, n_edges), fractions.

        Mountain and valley creases get their group's percent (carried over
        from the stage before where a stage does not name the group); every
        other edge 0.

        Parameters
        ----------
        mesh : barhinge.CreasePattern
            The pattern or its triangulation (same first edges).

        Raises
        ------
        SceneError
            A group names an edge index the mesh does not have or an edge
            that is no mountain or valley crease, two index groups share a
            crease, or a crease is in no group.
        """
        assign = np.asarray(mesh.assignments)
        n = len(assign)
        fold = np.isin(assign, ("M", "V"))
        first_use = {}
        for k, stage in enumerate(self.stages, start=1):
            for g, _ in stage:
                first_use.setdefault(g, k)
        selectors = dict(self.groups)
        names = list(selectors) + [b for b in BUILTIN if b not in selectors]
        member = np.full(n, -1, dtype=np.int64)  # index in `names` of each crease's group
        rank = np.full(n, 3, dtype=np.int64)  # of that group: 0 index list, 1 assignment, 2 "*"
        for gi, name in enumerate(names):
            if name not in first_use:
                continue
            sel = selectors.get(name, name)
            used = f"group {name!r} (stage {first_use[name]})"
            if isinstance(sel, tuple):
                idx = np.asarray(sel, dtype=np.int64)
                out = idx[idx >= n]
                if out.size:
                    raise SceneError(
                        f"Schedule: {used}: crease {int(out[0])}, but the pattern's edges are "
                        f"0..{n - 1}; crease indices are pattern edge indices")
                not_fold = idx[~fold[idx]]
                if not_fold.size:
                    e = int(not_fold[0])
                    raise SceneError(
                        f"Schedule: {used}: edge {e} is a {assign[e]} edge, not a mountain or valley "
                        "crease; list only M and V edges")
                level = 0
            elif sel == "*":
                idx, level = np.flatnonzero(fold), 2
            else:
                idx, level = np.flatnonzero(assign == sel), 1
            clash = idx[rank[idx] == level]
            if clash.size:
                e = int(clash[0])
                raise SceneError(
                    f"Schedule: {used}: crease {e} is also in group {names[member[e]]!r}; give each "
                    "crease one group")
            take = idx[rank[idx] > level]
            member[take] = gi
            rank[take] = level
        lost = np.flatnonzero(fold & (member < 0))
        if lost.size:
            e = int(lost[0])
            raise SceneError(
                f"Schedule: crease {e} ({assign[e]}) is in no group of a stage; add it to a group, "
                "or fold every other crease with group '*'")
        out = np.zeros((len(self.stages), n))
        now = np.zeros(len(names))
        for k, stage in enumerate(self.stages):
            for g, p in stage:
                now[names.index(g)] = p
            out[k, fold] = now[member[fold]]
        return out


def hinge_percents(model, schedule: Schedule) -> np.ndarray:
    """Fold percent of every hinge of ``model`` in every stage, shape (n_stages, n_hinges).

    Fold hinges take their crease's percent (`Schedule.crease_percents`),
    facet hinges 0 (their target is their rest angle whatever the percent).
    """
    per_edge = schedule.crease_percents(model.scene.mesh)
    return np.where(model.hinge_is_fold[None, :], per_edge[:, model.hinge_edges], 0.0)
