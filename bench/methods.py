#!/usr/bin/env python3
"""flexcms method comparison: Craig-Bampton, Craig-Chang and modal reduction of one part.

    python3 bench/methods.py [--geo meshes/bar_tet10.geo] [--np 1] [--repeats 1] [--modes 4,8,16]

The part: the steel bar (E 2.1e11 Pa, nu 0.3, rho 7850 kg/m^3), free, with RBE2 spiders on
both end faces (end_a, end_b).

1. Meshes the .geo with gmsh (binary MSH 4.1, cached in the work directory by the .geo's hash).
2. Reference: full model, -cms_method modal -cms_nmodes 30 -spider end_a,end_b (cached); the 6
   lowest modes must be rigid.
3. For every m in --modes:
     cb    -cms_nmodes m      -spider end_a,end_b -interface end_a,end_b
     cc    -cms_nmodes m      -spider end_a,end_b -interface end_a,end_b
     modal -cms_nmodes m+6    -spider end_a,end_b   (modal counts the 6 rigid modes: m + 6
                                                     gives m elastic modes, a fair count)
   plus, unless --no-slepc, cb with -fixed_eps_type krylovschur at the first m (SLEPc's
   Krylov-Schur instead of the default block shift-invert Lanczos).
4. Reports per run the stage times of the summary line "stage times [s]: ..., total X"
   (medians over --repeats) and the relative error of the first k <= 8 non-rigid frequencies
   (max, mean) against the reference (sorted frequencies compared index by index).

Results: a markdown table on stdout, bench/results/methods/<date>-<machine>.md and .json
(bench/benchlib.py: the layout and what every result records).
"""
import argparse
import hashlib
import json
import math
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import benchlib  # noqa: E402

RESULTS = benchlib.RESULTS
MATERIAL = ["-material_E", "2.1e11", "-material_nu", "0.3", "-material_rho", "7850"]
SPIDERS = ["-spider", "end_a,end_b"]
INTERFACE = ["-interface", "end_a,end_b"]
REFERENCE_OPTS = ["-cms_method", "modal", "-cms_nmodes", "30"] + SPIDERS
NFREQ = 8   # elastic frequencies compared
NRIGID = 6  # rigid modes of the free part


def ensure_h5py():
    benchlib.ensure_h5py(os.path.basename(sys.argv[0]))


def log(msg):
    print(msg, flush=True)


def sha256(data):
    return hashlib.sha256(data).hexdigest()


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


class Runner:
    def __init__(self, args):
        self.flexcms, self.work, self.timeout = args.flexcms, args.work, args.timeout
        self.env = benchlib.mpi_env()

    def run(self, np, opts):
        """Run flexcms on np ranks; returns (rc, combined output, wall seconds)."""
        cmd = [self.flexcms] + opts
        if np > 1:
            cmd = ["mpiexec", "--oversubscribe", "-n", str(np)] + cmd
        t0 = time.time()
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             env=self.env, cwd=self.work, **benchlib.OWN_GROUP)
        try:
            out, _ = p.communicate(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGTERM)
            try:
                out, _ = p.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                out, _ = p.communicate()
            out += f"\nflexcms: error: killed after the {self.timeout:.0f} s timeout\n"
        return p.returncode, out, time.time() - t0


def parse_summary(text):
    r = {}
    m = re.search(r"stage times \[s\]:(.*)$", text, re.M)
    if m:
        stages = {}
        for item in m.group(1).split(","):
            item = item.strip()
            if item:
                name, value = item.rsplit(" ", 1)
                stages[name] = float(value)
        r["total"] = stages.pop("total", None)
        r["stages"] = stages
    m = re.search(r"numeric factorizations: (\d+) \(([\d.eE+-]+) s\)", text)
    if m:
        r["numeric_factor"] = float(m.group(2))
    m = re.search(r"factorization phases: analysis ([\d.eE+-]+) s .*, numeric ([\d.eE+-]+) s", text)
    if m:  # direct MUMPS interface only
        r["factor_analysis"], r["factor_numeric"] = float(m.group(1)), float(m.group(2))
    m = re.search(r"factorization work: ([\d.eE+-]+) flops, ([\d.eE+-]+) on the busiest", text)
    if m:  # MUMPS' statistics
        r["factor_flops"], r["factor_flops_busiest"] = float(m.group(1)), float(m.group(2))
    m = re.search(r"DOF: (\d+) free, (\d+) fixed, (\d+) boundary", text)
    if m:
        r["dof_free"], r["dof_fixed"], r["dof_boundary"] = (int(g) for g in m.groups())
    m = re.search(r"raw basis (\d+).*final (\d+) modes", text)
    if m:
        r["raw_basis"], r["final_modes"] = (int(g) for g in m.groups())
    m = re.search(r"rigid modes (\d+), dependent removed (\d+)", text)
    if m:
        r["rigid_modes"], r["dependent_removed"] = int(m.group(1)), int(m.group(2))
    m = re.search(r"eigensolver: (\d+) normal modes, max relative residual (\S+), (\d+) restarts", text)
    if m:
        r["eig_residual"], r["eig_restarts"] = float(m.group(2).rstrip(",")), int(m.group(3))
    m = re.search(r"BLAS: (.*)$", text, re.M)
    if m:
        r["blas"] = m.group(1).strip()
    return r


