#!/usr/bin/env python3
"""Time two flexcms builds against each other, interleaved: A B A B ... on the Craig-Bampton benchmark.

    python3 bench/ab.py OLD NEW [--np 2] [--repeats 5] [--nmodes 20] [--geo meshes/bar_bench.geo] [--note TEXT]

OLD (A) and NEW (B): a git revision (built in a temporary git worktree, bench/benchlib.py), a
build directory holding flexcms, or the executable. The case is bench/perf.py's: the steel bar
of meshes/bar_bench.geo (165,636 DOF, meshed by gmsh and cached in --work), free, RBE2 spiders on
end_a and end_b as the interface, Craig-Bampton with 20 fixed-boundary modes, orthonormalized,
HDF5, on 2 ranks, one BLAS thread per rank. Every round runs A, then B, so that both see the same
machine state; per run: wall (process start to exit), flexcms' stage times and factorization,
and with --events the named PETSc events per stage (-log_view, the slowest rank). Printed and
written: medians over the rounds for each build, the ratio B / A of the medians, the median of
the per-round ratios B_i / A_i of the wall time (the figure least sensitive to a drifting
machine), and the largest relative difference between the two builds' frequencies (a check that
both computed the same model: elastic modes, last round). Result: bench/results/ab/<date>-<machine>.md and .json.
"""
import argparse
import os
import re
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import benchlib  # noqa: E402
import methods  # noqa: E402
import perf  # noqa: E402

ROOT = benchlib.ROOT
STAGES = perf.PAR_STAGES


def one_run(runner, exe, msh, args, label, r):
    out = os.path.join(args.work, f"ab_{label}.h5")
    log = os.path.join(args.work, f"ab_{label}.log_view") if args.events else None
    runner.flexcms = exe
    cb = [str(args.nmodes) if i > 0 and perf.CB[i - 1] == "-cms_nmodes" else x for i, x in enumerate(perf.CB)]
    opts = (["-mesh", msh] + methods.MATERIAL + cb + ["-output", out, "-cms_progress", "0"]
            + (["-log_view", ":" + log] if log else []) + args.extra.split())
    rc, text, wall = runner.run(args.np, opts)
    if rc != 0:
        sys.exit(f"ab.py: {label} run {r + 1} failed (exit {rc}): {methods.first_error(text)}")
    s = methods.parse_summary(text)
    s["wall"] = wall
    s["rss_kb"] = [int(x) for x in re.findall(r"flexcms-peak-rss-kb (\d+)", text)]
    freq, kind, _ = methods.read_modes(out)
    s["elastic_hz"] = sorted(f for f, k in zip(freq, kind) if k != "rigid")
    os.remove(out)
    if log:
        s["events"] = perf.logged_events(log, args.events.split(","))
        os.remove(log)
    methods.log(f"  round {r + 1}, {label}: wall {wall:.2f} s, factorization {s.get('numeric_factor', 0):.2f} s, "
                f"eigensolve {s.get('stages', {}).get('eigensolve', 0):.2f} s")
    return s


def summary(samples):
    med = methods.median
    keys = [k for k in STAGES if any(k in s.get("stages", {}) for s in samples)]
    ev = sorted({k for s in samples for k in s.get("events", {})})
    return {"wall": med([s["wall"] for s in samples]), "walls": [s["wall"] for s in samples], "total": med([s.get("total") for s in samples]),
            "factorization": med([s.get("numeric_factor") for s in samples]), "numeric": med([s.get("factor_numeric") for s in samples]),
            "stages": {k: med([s["stages"].get(k) for s in samples]) for k in keys},
            "events": {k: med([s.get("events", {}).get(k) for s in samples]) for k in ev},
            "rss_mb_max_rank": max(max(s["rss_kb"] or [0]) for s in samples) / 1024.0, "dof_free": samples[0].get("dof_free"),
            "blas": samples[0].get("blas")}


def fmt(x, f="{:.2f}"):
    return "" if x is None else f.format(x)


def ratio(b, a):
    return b / a if a and b is not None else None


