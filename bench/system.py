#!/usr/bin/env python3
"""flexcms reduced models inside an assembly: the error of what the multibody code computes
(the body attached to the rest of the mechanism) against the run time of the reduction.

    python3 bench/system.py [--modes 10,20,40] [--methods cb,cc,modal] [--repeats 3] [--k 10]
                            [--stiffness 1e2:1e12:2] [--mass-ratios 1,10] [--np 1]

The part: the free steel bar of meshes/bar_tet10.msh (1.0 x 0.1 x 0.05 m, tet10, E 2.1e11 Pa,
nu 0.3, rho 7850 kg/m^3, 39.25 kg) with RBE2 spiders on both end faces (end_a, end_b), the
attachment points. Its reduced model is what a multibody code loads: the orthonormalized modes
of /modes/*, the enabled ones and the rigid-body motion (scripts/cms_system.py). The systems:

  springs k   ground springs on both spider nodes, 6 x 6 diagonal: k on the translations, k L^2
              on the rotations (L = 1.006 m, the bar's bounding-box diagonal), k over --stiffness
              (default 1e2 .. 1e12 N/m every 2 decades: nearly free to nearly clamped; the bar's
              own end stiffnesses range from ~7e5 N/m in bending to ~1e9 N/m axially);
  masses r    a point mass r times the bar's mass on each spider node, rotary inertia
              m (L/10)^2 about each axis (a heavy neighbour; free system);
  chain       a second copy of the bar, its end_a joined rigidly to end_b of the first (free).

Reference: the same systems on the full K and M of the bar (one flexcms -write_matrices run),
solved by scipy (shift-invert Lanczos); the full solutions are computed once per system.
Cases: cb, cc and modal at every m of --modes (cb, cc: -cms_nmodes m; modal: m + 6, the same
m elastic modes), and at the middle m two selections that disable modes: the band
(-cms_fmax F, default 4000 Hz: only the final modes up to F enabled; for cb and cc it also
computes every normal mode below F instead of m) and a list (-cms_disable of the 6 highest
final modes). Per case: the flexcms total time (/timing total, median of --repeats), and per
system the largest relative error of the first k system frequencies (after the 6 zero ones of a
free system) and the largest 1 - MAC of the system's shapes at the attachment points.

Results: bench/results/system/<date>-<machine>.json, .md (tables) and .png (error against time,
one curve per system, one panel per method); docs/performance.md renders them (bench/report.py).
"""
import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(1, os.path.join(ROOT, "scripts"))
import methods  # noqa: E402  (bench/methods.py: runner, summary parser, options of the part)

methods.ensure_h5py()
import benchlib  # noqa: E402
import cms_system as cs  # noqa: E402  (scripts/cms_system.py: the systems, reduced and full)
import numpy as np  # noqa: E402

BENCHMARK = "system"
MESH = os.path.join(ROOT, "meshes", "bar_tet10.msh")
MATERIAL, SPIDERS, INTERFACE, NRIGID = methods.MATERIAL, methods.SPIDERS, methods.INTERFACE, methods.NRIGID
log = methods.log


def base_opts(method, m):
    if method == "modal":
        return ["-cms_method", "modal", "-cms_nmodes", str(m + NRIGID)] + SPIDERS
    return ["-cms_method", method, "-cms_nmodes", str(m)] + SPIDERS + INTERFACE


def run_flexcms(args, runner, opts, out, extra=()):
    rc, text, wall = runner.run(args.np, ["-mesh", MESH] + MATERIAL + opts + ["-output", out, "-cms_progress", "0"] + list(extra))
    if rc != 0:
        return None, methods.first_error(text)
    return methods.parse_summary(text), None