def first_error(text):
    m = re.search(r"flexcms: error: (.*)", text)
    if m:
        return m.group(1).strip()
    lines = text.strip().splitlines()
    return lines[-1] if lines else ""


def read_modes(path):
    import h5py
    with h5py.File(path, "r") as f:
        freq = [float(x) for x in f["modes/frequency"][:]]
        kind = [k.decode() if isinstance(k, bytes) else str(k) for k in f["modes/kind"][:]]
        # the rigid modes' /modes/frequency is 0 by definition: their computed size from the eigenvalue
        comp = [math.sqrt(abs(float(x))) / (2 * math.pi) for x in f["modes/eigenvalue"][:]]
    return freq, kind, comp


def mesh(args):
    base = os.path.splitext(os.path.basename(args.geo))[0]
    msh = os.path.join(args.work, base + ".msh")
    stamp = msh + ".sha256"
    key = sha256(open(args.geo, "rb").read())
    if os.path.exists(msh) and os.path.exists(stamp) and open(stamp).read().strip() == key:
        log(f"mesh: cached {msh}")
        return msh, key
    gmsh = shutil.which("gmsh") or sys.exit("methods.py: gmsh not found")
    log(f"mesh: gmsh -3 -format msh41 -bin {os.path.relpath(args.geo, ROOT)}")
    subprocess.run([gmsh, "-3", "-format", "msh41", "-bin", args.geo, "-o", msh], check=True, stdout=subprocess.DEVNULL)
    with open(stamp, "w") as f:
        f.write(key + "\n")
    return msh, key


def reference(args, runner, msh, mesh_key):
    base = os.path.splitext(os.path.basename(msh))[0]
    cache = os.path.join(args.work, f"reference_{base}.json")
    key = sha256((mesh_key + " ".join(REFERENCE_OPTS + MATERIAL)).encode())
    if os.path.exists(cache) and not args.fresh_reference:
        ref = json.load(open(cache))
        if ref.get("key") == key:
            log(f"reference: cached {cache}")
            return ref
    out = os.path.join(args.work, f"reference_{base}.h5")
    log(f"reference: {' '.join(REFERENCE_OPTS)} on {args.np} rank(s) ...")
    rc, text, wall = runner.run(args.np, ["-mesh", msh] + MATERIAL + REFERENCE_OPTS + ["-output", out, "-cms_progress", "0"])
    if rc != 0:
        sys.exit(f"reference run failed (exit {rc}): {first_error(text)}")
    freq, kind, comp = read_modes(out)
    os.remove(out)
    order = sorted(range(len(freq)), key=lambda i: freq[i])
    freq, kind, comp = [freq[i] for i in order], [kind[i] for i in order], [comp[i] for i in order]
    # the free part: exactly the 6 lowest modes rigid, well separated from the first elastic one
    if kind[:NRIGID] != ["rigid"] * NRIGID or "rigid" in kind[NRIGID:] or max(comp[:NRIGID]) > 1e-3 * freq[NRIGID]:
        sys.exit(f"reference: the 6 lowest modes are not rigid: {list(zip(comp[:8], kind[:8]))}")
    ref = {"key": key, "options": " ".join(REFERENCE_OPTS), "ranks": args.np, "rigid_hz": comp[:NRIGID],
           "elastic_hz": freq[NRIGID:], "summary": parse_summary(text), "wall": wall}
    json.dump(ref, open(cache, "w"), indent=1)
    log(f"reference: 6 rigid modes (max sqrt|eigenvalue| / 2 pi {max(comp[:NRIGID]):.2e} Hz), first elastic {freq[NRIGID]:.3f} Hz")
    return ref


