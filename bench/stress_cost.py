#!/usr/bin/env python3
"""The cost of the modal stresses: the Craig-Bampton benchmark with and without them, interleaved.

    python3 bench/stress_cost.py [BUILD] [--np 2] [--repeats 2] [--note TEXT]

BUILD: a build directory holding flexcms, the executable or a git revision (default: this
checkout's build/). The case is bench/perf.py's: the steel bar of meshes/bar_bench.geo (165,636
DOF, meshed by gmsh and cached in --work), free, RBE2 spiders on end_a and end_b as the
interface, Craig-Bampton with 20 fixed-boundary modes (32 final modes with the 12 boundary
ones), orthonormalized, HDF5, on 2 ranks, one BLAS thread per rank. Variants, one run of each per
round: none (no stresses), stress+strain (-output_stress -output_strain, float64), and
stress+strain single (-output_stress_precision single). Per run: wall (process start to exit),
the write stage (flexcms' summary), the recovery itself (the PETSc event CmsStress under
-log_view, the slowest rank) and the size of the result file. Printed and written: medians over
the rounds and the differences to "none". Result: bench/results/stress_cost/<date>-<machine>.md
and .json.
"""
import argparse
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import benchlib  # noqa: E402
import methods  # noqa: E402
import perf  # noqa: E402

ROOT = benchlib.ROOT
VARIANTS = {"none": [], "stress+strain": ["-output_stress", "-output_strain"],
            "stress+strain single": ["-output_stress", "-output_strain", "-output_stress_precision", "single"]}


def one_run(runner, msh, args, label, extra, r):
    out = os.path.join(args.work, "stress_cost.h5")
    log = os.path.join(args.work, "stress_cost.log_view")
    opts = ["-mesh", msh] + methods.MATERIAL + perf.CB + extra + ["-output", out, "-cms_progress", "0", "-log_view", ":" + log]
    rc, text, wall = runner.run(args.np, opts)
    if rc != 0:
        sys.exit(f"stress_cost.py: {label} run {r + 1} failed (exit {rc}): {methods.first_error(text)}")
    s = methods.parse_summary(text)
    s["wall"] = wall
    s["size_mb"] = os.path.getsize(out) / 1e6
    s["stress_s"] = sum(v for k, v in perf.logged_events(log, ["CmsStress"]).items())
    import h5py
    with h5py.File(out) as f:
        s["final_modes"] = int(f["/modes/frequency"].shape[0])
        s["dof_free"] = int((f["/dofs/equation"][()] >= 0).sum())
    os.remove(out)
    os.remove(log)
    methods.log(f"  round {r + 1}, {label}: wall {wall:.2f} s, write {s.get('stages', {}).get('write', 0):.2f} s, "
                f"recovery {s['stress_s']:.2f} s, file {s['size_mb']:.1f} MB")
    return s


def table(meta, res):
    med = methods.median
    rows = ["| variant | wall [s] | runs [s] | write stage [s] | stress recovery (CmsStress) [s] | result file [MB] | wall − none [s] | file / none |",
            "|---|---|---|---|---|---|---|---|"]
    base = res["none"]
    for label, v in res.items():
        rows.append(f"| {label} | {v['wall']:.2f} | {', '.join(f'{x:.2f}' for x in v['walls'])} | {v['write']:.2f} | {v['stress_s']:.2f} | "
                    f"{v['size_mb']:.1f} | {v['wall'] - base['wall']:+.2f} | {v['size_mb'] / base['size_mb']:.2f} |")
    head = (f"{meta['mesh']}, {meta.get('dof_free', '?')} free DOF, Craig-Bampton, 12 boundary DOF (2 RBE2 spiders), 20 fixed-boundary modes "
            f"({meta.get('final_modes', '?')} final modes, every one with stresses), orthonormalized, HDF5, all nodes written; {meta['np']} ranks, "
            f"1 BLAS thread per rank; medians of {meta['repeats']} rounds (one run of each variant per round); load average "
            f"{meta['load_before']:.1f} before, {meta['load_after']:.1f} after. The wall times of a loaded machine vary by seconds "
            f"between runs; the write stage and the recovery's own event are the figures of the cost\n\n")
    return head + "\n".join(rows) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build", nargs="?", default=os.path.join(ROOT, "build"), help="build directory, executable or git revision")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "bar_bench.geo"))
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "flexcms_ab"), help="work directory (mesh cache, outputs)")
    ap.add_argument("--build-cache", default=os.path.join(tempfile.gettempdir(), "flexcms_builds"))
    ap.add_argument("--results", default=benchlib.RESULTS)
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--events", default="")
    ap.add_argument("--note", default="")
    args = ap.parse_args()
    methods.ensure_h5py()
    args.geo, args.work = os.path.abspath(args.geo), os.path.abspath(args.work)
    os.makedirs(args.work, exist_ok=True)
    args.flexcms, prov_bin = benchlib.flexcms_of(args.build, args.build_cache, 2, methods.log)
    runner = perf.PerfRunner(args)
    load_before, t0 = os.getloadavg()[0], time.time()
    msh, _ = methods.mesh(args)
    samples = {k: [] for k in VARIANTS}
    for r in range(args.repeats):
        for label, extra in VARIANTS.items():
            samples[label].append(one_run(runner, msh, args, label, extra, r))
    med = methods.median
    res = {k: {"wall": med([s["wall"] for s in v]), "walls": [s["wall"] for s in v], "write": med([s["stages"].get("write", 0) for s in v]),
               "stress_s": med([s["stress_s"] for s in v]), "size_mb": med([s["size_mb"] for s in v])} for k, v in samples.items()}
    first = samples["none"][0]
    meta = {"mesh": os.path.relpath(args.geo, ROOT), "np": args.np, "repeats": args.repeats, "dof_free": first.get("dof_free"),
            "final_modes": first.get("final_modes"), "load_before": load_before, "load_after": os.getloadavg()[0], "seconds": time.time() - t0}
    md = table(meta, res)
    prov = benchlib.provenance({"flexcms": prov_bin}, args.note)
    benchlib.write_result("stress_cost", "The cost of the modal stresses (`bench/stress_cost.py`)", prov,
                          {"meta": meta, "results": res, "samples": samples}, md, args.results)
    print()
    print(md)
    methods.warn_load({"load_before": load_before, "load_after": meta["load_after"]})


if __name__ == "__main__":
    main()
