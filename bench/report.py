#!/usr/bin/env python3
"""Render docs/performance.md from the latest result of every benchmark in bench/results/.

    python3 bench/report.py [--results bench/results] [--out docs/performance.md] [--check]

Every figure on the page is read from a result file (bench/results/<benchmark>/<date>-<machine>.json,
the newest of each benchmark), and every section names the machine, date and commit of its
result, the command that reproduces it and the file itself. Whether the code (src/, include/,
CMakeLists.txt) has changed since a result's commit is computed from git when the page is
rendered. --check: exit 1 if the page on disk differs from what the results give (a stale page).
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import benchlib  # noqa: E402

ROOT = benchlib.ROOT
OUT = os.path.join(ROOT, "docs", "performance.md")
STAGES = ["read", "partition", "assemble", "factor", "constraint modes", "eigensolve", "projection", "orthonormalization", "check", "write"]
# what each PETSc event of the stage tables measures (names registered in src/)
EVENTS = {"CmsMumpsFactor": "MUMPS' numeric factorization", "CmsMumpsSolve": "MUMPS solves with the factor",
          "CmsBlockSolve": "the eigensolver's block solves with the factor", "CmsBlockOrth": "the eigensolver's block M-orthogonalization",
          "CmsBlockRR": "the eigensolver's Rayleigh-Ritz steps", "CmsBlockFinish": "the eigensolver's final refinement",
          "CmsBlockPurify": "the eigensolver's final inverse-iteration step", "CmsSpmm": "sparse matrix times dense block products",
          "CmsElemMatrices": "element matrices", "CmsH5Write": "HDF5 writes"}


def f2(x, f="{:.2f}"):
    return "-" if x is None else f.format(x)


def pct(x, total):
    return f"{100.0 * x / total:.0f} %" if x is not None and total else "-"


def code_changes(commit):
    """Commits that changed the code since commit (None if git cannot tell)."""
    sha = (commit or "").replace("-dirty", "")
    if not sha or not benchlib.resolve_commit(sha):
        return None
    out = benchlib.git(["rev-list", "--count", f"{sha}..HEAD", "--"] + benchlib.BUILD_INPUTS, ROOT)
    return int(out) if out is not None else None


def provenance_lines(d, out_dir):
    p = d["provenance"]
    bins = p.get("binaries", {})
    commits = "; ".join(f"{k} {benchlib.commit_text(v)}" for k, v in bins.items()) if len(bins) > 1 else \
        (benchlib.commit_text(next(iter(bins.values()))) if bins else p.get("commit"))
    md = os.path.splitext(d["_path"])[0] + ".md"
    date = p["date"].replace("T", " ").replace("Z", " UTC")
    lines = [f"Machine {benchlib.machine_text(p['machine'])}; {date}; commit {commits}.",
             f"Reproduce: `{p['command']}`. Result: [{os.path.relpath(md, ROOT)}]({os.path.relpath(md, out_dir)}) (every run: the `.json` beside it)."]
    if p.get("note"):
        lines.append(f"Note recorded with the run: {p['note']}")
    code = [v.get("source_commit") or v.get("commit") for v in bins.values()] or [p.get("commit")]
    n = [code_changes(c) for c in code if c and c not in ("unknown", "not recorded")]
    if n and all(x is not None for x in n) and max(n) > 0:
        lines.append(f"The code has changed in {max(n)} commit(s) since (git, at rendering): these figures are of the code at the commit above.")
    return [" ".join(lines), ""]


def stage_split(row):
    """Stage rows of one run: (name, seconds, share of flexcms' total), largest first."""
    st = row.get("stages", {})
    total = row.get("total") or sum(v for v in st.values() if v)
    return [(k, st[k], pct(st[k], total)) for k in sorted(st, key=lambda k: -(st[k] or 0)) if st.get(k)], total


def events_split(row):
    ev = row.get("events") or {}
    return sorted(((k, v) for k, v in ev.items() if v), key=lambda kv: -kv[1])


PARTS = {"perf": ("Craig-Bampton benchmark", "free steel bar with RBE2 spiders on both end faces"),
         "perf_large": ("Craig-Bampton at 10^6 DOF", "free steel bar with RBE2 spiders on both end faces"),
         "shells": ("Craig-Bampton of a shell model", "free steel tube of flat 4-node shells (6 DOF per node, wall 2 mm) with RBE2 "
                    "spiders on both end circles")}


def perf_section(d, out_dir, kind="perf"):
    runs = [r for r in d["runs"] if "stages" in r]
    m = d["meta"]
    title, part = PARTS[kind]
    L = [f"## {title}", ""]
    L.append(f"`{m['mesh']}`: {m.get('dof')} free DOF, {part} as the interface "
             f"(12 boundary DOF), 20 fixed-boundary modes, orthonormalized, written to HDF5; medians of {m.get('repeats')} run(s)"
             f"{', interleaved' if m.get('interleave') else ''}; one BLAS thread per rank.")
    L.append("")
    L += provenance_lines(d, out_dir)
    L += ["| variant | ranks | wall [s] | factorization [s] | wall / factorization | eigensolve [s] | GFLOP/s per core (numeric phase) | peak RSS / rank [MB] | max rel. error, 10 frequencies |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        L.append(f"| {r['label']} | {r['np']} | {f2(r.get('wall'))} | {f2(r.get('factorization'))} | {f2(r.get('ratio'))} | "
                 f"{f2(r['stages'].get('eigensolve'))} | {f2(r.get('gflops_numeric'), '{:.1f}')} | {f2(r.get('rss_mb_max_rank'), '{:.0f}')} | "
                 f"{f2(r.get('max_rel_error'), '{:.2e}')} |")
    L.append("")
    main = max((r for r in runs if r["label"].startswith("default")), key=lambda r: r["np"], default=runs[0] if runs else None)
    if main:
        split, total = stage_split(main)
        (k1, v1, s1), (k2, v2, s2) = (split + [("-", 0, "-")] * 2)[:2]
        L.append(f"Where the time goes ({main['label']} variant, {main['np']} rank(s)): {k1} {s1} and {k2} {s2} of flexcms' total of "
                 f"{f2(total)} s ({f2(main.get('wall'))} s wall; the rest is process start-up and MPI). The stages:")
        L.append("")
        L += ["| stage | time [s] | share of the total |", "|---|---|---|"] + [f"| {k} | {v:.2f} | {s} |" for k, v, s in split]
        L.append("")
        if main.get("numeric") and main.get("analysis"):
            L.append(f"The factorization is MUMPS' analysis ({main['analysis']:.2f} s: set-up, ordering, symbolic) and its numeric phase "
                     f"({main['numeric']:.2f} s, {f2(main.get('flops'), '{:.3g}')} flops, {f2(main.get('gflops_numeric'), '{:.1f}')} GFLOP/s "
                     f"per core on the busiest rank).")
            L.append("")
        ev = events_split(main)
        if ev:
            L += ["PETSc events of the same runs (`-log_view`, the slowest rank, medians; an event's time includes the events it calls, "
                  "e.g. the MUMPS solves inside the block solves):", "", "| stage / event | what | time [s] |", "|---|---|---|"]
            L += [f"| {k} | {EVENTS.get(k.split('/')[-1], '')} | {v:.3f} |" for k, v in ev]
            L.append("")
        else:
            L.append("The factor stage is the one numeric factorization of K_ii; the eigensolve stage is the block shift-invert "
                     "Lanczos iteration on that factor (block solves, mass products, M-orthogonalization, Rayleigh-Ritz steps). This "
                     "result holds no PETSc event times, so how the eigensolve splits among those is not given here; `bench/perf.py` "
                     "records them by default.")
            L.append("")
        one = next((r for r in runs if r["label"] == main["label"] and r["np"] == 1), None)
        if one and main["np"] == 2:
            eff = [f"{k} {one['stages'][k] / (2 * main['stages'][k]):.2f}" for k in STAGES if one["stages"].get(k) and main["stages"].get(k)]
            L.append(f"2-rank parallel efficiency T1 / (2 T2): wall {one['wall'] / (2 * main['wall']):.2f}; " + ", ".join(eff) + ".")
            L.append("")
    st = m.get("startup")
    if st:
        L.append(f"Start-up, `mpiexec -n {st['np']} flexcms -help` (medians of {st['repeats']}, interleaved): {st['default']:.3f} s with flexcms' "
                 f"shared-memory transport defaults, {st['ompi']:.3f} s with Open MPI's own selection (`FLEXCMS_MPI_DEFAULTS=0`).")
        L.append("")
    return L


def exudyn_section(d, out_dir):
    L = ["## flexcms against Exudyn", ""]
    L.append(f"The same part ({d['dofs']} DOF, free, RBE2 interfaces at both ends, {d['nmodes']} fixed-boundary modes) reduced by flexcms end to end "
             f"(`mpiexec -n {d['ranks']}`, process start to exit) and by Exudyn {d['exudyn_version']}'s `ComputeHurtyCraigBamptonModes` on the same "
             f"K and M (one process, {d.get('exudyn_blas_threads', 1)} BLAS thread).")
    L.append("")
    L += provenance_lines(d, out_dir)
    L += ["| | time [s] |", "|---|---|",
          f"| flexcms, wall (median of {len(d['flexcms_wall_s'])}) | {d['flexcms_wall_median_s']:.2f} |",
          f"| Exudyn, wall | {d['exudyn_hcb_s']:.2f} |",
          f"| ratio Exudyn / flexcms, wall | {d['ratio_exudyn_over_flexcms']:.1f} |"]
    if d.get("flexcms_cpu_s"):
        import statistics
        c = statistics.median(d["flexcms_cpu_s"])
        L.append(f"| ratio Exudyn / flexcms, CPU time of all processes | {d['exudyn_hcb_cpu_s'] / c:.1f} |")
    L += ["", f"Agreement: fixed-boundary frequencies to {d['fixed_boundary_hz']['max_rel_diff']:.1e}, the first "
          f"{len(d['elastic_hz']['flexcms'])} free-free elastic frequencies of the two reduced models to {d['elastic_hz']['max_rel_diff']:.1e} "
          f"(max relative difference). Exudyn's peak memory: {d['exudyn_peak_rss_gib']:.2f} GiB.", ""]
    return L


def ab_section(d, out_dir):
    m, A, B = d["meta"], d["results"]["A"], d["results"]["B"]
    L = ["## Two builds, interleaved", "", f"`{m['mesh']}` on {m['np']} ranks, {m['nmodes']} modes; {m['repeats']} rounds A B.", ""]
    L += provenance_lines(d, out_dir)
    L += ["| | wall [s] | factorization [s] | eigensolve [s] |", "|---|---|---|---|",
          f"| A `{m['A']['spec']}` | {f2(A['wall'])} | {f2(A['factorization'])} | {f2(A['stages'].get('eigensolve'))} |",
          f"| B `{m['B']['spec']}` | {f2(B['wall'])} | {f2(B['factorization'])} | {f2(B['stages'].get('eigensolve'))} |", "",
          f"Median of the per-round wall ratios B / A: {d['round_ratio']:.3f}; elastic frequencies agree to {d['freq_rel_diff']:.1e}.", ""]
    return L


def many_boundary_section(d, out_dir):
    L = ["## Many boundary DOF", "", "Craig-Bampton of `meshes/bdof_block_hex20.geo` with its whole face z = 0 as the interface: the reduced model has "
         "about as many modes as boundary DOF, so the dense stages dominate.", ""]
    L += provenance_lines(d, out_dir)
    stg = ["constraint modes", "eigensolve", "projection", "orthonormalization", "write"]
    L += ["| binary | boundary DOF | modes | wall [s] | " + " | ".join(f"{s} [s]" for s in stg) + " |", "|---|---|---|---|" + "---|" * len(stg)]
    for r in d["rows"]:
        L.append(f"| {r['binary']} | {r['boundary_dofs']} | {r['modes']} | {r['wall']:.2f} | " + " | ".join(f2(r.get(s), "{:.3f}") for s in stg) + " |")
    L.append("")
    return L


def methods_section(d, out_dir):
    m = d["meta"]
    L = ["## Choosing a method", "", f"`{m['mesh']}` ({m['dof_free']} free DOF), free, RBE2 spiders on both ends; {m['np']} rank(s), medians of "
         f"{m['repeats']}; error of the first k elastic frequencies against the full model (`{m['reference_options']}`).", ""]
    L += provenance_lines(d, out_dir)
    L += ["| method | retained modes m | reduced size | total [s] | factorization [s] | eigensolve [s] | max rel. error | mean rel. error |",
          "|---|---|---|---|---|---|---|---|"]
    for r in d["runs"]:
        if r.get("total") is None:
            continue
        L.append(f"| {r['label']} | {r['modes']} | {r.get('final_modes')} | {f2(r['total'])} | {f2(r.get('factor'))} | {f2(r.get('eigensolve'))} | "
                 f"{f2(r.get('max_rel_error'), '{:.2e}')} | {f2(r.get('mean_rel_error'), '{:.2e}')} |")
    L.append("")
    return L


def accuracy_section(d, out_dir, kind):
    L = [f"## Run time against error, {kind} spiders", ""]
    refs = d.get("references", {})
    L.append("The free bar of `meshes/bar_sized.geo` at " + ", ".join(f"{s} ({r['free_dofs']} free DOF)" for s, r in refs.items())
             + f", {kind} spiders on both ends; against a Sturm-checked full-model reference: the frequency error of the first k elastic "
             "frequencies, the MAC of their shapes and the static error of the interface flexibility.")
    L.append("")
    L += provenance_lines(d, out_dir)
    png = os.path.splitext(d["_path"])[0] + ".png"
    if os.path.exists(png):
        L += [f"![error against run time]({os.path.relpath(png, out_dir)})", ""]
    L += ["| size | method | m | total [s] | peak RSS [MB] | max freq. error | min MAC | static error |", "|---|---|---|---|---|---|---|---|"]
    for r in d["runs"]:
        if r.get("total") is None:
            continue
        L.append(f"| {r['size']} | {r['method']} | {r['modes']} | {r['total']:.2f} | {f2(r.get('peak_rss_mb'), '{:.0f}')} | "
                 f"{f2(r.get('max_rel_error'), '{:.2e}')} | {f2(r.get('mac_min'), '{:.6f}')} | {f2(r.get('static_error'), '{:.2e}')} |")
    L.append("")
    return L


def system_section(d, out_dir):
    m = d["meta"]
    L = ["## The reduced body inside an assembly", ""]
    L.append(f"What the multibody code computes: the reduced bar (`{m['mesh']}`, {m['free_dofs']} equations, RBE2 spiders on both ends; enabled "
             f"modes and the rigid-body motion, as loaded from `/modes/*`) attached to ground springs on both attachment points (k N/m, "
             f"k L² N·m/rad), to point masses ({', '.join(f'{x:g}' for x in m['mass_ratios'])} times its mass, rotary inertia m (L/10)²) or to a "
             f"second bar (a chain joined rigidly at one end), against the full model of the same system. Largest relative error of the "
             f"first {m['k']} system frequencies (after the 6 zero ones of a free system) and 1 − MAC of their shapes at the attachment points, "
             "against flexcms' run time; cases with modes disabled: a band (`-cms_fmax`) and a list (`-cms_disable`).")
    L.append("")
    L += provenance_lines(d, out_dir)
    if d.get("plot") and os.path.exists(os.path.join(os.path.dirname(d["_path"]), d["plot"])):
        L += [f"![system error against run time]({os.path.relpath(os.path.join(os.path.dirname(d['_path']), d['plot']), out_dir)})", ""]
    for key, what in (("max_rel_error", f"Largest relative error of the first {m['k']} system frequencies (clamped limit: the body with its "
                                         "attachment points clamped against the full model clamped):"),
                      ("max_one_minus_mac", "Largest 1 − MAC of the same modes' shapes at the attachment points (rotations times L, "
                                            "index by index: a mode out of order shows as 1):")):
        L += [what, "", "| case | modes used | total [s] | " + " | ".join(m["systems"]) + (" | clamped limit |" if key == "max_rel_error" else " |"),
              "|---|---|---|" + "---|" * (len(m["systems"]) + (key == "max_rel_error"))]
        for r in d["runs"]:
            if "systems" not in r:
                continue
            L.append(f"| {r['label']} | {r['used']} / {r['modes']} | {r['total']:.2f} | " +
                     " | ".join(f2(r["systems"][s][key], "{:.1e}") for s in m["systems"]) +
                     (f" | {f2(r.get('clamped_max_rel_error'), '{:.1e}')} |" if key == "max_rel_error" else " |"))
        L.append("")
    L += [d.get("advice", ""), ""]
    return L


def lean_section(d, out_dir):
    L = ["## Full against lean runs", "", f"`options/bar_cb.yml` ({d['np']} rank(s), medians of {d['repeats']}): what a run not asked for costs.", ""]
    L += provenance_lines(d, out_dir)
    L += ["| run | options | wall [s] | flexcms total [s] | peak memory [MiB] | file [KiB] | reduced matrices = full |", "|---|---|---|---|---|---|---|"]
    for r in d["rows"]:
        L.append(f"| {r['variant']} | `{r['options']}` | {f2(r['wall_s'])} | {f2(r['total_s'])} | {r['peak_mib']:.0f} | {r['file_kib']:.0f} | "
                 f"{'yes' if r['reduced_equal_full'] else 'no'} |")
    L.append("")
    return L


def orderings_section(d, out_dir):
    m = d["meta"]
    L = ["## Fill-reducing orderings", "", f"The factorization of K_ii ({m['mesh_summary']}, clamped at end_a, end_b as the interface) with each of "
         "MUMPS' orderings; fill and flops as MUMPS reports them.", ""]
    L += provenance_lines(d, out_dir)
    L += ["| ranks | ordering | used | entries in the factors | flops (estimate) | factorization [s] |", "|---|---|---|---|---|---|"]
    for r in d["orderings"]:
        if r.get("factor") is None:
            continue
        L.append(f"| {r['ranks']} | {r['ordering']} | {r.get('mumps_ordering')} | {f2(r.get('factor_entries'), '{:,.0f}')} | "
                 f"{f2(r.get('flops_estimate'), '{:.3g}')} | {f2(r.get('factor'))} |")
    L.append("")
    return L


def at_a_glance(results):
    """One line per headline figure, from the same result files as the sections."""
    out = []
    d = benchlib.latest("perf", results)
    if d:
        for r in sorted((r for r in d["runs"] if r.get("label") == "default" and "stages" in r), key=lambda r: r["np"]):
            out.append(f"- Craig-Bampton, {d['meta'].get('dof')} free DOF, 20 modes, {r['np']} rank(s): {r['wall']:.2f} s wall, "
                       f"{r['ratio']:.2f} times its one factorization ({d['provenance']['date'][:10]}).")
    d = benchlib.latest("perf_large", results)
    if d:
        for r in (r for r in d["runs"] if "stages" in r):
            out.append(f"- The same at {d['meta'].get('dof')} free DOF, {r['np']} rank(s): {r['wall']:.1f} s wall, "
                       f"{r['rss_mb_max_rank'] / 1024:.1f} GiB per rank ({d['provenance']['date'][:10]}).")
    d = benchlib.latest("exudyn", results)
    if d:
        out.append(f"- Exudyn's Hurty-Craig-Bampton on the same K and M: {d['ratio_exudyn_over_flexcms']:.1f} times flexcms' wall time "
                   f"({d['provenance']['date'][:10]}).")
    return out


def scaling_section(d, out_dir):
    m = d["meta"]
    runs = [r for r in d["runs"] if "error" not in r]
    L = ["## Cost against model size", "",
         f"`{m['mesh']}` meshed at h = {', '.join(f'{h:g}' for h in m['h'])}, every method on {m['np']} ranks (cb and cc: 20 modes, "
         f"the two RBE2 spiders as the interface; modal: 26 with the 6 rigid); medians of {m['repeats']} run(s), the methods "
         "interleaved per size. Exponents p: least-squares fits of c n^p over the sizes, n the free DOF.", ""]
    L += provenance_lines(d, out_dir)
    png = os.path.splitext(d["_path"])[0] + ".png"
    if os.path.exists(png):
        L += [f"![cost against model size]({os.path.relpath(png, out_dir)})", ""]
    L += ["| free DOF | method | wall [s] | factorization [s] | flops | peak RSS / rank [MB] | largest stages (share of flexcms' total) |",
          "|---|---|---|---|---|---|---|"]
    for r in runs:
        split, _ = stage_split(r)
        L.append(f"| {r['dof_free']} | {r['method']} | {f2(r['wall'])} | {f2(r['factorization'])} | {f2(r.get('flops'), '{:.3g}')} | "
                 f"{f2(r.get('rss_mb'), '{:.0f}')} | {', '.join(f'{k} {sh}' for k, _, sh in split[:2])} |")
    L.append("")
    fits = m.get("fits", {})
    if fits:
        L += ["| method | p (wall) | p (factorization time) | p (flops) | p (peak RSS) |", "|---|---|---|---|---|"]
        L += [f"| {k} | {f2(v.get('wall'))} | {f2(v.get('factorization'))} | {f2(v.get('flops'))} | {f2(v.get('rss_mb'))} |" for k, v in fits.items()]
        L.append("")
    return L


def stress_cost_section(d, out_dir):
    m, res = d["meta"], d["results"]
    base = res.get("none", {})
    L = ["## The cost of modal stresses", "",
         f"`{m['mesh']}`: {m.get('dof_free')} free DOF, Craig-Bampton with 20 fixed-boundary modes ({m.get('final_modes')} final modes, "
         f"every one with stresses and strains at all nodes), {m['np']} ranks; medians of {m['repeats']} interleaved rounds.", ""]
    L += provenance_lines(d, out_dir)
    L += ["| variant | wall [s] | write stage [s] | stress recovery [s] | result file [MB] | wall − none [s] | file / none |", "|---|---|---|---|---|---|---|"]
    for k, r in res.items():
        L.append(f"| {k} | {f2(r['wall'])} | {f2(r['write'])} | {f2(r['stress_s'])} | {r['size_mb']:.1f} | "
                 f"{f2(r['wall'] - base['wall'], '{:+.2f}') if base else '-'} | {f2(r['size_mb'] / base['size_mb']) if base else '-'} |")
    L.append("")
    return L


SECTIONS = [("perf", lambda d, o: perf_section(d, o)), ("perf_large", lambda d, o: perf_section(d, o, "perf_large")),
            ("shells", lambda d, o: perf_section(d, o, "shells")), ("scaling", scaling_section),
            ("stress_cost", stress_cost_section),
            ("ab", ab_section), ("exudyn", exudyn_section), ("many_boundary", many_boundary_section), ("methods", methods_section),
            ("accuracy", lambda d, o: accuracy_section(d, o, "RBE2")), ("accuracy_rbe3", lambda d, o: accuracy_section(d, o, "RBE3")),
            ("system", system_section), ("lean", lean_section), ("orderings", orderings_section)]
SCRIPT = {"perf": "bench/perf.py", "perf_large": "bench/perf.py --large", "shells": "bench/shells.py", "scaling": "bench/scaling.py", "stress_cost": "bench/stress_cost.py", "ab": "bench/ab.py OLD NEW", "exudyn": "bench/exudyn_hcb.py",
          "many_boundary": "bench/many_boundary.py", "methods": "bench/methods.py", "accuracy": "bench/accuracy.py",
          "accuracy_rbe3": "bench/accuracy.py --spider rbe3", "system": "bench/system.py", "lean": "bench/lean.py", "orderings": "bench/run_bench.py"}


def render(results, out):
    out_dir = os.path.dirname(os.path.abspath(out))
    L = ["# Performance", "",
         "<!-- rendered by bench/report.py from bench/results/: edit the script or re-run the benchmarks, not this page -->", "",
         "Every figure below is read from the latest result file of a benchmark in `bench/results/<benchmark>/<date>-<machine>.json`; each "
         "section names the machine, the date and the commit of its result, the command that reproduces it and the file. How the "
         "benchmarks measure (medians of interleaved runs, ratios within one run, one BLAS thread per rank, a shared machine) is in "
         "[bench/README.md](" + os.path.relpath(os.path.join(ROOT, "bench", "README.md"), out_dir) + "). Wall times are process start to "
         "exit; stage times are flexcms' own (its summary line and `/timing` in the result file).", ""]
    glance = at_a_glance(results)
    if glance:
        L += ["At a glance (each figure from the section below it names):", ""] + glance + [""]
    missing = []
    for name, fn in SECTIONS:
        d = benchlib.latest(name, results)
        if d is None:
            missing.append(name)
            continue
        L += fn(d, out_dir)
    if missing:
        L += ["## Not yet measured", "", "No result in `bench/results/` yet for: " + ", ".join(f"{m} (`python3 {SCRIPT[m]}`)" for m in missing) + ".", ""]
    return "\n".join(L).rstrip("\n") + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=benchlib.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--out", default=OUT, help="the page (default docs/performance.md)")
    ap.add_argument("--check", action="store_true", help="do not write: exit 1 if the page differs from what the results give")
    a = ap.parse_args()
    text = render(a.results, a.out)
    if a.check:
        old = open(a.out).read() if os.path.exists(a.out) else ""
        if old != text:
            print(f"{benchlib.shown(a.out)} is not what bench/report.py renders from {benchlib.shown(a.results)}: re-run python3 bench/report.py")
            return 1
        print(f"{benchlib.shown(a.out)} is up to date")
        return 0
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write(text)
    print(f"wrote {benchlib.shown(a.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