def cases(modes, block):
    """(label, method, retained m, options)"""
    out = []
    for m in modes:
        out.append(("cb", "cb", m, ["-cms_method", "cb", "-cms_nmodes", str(m)] + SPIDERS + INTERFACE))
        out.append(("cc", "cc", m, ["-cms_method", "cc", "-cms_nmodes", str(m)] + SPIDERS + INTERFACE))
        out.append(("modal", "modal", m, ["-cms_method", "modal", "-cms_nmodes", str(m + NRIGID)] + SPIDERS))
    if block:
        m = modes[0]
        out.append(("cb (SLEPc eigensolver)", "cb", m, ["-cms_method", "cb", "-cms_nmodes", str(m)] + SPIDERS + INTERFACE + ["-fixed_eps_type", "krylovschur"]))
    return out


def run_case(args, runner, msh, ref, label, method, m, opts):
    samples = []
    for k in range(args.repeats):
        out = os.path.join(args.work, "methods_run.h5")
        log(f"{label}, m = {m}: run {k + 1}/{args.repeats} ...")
        rc, text, wall = runner.run(args.np, ["-mesh", msh] + MATERIAL + opts + ["-output", out, "-cms_progress", "0"])
        if rc != 0:
            samples.append({"rc": rc, "wall": wall, "error": first_error(text)})
            log(f"  failed (exit {rc}): {first_error(text)}")
            continue
        s = parse_summary(text)
        freq, kind, _ = read_modes(out)
        os.remove(out)
        s.update(rc=0, wall=wall, nonrigid_hz=sorted(f for f, kd in zip(freq, kind) if kd != "rigid"))
        samples.append(s)
        log(f"  total {s.get('total')} s")
    row = {"label": label, "method": method, "modes": m, "options": " ".join(opts), "samples": samples}
    ok = [s for s in samples if s["rc"] == 0]
    if not ok:
        row["error"] = samples[-1].get("error") if samples else "not run"
        return row
    s0 = ok[0]
    for key in ("dof_free", "dof_boundary", "raw_basis", "final_modes", "rigid_modes", "dependent_removed", "blas", "eig_residual", "eig_restarts"):
        row[key] = s0.get(key)
    row["total"] = median([s.get("total") for s in ok])
    row["factor"] = median([s.get("stages", {}).get("factor") for s in ok])
    row["numeric_factor"] = median([s.get("numeric_factor") for s in ok])
    row["eigensolve"] = median([s.get("stages", {}).get("eigensolve") for s in ok])
    row["constraint_modes"] = median([s.get("stages", {}).get("constraint modes") for s in ok])
    row["stages"] = {n: median([s["stages"].get(n) for s in ok]) for n in s0.get("stages", {})}
    row["wall"] = median([s["wall"] for s in ok])
    fr, rf = s0["nonrigid_hz"], ref["elastic_hz"]
    k = min(NFREQ, len(fr), len(rf))
    err = [abs(a - b) / b for a, b in zip(fr[:k], rf[:k])]
    row.update(k=k, frequencies_hz=fr[:k], rel_error=err, max_rel_error=max(err) if err else None,
               mean_rel_error=statistics.mean(err) if err else None)
    return row


def fmt(x, f="{:.2f}"):
    return "-" if x is None else f.format(x)


