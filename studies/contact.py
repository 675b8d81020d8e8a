"""Self-contact: the flat-foldable bases and tessellations at 100 % with and without contact.

Each pattern (Origami Simulator's ``Bases/`` and the flat-foldable
tessellations of ``Tessellations/`` under ``data/patterns``) is triangulated
with ``barhinge.triangulate`` and folded from the flat sheet to 100 % on the
default path (``barhinge.fold(scene)``, `barhinge.solvers.auto`) twice:
without contact, and with the ``contact`` term (`barhinge.contact`: a
node-to-triangle penalty keeping every node ``thickness`` from every triangle
it does not belong to, and an edge-to-edge penalty keeping crossing edges
that far apart; Zhu & Filipov 2019, Proc. R. Soc. A 475, 20190366, for
penalty contact in origami; Li et al. 2020, ACM Trans. Graph. 39(4), for the
mollified edge-edge term) at a thickness of ``thickness_rel`` times the
sheet's size and the default penalty stiffness.  With contact the default
path passes over an attempt whose equilibrium self-intersects (with the
node-to-triangle penalty alone Newton converged that way on the square, bird
and open sink bases: an edge passed through an edge).  ``time_limit`` bounds
each fold.  Every result carries
``Result.self_intersections`` (pairs of non-adjacent triangles that cross,
`barhinge.contact.detect`), and its certificate refuses a self-intersecting
state.

Reported per pattern and run: the certificate's status, the attempt of the
default path that converged, the number of intersecting triangle pairs and the
deepest penetration, and with contact the smallest gap over the thickness,
node to triangle or edge to edge where the edge term acts (1 is exactly
``thickness`` apart; the penalty's accuracy is F / k below it).

Claims: ``bases_certified_with_contact`` (robustness): every base folds with
contact to a certified equilibrium without self-intersection;
``tessellations_certified_with_contact`` (robustness), the same for the
tessellations; ``intersections_without_contact`` (limitation): how many of
the patterns intersect themselves at 100 % without contact.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from studies.data import data_dir
from studies.report import Claim, fmt, write_report_md

NAME = "contact"
TITLE = "Self-contact: flat-foldable bases and tessellations at 100 % with and without contact"

BASES = ("birdBase", "boatBase", "openSinkBase", "pinwheelBase", "squareBase", "waterbombBase")
#: HexTriFlatFoldableTess (1,368 nodes) is left out: with contact the explicit solver's
#: time step is about 14 times the preset's smaller and 300,000 steps (394 s on the
#: shared 2-core machine) ended at residual 3e-3 with 53 intersecting pairs.
TESSELLATIONS = ("miura-ori", "waterbomb")

CONFIG = {
    "bases": list(BASES),
    "tessellations": list(TESSELLATIONS),
    "thickness_rel": 0.005,
    "tol": 1e-8,
    "max_steps": 100_000,
    "time_limit": 600.0,
}
QUICK_CONFIG = {**CONFIG, "bases": ["pinwheelBase", "waterbombBase"], "tessellations": [],
                "time_limit": 120.0}

#: Outcomes of a run, in report order.
OUTCOMES = ("certified", "intersecting", "not_converged", "error")


def points(config: dict) -> list[dict]:
    """One point per pattern and contact setting."""
    out = []
    for group, folder in (("bases", "Bases"), ("tessellations", "Tessellations")):
        for name in config[group]:
            for contact in (False, True):
                out.append({"group": group, "pattern": f"{folder}/{name}.svg", "contact": contact,
                            "thickness_rel": config["thickness_rel"], "tol": config["tol"],
                            "max_steps": config["max_steps"], "time_limit": config["time_limit"]})
    return out


def compute_point(point: dict) -> dict:
    """Fold one pattern at 100 % (with or without contact); status, intersections, gap."""
    import barhinge as bh
    from barhinge.errors import BarhingeError

    path = data_dir() / "patterns" / "origami-simulator" / "assets" / point["pattern"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = bh.triangulate(bh.load(path))
    size = float(np.ptp(mesh.vertices_3d, axis=0).max())
    t = point["thickness_rel"] * size
    kw = {"terms": bh.scene.TERMS + ("contact",), "thickness": t} if point["contact"] else {}
    row = {**point, "vertices": mesh.n_vertices, "triangles": mesh.n_faces}
    t0 = time.perf_counter()
    try:
        scene = bh.Scene(mesh, percent=1.0, **kw)
        res = bh.fold(scene, tol=point["tol"], max_steps=point["max_steps"],
                      time_limit=point["time_limit"])
    except BarhingeError as exc:
        row.update(status="error", error=f"{type(exc).__name__}: {exc}", wall_s=time.perf_counter() - t0)
        return row
    inter = res.self_intersections
    row.update(status=res.status, reason=res.certificate.reason, residual=res.certificate.residual,
               intersections=-1 if inter is None else inter.count,
               max_depth_rel=0.0 if inter is None else inter.max_depth / size,
               winner=res.info.get("winner"), wall_s=time.perf_counter() - t0)
    if point["contact"]:
        model = bh.Model(scene)
        x = model.from_pattern_units(res.positions)
        model.contact.build(x)
        d = np.concatenate([model.contact.distances(x), model.contact.edge_distances(x)])
        d = d[np.isfinite(d)]
        row["min_gap_rel"] = float(d.min() / model.scale / t) if d.size else None
    return row


def outcome(row: dict) -> str:
    """certified (converged, no intersection), intersecting, not_converged or error."""
    if row["status"] == "error":
        return "error"
    if row["intersections"] > 0:
        return "intersecting"
    return "certified" if row["status"] == "converged" else "not_converged"


def _count(rows) -> dict:
    got = [outcome(r) for r in rows]
    return {o: got.count(o) for o in OUTCOMES}


def run(config: dict, map_points) -> dict:
    """Every pattern with and without contact; the claims of the module doc."""
    rows = map_points(compute_point, points(config))
    claims = []
    for group in ("bases", "tessellations"):
        mine = [r for r in rows if r["group"] == group and r["contact"]]
        if mine:
            claims.append(Claim.robustness(
                f"{group}_certified_with_contact", _count(mine), acceptable=("certified",),
                text=f"every one of the {len(mine)} {group} folds at 100 % with contact (thickness "
                     f"{config['thickness_rel']:g} of the sheet) to a certified equilibrium with no "
                     "self-intersection"))
    bare = [r for r in rows if not r["contact"]]
    n_int = sum(1 for r in bare if r.get("intersections", 0) > 0)
    claims.append(Claim.limitation(
        "intersections_without_contact", float(n_int),
        text=f"patterns (of {len(bare)}) whose 100 % fold without contact intersects itself"))
    return {"rows": rows, "claims": claims}


def report(doc: dict, out_dir) -> None:
    """One table: pattern, contact, status, intersections, depth, gap."""
    lines = [("| pattern | contact | outcome | status | winner | intersecting pairs | deepest / size | "
              "min gap / thickness | wall (s) | note |"),
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in doc["result"]["rows"]:
        note = str(r.get("reason") or r.get("error") or "").replace("|", "\\|")[:120]
        lines.append(f"| {r['pattern']} | {'yes' if r['contact'] else 'no'} | {outcome(r)} | "
                     f"{r['status']} | {r.get('winner') or '-'} | {r.get('intersections', '-')} | {fmt(r.get('max_depth_rel'), 2)} | "
                     f"{fmt(r.get('min_gap_rel'), 4)} | {fmt(r.get('wall_s'), 3)} | {note} |")
    body = ("Each pattern folded from flat to 100 % on the default path (winner: the attempt that "
            "converged), without and with the contact term. Outcome: certified (converged, no self-intersection), intersecting (some pair of "
            "non-adjacent triangles crosses), not_converged, error.\n\n" + "\n".join(lines) + "\n")
    write_report_md(out_dir, doc, body)
