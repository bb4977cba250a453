"""The reduced body inside an assembly (scripts/cms_system.py), against independent truth:

--case reference: the full-model system solve (scipy on flexcms' -write_matrices K and M)
   1. an axial bar (beam_line100, 1 m, 100 linear elements, every component but ux fixed) clamped
      at the root with a ground spring k at the tip: omega = x/L sqrt(E/rho) with x the roots of
      tan x = -x/alpha, alpha = k L/(EA), for alpha = 0.1, 1, 10, first 3 roots; linear elements
      with consistent mass overestimate f by about (x h/L)^2/24 (3e-4 for x = 8.6): tolerance
      1e-3, and every computed frequency above the exact one;
   2. point masses with rotary inertia on both spider nodes of the free bar (bar_tet10): the
      system's elastic frequencies equal those of flexcms' own -pointmass model (modal, on the
      mesh), 1e-8 (two solvers of the same equations).
--case limits: the free bar, Craig-Bampton and Craig-Chang with 10 normal modes:
   3. springs -> 0 (1e-6 N/m): the system's 6 lowest frequencies below 1e-3 Hz and the next ones
      the reduced model's own free-free frequencies (/modes/frequency), 1e-9; the full system
      likewise tends to the full model's free-free frequencies (flexcms modal), 1e-7;
   4. springs -> infinity (k N/m and k N m/rad; the first 10 frequencies' error falls as
      ~2e9 N/m / k): at k = 1e14 the full system is the full model with the spider nodes clamped
      (scipy, their equations removed) to 5e-5; the Craig-Bampton system tends to the same
      clamped frequencies (exact for its 10 retained fixed-interface modes), 5e-5 at 1e14 and 30
      times closer than at 1e12; the
      Craig-Bampton body clamped (null space of its attachment rows) equals the full clamped
      model and its raw fixed-interface eigenvalues /reduced/eigenvalue to 1e-8; the Craig-Chang
      system tends to its own clamped body (5e-4 at 1e13, 30 times closer than at 1e11), which
      lies at or above the full clamped frequencies (Rayleigh-Ritz). (Beyond ~1e15 the round-off
      of the stiff springs in the system's eigensolve takes over.)
   5. RBE3 spiders (the full matrices hold 6 multiplier equations per spider): the soft-spring
      full system tends to flexcms' free-free modal model (1e-7) and the clamped Craig-Bampton
      body equals the full clamped model (1e-8).
--case script: scripts/check_system.py end to end on a Craig-Bampton model with modes disabled:
   every system frequency of the selected modes at or above that of every mode, and that at or
   above the full system's, index by index (a Ritz subspace of a Ritz subspace: Poincare
   separation), so the printed errors are of stiffening only; the soft springs' error is the
   reduced model's own free-free error; bad input (a missing file, matrices without K, an
   unknown node, an empty range, a raw basis) is exit 2 naming it.
--case raw: the system from /modes/* (Lambda, I, Phi at the attachment nodes) against the same
   system from /reduced/stiffness, /reduced/mass, /reduced/transformation and the raw basis at
   the attachment nodes (the same model run with -cms_orthonormalize false): cb, cc and modal,
   with the default selection and with modes disabled: the reduced matrices and attachment rows
   agree to round-off (Q_s' K-hat Q_s - Lambda within 1e-12 lambda_max, Q_s' M-hat Q_s - I and
   the rows within 1e-10); springs 1e6 and 1e10, chain and masses: system frequencies to 1e-10
   (or, for stiff springs, 10 eps lambda_max / lambda_1 of the system: the resolution of its
   eigensolve) and attachment shapes to 1 - MAC <= 1e-10. For cb the raw basis at the attachment DOF is the
   unit pattern of /reduced/boundary_dof (constraint modes 1 at their DOF, normal modes 0)."""
import math
import os
import sys

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np
from scipy.optimize import brentq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import cms_system as cs  # noqa: E402

E, NU, RHO = 2.1e11, 0.3, 7850.0
BAR = ["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, RHO), "-spider", "end_a,end_b"]


def run_kept(args, ranks, matrices=False):
    """fr.run, keeping the result file and the matrices on disk (cms_system reads files)."""
    import tempfile
    d = tempfile.mkdtemp(prefix="flexcms_system_")
    out = os.path.join(d, "out.h5")
    mats = os.path.join(d, "matrices")
    import subprocess
    cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", str(ranks), fr.executable()] + [str(a) for a in args]
    cmd += ["-output", out, "-cms_progress", "0"] + (["-write_matrices", mats] if matrices else [])
    p = subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=600, env=fr.mpi_env(ranks))
    print(f"run: flexcms {' '.join(str(a) for a in args)}{' -write_matrices' if matrices else ''} -> exit {p.returncode}")
    if p.returncode != 0:
        cleanup(d)
        raise fr.RunError(f"flexcms exited {p.returncode}\n{p.stdout}\n{p.stderr}")
    return out, (mats if matrices else None), d


