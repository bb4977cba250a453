#!/usr/bin/env python3
"""flexcms performance benchmark: Craig-Bampton of the 165,636-DOF steel bar.

    python3 bench/perf.py [--np 1 2] [--repeats 3] [--variants default,slepc,baseline] [--interleave]
                          [--events CmsBlockSolve,CmsSpmm] [--large] [--shifted] [--note TEXT]

The part: meshes/bar_bench.geo (1.0 x 0.1 x 0.05 m, tet10, 55,212 nodes, 165,636 DOF, 163,338
free once the two spider faces are tied), steel E 2.1e11 Pa, nu 0.3, rho 7850 kg/m^3, free, an
RBE2 spider on each end face (end_a, end_b) as the two attachment points (12 boundary DOF),
Craig-Bampton with 20 fixed-boundary modes, orthonormalized, written to HDF5: options/bar_cb.yml
with the mesh replaced.

For every variant and rank count, --repeats runs (variant after variant, or with --interleave
one run of each per round, so that a comparison sees one machine state); per run:
  wall           process start to exit (mpiexec included), measured here
  factorization  the one numeric factorization of K_ii (analysis + numeric, flexcms' summary)
  ratio          wall / factorization of the same run
  analysis, numeric phase, wall / numeric phase
                 the factorization's two parts (MUMPS set-up, ordering and symbolic analysis;
                 the numeric phase, JOB = 2) and the ratio to the numeric phase alone (direct
                 MUMPS interface only)
  flops, GFLOP/s per core
                 MUMPS' flops of the elimination, and the busiest rank's flops per second of
                 the numeric phase (that rank sets its time; compare with the BLAS' dgemm)
  stages         the summary's stage times; peak RSS, system time and minor page faults of
                 every rank (/usr/bin/time; the busiest rank's, medians): the price of fresh
                 memory, which varies between machines of this kind
  events         with --events (default: the eigensolver's and MUMPS' kernels), every run under
                 -log_view; the named PETSc events' times per stage (slowest rank, medians):
                 where the time of a stage goes
  error          max relative error of the first 10 elastic frequencies against the full model
                 (modal reduction of the same free part with the same spiders, cached)
Times are medians over the repeats; the ratio is the median of the per-run ratios. The 2-rank
parallel efficiency T1 / (2 T2) is reported per stage when both rank counts ran.

Variants: default (what a user gets); petsc_mumps (-factor_type petsc: PETSc's
MATSOLVERMUMPS instead of flexcms' direct MUMPS interface); no_blocks (-factor_mat_mumps_icntl_15 0:
the MUMPS analysis on variables instead of node blocks); ompi_default (FLEXCMS_MPI_DEFAULTS=0:
Open MPI's own transport selection instead of shared memory on one node); slepc
(-fixed_eps_type krylovschur: SLEPc's Krylov-Schur instead of the block eigensolver); baseline (the
plain PETSc pipeline: SLEPc eigensolver, MatSetValues assembly, input node order, PETSc's MUMPS
interface, Open MPI's transport selection). On request only: pord, vertex_ordering, own_start,
no_node_blocks, orth_cgs2, basis80, m100, m100_step, m100_step_all (VARIANTS below says what each
changes). --large: the 10^6-DOF variant of the part (gmsh -setnumber h 0.0047), default
variant, one run per rank count, written as the benchmark perf_large. --shifted: the shifted
problems (modal, Craig-Chang) with the block eigensolver and with SLEPc, interleaved.

Results: bench/results/perf/<date>-<machine>.md and .json (bench/benchlib.py: the layout and the
provenance every result records); --large also bench/results/perf_large/.
"""
import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import methods  # noqa: E402  (Runner, parse_summary, mesh, reference, median, log)

