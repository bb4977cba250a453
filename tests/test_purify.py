"""Block eigensolver, the final inverse-iteration step ("purification"): after the refined Ritz
vectors' small Rayleigh-Ritz, a vector whose true residual is above -<prefix>eps_blocklanczos_purify_tol
(default: the convergence tolerance -<prefix>eps_tol) gets one block solve. By default only
those vectors are solved (-<prefix>eps_blocklanczos_purify selected): their images, M-orthogonalized against
the kept vectors, get a Rayleigh-Ritz of their own and the two sets are merged by eigenvalue;
-<prefix>eps_blocklanczos_purify all solves every one and makes the Rayleigh-Ritz on all, as before.

 - Craig-Bampton of the bar, 1 and 2 ranks: a first run without the step (tolerance 0.5) gives
   the refined residuals r; a tolerance t between two of them selects the k modes above it. The
   step is reported on exactly k vectors (all n with `all`), it costs k (n) solved columns more,
   every selected residual goes down, none ends above max(t, the `all` run's), the eigenvalues
   come out in ascending order, the fixed-boundary modes are M-orthonormal (their block of the
   written reduced mass is I to 1e-12), and the eigenvalues and mode subspaces agree with the
   `all` run and the run without the step;
 - the same with -fixed_eps_tol 1e-5 (residuals up to about 1e-6 before the step): there the
   orthogonalization of the stepped vectors against the kept ones shows, M-orthonormality to
   1e-13 (round-off 1e-15; without it 9e-13 to 1.3e-12);
 - the thin plate (hex20, 1 x 1 x 1/1000, the ill-conditioned pencil for which the step exists):
   the step happens without being asked for, on every vector, and `selected` and `all` give the
   same result;
 - the default threshold follows -<prefix>eps_tol (the -info line names both);
 - bad values exit 2 naming the option, without a result file."""
import re

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

NU, RHO = 0.3, 7850.0
STEP = re.compile(r"block: refined residual (\S+) above (\S+): one inverse-iteration step on (\d+) of (\d+) vectors")
DONE = re.compile(r"block: (\d+) solves, (\d+) restarts \(blocks of \d+, basis \d+, tolerance (\S+), inverse-iteration step above (\S+)\)")


def cb(*extra):
    return fr.bar_cb("-info", *extra)


def info(res, prefix):
    out = res.stdout + res.stderr
    step = [m for m in STEP.finditer(out) if m.string[max(0, m.start() - len(prefix)):m.start()] == prefix]
    done = [m for m in DONE.finditer(out) if m.string[max(0, m.start() - len(prefix)):m.start()] == prefix]
    return (tuple(int(x) for x in step[-1].groups()[2:]) if step else None,
            (int(done[-1].group(1)), float(done[-1].group(3)), float(done[-1].group(4))) if done else None)


def normal(res, name):
    kind = np.asarray(res["/reduced/kind"]).astype(str)
    return np.asarray(res[name], float)[kind == "normal"]


def test_cb(c, ranks, tol=None, orth=1e-12, orth_why=""):
    lab = f"CB, {ranks} rank(s)" + (f", -fixed_eps_tol {tol}" if tol else "")
    loose = ("-fixed_eps_tol", tol) if tol else ()

    def cb(*extra):
        return fr.bar_cb("-info", *loose, *extra)

    base = fr.run(cb("-fixed_eps_blocklanczos_purify_tol", 0.5), ranks=ranks, quiet=True)
    step0, done0 = info(base, "fixed_")
    c.true(f"{lab}: no step with the threshold 0.5", step0 is None and done0 is not None, (step0, done0))
    r = normal(base, "/reduced/eigen_residual")
    rs = np.sort(r)
    # in the widest gap between two residuals (by ratio): the residuals of a run on 2 ranks vary
    # from run to run with the order of MUMPS' parallel sums, by far less than such a gap
    m = 1 + int(np.argmax(rs[1:] / rs[:-1]))
    t = float(np.sqrt(rs[m - 1] * rs[m]))  # k = n - m above it
    k, n = int(np.sum(r > t)), len(r)
    c.true(f"{lab}: the threshold {t:.3g} selects a strict subset ({k} of {n})", 0 < k < n, np.array2string(rs, precision=2))
    sel = fr.run(cb("-fixed_eps_blocklanczos_purify_tol", repr(t)), ranks=ranks, quiet=True)
    alls = fr.run(cb("-fixed_eps_blocklanczos_purify_tol", repr(t), "-fixed_eps_blocklanczos_purify", "all"), ranks=ranks, quiet=True)
    (ss, ds), (sa, da) = info(sel, "fixed_"), info(alls, "fixed_")
    # On several ranks every run has its own residuals (the order of MUMPS' parallel sums): a
    # residual within a factor SPREAD of the threshold may fall on either side in the selected
    # run. The count is then bounded by the residuals surely above and possibly above it.
    spread = 1.0 if ranks == 1 else 3.0
    k_lo, k_hi = int(np.sum(r > t * spread)), int(np.sum(r > t / spread))
    ks = ss[0] if ss else None
    c.true(f"{lab}: selected: the step on the vectors above the threshold ({k_lo}..{k_hi} of {n} from the first run's residuals)",
           ss is not None and ss[1] == n and k_lo <= ks <= k_hi, ss)
    c.equal(f"{lab}: all: the step on every vector", sa[:2] if sa else None, (n, n))
    c.equal(f"{lab}: selected: as many solved columns more as vectors stepped", ds[0] - done0[0] if ds else None, ks)
    c.equal(f"{lab}: all: {n} solved columns more", da[0] - done0[0] if da else None, n)
    rsel, rall = normal(sel, "/reduced/eigen_residual"), normal(alls, "/reduced/eigen_residual")
    sure = r > t * spread
    c.true(f"{lab}: every selected vector's residual went down", bool(np.all(rsel[sure] < r[sure])), np.array2string(np.c_[r, rsel][sure], precision=2))
    c.less(f"{lab}: the largest residual against max(threshold, the all run's)", float(np.max(rsel)) / max(t, float(np.max(rall))), 1.5,
           "the kept vectors are at most the threshold")
    kind = np.asarray(sel["/reduced/kind"]).astype(str) == "normal"
    lam = np.asarray(sel["/reduced/eigenvalue"], float)[kind]
    c.true(f"{lab}: selected: the stepped and the kept modes merged in ascending order", bool(np.all(np.diff(lam) >= 0)), np.array2string(lam, precision=6))
    for name, res in (("selected", sel), ("all", alls)):
        mh = np.asarray(res["/reduced/mass"], float)[np.ix_(kind, kind)]
        c.less(f"{lab}: {name}: the fixed-boundary modes are M-orthonormal (their block of the reduced mass)", float(np.max(np.abs(mh - np.eye(len(mh))))), orth,
               orth_why)
    c.less(f"{lab}: fixed-boundary eigenvalues, selected vs all", fr.rel_diff(alls["/reduced/eigenvalue"], sel["/reduced/eigenvalue"]), 1e-11,
           "an eigenvalue's error is of the order of its residual squared")
    c.less(f"{lab}: fixed-boundary eigenvalues, selected vs no step", fr.rel_diff(base["/reduced/eigenvalue"], sel["/reduced/eigenvalue"]), 1e-11, "")
    # the final modes' frequencies include the boundary eigenvectors': Ritz values of the reduced
    # basis, not eigenvalues of the full model, so they move with its vectors to first order
    c.less(f"{lab}: final eigenvalues, selected vs all", fr.rel_diff(alls["/modes/eigenvalue"], sel["/modes/eigenvalue"]), max(1e-10, 10 * t),
           "the kept vectors, stepped or not, differ by about the threshold")
    c.less(f"{lab}: final eigenvalues, selected vs no step", fr.rel_diff(base["/modes/eigenvalue"], sel["/modes/eigenvalue"]), max(1e-8, 10 * float(rs[-1])),
           "the vectors change by their residuals")
    c.less(f"{lab}: mode subspaces, selected vs all (sine of the largest principal angle)",
           fr.subspace_sine(alls["/modes/shapes"], sel["/modes/shapes"]), 1e-8, "")


