"""Record (or check) the numbers the restructuring must not change.

Every term's energy, gradient and Hessian at recorded states, and short runs of
every solver, on a fixed set of scenes, written to ``--out`` (an ``.npz``).  Run
once before moving code and once after; ``--check REF`` compares with a
recording and prints the largest difference of each entry.

    python tools/house_record.py --out /tmp/before.npz
    python tools/house_record.py --check /tmp/before.npz
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import barhinge as bh

ROOT = Path(__file__).resolve().parents[1]


def _pattern(name):
    for base in (ROOT / "data" / "patterns", ROOT / "barhinge" / "examples" / "patterns"):
        for p in sorted(base.rglob(name)):
            return bh.load(p)
    raise FileNotFoundError(name)


def scenes():
    """Name -> Scene or model factory of the recorded set."""
    bird = bh.triangulate(_pattern("birdBase.svg"))
    miura = bh.triangulate(bh.patterns.miura(3, 3))
    phys = bh.PhysicalStiffness(E=3e9, nu=0.3, t=1e-3, crease_length_scale=0.05)
    out = {
        "bird_os": lambda: bh.Scene(bird, percent=0.5),
        "bird_os_faces_only": lambda: bh.Scene(bird, terms=("faces",), percent=0.5),
        "bird_os_bars_only": lambda: bh.Scene(bird, terms=("bars",), percent=0.5),
        "bird_os_fold_only": lambda: bh.Scene(bird, terms=("fold_hinges",), percent=0.5),
        "bird_os_facet_only": lambda: bh.Scene(bird, terms=("facet_hinges",), percent=0.5),
        "miura_phys": lambda: bh.Scene(miura, stiffness=phys, percent=0.4),
        "miura_laws": lambda: bh.Scene(miura, percent=0.4, laws={
            "fold_hinges": ("enhanced_linear", {"theta1": 0.6, "theta2": 5.7}), "bars": "ogden"}),
        "miura_laws_other": lambda: bh.Scene(miura, percent=0.6, laws={
            "fold_hinges": "super_linear", "facet_hinges": "enhanced_linear_afem", "bars": "stvenant"}),
        "bird_contact": lambda: bh.Scene(bird, terms=("bars", "fold_hinges", "facet_hinges", "contact"),
                                         thickness=0.5, percent=0.3),
    }
    return out


def states(model, rng):
    x0 = np.asarray(model.x0, dtype=float)
    size = float(np.ptp(x0, axis=0).max())
    yield "rest", x0.copy()
    yield "noise", x0 + 1e-3 * size * rng.standard_normal(x0.shape)


def _record_state(rec, key, model, x, energy=True):
    """Energy per term (unless ``energy`` is False: a model without one), gradient and Hessian
    (CSR arrays, sorted indices) of ``model`` at ``x``, under ``key/``."""
    if energy:
        for t, e in model.energy_terms(x).items():
            rec[f"{key}/energy/{t}"] = np.float64(e)
    rec[f"{key}/gradient"] = model.gradient(x)
    h = model.hessian(x).tocsr()
    h.sort_indices()
    rec[f"{key}/hessian/data"] = h.data
    rec[f"{key}/hessian/indices"] = h.indices.astype(np.int64)
    rec[f"{key}/hessian/indptr"] = h.indptr.astype(np.int64)


def _record_merlin(rec, name, model):
    """Energy (where the model has one), gradient, Hessian and angles of a MERLIN model, at a
    perturbed state (Kresling: seed 7, as first recorded) and, for the reference models, also
    at a large perturbation that folds some hinges far from rest (the laws' stiffening branches)."""
    x0 = np.asarray(model.x0, float)
    size = float(np.ptp(x0, axis=0).max())
    rng = np.random.default_rng(7)
    perturbations = {"": 1e-3 * rng.standard_normal(x0.shape)}
    if name != "merlin_kresling":
        perturbations["/large"] = 0.15 * size * rng.standard_normal(x0.shape)
    for suffix, dx in perturbations.items():
        key = name + suffix
        x = x0 + dx
        _record_state(rec, key, model, x, energy=model.hinge_length_mode == "rest")
        rec[f"{key}/dihedral_angles"] = model.dihedral_angles(x)
        rec[f"{key}/bar_strain"] = model.bar_strain(x)


def record():
    rec = {}
    rng = np.random.default_rng(20261225)
    for name, make in scenes().items():
        scene = make()
        model = bh.Model(scene)
        for sname, x in states(model, rng):
            key = f"{name}/{sname}"
            _record_state(rec, key, model, x)
            rec[f"{key}/fold_angles"] = model.fold_angles(x)
    merlin = {"merlin_kresling": bh.MerlinModel.kresling}
    for ref in sorted((ROOT / "data" / "implicit-reference").glob("*.json")):
        merlin[f"merlin_{ref.stem}"] = lambda ref=ref: bh.MerlinModel.from_reference_json(ref)
    for name, make in merlin.items():
        _record_merlin(rec, name, make())
    runs = {
        "newton": dict(solver="newton"),
        "relax": dict(solver="relax", tol=1e-6, max_steps=20000),
        "explicit": dict(solver="explicit", tol=1e-3, max_steps=20000),
    }
    bird = scenes()["bird_os"]
    for rname, opts in runs.items():
        opts = dict(opts)
        solver = opts.pop("solver")
        try:
            r = bh.fold(bird(), solver=solver, **opts)
        except TypeError as exc:  # an option name this solver does not take
            print(f"{rname}: {exc}", file=sys.stderr)
            raise
        rec[f"run/{rname}/positions"] = np.asarray(r.positions)
    path = bh.path(bh.MerlinModel.kresling(), max_increments=5)
    rec["run/merlin_arclength/positions"] = np.asarray(path.positions[-1])
    rec["run/merlin_arclength/load_factor"] = np.asarray(path.load_factor)
    r = bh.fold(scenes()["miura_laws"](), solver="newton")
    rec["run/newton_laws/positions"] = np.asarray(r.positions)
    r = bh.fold(scenes()["bird_os"]())
    rec["run/auto/positions"] = np.asarray(r.positions)
    rec["run/auto/status"] = np.array(r.certificate.status)
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out")
    ap.add_argument("--check")
    args = ap.parse_args(argv)
    rec = record()
    if args.out:
        np.savez_compressed(args.out, **rec)
        print(f"wrote {len(rec)} entries to {args.out}")
    if args.check:
        ref = dict(np.load(args.check, allow_pickle=False))
        worst = 0.0
        missing = sorted(set(ref) ^ set(rec))
        for k in sorted(set(ref) & set(rec)):
            a, b = ref[k], rec[k]
            if a.dtype.kind in "US":
                d = 0.0 if a == b else np.inf
            elif a.shape != b.shape:
                d = np.inf
            else:
                scale = max(1.0, float(np.max(np.abs(a))) if a.size else 1.0)
                d = float(np.max(np.abs(a - b))) / scale if a.size else 0.0
            if d > 0:
                print(f"{k}: max relative difference {d:.3e}")
            worst = max(worst, d)
        print(f"{len(ref)} entries compared; worst relative difference {worst:.3e}; "
              f"entries in one recording only: {missing}")
        return 0 if worst <= 1e-12 and not missing else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