ROOT = methods.ROOT
CB = ["-cms_method", "cb", "-cms_nmodes", "20", "-cms_orthonormalize", "true"] + methods.SPIDERS + methods.INTERFACE
VARIANTS = {  # options, or (options, environment)
    "default": [],
    "petsc_mumps": ["-factor_type", "petsc"],  # PETSc's MATSOLVERMUMPS instead of the direct interface
    "no_blocks": ["-factor_mat_mumps_icntl_15", "0"],  # MUMPS analysis on variables, not node blocks
    "pord": ["-factor_vertex_ordering", "0"],  # MUMPS' PORD instead of the vertex ordering (the default on 2+ ranks)
    "vertex_ordering": ["-factor_vertex_ordering"],  # the vertex ordering on 1 rank too
    "ompi_default": ([], {"FLEXCMS_MPI_DEFAULTS": "0"}),  # Open MPI's own transport selection (UCX probe)
    "basis80": ["-fixed_eps_ncv", "80"],  # a larger block eigensolver basis (2 nev + 5 b)
    "own_start": ["-fixed_eps_blocklanczos_start_shared", "false"],  # the start block solved by the eigensolver, not with the constraint modes
    "no_node_blocks": ["-cms_spmm_node_blocks", "false"],  # the mass products entry by entry, not one scalar per alpha I_3 node block
    "orth_cgs2": ["-fixed_eps_blocklanczos_orth", "cgs2"],  # two full Gram-Schmidt passes per block
    "slepc": ["-fixed_eps_type", "krylovschur"],
    # 100 modes; with the final inverse-iteration step held to 5e-9 it happens on a few vectors in
    # every run (at the default 1e-8 in some runs only): on those (default) or on all 100
    "m100": ["-cms_nmodes", "100"],
    "m100_step": ["-cms_nmodes", "100", "-fixed_eps_blocklanczos_purify_tol", "5e-9"],
    "m100_step_all": ["-cms_nmodes", "100", "-fixed_eps_blocklanczos_purify_tol", "5e-9", "-fixed_eps_blocklanczos_purify", "all"],
    # the plain PETSc pipeline, as far as options reach (the sparse x dense kernel is always flexcms')
    "baseline": (["-fixed_eps_type", "krylovschur", "-cms_assembly", "petsc", "-cms_node_order", "input", "-factor_type", "petsc"],
                 {"FLEXCMS_MPI_DEFAULTS": "0"}),
}
EVENTS = "CmsMumpsFactor,CmsMumpsSolve,CmsBlockSolve,CmsBlockOrth,CmsBlockRR,CmsBlockFinish,CmsSpmm,CmsElemMatrices,CmsH5Write"
NCMP = 10
PAR_STAGES = ["read", "partition", "assemble", "factor", "constraint modes", "eigensolve", "projection", "orthonormalization", "check", "write"]


class PerfRunner(methods.Runner):
    def run(self, np, opts, env=None):
        """As methods.Runner.run, with every rank under /usr/bin/time for its peak RSS, system
        time and minor page faults."""
        cmd = ["/usr/bin/time", "-f", "flexcms-peak-rss-kb %M flexcms-sys-s %S flexcms-minflt %R", self.flexcms] + opts
        if np > 1:
            cmd = ["mpiexec", "--oversubscribe", "-n", str(np)] + cmd
        t0 = time.time()
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=dict(self.env, **(env or {})),
                           cwd=self.work, timeout=self.timeout)
        return p.returncode, p.stdout, time.time() - t0


def frequencies(path):
    freq, kind, _ = methods.read_modes(path)
    return sorted(f for f, k in zip(freq, kind) if k != "rigid")