def cleanup(*dirs):
    import shutil
    if not os.environ.get("FLEXCMS_KEEP"):
        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)


def axial_roots(alpha, n):
    """First n roots of tan x = -x / alpha, i.e. alpha sin x + x cos x = 0, one in each
    ((j - 1/2) pi, j pi)."""
    g = lambda x: alpha * math.sin(x) + x * math.cos(x)  # noqa: E731
    return [brentq(g, (j - 0.5) * math.pi, j * math.pi, xtol=1e-15) for j in range(1, n + 1)]


def case_reference(c, np_):
    # 1. axial bar with a tip spring
    A, I, L = 1e-4, 1e-9, 1.0
    bo = ["-beams", "beam", "-beam_beam_A", repr(A), "-beam_beam_Iy", repr(I), "-beam_beam_Iz", repr(I), "-beam_beam_J", repr(2 * I)]
    args = ["-mesh", fr.mesh("beam_line100"), *fr.material(E, NU, RHO), *bo, "-fix", "root,beam:yzrxryrz", "-cms_method", "modal",
            "-cms_nmodes", 3]
    out, mats, d = run_kept(args, np_, matrices=True)
    h = cs.read_h5(out)
    K, M, dm = cs.read_matrices(mats)
    tip = int(h["/mesh/node_ids"][np.argmax(h["/mesh/coordinates"][:, 0])])
    full = cs.full_body(K, M, dm, [tip], L)
    c.equal("axial bar: equations (ux of the 100 free nodes)", K.shape[0], 100)
    c0 = math.sqrt(E / RHO)
    for alpha in (0.1, 1.0, 10.0):
        s = cs.ground_springs([tip], alpha * E * A / L, L)
        lf, _ = cs.solve_full(full, s, 5, sigma=-1.0)
        for j, x in enumerate(axial_roots(alpha, 3)):
            fe = x / L * c0 / (2 * math.pi)
            ff = cs.frequencies(lf)[j]
            c.close(f"alpha = {alpha}: full system, axial mode {j + 1} [Hz]", ff, fe, rtol=1e-3,
                    why="tan x = -x/alpha; linear elements ~(x h/L)^2/24")
            c.true(f"alpha = {alpha}: mode {j + 1} above the exact frequency (consistent mass, stiff elements)", ff >= fe * (1 - 1e-12),
                   f"{ff:.8g} >= {fe:.8g}")
    cleanup(d)
    # 2. heavy neighbours: point masses on the spider nodes, against flexcms' -pointmass
    m, J = 12.5, (0.3, 0.7, 0.5)
    out, mats, d = run_kept(BAR + ["-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 4], np_, matrices=True)
    h = cs.read_h5(out)
    K, M, dm = cs.read_matrices(mats)
    nodes = cs.attachment_nodes(h)
    full = cs.full_body(K, M, dm, nodes, cs.model_length(h))
    A6 = cs.mass_matrix(m, np.diag(J))
    s = cs.System("masses", masses=[(0, nd, A6) for nd in nodes])
    lf, _ = cs.solve_full(full, s, 6 + 8, cs.default_sigma(h))
    ref = fr.run(BAR + ["-pointmass", "end_a,end_b", "-pointmass_end_a_m", repr(m), "-pointmass_end_b_m", repr(m),
                        "-pointmass_end_a_inertia", "0.3,0.7,0.5,0,0,0", "-pointmass_end_b_inertia", "0.3,0.7,0.5,0,0,0",
                        "-cms_method", "modal", "-cms_nmodes", 14], ranks=np_)
    fe = fr.elastic_frequencies(ref)
    got = cs.frequencies(lf)[6:]
    c.less("masses: 6 lowest system frequencies [Hz] (free system)", float(np.max(cs.frequencies(lf)[:6])), 1e-2)
    c.less("masses: elastic system frequencies against flexcms -pointmass (modal), max rel. difference",
           float(np.max(np.abs(got - fe) / fe)), 1e-8, why="the same equations, two eigensolvers")
    cleanup(d)


def case_limits(c, np_):
    out_cb, mats, d1 = run_kept(BAR + ["-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 10], np_, matrices=True)
    out_cc, _, d2 = run_kept(BAR + ["-interface", "end_a,end_b", "-cms_method", "cc", "-cms_nmodes", 10], np_)
    hcb, hcc = cs.read_h5(out_cb), cs.read_h5(out_cc)
    K, M, dm = cs.read_matrices(mats)
    nodes = cs.attachment_nodes(hcb)
    L = cs.model_length(hcb)
    full = cs.full_body(K, M, dm, nodes, L)
    sigma = cs.default_sigma(hcb)
    k = 10
    # 3. springs -> 0
    soft = cs.ground_springs(nodes, 1e-6, L)
    lf, _ = cs.solve_full(full, soft, 6 + k, sigma)
    ref = fr.run(BAR + ["-cms_method", "modal", "-cms_nmodes", 6 + k], ranks=np_)
    fe = fr.elastic_frequencies(ref)[:k]
    c.less("soft springs: full system, 6 lowest frequencies [Hz]", float(np.max(cs.frequencies(lf)[:6])), 1e-2)
    c.less("soft springs: full system -> free-free full model (flexcms modal), max rel. difference",
           float(np.max(np.abs(cs.frequencies(lf)[6:6 + k] - fe) / fe)), 1e-7)
    for name, h in (("cb", hcb), ("cc", hcc)):
        body = cs.reduced_body(h, nodes)
        lr, _ = cs.solve_reduced(body, soft)
        own = np.sort(np.asarray(h["/modes/frequency"])[[kk != "rigid" for kk in h["kind"]]])
        n = len(own)
        c.less(f"soft springs: {name} system, 6 lowest frequencies [Hz]", float(np.max(cs.frequencies(lr)[:6])), 1e-2)
        c.less(f"soft springs: {name} system -> its own free-free frequencies ({n} modes), max rel. difference",
               float(np.max(np.abs(cs.frequencies(lr)[6:6 + n] - own) / own)), 1e-9)
    # 4. springs -> infinity: the error falls as 1/k down to the round-off of the stiff springs
    def stiff(k):
        return cs.ground_springs(nodes, k, L, kr=k)

    lc = cs.clamped_full(full, nodes, k)
    fc = cs.frequencies(lc)
    lf, _ = cs.solve_full(full, stiff(1e14), k, sigma)
    c.less("springs 1e14: full system -> full model clamped at the spider nodes, max rel. difference",
           float(np.max(np.abs(cs.frequencies(lf) - fc) / fc)), 5e-5, why="error ~ 2e9 N/m / k")
    def errors(body, stiffnesses, target):
        """{k: max rel. error of the body's first frequencies on springs k against target}"""
        out = {}
        for ks in stiffnesses:
            lr, _ = cs.solve_reduced(body, stiff(ks))
            out[ks] = float(np.max(np.abs(cs.frequencies(lr)[:len(target)] - target) / target))
        return out

    cb = cs.reduced_body(hcb, nodes)
    err = errors(cb, (1e12, 1e14), fc)
    c.less("springs 1e14: cb system -> full clamped model (10 retained modes), max rel. difference", err[1e14], 5e-5)
    c.greater("cb system: error at 1e12 / error at 1e14 (convergence as 1/k)", err[1e12] / err[1e14], 30.0)
    fcb = cs.frequencies(cs.clamped_reduced(cb, nodes))[:k]
    c.less("cb body clamped = full clamped model (Craig-Bampton exact for its retained modes), max rel. difference",
           float(np.max(np.abs(fcb - fc) / fc)), 1e-8)
    lam_raw = np.asarray(hcb["/reduced/eigenvalue"])
    raw = np.sort(cs.frequencies(lam_raw[np.array(cs.strings(hcb["/reduced/kind"])) == "normal"]))
    c.less("cb body clamped = its raw fixed-interface modes (/reduced/eigenvalue), max rel. difference",
           float(np.max(np.abs(fcb - raw) / raw)), 1e-8)
    cc = cs.reduced_body(hcc, nodes)
    fcc = cs.frequencies(cs.clamped_reduced(cc, nodes))[:k]
    err = errors(cc, (1e11, 1e13), fcc)
    c.less("springs 1e13: cc system -> its own clamped body, max rel. difference", err[1e13], 5e-4)
    c.greater("cc system: error at 1e11 / error at 1e13 (convergence as 1/k)", err[1e11] / err[1e13], 30.0)
    c.true("cc body clamped: every frequency at or above the full clamped one (Rayleigh-Ritz)",
           bool(np.all(fcc >= fc * (1 - 1e-9))), f"lowest ratio {float(np.min(fcc / fc)):.6f}, highest {float(np.max(fcc / fc)):.6f}")
    cleanup(d1, d2)
    # 5. RBE3 spiders: the full model's multiplier equations (no DOF-map rows) in the shift-invert solve
    rbe3 = ["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, RHO), "-spider", "end_a:rbe3,end_b:rbe3"]
    out, mats, d3 = run_kept(rbe3 + ["-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 6], np_, matrices=True)
    h = cs.read_h5(out)
    K, M, dm = cs.read_matrices(mats)
    c.equal("RBE3: multiplier rows beyond the DOF map (6 per spider)", K.shape[0] - len(dm["equation"]), 12)
    nodes = cs.attachment_nodes(h)
    full = cs.full_body(K, M, dm, nodes, L)
    lf, _ = cs.solve_full(full, cs.ground_springs(nodes, 1e-6, L), 6 + 8, cs.default_sigma(h))
    ref = fr.run(rbe3 + ["-cms_method", "modal", "-cms_nmodes", 14], ranks=np_)
    fe = fr.elastic_frequencies(ref)[:8]
    c.less("RBE3, soft springs: full system -> free-free full model (flexcms modal), max rel. difference",
           float(np.max(np.abs(cs.frequencies(lf)[6:14] - fe) / fe)), 1e-7)
    fc = cs.frequencies(cs.clamped_full(full, nodes, 6))
    fcb = cs.frequencies(cs.clamped_reduced(cs.reduced_body(h, nodes), nodes))[:6]
    c.less("RBE3: cb body clamped = full clamped model, max rel. difference", float(np.max(np.abs(fcb - fc) / fc)), 1e-8)
    cleanup(d3)


def case_raw(c, np_):
    base = BAR + ["-interface", "end_a,end_b"]
    variants = [("cb", ["-cms_method", "cb", "-cms_nmodes", 8], []), ("cb", ["-cms_method", "cb", "-cms_nmodes", 8], ["-cms_disable", "15-20"]),
                ("cc", ["-cms_method", "cc", "-cms_nmodes", 8], []), ("cc", ["-cms_method", "cc", "-cms_nmodes", 8], ["-cms_disable", "9,12"]),
                ("modal", ["-cms_method", "modal", "-cms_nmodes", 16], [])]
    for name, opts, sel in variants:
        o = (BAR if name == "modal" else base) + opts
        out, _, d1 = run_kept(o + sel, np_)
        raw, _, d2 = run_kept(o + ["-cms_orthonormalize", "false"], np_)
        h, hr = cs.read_h5(out), cs.read_h5(raw)
        nodes = cs.attachment_nodes(h)
        L = cs.model_length(h)
        label = f"{name}{' ' + ' '.join(sel) if sel else ''}"
        nsel = len(cs.selection(h))
        c.true(f"{label}: selection", nsel < len(h["kind"]) or not sel, f"{nsel} of {len(h['kind'])} modes (rigid + enabled)")
        a, b = cs.reduced_body(h, nodes), cs.raw_body(h, hr, nodes)
        lmax = float(np.max(np.abs(np.diag(a.K))))
        c.less(f"{label}: Q_s' K-hat Q_s against Lambda, max difference / lambda_max", float(np.max(np.abs(b.K - a.K))) / lmax, 1e-12)
        c.less(f"{label}: Q_s' M-hat Q_s against I, max difference", float(np.max(np.abs(b.M - a.M))), 1e-10)
        c.less(f"{label}: T_a Q_s against Phi_a at the attachment nodes, max difference / max |Phi_a|",
               max(float(np.max(np.abs(a.rows[nd] - b.rows[nd])) / np.max(np.abs(a.rows[nd]))) for nd in nodes), 1e-10)
        if name == "cb":
            bd = np.asarray(h["/reduced/boundary_dof"])
            kinds = cs.strings(h["/reduced/kind"])
            T = hr["/modes/shapes"]
            E_ = np.zeros((len(kinds), len(bd)))
            E_[[i for i, kk in enumerate(kinds) if kk == "constraint"], np.arange(len(bd))] = 1.0
            c.less(f"{label}: raw basis at the boundary DOF = unit pattern of /reduced/boundary_dof, max difference",
                   float(np.max(np.abs(T[:, bd] - E_))), 1e-12)
        systems = [cs.ground_springs(nodes, 1e6, L), cs.ground_springs(nodes, 1e10, L),
                   cs.heavy_neighbours(nodes, 40.0, 0.1 * L), cs.chain(cs.spider_node(h, "end_a"), cs.spider_node(h, "end_b"))]
        for s in systems:
            la, Xa = cs.solve_reduced(a, s)
            lb, Xb = cs.solve_reduced(b, s)
            r = cs.compare((la, Xa), (lb, Xb), 10, s.nzero)
            # the eigensolve of the system resolves lambda_i to ~eps lambda_max(K_sys): above 1e-10 for stiff springs
            lam1 = la[s.nzero]
            tol = max(1e-10, 10 * np.finfo(float).eps * float(np.max(np.abs(la))) / lam1)
            c.less(f"{label}, {s.label}: /modes/* against /reduced/* + Q, max rel. frequency difference ({r['k']} modes)",
                   r["max_rel_error"], tol, why="1e-10, or 10 eps lambda_max / lambda_1 of the system")
            c.less(f"{label}, {s.label}: 1 - MAC of the attachment shapes", r["max_one_minus_mac"], 1e-10)
        cleanup(d1, d2)


def case_script(c, np_):
    import json
    import subprocess
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "check_system.py")
    opts = BAR + ["-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 8]
    out, mats, d1 = run_kept(opts + ["-cms_disable", "17-20"], np_, matrices=True)
    raw, _, d2 = run_kept(opts + ["-cms_orthonormalize", "false"], np_)
    h = cs.read_h5(out)
    a, b = cs.spider_node(h, "end_a"), cs.spider_node(h, "end_b")
    js = os.path.join(d1, "check.json")

    def run(*args):
        p = subprocess.run([sys.executable, script, *map(str, args)], capture_output=True, text=True, timeout=600)
        return p.returncode, p.stdout, p.stderr

    rc, so, se = run(out, "--matrices", mats, "--stiffness", "1e-4,1e6,1e12", "--masses", "40", "--chain", f"{a},{b}", "--json", js)
    print(so)
    c.equal("check_system.py exit code", rc, 0, se.strip()[-300:])
    r = json.load(open(js))
    c.equal("systems in the table", len(r["selected"]), 5)
    lowest = 1.0
    for name, x in r["selected"].items():
        y = r["all"][name]
        fs, fa, ff = (np.array(v) for v in (x["freq_hz"], y["freq_hz"], x["ref_hz"]))
        lowest = min(lowest, float(np.min(fs / fa)), float(np.min(fa / ff)))
    c.true("every selected-mode frequency >= every-mode frequency >= full frequency (index by index)", lowest >= 1 - 1e-9,
           f"lowest ratio {lowest:.12f}")
    own = np.sort(np.asarray(h["/modes/frequency"])[[k != "rigid" for k in h["kind"]]])[:10]
    ref = fr.run(BAR + ["-cms_method", "modal", "-cms_nmodes", 16], ranks=np_, quiet=True)
    fe = fr.elastic_frequencies(ref)[:10]
    c.close("springs 1e-4, every mode: error = the reduced model's own free-free error", r["all"]["springs 1e-04"]["max_rel_error"],
            float(np.max(np.abs(own - fe) / fe)), rtol=1e-6)
    bad = [("a missing result file", [os.path.join(d1, "none.h5"), "--matrices", mats], "none.h5"),
           ("matrices without K", [out, "--matrices", d1], "K.petsc"),
           ("an unknown node", [out, "--matrices", mats, "--nodes", "999999"], "999999"),
           ("an empty stiffness range", [out, "--matrices", mats, "--stiffness", "1e6:1e2"], "--stiffness"),
           ("a raw basis", [raw, "--matrices", mats], "-cms_orthonormalize false")]
    for what, args, culprit in bad:
        rc, so, se = run(*args)
        c.true(f"check_system.py with {what}: exit 2 naming {culprit!r}", rc == 2 and culprit in se, f"exit {rc}: {se.strip()[-200:]}")
    cleanup(d1, d2)


def main():
    a = fr.parse_args(lambda p: p.add_argument("--case", choices=("reference", "limits", "raw", "script"), required=True))
    c = fr.Checks(f"reduced body in an assembly: {a.case} (np = {a.np})")
    {"reference": case_reference, "limits": case_limits, "raw": case_raw, "script": case_script}[a.case](c, a.np)
    c.finish()


if __name__ == "__main__":
    main()