def test_plate(c):
    lab = "thin plate 1 x 1 x 1/1000, modal"
    args = ["-mesh", fr.mesh("plate1000_hex20"), *fr.material(2e11, NU, RHO), "-fix", "sides:z", "-cms_method", "modal",
            "-cms_nmodes", 8, "-info"]
    sel = fr.run(args, ranks=1, quiet=True)
    alls = fr.run([*args, "-free_eps_blocklanczos_purify", "all"], ranks=1, quiet=True)
    (ss, ds), (sa, _) = info(sel, "free_"), info(alls, "free_")
    c.true(f"{lab}: the step happens by default, on every vector (the rounding of the pencil)",
           ss is not None and ss[0] == ss[1], ss)
    c.equal(f"{lab}: the default threshold is the tolerance", (ds[1], ds[2]) if ds else None, (1e-8, 1e-8))
    c.equal(f"{lab}: all: the same vectors", sa, ss)
    for name in ("/modes/eigenvalue", "/reduced/eigen_residual"):
        c.less(f"{lab}: {name}, selected vs all", fr.rel_diff(alls[name], sel[name]), 1e-13, "the same computation")


def test_options(c):
    res = fr.run(cb("-fixed_eps_tol", "1e-6"), ranks=1, quiet=True)
    _, d = info(res, "fixed_")
    c.equal("-fixed_eps_tol 1e-6: the step's threshold follows it", (d[1], d[2]) if d else None, (1e-6, 1e-6))
    res = fr.run(cb("-fixed_eps_tol", "1e-6", "-fixed_eps_blocklanczos_purify_tol", "1e-9"), ranks=1, quiet=True)
    _, d = info(res, "fixed_")
    c.equal("-fixed_eps_blocklanczos_purify_tol 1e-9 overrides it", (d[1], d[2]) if d else None, (1e-6, 1e-9))
    for opt, val in (("-fixed_eps_blocklanczos_purify", "some"), ("-fixed_eps_blocklanczos_purify_tol", "0"), ("-fixed_eps_blocklanczos_purify_tol", "1")):
        bad = fr.run(cb(opt, val), ranks=1, quiet=True, expect_rc=None)
        out = bad.stderr + bad.stdout
        c.equal(f"{opt} {val}: exit code", bad.rc, 2)
        c.true(f"{opt} {val}: the message names the option", opt in out, out.strip()[:200])
        c.true(f"{opt} {val}: no result file", "/modes/shapes" not in bad, "")


def main():
    c = fr.Checks("block eigensolver: the inverse-iteration step on the vectors above the threshold")
    for ranks in (1, 2):
        test_cb(c, ranks, orth_why="round-off, 2e-15 here")
    # larger residuals (about 1e-6 before the step), so that the stepped vectors' orthogonalization
    # against the kept ones shows: without it 9e-13 and 2e-12, with it round-off (1e-15)
    for ranks in (1, 2):
        test_cb(c, ranks, tol="1e-5", orth=1e-13, orth_why="the stepped vectors orthogonalized against the kept ones")
    test_plate(c)
    test_options(c)
    c.finish()


if __name__ == "__main__":
    main()