def one_run(args, runner, msh, ref, label, np, extra, r):
    """Run r + 1 of a variant: the summary's numbers, wall, peak RSS, error; or an error entry."""
    extra, env = extra if isinstance(extra, tuple) else (extra, {})
    out = os.path.join(args.work, f"perf_{label}_np{np}.h5")
    log = os.path.join(args.work, f"perf_{label}_np{np}.log_view") if args.events else None
    rc, text, wall = runner.run(np, ["-mesh", msh] + methods.MATERIAL + CB + extra + ["-output", out, "-cms_progress", "0"]
                                + (["-log_view", ":" + log] if log else []), env)
    if rc != 0:
        methods.log(f"  {label} np {np}: FAILED (exit {rc}): {methods.first_error(text)}")
        return {"failed": methods.first_error(text)}
    s = methods.parse_summary(text)
    f = frequencies(out)
    os.remove(out)
    el = ref["elastic_hz"][:NCMP]
    s["wall"] = wall
    s["rss_kb"] = [int(x) for x in re.findall(r"flexcms-peak-rss-kb (\d+)", text)]
    s["sys_s"] = [float(x) for x in re.findall(r"flexcms-sys-s ([0-9.]+)", text)]
    s["minflt"] = [int(x) for x in re.findall(r"flexcms-minflt (\d+)", text)]
    s["max_rel_error"] = max(abs(a - b) / b for a, b in zip(f[:NCMP], el))
    s["ratio"] = wall / s["numeric_factor"] if s.get("numeric_factor") else None
    s["ratio_numeric"] = wall / s["factor_numeric"] if s.get("factor_numeric") else None
    s["gflops_numeric"] = s["factor_flops_busiest"] / s["factor_numeric"] * 1e-9 if s.get("factor_numeric") and s.get("factor_flops_busiest") else None
    if log:
        s["events"] = logged_events(log, args.events.split(","))
        os.remove(log)
    methods.log(f"  {label} np {np} run {r + 1}: wall {wall:.2f} s, factorization {s.get('numeric_factor', 0):.2f} s, ratio {s['ratio']:.2f}, error {s['max_rel_error']:.2e}")
    return s


def logged_events(path, names):
    """{"stage/event": max time over the ranks [s]} of the named events in a -log_view file."""
    ev, stage = {}, None
    for line in open(path):
        m = re.match(r"--- Event Stage \d+: (.+)", line)
        if m:
            stage = m.group(1).strip()
            continue
        f = line.split()
        if stage and stage != "Main Stage" and len(f) > 3 and f[0] in names:
            ev[f"{stage}/{f[0]}"] = float(f[3])
    return ev


def summarize(label, np, samples):
    """Medians over the runs of one variant and rank count."""
    bad = [s for s in samples if "failed" in s]
    if bad:
        return {"label": label, "np": np, "error": bad[0]["failed"]}
    med = methods.median
    stages = {k: med([s["stages"].get(k) for s in samples]) for k in samples[0]["stages"]}
    return {"label": label, "np": np, "repeats": len(samples), "wall": med([s["wall"] for s in samples]),
            "total": med([s["total"] for s in samples]), "factorization": med([s["numeric_factor"] for s in samples]),
            "ratio": med([s["ratio"] for s in samples]), "stages": stages,
            "analysis": med([s.get("factor_analysis") for s in samples]), "numeric": med([s.get("factor_numeric") for s in samples]),
            "ratio_numeric": med([s.get("ratio_numeric") for s in samples]),
            "flops": med([s.get("factor_flops") for s in samples]), "gflops_numeric": med([s.get("gflops_numeric") for s in samples]),
            "rss_mb_max_rank": max(max(s["rss_kb"] or [0]) for s in samples) / 1024.0,
            "sys_max_rank": med([max(s["sys_s"]) if s.get("sys_s") else None for s in samples]),
            "minflt_max_rank": med([max(s["minflt"]) if s.get("minflt") else None for s in samples]),
            "max_rel_error": max(s["max_rel_error"] for s in samples), "eig_residual": max(s.get("eig_residual", 0) for s in samples),
            "dof_free": samples[0].get("dof_free"), "blas": samples[0].get("blas"), "samples": samples,
            "events": {k: med([s.get("events", {}).get(k) for s in samples]) for k in samples[0].get("events", {})}}


def run_variants(args, runner, msh, ref, cases, repeats, interleave):
    """cases: (label, np, extra) triples. Every case `repeats` times, either case after case or
    (interleave) one run of every case per round, so that all see the same machine state."""
    samples = {i: [] for i in range(len(cases))}
    if interleave:
        for r in range(repeats):
            for i, (label, np, extra) in enumerate(cases):
                samples[i].append(one_run(args, runner, msh, ref, label, np, extra, r))
    else:
        for i, (label, np, extra) in enumerate(cases):
            for r in range(repeats):
                samples[i].append(one_run(args, runner, msh, ref, label, np, extra, r))
                if "failed" in samples[i][-1]:
                    break
    return [summarize(label, np, samples[i]) for i, (label, np, _) in enumerate(cases)]


