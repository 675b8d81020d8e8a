"""CPU time per Newton iteration at 2.5k and 10k unknowns, beside the goals and python-merlin2.

Goals: one Newton iteration <= 0.01 s at 2.5k unknowns and <= 0.08 s
at 10k.  The sheets are N5B8 Miura-ori of 10 x 10 and 20 x 20 unit cells
(``barhinge.triangulate(patterns.miura(n, n), panels="n5b8")``: 841 and 3,281
nodes, 2,523 and 9,843 unknowns before supports) with the Origami Simulator
stiffness (bars + fold/facet hinges + faces), timed at their Newton
equilibria folded 30 %.  One iteration is split into

* assembly: ``gradient`` + free-DOF ``reduced_hessian`` (exact, sparse),
* analysis: the symbolic Cholesky analysis, once per sparsity pattern
  (`barhinge.linalg.factorization.Cholesky`; reused by every iteration of
  a run, so it is not part of an iteration),
* factorisation: the numeric supernodal Cholesky of the free block
  (``shifted_factor``; tau = 0 at the equilibrium),
* solve: one forward/back substitution,
* line search: one energy evaluation (an accepted full step),

and the same iteration with the factorisation used before (symmetric-mode
SuperLU with its MMD ordering and its definiteness check from the pivots) is
timed in the same run for the ratio.

The python-merlin2 comparison of the 2.5k sheet is kept: python-merlin2's
figure (data/implicit-reference/README.md) is 10.6 CPU s per iteration at
2,523 unknowns, a Miura sheet of 10 x 10 unit cells in its N5B8 panel model
(dense global stiffness and an SVD-based ``lstsq`` solve);
``MerlinModel.n5b8`` of the same sheet (Filipov 2017 calibration, folded
45 deg) is timed through one MGDCM iteration of
``barhinge.solvers.arclength`` (assembly = ``internal_gradient_hessian`` and
the free-DOF slice, solve = one sparse LU with the two right-hand sides
``[F, R]``).

Each part is timed ``--repeat`` times and the smallest CPU time
(``time.process_time``) is printed: the host is a shared 2-core machine whose
load inflates every figure; the minimum is the least disturbed, and the
ratios within one run are what to compare.  Run it with
``OPENBLAS_NUM_THREADS=1`` on a shared machine (two BLAS threads on two
loaded cores were no faster).

Run:  .venv/bin/python benchmarks/newton_iteration.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from barhinge import Model, Scene, triangulate
from barhinge.pattern import generators as patterns
from barhinge.merlin.model import MerlinModel
from barhinge.solvers import newton
from barhinge.linalg.factorization import Cholesky
from barhinge.linalg.linear import StaticProblem, shifted_factor

from _timing import min_cpu

MERLIN2_CPU_PER_ITERATION = 10.6  # s, 2,523 unknowns (implicit-reference/README.md)
MERLIN2_UNKNOWNS = 2523
REPEAT = 7
#: the goals: seconds per Newton iteration allowed at these cell counts (2,523 and 9,843 unknowns)
GOALS = {10: 0.01, 20: 0.08}


def _superlu_factor(k):
    """The factorisation Newton used before (symmetric-mode SuperLU, pivots checked)."""
    lu = spla.splu(k, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                   options=dict(SymmetricMode=True))
    assert np.all(lu.U.diagonal() > 0.0)
    return lu


def iteration_profile(cells: int, repeat: int) -> dict:
    """Seconds of each part of one Newton iteration on the N5B8 Miura of ``cells`` x ``cells``."""
    model = Model(Scene(triangulate(patterns.miura(cells, cells), panels="n5b8"), percent=0.3))
    sol = newton.iterate(model)
    x = sol.x
    prob = StaticProblem(model, percent_start=model.percent)
    prob.set_t(1.0)
    prob.refresh_supports(x)
    model.track(x)
    k = prob.reduced_hessian(x)
    g = prob.gradient(x).reshape(-1)[prob.free]
    chol = Cholesky()
    _, tau, definite = shifted_factor(k, factor=chol)
    lu = _superlu_factor(k)
    out = dict(
        unknowns=3 * model.n_nodes, free=len(prob.free), nnz=k.nnz, newton_iterations=sol.iterations,
        tau=tau, definite=definite,
        assembly=min_cpu(lambda: (prob.gradient(x), prob.reduced_hessian(x)), repeat),
        analysis=min_cpu(lambda: Cholesky().factor(k), 3),
        factor=min_cpu(lambda: shifted_factor(k, factor=chol), repeat),
        solve=min_cpu(lambda: chol.solve(-g), repeat),
        energy=min_cpu(lambda: prob.energy(x), repeat),
        superlu_factor=min_cpu(lambda: _superlu_factor(k), repeat),
        superlu_solve=min_cpu(lambda: lu.solve(-g), repeat),
    )
    out["analysis"] = max(out["analysis"] - out["factor"], 0.0)  # a fresh object: analysis + factor
    out["iteration"] = out["assembly"] + out["factor"] + out["solve"] + out["energy"]
    out["iteration_superlu"] = (out["assembly"] + out["superlu_factor"] + out["superlu_solve"]
                                + out["energy"])
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=REPEAT)
    args = ap.parse_args(argv)
    print(f"one Newton iteration, smallest CPU time of {args.repeat} (s); shared machine, load "
          f"{os.getloadavg()[0]:.1f}")
    hdr = (f"{'sheet':16s} {'unknowns':>8s} {'assembly':>9s} {'factor':>9s} {'solve':>8s} "
           f"{'energy':>8s} {'iteration':>10s} {'goal':>6s} {'SuperLU it.':>12s} {'speed-up':>9s} "
           f"{'analysis (once)':>16s}")
    print(hdr)
    print("-" * len(hdr))
    profiles = {}
    for cells, goal in GOALS.items():
        p = profiles[cells] = iteration_profile(cells, args.repeat)
        verdict = "meets" if p["iteration"] <= goal else "MISSES"
        print(f"miura {cells}x{cells} n5b8 {p['unknowns']:8d} {p['assembly']:9.4f} {p['factor']:9.4f} "
              f"{p['solve']:8.4f} {p['energy']:8.4f} {p['iteration']:10.4f} {goal:6.2f} "
              f"{p['iteration_superlu']:12.4f} {p['iteration_superlu'] / p['iteration']:8.1f}x "
              f"{p['analysis']:16.4f}  {verdict} the goal")
    print()
    _merlin(profiles[10])


def _merlin(p10):
    """python-merlin2's 10.6 CPU s per iteration beside ours on the 10 x 10 sheet."""
    # MERLIN2's own N5B8 model of the same sheet (MerlinModel.n5b8: centre nodes, Filipov
    # calibration, Ogden bars, enhanced-linear folds, super-linear bends), folded 45 deg
    quads = np.asarray(patterns.miura(10, 10).faces).tolist()
    nodes = patterns.miura_folded(10, 10, theta=np.pi / 4)
    mm = MerlinModel.n5b8(nodes, quads, modulus=1e9, poisson=0.3, thickness=1e-3)
    assert 3 * mm.n_nodes == MERLIN2_UNKNOWNS, mm.n_nodes
    mfixed = np.zeros((mm.n_nodes, 3), bool)
    mfixed[0] = True
    mfixed[1, [0, 2]] = True
    mfixed[2 * 10 + 1, 2] = True  # vertex (1, 0): a statically determinate set
    free = np.flatnonzero(~mfixed.ravel())
    F = np.zeros(3 * mm.n_nodes)
    F[3 * np.arange(441) + 0] = np.where(nodes[:, 0] > nodes[:, 0].max() - 1e-9, 1.0, 0.0)
    rng = np.random.default_rng(1)
    xm = mm.x0 + 1e-3 * rng.normal(size=mm.x0.shape)  # off equilibrium, hinges loaded
    n_mfree = len(free)

    def m_assemble():
        return mm.internal_gradient_hessian(xm)

    gm, Km = m_assemble()
    Kff = Km[free][:, free] + 1e-8 * sp.identity(n_mfree, format="csr")
    rhs = np.column_stack([F[free], -gm.reshape(-1)[free]])

    def m_solve():
        return spla.splu(Kff.tocsc()).solve(rhs)

    def m_assemble_slice():
        _, K2 = m_assemble()
        return K2[free][:, free]

    tm_asm, tm_sol = min_cpu(m_assemble_slice, REPEAT), min_cpu(m_solve, REPEAT)

    print(f"MerlinModel.n5b8: {mm.n_nodes} nodes, {3 * mm.n_nodes} unknowns ({n_mfree} free), "
          f"{len(mm.bars)} bars, {len(mm.hinges)} hinges; K has {Kff.nnz} non-zeros (free block)")
    print(f"smallest of {REPEAT} repeats, CPU s per iteration:\n")
    hdr = f"{'code / solver':46s} {'unknowns':>9s} {'assembly':>10s} {'solve':>10s} {'total':>10s} {'speed-up':>10s}"
    print(hdr)
    print("-" * len(hdr))
    t_asm, t_sol = p10["assembly"], p10["factor"] + p10["solve"]
    for name, a, s in (("barhinge newton (Scene, exact sparse K)", t_asm, t_sol),
                       ("barhinge arclength (MerlinModel.n5b8, MGDCM)", tm_asm, tm_sol)):
        tot = a + s
        print(f"{name:46s} {MERLIN2_UNKNOWNS:9d} {a:10.4f} {s:10.4f} {tot:10.4f} "
              f"{MERLIN2_CPU_PER_ITERATION / tot:9.0f}x")
    print(f"{'python-merlin2 (dense K, SVD lstsq; reference)':46s} {MERLIN2_UNKNOWNS:9d} "
          f"{'-':>10s} {'-':>10s} {MERLIN2_CPU_PER_ITERATION:10.4f} {'1x':>10s}")


if __name__ == "__main__":
    main()