def table(meta, res):
    A, B = res["A"], res["B"]
    keys = list(A["stages"])
    lines = [f"{meta['mesh']}, {A['dof_free']} free DOF, Craig-Bampton, 12 boundary DOF (2 RBE2 spiders), {meta['nmodes']} fixed-boundary modes, "
             f"orthonormalized, HDF5{'; extra options `' + meta['extra'] + '`' if meta['extra'] else ''}; {meta['np']} ranks, BLAS {A['blas']}, "
             f"1 thread per rank; medians of {meta['repeats']} rounds A B; load average {meta['load_before']:.1f} before, {meta['load_after']:.1f} after", "",
             f"A = OLD `{meta['A']['spec']}` ({benchlib.commit_text(meta['A'])}), B = NEW `{meta['B']['spec']}` ({benchlib.commit_text(meta['B'])})", "",
             "| | wall [s] | runs [s] | factorization [s] | numeric phase [s] | " + " | ".join(f"{k} [s]" for k in keys) + " | peak RSS / rank [MB] |",
             "|---|---|---|---|---|" + "---|" * len(keys) + "---|"]
    for name, r in (("A (OLD)", A), ("B (NEW)", B)):
        lines.append(f"| {name} | {fmt(r['wall'])} | {', '.join(f'{w:.2f}' for w in r['walls'])} | {fmt(r['factorization'])} | {fmt(r['numeric'])} | "
                     + " | ".join(fmt(r["stages"].get(k)) for k in keys) + f" | {r['rss_mb_max_rank']:.0f} |")
    lines.append(f"| B / A | **{fmt(ratio(B['wall'], A['wall']), '{:.3f}')}** | | {fmt(ratio(B['factorization'], A['factorization']), '{:.3f}')} | "
                 f"{fmt(ratio(B['numeric'], A['numeric']), '{:.3f}')} | " + " | ".join(fmt(ratio(B["stages"].get(k), A["stages"].get(k)), "{:.3f}") for k in keys) + " | |")
    lines += ["", f"Median of the per-round wall ratios B_i / A_i: **{res['round_ratio']:.3f}** (rounds: {', '.join(f'{x:.3f}' for x in res['round_ratios'])}).",
              f"Elastic frequencies of A and B (last round): max relative difference {res['freq_rel_diff']:.1e} over {res['nfreq']} modes."]
    if A["events"]:
        ev = list(A["events"])
        lines += ["", "PETSc events (`-log_view`, the slowest rank, medians) [s]:", "", "| | " + " | ".join(ev) + " |", "|---|" + "---|" * len(ev)]
        for name, r in (("A", A), ("B", B)):
            lines.append(f"| {name} | " + " | ".join(fmt(r["events"].get(k), "{:.3f}") for k in ev) + " |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", help="A: git revision, build directory or flexcms executable")
    ap.add_argument("new", help="B: git revision, build directory or flexcms executable")
    ap.add_argument("--np", type=int, default=2, help="ranks (default 2)")
    ap.add_argument("--repeats", type=int, default=5, help="rounds A B (default 5)")
    ap.add_argument("--nmodes", type=int, default=20, help="fixed-boundary modes (default 20)")
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "bar_bench.geo"))
    ap.add_argument("--extra", default="", help="more flexcms options for both builds, one string")
    ap.add_argument("--events", default="", help="comma-separated PETSc log events (e.g. " + perf.EVENTS + "): every run with -log_view")
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "flexcms_ab"), help="work directory (mesh cache, outputs)")
    ap.add_argument("--build-cache", default=os.path.join(tempfile.gettempdir(), "flexcms_builds"))
    ap.add_argument("--results", default=benchlib.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--note", default="", help="free text recorded in the result file")
    args = ap.parse_args()
    methods.ensure_h5py()
    args.geo = os.path.abspath(args.geo)
    args.work = os.path.abspath(args.work)
    os.makedirs(args.work, exist_ok=True)
    exe, prov_bin = {}, {}
    for key, spec in (("A", args.old), ("B", args.new)):
        exe[key], prov_bin[key] = benchlib.flexcms_of(spec, args.build_cache, 2, methods.log)
        methods.log(f"{key}: {spec} -> {exe[key]} ({prov_bin[key]['commit']})")
    args.flexcms = exe["A"]
    runner = perf.PerfRunner(args)
    load_before, t0 = os.getloadavg()[0], time.time()
    msh, _ = methods.mesh(args)
    samples = {"A": [], "B": []}
    for r in range(args.repeats):
        for key in ("A", "B"):
            samples[key].append(one_run(runner, exe[key], msh, args, key, r))
    res = {k: summary(v) for k, v in samples.items()}
    res["round_ratios"] = [b["wall"] / a["wall"] for a, b in zip(samples["A"], samples["B"])]
    res["round_ratio"] = methods.median(res["round_ratios"])
    fa, fb = samples["A"][-1]["elastic_hz"], samples["B"][-1]["elastic_hz"]
    res["nfreq"] = min(len(fa), len(fb))
    res["freq_rel_diff"] = max(abs(x - y) / x for x, y in zip(fa, fb)) if len(fa) == len(fb) and fa else float("inf")
    meta = {"mesh": os.path.relpath(args.geo, ROOT), "np": args.np, "nmodes": args.nmodes, "repeats": args.repeats, "extra": args.extra,
            "load_before": load_before, "load_after": os.getloadavg()[0], "seconds": time.time() - t0,
            "A": dict(prov_bin["A"], spec=args.old), "B": dict(prov_bin["B"], spec=args.new)}
    md = table(meta, res)
    prov = benchlib.provenance({"A": prov_bin["A"], "B": prov_bin["B"]}, args.note)
    benchlib.write_result("ab", "Two builds timed against each other, interleaved (`bench/ab.py`)", prov,
                          {"meta": meta, "results": {"A": res["A"], "B": res["B"]}, "round_ratios": res["round_ratios"],
                           "round_ratio": res["round_ratio"], "freq_rel_diff": res["freq_rel_diff"], "samples": samples}, md, args.results)
    print()
    print(md)
    methods.warn_load({"load_before": load_before, "load_after": meta["load_after"]})
    if len(fa) != len(fb) or res["freq_rel_diff"] > 1e-6:
        print(f"WARNING: the two builds' frequencies differ by {res['freq_rel_diff']:.1e}: they did not compute the same model")


if __name__ == "__main__":
    main()