def fmt(x, f="{:.2f}"):
    return "" if x is None else f.format(x)


def table(meta, rows):
    out = [f"{meta['mesh']}, {meta['dof']} free DOF, Craig-Bampton, 12 boundary DOF (2 RBE2 spiders), 20 fixed-boundary modes (variants m100*: 100), orthonormalized, HDF5; "
           f"BLAS {meta['blas']}, {meta['ncores']} cores; medians of {meta['repeats']} run(s){', interleaved' if meta.get('interleave') else ''}; load average {meta['load_before']:.1f} before, {meta['load_after']:.1f} after", ""]
    names = sorted({k for r in rows if "stages" in r for k in r["stages"]}, key=lambda k: PAR_STAGES.index(k) if k in PAR_STAGES else 99)
    out.append("| variant | ranks | wall [s] | factorization [s] | wall / factorization | analysis [s] | numeric phase [s] | wall / numeric phase | flops | GFLOP/s per core | "
               + " | ".join(names) + " | peak RSS / rank [MB] | system time / rank [s] | minor faults / rank | max rel. error (10 freq.) |")
    out.append("|---|---|---|---|---|---|---|---|---|---|" + "---|" * len(names) + "---|---|---|---|")
    for r in rows:
        if "error" in r:
            out.append(f"| {r['label']} | {r['np']} | failed: {r['error']} |")
            continue
        out.append(f"| {r['label']} | {r['np']} | {fmt(r['wall'])} | {fmt(r['factorization'])} | {fmt(r['ratio'])} | {fmt(r.get('analysis'))} | {fmt(r.get('numeric'))} | {fmt(r.get('ratio_numeric'))} | {fmt(r.get('flops'), '{:.3g}')} | {fmt(r.get('gflops_numeric'), '{:.1f}')} | "
                   + " | ".join(fmt(r["stages"].get(k)) for k in names)
                   + f" | {fmt(r['rss_mb_max_rank'], '{:.0f}')} | {fmt(r.get('sys_max_rank'))} | {fmt(r.get('minflt_max_rank'), '{:.0f}')} | {fmt(r['max_rel_error'], '{:.2e}')} |")
    eff = [r for r in rows if "stages" in r]
    for label in sorted({r["label"] for r in eff}):
        one = next((r for r in eff if r["label"] == label and r["np"] == 1), None)
        two = next((r for r in eff if r["label"] == label and r["np"] == 2), None)
        if one and two:
            items = [f"{k} {one['stages'][k] / (2 * two['stages'][k]):.2f}" for k in names if one["stages"].get(k) and two["stages"].get(k)]
            out += ["", f"2-rank parallel efficiency T1/(2 T2), {label}: " + ", ".join(items) + f"; wall {one['wall'] / (2 * two['wall']):.2f}"]
    evs = [r for r in rows if r.get("events")]
    if evs:
        keys = sorted({k for r in evs for k in r["events"]}, key=lambda k: (PAR_STAGES.index(k.split("/")[0]) if k.split("/")[0] in PAR_STAGES else 99, k))
        out += ["", "Logged events (`-log_view`, the slowest rank, medians) [s]:", "", "| variant | ranks | " + " | ".join(keys) + " |",
                "|---|---|" + "---|" * len(keys)]
        out += [f"| {r['label']} | {r['np']} | " + " | ".join(fmt(r["events"].get(k), "{:.3f}") for k in keys) + " |" for r in evs]
    st = meta.get("startup")
    if st:
        out += ["", f"Start-up, `mpiexec -n {st['np']} flexcms -help` (process start to exit, medians of {st['repeats']}, interleaved): "
                f"shared-memory transport (default) {st['default']:.3f} s, Open MPI's own selection (FLEXCMS_MPI_DEFAULTS=0) {st['ompi']:.3f} s, "
                f"difference {st['ompi'] - st['default']:.3f} s"]
    return "\n".join(out) + "\n"