def table(meta, rows):
    L = [f"flexcms methods: {meta['mesh']} ({meta['dof_free']} free DOF, {meta['dof_boundary']} boundary DOF for cb/cc), "
         f"free bar, spiders on end_a, end_b; {meta['np']} rank(s), BLAS {meta['blas']}, 1 thread/rank; "
         f"times median of {meta['repeats']} run(s); load average {meta['load_before']:.1f} before, {meta['load_after']:.1f} after ({meta['ncores']} cores)",
         "",
         f"Reference: `{meta['reference_options']}` (6 rigid + {len(meta['reference_elastic_hz'])} elastic modes; "
         f"first elastic {', '.join(f'{f:.2f}' for f in meta['reference_elastic_hz'][:NFREQ])} Hz).",
         "Retained modes m: cb = m fixed-interface modes (+ 12 constraint modes), cc = m free-interface "
         "elastic modes (+ 6 rigid + 12 attachment modes), modal = `-cms_nmodes m+6` (m elastic + 6 rigid). "
         "Error: |f - f_ref| / f_ref of the first k elastic frequencies (k = 8 or all the model has), sorted, index by index.",
         "",
         "| method | retained modes m | reduced size | total [s] | factorization [s] | eigensolve [s] | eigensolver residual (restarts) | k | max rel. error | mean rel. error |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("total") is None:
            L.append(f"| {r['label']} | {r['modes']} | failed: {r.get('error')} | | | | | | | |")
            continue
        L.append(f"| {r['label']} | {r['modes']} | {r.get('final_modes')} | {fmt(r['total'])} | {fmt(r['factor'])} | "
                 f"{fmt(r['eigensolve'])} | {fmt(r.get('eig_residual'), '{:.1e}')} ({r.get('eig_restarts')}) | {r['k']} | {fmt(r['max_rel_error'], '{:.2e}')} | {fmt(r['mean_rel_error'], '{:.2e}')} |")
    return "\n".join(L) + "\n"


def warn_load(meta):
    if max(meta["load_before"], meta["load_after"]) > (os.cpu_count() or 1):
        print(f"WARNING: load average exceeds {os.cpu_count()} cores: times are not those of an idle machine")


def publish(args, benchmark, title, meta, rows, md, binaries=None):
    """Write the result of a benchmark into the layout (benchlib.write_result: {"meta", "runs"}
    with the provenance of args.flexcms, or of binaries), print the table and the load warning."""
    prov = benchlib.provenance(binaries or {"flexcms": args.flexcms}, getattr(args, "note", ""))
    path = benchlib.write_result(benchmark, title, prov, {"meta": meta, "runs": rows}, md, getattr(args, "results", RESULTS))
    print()
    print(md)
    warn_load(meta)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geo", default=os.path.join(ROOT, "meshes", "bar_tet10.geo"), help="bar geometry with groups end_a, end_b (default meshes/bar_tet10.geo, 12k DOF; meshes/bar_bench.geo: 165k DOF)")
    ap.add_argument("--np", type=int, default=1, help="ranks (default 1)")
    ap.add_argument("--repeats", type=int, default=1, help="runs per case; times are medians (default 1)")
    ap.add_argument("--modes", default="4,8,16", help="retained mode counts m (default 4,8,16)")
    ap.add_argument("--methods", default="cb,cc,modal", help="subset of cb,cc,modal (default all)")
    ap.add_argument("--no-slepc", action="store_true", help="skip the cb -fixed_eps_type krylovschur row")
    ap.add_argument("--work", default=None, help="work directory (default methods/ next to the flexcms binary)")
    ap.add_argument("--results", default=RESULTS, help="root of the results layout (default bench/results): <results>/methods/<date>-<machine>.md, .json")
    ap.add_argument("--note", default="", help="free text recorded in the result file")
    ap.add_argument("--fresh-reference", action="store_true", help="recompute the cached reference")
    ap.add_argument("--timeout", type=float, default=3600, help="seconds per run (default 3600)")
    args = ap.parse_args()
    ensure_h5py()
    args.geo = os.path.abspath(args.geo)
    args.flexcms = os.path.abspath(os.environ.get("FLEXCMS", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "flexcms")))
    if not os.access(args.flexcms, os.X_OK):
        sys.exit(f"methods.py: no flexcms executable at {args.flexcms} (set FLEXCMS or run bash scripts/build.sh)")
    modes = [int(x) for x in args.modes.split(",") if x.strip()]
    methods = set(args.methods.split(","))
    args.work = os.path.abspath(args.work or os.path.join(os.path.dirname(args.flexcms), "methods"))
    os.makedirs(args.work, exist_ok=True)
    os.makedirs(args.results, exist_ok=True)
    runner = Runner(args)

    t0, load_before = time.time(), os.getloadavg()[0]
    msh, key = mesh(args)
    ref = reference(args, runner, msh, key)
    rows = [run_case(args, runner, msh, ref, *c) for c in cases(modes, not args.no_slepc and "cb" in methods) if c[1] in methods]
    ok = next((r for r in rows if r.get("total") is not None and r["method"] != "modal"), {})
    meta = {
        "mesh": os.path.relpath(args.geo, ROOT),
        "np": args.np, "repeats": args.repeats, "modes": modes, "ncores": os.cpu_count(),
        "dof_free": ok.get("dof_free", ref["summary"].get("dof_free")), "dof_boundary": ok.get("dof_boundary"),
        "blas": ok.get("blas", ref["summary"].get("blas")), "load_before": load_before, "load_after": os.getloadavg()[0],
        "wall_seconds": time.time() - t0, "reference_options": ref["options"], "reference_rigid_hz": ref["rigid_hz"],
        "reference_elastic_hz": ref["elastic_hz"],
    }
    publish(args, "methods", "Method comparison: Craig-Bampton, Craig-Chang and modal reduction (`bench/methods.py`)", meta, rows, table(meta, rows))
    print(f"done in {meta['wall_seconds']:.0f} s")


if __name__ == "__main__":
    main()