def timed_case(args, runner, label, opts):
    """Runs the case --repeats times; returns (the result file of the first run read, row)."""
    out = os.path.join(args.work, "system_run.h5")
    totals, h, err = [], None, None
    for rep in range(args.repeats):
        log(f"{label}: run {rep + 1}/{args.repeats} ...")
        s, err = run_flexcms(args, runner, opts, out)
        if s is None:
            log(f"  failed: {err}")
            break
        totals.append(s.get("total"))
        if h is None:
            h = cs.read_h5(out)
        os.remove(out)
    row = {"label": label, "options": " ".join(opts), "totals_s": totals}
    if h is None:
        row["error"] = err
        return None, row
    info = cs.describe(h)
    row.update(total=statistics.median(t for t in totals if t is not None), modes=info["modes"], used=info["used"],
               rigid=info["rigid"])
    return h, row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--modes", default="10,20,40", help="retained mode counts m (default 10,20,40)")
    ap.add_argument("--methods", default="cb,cc,modal")
    ap.add_argument("--repeats", type=int, default=3, help="runs per case, times are medians (default 3)")
    ap.add_argument("--k", type=int, default=10, help="system frequencies compared (default 10)")
    ap.add_argument("--stiffness", default="1e2:1e12:2", help="ground springs: a:b:s, every s decades (default 1e2:1e12:2)")
    ap.add_argument("--mass-ratios", default="1,10", help="point masses on the attachment points, in units of the part's mass")
    ap.add_argument("--band-fmax", type=float, default=4000.0, help="the band case's -cms_fmax (Hz, default 4000)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks (default 1)")
    ap.add_argument("--work", default=None, help="work directory (default system/ next to the flexcms binary)")
    ap.add_argument("--results", default=benchlib.RESULTS, help="root of the results layout (default bench/results)")
    ap.add_argument("--note", default="", help="free text recorded in the result files")
    ap.add_argument("--timeout", type=float, default=600)
    args = ap.parse_args()
    args.flexcms = os.path.abspath(os.environ.get("FLEXCMS", os.path.join(ROOT, "build", "flexcms")))
    if not os.access(args.flexcms, os.X_OK):
        sys.exit(f"system.py: no flexcms executable at {args.flexcms} (set FLEXCMS or run bash scripts/build.sh)")
    modes = [int(x) for x in args.modes.split(",") if x.strip()]
    stiff = cs.parse_range(args.stiffness)
    ratios = [float(x) for x in args.mass_ratios.split(",") if x.strip()]
    which = [m for m in args.methods.split(",") if m]
    args.work = os.path.abspath(args.work or os.path.join(os.path.dirname(args.flexcms), "system"))
    os.makedirs(args.work, exist_ok=True)
    runner = methods.Runner(args)
    t0, load_before = time.time(), os.getloadavg()[0]

    # the full model and the systems
    ref_h5, mats = os.path.join(args.work, "system_matrices.h5"), os.path.join(args.work, "matrices")
    log("full model: flexcms -cms_method cb -cms_nmodes 1 -write_matrices ...")
    s, err = run_flexcms(args, runner, base_opts("cb", 1), ref_h5, ["-write_matrices", mats])
    if s is None:
        sys.exit(f"system.py: the -write_matrices run failed: {err}")
    h0 = cs.read_h5(ref_h5)
    K, M, dm = cs.read_matrices(mats)
    nodes = cs.attachment_nodes(h0)
    L = cs.model_length(h0)
    mass = cs.describe(h0)["mass"]
    a, b = cs.spider_node(h0, "end_a"), cs.spider_node(h0, "end_b")
    systems = [cs.ground_springs(nodes, k, L, f"springs {k:.0e}") for k in stiff]
    systems += [cs.heavy_neighbours(nodes, r * mass, 0.1 * L, f"masses {r:g}x") for r in ratios]
    systems.append(cs.chain(a, b, "chain"))
    full = cs.full_body(K, M, dm, nodes, L)
    sigma = cs.default_sigma(h0)
    cache = {}
    t1 = time.time()
    for sy in systems:
        cache[sy.label] = cs.solve_full(full, sy, cs.NRIGID + args.k + 4, sigma)
        log(f"full {sy.label}: first frequencies {np.round(cs.frequencies(cache[sy.label][0])[sy.nzero:sy.nzero + 3], 2).tolist()} Hz")
    full_seconds = time.time() - t1
    fc = cs.frequencies(cs.clamped_full(full, nodes, args.k))
    references = {sy.label: {"first_hz": cs.frequencies(cache[sy.label][0])[sy.nzero:sy.nzero + args.k].tolist(), "zero_modes": sy.nzero}
                  for sy in systems}

    # the cases
    rows = []
    mid = modes[len(modes) // 2]
    for meth in which:
        for m in modes:
            rows.append(evaluated_case(args, runner, f"{meth} m={m}", base_opts(meth, m), meth, m, "default", nodes, L, full, systems, sigma, cache, fc))
            if m != mid or "systems" not in rows[-1]:
                continue
            nm = rows[-1]["modes"]
            band = base_opts(meth, m)[:2] + SPIDERS + ([] if meth == "modal" else INTERFACE) + ["-cms_fmax", repr(args.band_fmax)]
            rows.append(evaluated_case(args, runner, f"{meth} band <= {args.band_fmax:g} Hz", band, meth, m, "band", nodes, L, full, systems,
                                       sigma, cache, fc))
            rows.append(evaluated_case(args, runner, f"{meth} m={m}, -cms_disable {nm - 5}-{nm}", base_opts(meth, m) + ["-cms_disable", f"{nm - 5}-{nm}"],
                                       meth, m, "list", nodes, L, full, systems, sigma, cache, fc))
    meta = {"date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "mesh": os.path.relpath(MESH, ROOT), "free_dofs": int(K.shape[0]),
            "mass": mass, "length": L, "attachment_nodes": nodes, "np": args.np, "repeats": args.repeats, "k": args.k, "modes": modes,
            "stiffness": stiff, "mass_ratios": ratios, "band_fmax": args.band_fmax, "systems": [sy.label for sy in systems],
            "clamped_hz": fc.tolist(), "full_solve_seconds": full_seconds, "ncores": os.cpu_count(), "load_before": load_before,
            "load_after": os.getloadavg()[0], "wall_seconds": time.time() - t0}
    md = write_results(args, meta, rows, references)
    print()
    print(md)
    methods.warn_load(meta)
    print(f"done in {meta['wall_seconds']:.0f} s")


def evaluated_case(args, runner, label, opts, meth, m, variant, nodes, L, full, systems, sigma, cache, fc):
    """One case run and its reduced body (default selection of its file) in every system."""
    h, row = timed_case(args, runner, label, opts)
    row.update(method=meth, m=m, variant=variant)
    if h is not None:
        body = cs.reduced_body(h, nodes, "file", L)
        row["systems"] = cs.evaluate(body, full, systems, args.k, sigma, cache)
        row["clamped_max_rel_error"] = clamped_error(body, nodes, fc)
    return row


def clamped_error(body, nodes, fc):
    """Largest relative error of the reduced body's clamped-interface frequencies (the limit of
    infinitely stiff springs) against the full model's, over the first len(fc)."""
    f = cs.frequencies(cs.clamped_reduced(body, nodes))
    kk = min(len(f), len(fc))
    return float(np.max(np.abs(f[:kk] - fc[:kk]) / fc[:kk])) if kk else None


def recommendation(meta, rows):
    """Which method has the smallest frequency error per system at each m (default selection,
    all k frequencies compared): {system: {m: method}}."""
    best = {}
    for sy in meta["systems"]:
        for m in meta["modes"]:
            cand = [(r["systems"][sy]["max_rel_error"], r["method"]) for r in rows
                    if r.get("variant") == "default" and r["m"] == m and "systems" in r and r["systems"][sy]["k"] == meta["k"]]
            if cand:
                best.setdefault(sy, {})[m] = min(cand)[1]
    return best


NAMES = {"cb": "Craig-Bampton (`cb`)", "cc": "Craig-Chang (`cc`)", "modal": "modal reduction (`modal`)"}


def advice(meta, rows, best):
    """The sentence for the user, from the results: the winner at the middle m for the spring
    stiffnesses (consecutive ranges of one winner), the heavy neighbours and the chain, and what
    disabling modes cost."""
    m = meta["modes"][len(meta["modes"]) // 2]
    springs = [s for s in meta["systems"] if s.startswith("springs")]
    spans, cur = [], None
    for s in springs:
        w = best.get(s, {}).get(m)
        k = s.split()[1]
        if cur and cur[0] == w:
            cur[2] = k
        else:
            cur = [w, k, k]
            spans.append(cur)
    by = {}
    for w, lo, hi in spans:
        if w:
            by.setdefault(w, []).append(f"ground springs {lo}" + ("" if lo == hi else f" to {hi}") + " N/m")
    for s in meta["systems"]:
        if not s.startswith("springs") and best.get(s, {}).get(m):
            by.setdefault(best[s][m], []).append(s)
    parts = [f"{NAMES.get(w, w)} for {', '.join(v)}" for w, v in by.items()]
    size = {r["method"]: r["used"] for r in rows if r.get("variant") == "default" and r["m"] == m and "systems" in r}
    clamped = {r["method"]: r.get("clamped_max_rel_error") for r in rows if r.get("variant") == "default" and r["m"] == m and "systems" in r}
    text = (f"Which method to pick for which attachment (the smallest error of the first {meta['k']} system frequencies at m = {m} retained "
            f"modes: " + ", ".join(f"{k} {v} modes used" for k, v in size.items()) + "): " + "; ".join(parts) + ".")
    if clamped:
        text += (" Towards a clamped attachment the fixed-interface basis is exact for its retained modes, the others are not (clamped "
                 "limit: " + ", ".join(f"{k} {fmt(v)}" for k, v in clamped.items()) + ").")
    text += " Check your own part at your attachment stiffness with `scripts/check_system.py` ([verification](user/verification.md#the-reduced-body-in-an-assembly))."
    worst = []
    for r in rows:
        if r.get("variant") in ("band", "list") and "systems" in r:
            base = next((x for x in rows if x["method"] == r["method"] and x["m"] == r["m"] and x.get("variant") == "default" and "systems" in x), None)
            if base:
                e1, sy = max((r["systems"][s]["max_rel_error"], s) for s in meta["systems"])
                worst.append((e1, r["label"], sy, base["systems"][sy]["max_rel_error"]))
    if worst:
        e1, lab, sy, e0 = max(worst)
        text += (f" Disabling modes stiffens the attached body: {lab} has a frequency error of {e1:.1e} for {sy}, against {e0:.1e} with "
                 f"every mode of the m = {m} model enabled.")
    return text


def fmt(x, f="{:.1e}"):
    return "-" if x is None else f.format(x)


def write_results(args, meta, rows, references):
    prov = benchlib.provenance({"flexcms": args.flexcms}, args.note)
    labels = meta["systems"]
    head = "| case | modes used / final | total [s] | " + " | ".join(labels) + " | clamped limit |"
    sep = "|---|---|---|" + "---|" * (len(labels) + 1)
    T = {}
    for key, name in (("max_rel_error", "freq"), ("max_one_minus_mac", "mac")):
        L = [head, sep]
        for r in rows:
            if "systems" not in r:
                L.append(f"| {r['label']} | failed: {r.get('error')} |" + " |" * (len(labels) + 2))
                continue
            cells = [fmt(r["systems"][s][key]) + ("" if r["systems"][s]["k"] == meta["k"] else f" ({r['systems'][s]['k']})") for s in labels]
            last = fmt(r.get("clamped_max_rel_error")) if key == "max_rel_error" else ""
            L.append(f"| {r['label']} | {r['used']} / {r['modes']} | {r['total']:.2f} | " + " | ".join(cells) + f" | {last} |")
        T[name] = "\n".join(L)
    best = recommendation(meta, rows)
    text = advice(meta, rows, best)
    btab = ["| system | " + " | ".join(f"m = {m}" for m in meta["modes"]) + " |", "|---|" + "---|" * len(meta["modes"])]
    for s in labels:
        btab.append(f"| {s} | " + " | ".join(best.get(s, {}).get(m, "-") for m in meta["modes"]) + " |")
    md = (f"Free steel bar `{meta['mesh']}` ({meta['free_dofs']} equations, {meta['mass']:.2f} kg), RBE2 spiders on end_a and end_b as the "
          f"attachment points; reduced models as a multibody code loads them (enabled modes and the rigid-body motion). Systems: ground "
          f"springs k N/m and k L² N·m/rad (L = {meta['length']:.3f} m) on both attachment points; point masses of {', '.join(f'{x:g}' for x in meta['mass_ratios'])} "
          f"times the bar's mass with rotary inertia m (L/10)² on both; a chain of two bars joined rigidly at end_b / end_a. Against the "
          f"full model of the same system (scipy, {meta['full_solve_seconds']:.0f} s for all). k = {meta['k']} system frequencies (after the 6 "
          f"zero ones of a free system; fewer compared in parentheses). Total: flexcms' own time, median of {meta['repeats']}; "
          f"{meta['np']} rank(s); load average {meta['load_before']:.1f} before, {meta['load_after']:.1f} after ({meta['ncores']} cores). "
          f"Clamped limit: the reduced body with its attachment points clamped against the full model clamped "
          f"({', '.join(f'{x:.1f}' for x in meta['clamped_hz'][:3])} ... Hz).\n\n"
          f"Largest relative error of the first {meta['k']} system frequencies:\n\n{T['freq']}\n\n"
          f"Largest 1 − MAC of the system shapes at the attachment points (rotations times L):\n\n{T['mac']}\n\n"
          f"Smallest frequency error per system at equal retained modes m (default selection):\n\n" + "\n".join(btab) + "\n\n" + text + "\n")
    stem = benchlib.result_stem(BENCHMARK, prov, args.results)
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    png = plot(meta, rows, stem + ".png")
    benchlib.write_result(BENCHMARK, "Reduced body inside an assembly: error against run time (`bench/system.py`)", prov,
                          {"meta": meta, "references": references, "runs": rows, "best": best, "advice": text,
                           "plot": os.path.basename(png) if png else None}, md, args.results)
    return md


def plot(meta, rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("system.py: matplotlib not installed (scripts/setup.sh installs python3-matplotlib): no plot")
        return None
    meths = [m for m in ("cb", "cc", "modal") if any(r["method"] == m for r in rows)]
    fig, axs = plt.subplots(2, len(meths), figsize=(5 * len(meths), 8), squeeze=False, sharey="row", sharex=True)
    springs = [s for s in meta["systems"] if s.startswith("springs")]
    cmap = plt.get_cmap("viridis")
    style = {s: dict(color=cmap(i / max(len(springs) - 1, 1)), ls="-") for i, s in enumerate(springs)}
    for j, s in enumerate(x for x in meta["systems"] if not x.startswith("springs")):
        style[s] = dict(color=["C3", "C1", "C5", "C6"][j % 4] if s != "chain" else "k", ls="--")
    floor = 1e-14
    for col, meth in enumerate(meths):
        for rowi, (key, name) in enumerate((("max_rel_error", "max rel. error, first k system frequencies"),
                                            ("max_one_minus_mac", "max 1 - MAC at the attachment points"))):
            ax = axs[rowi][col]
            for s in meta["systems"]:
                rr = sorted((r for r in rows if r["method"] == meth and r.get("variant") == "default" and "systems" in r), key=lambda r: r["m"])
                t = [r["total"] for r in rr]
                y = [max(r["systems"][s][key], floor) for r in rr]
                ax.loglog(t, y, marker="o", ms=4, label=s, **style[s])
                for r, ti, yi in zip(rr, t, y):
                    if s == meta["systems"][0]:
                        ax.annotate(str(r["m"]), (ti, yi), fontsize=7, xytext=(3, 3), textcoords="offset points")
                for r in (r for r in rows if r["method"] == meth and r.get("variant") in ("band", "list") and "systems" in r):
                    ax.loglog([r["total"]], [max(r["systems"][s][key], floor)], marker="x" if r["variant"] == "band" else "+",
                              ms=7, ls="none", color=style[s]["color"])
            ax.set_title(f"{meth}: {name}", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            if rowi == 1:
                ax.set_xlabel("flexcms total time [s] (median)")
    axs[0][0].legend(fontsize=7, loc="best")
    fig.suptitle("Reduced body in an assembly: error against run time\n(o: m retained modes, labels m; x: band -cms_fmax; +: -cms_disable list; "
                 f"values below {floor:g} drawn at {floor:g})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


if __name__ == "__main__":
    main()