SHIFTED = {"modal": ["-cms_method", "modal", "-cms_nmodes", "26"] + methods.SPIDERS,
           "cc": ["-cms_method", "cc", "-cms_nmodes", "20"] + methods.SPIDERS + methods.INTERFACE}


def shifted(args, runner, msh, ref, np):
    """The shifted problems (modal, Craig-Chang free interface: K - sigma M) with the block
    eigensolver (the default) and SLEPc's Krylov-Schur, interleaved runs: wall, eigensolve,
    the largest eigensolver residual and the frequency error against the full model."""
    rows = []
    samples = {(m, e): [] for m in SHIFTED for e in ("blocklanczos", "krylovschur")}
    for r in range(args.repeats):
        for (m, e), acc in samples.items():
            out = os.path.join(args.work, f"perf_shifted_{m}_{e}.h5")
            rc, text, wall = runner.run(np, ["-mesh", msh] + methods.MATERIAL + SHIFTED[m] + ["-free_eps_type", e, "-output", out, "-cms_progress", "0"])
            if rc != 0:
                sys.exit(f"perf.py: {m} with {e} failed (exit {rc}): {methods.first_error(text)}")
            s = methods.parse_summary(text)
            f = frequencies(out)
            os.remove(out)
            acc.append({"wall": wall, "eigensolve": s["stages"].get("eigensolve"), "residual": s.get("eig_residual"),
                        "error": max(abs(a - b) / b for a, b in zip(f[:NCMP], ref["elastic_hz"][:NCMP]))})
            methods.log(f"  shifted {m} {e} np {np} run {r + 1}: wall {wall:.2f} s, eigensolve {acc[-1]['eigensolve']:.2f} s, residual {acc[-1]['residual']:.1e}")
    for (m, e), acc in samples.items():
        rows.append({"method": m, "eigensolver": e, "np": np, "wall": methods.median([a["wall"] for a in acc]),
                     "eigensolve": methods.median([a["eigensolve"] for a in acc]), "residual": max(a["residual"] for a in acc),
                     "error": max(a["error"] for a in acc), "samples": acc})
    return rows


def shifted_table(rows):
    out = ["", f"Shifted problems (free part, RBE2 spiders; modal 26 modes, cc 20 modes + 12 attachment modes), {rows[0]['np']} ranks, medians, interleaved runs:", "",
           "| method | eigensolver | wall [s] | eigensolve [s] | max eigensolver residual | max rel. error (10 freq.) |", "|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['method']} | {r['eigensolver']} | {r['wall']:.2f} | {r['eigensolve']:.2f} | {r['residual']:.1e} | {r['error']:.2e} |")
    return "\n".join(out) + "\n"


