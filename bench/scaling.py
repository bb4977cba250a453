#!/usr/bin/env python3
"""flexcms cost against model size: the benchmark bar at 5 sizes, every method, on 2 ranks.

    python3 bench/scaling.py [--h 0.018,0.0125,0.009,0.0066,0.0047] [--methods cb,cc,modal]
                             [--np 2] [--repeats 1] [--note TEXT]

The part: meshes/bar_bench.geo (the free steel bar of bench/perf.py, tet10, RBE2 spiders on both
end faces as the two attachment points) meshed with gmsh -setnumber h H for each mesh size H: by
default about 2e4, 5e4, 1.6e5, 4e5 and 1e6 DOF. Methods, as in bench/perf.py: cb and cc with 20
modes and the two spiders as the interface, modal with 26 (6 rigid); orthonormalized; HDF5.

Every size runs every method `--repeats` times, one run of each method per round (interleaved:
the methods of one size see the same machine state). Per run: wall (process start to exit), the
one numeric factorization's time and MUMPS' flops, peak RSS of the busiest rank (/usr/bin/time),
and the summary's stage times. Reported per method against free DOF n: medians, and the
exponents p of least-squares fits t = c n^p (log-log) over the sizes; a PNG with the four
quantities on log-log axes; per size, the two stages that take most of the time.

Results: bench/results/scaling/<date>-<machine>.{json,md,png} (bench/benchlib.py).
"""
import argparse
import math
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import benchlib  # noqa: E402
import methods  # noqa: E402
import perf  # noqa: E402

ROOT = methods.ROOT
BENCHMARK = "scaling"
METHODS = {"cb": perf.CB, "cc": perf.SHIFTED["cc"] + ["-cms_orthonormalize", "true"], "modal": perf.SHIFTED["modal"]}
QUANTITIES = [("wall", "wall time [s]"), ("factorization", "numeric factorization [s]"), ("flops", "factorization flops"),
              ("rss_mb", "peak RSS of the busiest rank [MB]")]


def mesh_for(args, h):
    msh = os.path.join(args.work, f"bar_bench_h{h:g}.msh")
    if not os.path.exists(msh):
        methods.log(f"mesh: gmsh -3 -setnumber h {h:g} {os.path.relpath(args.geo, ROOT)}")
        subprocess.run(["gmsh", "-3", "-format", "msh41", "-bin", "-setnumber", "h", f"{h:g}", args.geo, "-o", msh + ".part"],
                       check=True, stdout=subprocess.DEVNULL)
        os.replace(msh + ".part", msh)
    return msh


def one_run(args, runner, msh, method, h, r):
    out = os.path.join(args.work, f"scaling_{method}.h5")
    opts = ["-mesh", msh] + methods.MATERIAL + METHODS[method] + ["-output", out, "-cms_progress", "0"]
    rc, text, wall = runner.run(args.np, opts)
    if os.path.exists(out):
        os.remove(out)
    if rc != 0:
        methods.log(f"  h {h:g} {method}: FAILED (exit {rc}): {methods.first_error(text)}")
        return {"failed": methods.first_error(text)}
    s = methods.parse_summary(text)
    rss = [int(x) for x in re.findall(r"flexcms-peak-rss-kb (\d+)", text)]
    row = {"wall": wall, "total": s.get("total"), "factorization": s.get("numeric_factor"), "flops": s.get("factor_flops"),
           "rss_mb": max(rss) / 1024.0 if rss else None, "stages": s.get("stages", {}), "dof_free": s.get("dof_free"), "blas": s.get("blas")}
    methods.log(f"  h {h:g} {method} run {r + 1}: {row['dof_free']} DOF, wall {wall:.2f} s, factorization {row['factorization']:.2f} s, "
                f"peak RSS {row['rss_mb']:.0f} MB")
    return row


def summarize(h, method, samples):
    bad = [s for s in samples if "failed" in s]
    if bad:
        return {"h": h, "method": method, "error": bad[0]["failed"]}
    med = methods.median
    stages = {k: med([s["stages"].get(k) for s in samples]) for k in samples[0]["stages"]}
    out = {"h": h, "method": method, "repeats": len(samples), "dof_free": samples[0]["dof_free"], "stages": stages,
           "total": med([s["total"] for s in samples]), "blas": samples[0].get("blas")}
    for key, _ in QUANTITIES:
        out[key] = med([s[key] for s in samples])
    return out


def fit_exponent(rows, key):
    """Least-squares slope of log(key) against log(DOF): the exponent p of key = c n^p."""
    pts = [(math.log(r["dof_free"]), math.log(r[key])) for r in rows if r.get(key) and r.get("dof_free")]
    if len(pts) < 2:
        return None
    mx, my = sum(x for x, _ in pts) / len(pts), sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else None


def where_time_goes(r):
    st = {k: v for k, v in r["stages"].items() if v}
    total = r.get("total") or sum(st.values())
    top = sorted(st, key=lambda k: -st[k])[:2]
    return ", ".join(f"{k} {100 * st[k] / total:.0f} %" for k in top)


def fmt(x, f="{:.2f}"):
    return "" if x is None else f.format(x)


