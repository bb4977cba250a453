#!/usr/bin/env python3
"""flexcms shell benchmark: Craig-Bampton of a 600,000-DOF shell tube.

    python3 bench/shells.py [--np 2] [--repeats 3] [--geo meshes/tube_shell_bench.geo] [--note TEXT]

The part: meshes/tube_shell_bench.geo, a steel tube (radius 0.05 m, length 1 m, wall 2 mm; E 2.1e11
Pa, nu 0.3, rho 7850 kg/m^3) of 99,800 flat 4-node shells on 100,000 nodes (6 DOF each),
free, an RBE2 spider on each end circle (end_a, end_b) as the two attachment points (12 boundary
DOF), Craig-Bampton with 20 fixed-boundary modes, orthonormalized, written to HDF5: the solid
bar's benchmark (bench/perf.py) with shells in place of tet10 solids.

Per run, as bench/perf.py: wall (process start to exit), the one numeric factorization of K_ii
and wall / factorization, the factorization's analysis and numeric phases, MUMPS' flops, the
summary's stage times, peak RSS per rank, and the largest relative error of the first 10 elastic
frequencies against the full model (modal reduction of the same free tube with the same
spiders, cached). Times are medians over the repeats.

Results: bench/results/shells/<date>-<machine>.md and .json (bench/benchlib.py).
"""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import methods  # noqa: E402
import perf  # noqa: E402

ROOT = methods.ROOT
SHELL = ["-shells", "tube", "-shell_tube_t", "0.002"]


def table(meta, rows):
    text = perf.table(meta, rows)
    return text.replace("Craig-Bampton, 12 boundary DOF", "flat 4-node shells (6 DOF per node), Craig-Bampton, 12 boundary DOF", 1) \
               .replace(" (variants m100*: 100)", "", 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "tube_shell_bench.geo"))
    ap.add_argument("--np", type=int, nargs="+", default=[2])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", default=None)
    ap.add_argument("--results", default=methods.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--fresh-reference", action="store_true")
    ap.add_argument("--events", default="", help="comma-separated PETSc log events timed per stage under -log_view (default none)")
    ap.add_argument("--note", default="", help="free text recorded in the result files")
    args = ap.parse_args()
    methods.ensure_h5py()
    args.geo = os.path.abspath(args.geo)
    args.flexcms = os.path.abspath(os.environ.get("FLEXCMS", os.path.join(ROOT, "build", "flexcms")))
    if not os.access(args.flexcms, os.X_OK):
        sys.exit(f"shells.py: no flexcms executable at {args.flexcms} (set FLEXCMS or run bash scripts/build.sh)")
    args.work = os.path.abspath(args.work or os.path.join(os.path.dirname(args.flexcms), "shells"))
    os.makedirs(args.work, exist_ok=True)
    runner = perf.PerfRunner(args)
    t0, load_before = time.time(), os.getloadavg()[0]
    msh, key = methods.mesh(args)
    methods.REFERENCE_OPTS = methods.REFERENCE_OPTS + SHELL  # the same free tube, modal
    ref_args = argparse.Namespace(**vars(args))
    ref_args.np = max(args.np)
    ref = methods.reference(ref_args, runner, msh, key)
    rows = perf.run_variants(args, runner, msh, ref, [("default", np, SHELL) for np in args.np], args.repeats, True)
    ok = next((r for r in rows if "stages" in r), {})
    meta = {"mesh": os.path.relpath(args.geo, ROOT), "dof": ok.get("dof_free"), "blas": ok.get("blas"), "ncores": os.cpu_count(),
            "repeats": args.repeats, "interleave": len(args.np) > 1, "load_before": load_before, "load_after": os.getloadavg()[0],
            "seconds": time.time() - t0, "reference": ref["options"]}
    methods.publish(args, "shells", "Craig-Bampton performance, shells (`bench/shells.py`)", meta, rows, table(meta, rows))


if __name__ == "__main__":
    main()