def startup(args, runner, np, repeats=7):
    """Median wall time of `mpiexec -n np flexcms -help`, with and without flexcms' transport
    defaults, interleaved so that both see the same machine."""
    t = {"default": [], "ompi": []}
    for _ in range(repeats):
        for key, env in (("default", {}), ("ompi", {"FLEXCMS_MPI_DEFAULTS": "0"})):
            cmd = ["mpiexec", "--oversubscribe", "-n", str(np), args.flexcms, "-help"]
            t0 = time.time()
            subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=dict(runner.env, **env), cwd=args.work)
            t[key].append(time.time() - t0)
    return {"np": np, "repeats": repeats, "default": methods.median(t["default"]), "ompi": methods.median(t["ompi"]), "samples": t}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "bar_bench.geo"))
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--variants", default="default,petsc_mumps,no_blocks,ompi_default,slepc,baseline",
                    help="comma-separated, of: " + ", ".join(VARIANTS) + "; none: only --large or --shifted")
    ap.add_argument("--large", action="store_true", help="also the 10^6-DOF variant (gmsh -setnumber h 0.0047), default variant, 1 run per rank count (result: perf_large)")
    ap.add_argument("--work", default=None)
    ap.add_argument("--results", default=methods.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--fresh-reference", action="store_true")
    ap.add_argument("--note", default="", help="free text recorded in the result files")
    ap.add_argument("--interleave", action="store_true", help="one run of every variant and rank count per round (same machine state for all) instead of variant after variant")
    ap.add_argument("--events", default=EVENTS, help=f"comma-separated PETSc log events: every run with -log_view, their times per stage in a table (default {EVENTS}; none: no -log_view)")
    ap.add_argument("--shifted", action="store_true", help="also modal and Craig-Chang (shifted K - sigma M) with the block eigensolver and with SLEPc, on the largest rank count")
    args = ap.parse_args()
    methods.ensure_h5py()
    if args.events == "none":
        args.events = ""
    variants = [] if args.variants == "none" else [v for v in args.variants.split(",") if v]
    bad = [v for v in variants if v not in VARIANTS]
    if bad:
        sys.exit(f"perf.py: unknown variant(s) {', '.join(bad)}; the variants are: {', '.join(VARIANTS)}")
    args.geo = os.path.abspath(args.geo)
    args.flexcms = os.path.abspath(os.environ.get("FLEXCMS", os.path.join(ROOT, "build", "flexcms")))
    if not os.access(args.flexcms, os.X_OK):
        sys.exit(f"perf.py: no flexcms executable at {args.flexcms} (set FLEXCMS or run bash scripts/build.sh)")
    args.work = os.path.abspath(args.work or os.path.join(os.path.dirname(args.flexcms), "perf"))
    os.makedirs(args.work, exist_ok=True)
    runner = PerfRunner(args)
    t0, load_before = time.time(), os.getloadavg()[0]
    msh, key = methods.mesh(args)
    ref_args = argparse.Namespace(**vars(args))
    ref_args.np = max(args.np)
    ref = methods.reference(ref_args, runner, msh, key)
    rows = run_variants(args, runner, msh, ref, [(label, np, VARIANTS[label]) for label in variants for np in args.np],
                        args.repeats, args.interleave)
    srows = shifted(args, runner, msh, ref, max(args.np)) if args.shifted else []
    if rows or srows:
        st = startup(args, runner, max(args.np))
        methods.log(f"start-up ({st['np']} ranks, -help): default {st['default']:.3f} s, Open MPI's selection {st['ompi']:.3f} s")
        ok = next((r for r in rows if "stages" in r), {})
        meta = {"mesh": os.path.relpath(args.geo, ROOT), "dof": ok.get("dof_free"), "blas": ok.get("blas"), "ncores": os.cpu_count(),
                "repeats": args.repeats, "interleave": args.interleave, "load_before": load_before, "load_after": os.getloadavg()[0],
                "seconds": time.time() - t0, "reference": ref["options"], "startup": st, "shifted": srows}
        methods.publish(args, "perf", "Craig-Bampton performance (`bench/perf.py`)", meta, rows,
                        table(meta, rows) + (shifted_table(srows) if srows else ""))
    if args.large:
        large = os.path.join(args.work, "bar_bench_1M.msh")
        if not os.path.exists(large):
            methods.log("mesh: gmsh -3 -setnumber h 0.0047 (10^6 DOF) ...")
            subprocess.run(["gmsh", "-3", "-format", "msh41", "-bin", "-setnumber", "h", "0.0047", args.geo, "-o", large], check=True, stdout=subprocess.DEVNULL)
        lref = {"elastic_hz": ref["elastic_hz"]}  # the coarse reference: a discretization-error measure only
        t1, lb = time.time(), os.getloadavg()[0]
        lrows = []
        for np in args.np:
            lrows += run_variants(args, runner, large, lref, [("default (error against the 165k-DOF reference)", np, [])], 1, False)
        ok = next((r for r in lrows if "stages" in r), {})
        lmeta = {"mesh": os.path.relpath(args.geo, ROOT) + " with -setnumber h 0.0047", "dof": ok.get("dof_free"), "blas": ok.get("blas"),
                 "ncores": os.cpu_count(), "repeats": 1, "interleave": False, "load_before": lb, "load_after": os.getloadavg()[0],
                 "seconds": time.time() - t1, "reference": ref["options"] + " on the 165k-DOF mesh"}
        methods.publish(args, "perf_large", "Craig-Bampton performance at 10^6 DOF (`bench/perf.py --large`)", lmeta, lrows, table(lmeta, lrows))


if __name__ == "__main__":
    main()