def table(meta, rows, fits):
    L = [f"{meta['mesh']} at mesh sizes h = {', '.join(f'{h:g}' for h in meta['h'])}, {meta['np']} ranks; cb and cc 20 modes with the two "
         f"RBE2 spiders as the interface, modal 26 (6 rigid); orthonormalized, HDF5; BLAS {meta['blas']}, {meta['ncores']} cores; "
         f"medians of {meta['repeats']} run(s), methods interleaved per size; load average {meta['load_before']:.1f} before, "
         f"{meta['load_after']:.1f} after", "",
         "| h | free DOF | method | wall [s] | flexcms total [s] | factorization [s] | wall / factorization | flops | peak RSS / rank [MB] | where the time goes |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            L.append(f"| {r['h']:g} | | {r['method']} | failed: {r['error']} |")
            continue
        ratio = r["wall"] / r["factorization"] if r.get("factorization") else None
        L.append(f"| {r['h']:g} | {r['dof_free']} | {r['method']} | {fmt(r['wall'])} | {fmt(r['total'])} | {fmt(r['factorization'])} | "
                 f"{fmt(ratio)} | {fmt(r['flops'], '{:.3g}')} | {fmt(r['rss_mb'], '{:.0f}')} | {where_time_goes(r)} |")
    L += ["", "Fitted exponents p of c n^p (least squares on log-log axes over the sizes):", "",
          "| method | " + " | ".join(label for _, label in QUANTITIES) + " |", "|---|" + "---|" * len(QUANTITIES)]
    for m, f in fits.items():
        L.append(f"| {m} | " + " | ".join(fmt(f.get(k)) for k, _ in QUANTITIES) + " |")
    return "\n".join(L) + "\n"


def plot(rows, fits, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 4, figsize=(17, 4.4))
    colors = {"cb": "C1", "cc": "C2", "modal": "C0"}
    for ax, (key, label) in zip(axs, QUANTITIES):
        for m in fits:
            rr = sorted((r for r in rows if r["method"] == m and r.get(key)), key=lambda r: r["dof_free"])
            if rr:
                p = fits[m].get(key)
                ax.loglog([r["dof_free"] for r in rr], [r[key] for r in rr], "o-", color=colors.get(m),
                          label=f"{m}" + (f" (p = {p:.2f})" if p is not None else ""))
        ax.set_xlabel("free DOF")
        ax.set_title(label, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("flexcms: cost against model size (2 ranks; p: fitted exponent of c n^p)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "bar_bench.geo"))
    ap.add_argument("--h", default="0.018,0.0125,0.009,0.0066,0.0047", help="mesh sizes (gmsh -setnumber h)")
    ap.add_argument("--methods", default="cb,cc,modal")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--work", default=None)
    ap.add_argument("--results", default=methods.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--note", default="", help="free text recorded in the result files")
    args = ap.parse_args()
    methods.ensure_h5py()
    hs = [float(x) for x in args.h.split(",") if x]
    meths = [m for m in args.methods.split(",") if m]
    bad = [m for m in meths if m not in METHODS]
    if bad:
        sys.exit(f"scaling.py: unknown method(s) {', '.join(bad)}; the methods are {', '.join(METHODS)}")
    args.geo = os.path.abspath(args.geo)
    args.flexcms = os.path.abspath(os.environ.get("FLEXCMS", os.path.join(ROOT, "build", "flexcms")))
    if not os.access(args.flexcms, os.X_OK):
        sys.exit(f"scaling.py: no flexcms executable at {args.flexcms} (set FLEXCMS or run bash scripts/build.sh)")
    args.work = os.path.abspath(args.work or os.path.join(os.path.dirname(args.flexcms), "scaling"))
    os.makedirs(args.work, exist_ok=True)
    runner = perf.PerfRunner(args)
    t0, load_before = time.time(), os.getloadavg()[0]
    rows = []
    for h in sorted(hs, reverse=True):  # smallest model first
        msh = mesh_for(args, h)
        samples = {m: [] for m in meths}
        for r in range(args.repeats):
            for m in meths:
                samples[m].append(one_run(args, runner, msh, m, h, r))
        rows += [summarize(h, m, samples[m]) for m in meths]
    ok = [r for r in rows if "error" not in r]
    fits = {m: {k: fit_exponent([r for r in ok if r["method"] == m], k) for k, _ in QUANTITIES} for m in meths}
    meta = {"mesh": os.path.relpath(args.geo, ROOT), "h": sorted(hs, reverse=True), "np": args.np, "blas": next((r["blas"] for r in ok if r.get("blas")), None),
            "ncores": os.cpu_count(), "repeats": args.repeats, "load_before": load_before, "load_after": os.getloadavg()[0],
            "seconds": time.time() - t0, "fits": fits}
    prov = benchlib.provenance({"flexcms": args.flexcms}, args.note)
    stem = benchlib.result_stem(BENCHMARK, prov, args.results)
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    plot(ok, fits, stem + ".png")
    md = table(meta, rows, fits) + f"\nCost against size on log-log axes: `{os.path.basename(stem)}.png` beside this file.\n"
    benchlib.write_result(BENCHMARK, "Cost against model size (`bench/scaling.py`)", prov, {"meta": meta, "runs": rows}, md, args.results)
    print()
    print(md)
    methods.warn_load(meta)


if __name__ == "__main__":
    main()
