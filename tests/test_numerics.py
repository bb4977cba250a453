"""Numerical robustness of the reductions against the scale and the conditioning of the model.

1. Unit of length: the cube of meshes/cube_tet10.msh with its coordinates multiplied by L from
   1e-12 to 1e12 (E and rho fixed). K scales as L and M as L^3, so every eigenvalue scales exactly
   as 1/L^2 and every frequency as 1/L: f(L) * L must equal f(1) to rounding, the 6 rigid-body
   modes must be found as geometric motions (the raw basis holds 6 rigid columns) and the
   eigensolver's residuals must be the same dimensionless numbers at every scale (modal with the
   block solver and with SLEPc's Krylov-Schur, Craig-Bampton; 1 and 2 ranks).
2. Ill-conditioned Craig-Bampton models:
   - a steel-aluminium part (mixed_small) with E_steel/E_alu = 1e9 and 1e12 fixed on its base:
     6 rigid modes (not a "mechanism"), the Craig-Bampton frequencies upper bounds of the free
     ones (Rayleigh-Ritz on a subspace), the soft limit f ~ sqrt(E_alu) between the two ratios;
     at 1e13, below the round-off floor, a clean exit 2 that names the rounding level, while a
     true mechanism (mechanism.msh) keeps the plain mechanism message;
   - a thin plate t/L = 1e-3 attached on one edge: 6 rigid modes and upper bounds of the free
     frequencies (the default -cms_dependent_tol repeated with 1e-14, with a note); the same
     tolerance 1e-10 given explicitly: exit 2 naming the option;
   - a needle a/L = 1e-4 and a plate t/L = 1e-5, each clamped at one end: the first eigenvalue
     of the interior problem (Euler-Bernoulli, Kirchhoff) lies far below the rounding level
     100 u max(K_jj/M_jj) of the model's own matrices, so no double-precision solver resolves it;
     the run must end with exit 3, the message saying "numerically singular", and no result file.
3. -cms_fmax above every eigenvalue of the model (modal, cb, cc): exit 2 naming -cms_fmax (not
   -cms_nmodes, not MUMPS); -cms_fmax so large that (2 pi fmax)^2 overflows, and inf: exit 2."""
import math
import os
import shutil
import tempfile

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

NU = 0.3
E, RHO = 2.1e11, 7850.0
U = np.finfo(float).eps
SCALES = (1e-12, 1e-6, 1.0, 1e5, 1e6, 1e7, 1e12)


def scaled_mesh(src, factors, dst):
    """Copy of an ASCII MSH 4.1 file with node coordinate d multiplied by factors[d]."""
    lines = open(src).read().split("\n")
    out, i = [], 0
    while i < len(lines):
        out.append(lines[i])
        if lines[i].strip() == "$Nodes":
            i += 1
            nblocks = int(lines[i].split()[0])
            out.append(lines[i])
            i += 1
            for _ in range(nblocks):
                n = int(lines[i].split()[3])
                out.append(lines[i])
                out.extend(lines[i + 1:i + 1 + n])  # node tags
                for ln in lines[i + 1 + n:i + 1 + 2 * n]:
                    v = ln.split()
                    out.append(" ".join(repr(float(x) * f) for x, f in zip(v[:3], factors)))
                i += 1 + 2 * n
            continue
        i += 1
    open(dst, "w").write("\n".join(out))


def elastic(res):
    return fr.elastic_frequencies(res)


def raw_rigid(res):
    return sum(1 for k in res.strings("/reduced/kind") if k == "rigid")


def normal_residual(res):
    kinds = np.array(res.strings("/reduced/kind"))
    r = res["/reduced/eigen_residual"][kinds == "normal"]
    return float(np.max(r)) if len(r) else 0.0


def error_line(res):
    return next((ln for ln in res.stderr.splitlines() if "flexcms: error" in ln), "")


# ---------------------------------------------------------------------------------------- 1
def test_scales(c, np_, tmp):
    print("-- 1. unit of length: cube_tet10 x L, f(L) L = f(1)")
    mat = fr.material(E, NU, RHO)
    meshes = {}
    for L in SCALES:
        meshes[L] = os.path.join(tmp, f"cube_{L:g}.msh")
        scaled_mesh(fr.mesh("cube_tet10"), (L, L, L), meshes[L])
    cases = [("modal", ["-cms_method", "modal", "-cms_nmodes", 12], SCALES, 6),
             ("modal krylovschur", ["-cms_method", "modal", "-cms_nmodes", 12, "-free_eps_type", "krylovschur"], (1e-12, 1.0, 1e6, 1e12), 6),
             ("cb", ["-cms_method", "cb", "-interface", "xmin", "-cms_nmodes", 6], SCALES if np_ == 1 else (1e-12, 1.0, 1e6, 1e12), 0)]
    for name, opts, scales, nraw in cases:
        ref = None
        for L in (1.0,) + tuple(s for s in scales if s != 1.0):
            res = fr.run(["-mesh", meshes[L], *mat, *opts], ranks=np_, expect_rc=None, quiet=True)
            tag = f"{name}, L = {L:g}"
            c.equal(f"{tag}: exit code", res.rc, 0, error_line(res))
            if res.rc != 0:
                continue
            c.equal(f"{tag}: rigid modes", res.attrs["/modes"]["rigid_modes"], 6, "a free cube")
            if nraw:
                c.equal(f"{tag}: rigid columns of the raw basis (geometric motions in the null space of K)", raw_rigid(res), nraw,
                        "all 6 geometric motions deflated, at every unit of length")
            fl = elastic(res) * L
            r = normal_residual(res)
            if ref is None:
                ref = (fl, r)
                print(f"  {name}: f(1) = {' '.join(f'{x:.8g}' for x in fl[:4])} ..., eigensolver residual {r:.2e}")
                continue
            n = min(len(fl), len(ref[0]))
            c.equal(f"{tag}: number of elastic modes", len(fl), len(ref[0]))
            rel = float(np.max(np.abs(fl[:n] - ref[0][:n]) / ref[0][:n]))
            # the scaled problem is K L, M L^3 up to the rounding of the coordinates and of the
            # element integrals: the same eigenvalues to about the eigensolver's accuracy tol^2
            c.less(f"{tag}: max |f(L) L / f(1) - 1|", rel, 1e-9, "f ~ 1/L exactly; measured <= 1e-13")
            c.less(f"{tag}: eigensolver residual (dimensionless)", r, 1e-6, f"converged at tol 1e-8, {ref[1]:.1e} at L = 1")


# ---------------------------------------------------------------------------------------- 2
def test_contrast_cb(c, np_):
    print("-- 2a. Craig-Bampton of a steel-aluminium part fixed on its base, E ratio 1e9 and 1e12")
    base = ["-mesh", fr.mesh("mixed_small"), *fr.material(E, NU, RHO), "-material_alu_rho", 2700]
    first = {}
    for ratio in (1e9, 1e12):
        mat = base + ["-material_alu_E", repr(E / ratio)]
        modal = fr.run(mat + ["-cms_method", "modal", "-cms_nmodes", 20], ranks=np_, quiet=True)
        cb = fr.run(mat + ["-cms_method", "cb", "-interface", "base", "-cms_nmodes", 8], ranks=np_, expect_rc=None, quiet=True)
        tag = f"ratio {ratio:.0e}"
        c.equal(f"{tag}: cb exit code (no false mechanism)", cb.rc, 0, error_line(cb))
        if cb.rc:
            continue
        c.equal(f"{tag}: cb rigid modes", cb.attrs["/modes"]["rigid_modes"], 6, "modal finds 6")
        c.equal(f"{tag}: modal rigid modes", modal.attrs["/modes"]["rigid_modes"], 6)
        fc, fm = elastic(cb), elastic(modal)
        n = min(len(fc), 6)
        # Rayleigh-Ritz: the k-th eigenvalue of a projection is at least the k-th of the model
        lower = float(np.min(fc[:n] / fm[:n] - 1))
        print(f"  {tag}: cb {' '.join(f'{x:.6g}' for x in fc[:4])}; modal {' '.join(f'{x:.6g}' for x in fm[:4])}")
        # lambda_max of the reduced model 2.2e9 (the steel's boundary modes), lambda_1 0.12 and 1.2e-4
        c.greater(f"{tag}: min over the first {n} elastic of f_cb / f_modal - 1", lower, -5e-3 if ratio > 1e9 else -1e-5,
                  "upper bounds, up to the round-off floor u lambda_max / lambda_1 (4e-6 at 1e9, 4e-3 at 1e12)")
        c.less(f"{tag}: f_cb / f_modal - 1 of the first elastic mode", float(fc[0] / fm[0] - 1), 1e-2, "8 fixed-base modes")
        first[ratio] = fc[0]
    # beyond the floor: E ratio 1e13 puts the first elastic eigenvalue (1.2e-5) below 100 u lambda_max
    # = 4.8e-5 of the reduced model: a clean error that says so; modal still finds 6 rigid modes
    mat = base + ["-material_alu_E", repr(E / 1e13)]
    cb = fr.run(mat + ["-cms_method", "cb", "-interface", "base", "-cms_nmodes", 8], ranks=np_, expect_rc=None, quiet=True)
    c.true("ratio 1e13: cb exit 2, the message names the rounding level, no result",
           cb.rc == 2 and "rounding level" in error_line(cb) and "/modes/frequency" not in cb, error_line(cb)[:200])
    modal = fr.run(mat + ["-cms_method", "modal", "-cms_nmodes", 10], ranks=np_, expect_rc=None, quiet=True)
    c.equal("ratio 1e13: modal rigid modes", modal.attrs["/modes"]["rigid_modes"] if modal.rc == 0 else f"exit {modal.rc}", 6)
    # a true mechanism (two cubes joined by one node): the threshold is far above the rounding level
    mech = fr.run(["-mesh", fr.mesh("mechanism"), *fr.material(E, NU, RHO), "-cms_method", "modal"], ranks=np_, expect_rc=None, quiet=True)
    c.true("mechanism.msh modal: exit 2, a mechanism, not the rounding-level message",
           mech.rc == 2 and "mechanism" in error_line(mech) and "rounding level" not in error_line(mech), error_line(mech)[:200])
    if len(first) == 2:
        # soft limit: the steel block moves rigidly, the low modes scale with sqrt(E_alu)
        rel = abs(first[1e12] * math.sqrt(1e3) / first[1e9] - 1)
        c.less("soft limit: f_1(1e12) sqrt(1e3) / f_1(1e9) - 1", rel, 5e-3, "round-off floor u lambda_max / lambda_1 = 4e-3 at 1e12")


def test_thin_plate_cb(c, np_):
    print("-- 2b. Craig-Bampton of a thin plate t/L = 1e-3 attached on the edge x = 0")
    args = ["-mesh", fr.mesh("plate_thin_hex20"), *fr.material(E, NU, RHO)]
    modal = fr.run(args + ["-cms_method", "modal", "-cms_nmodes", 12], ranks=np_, quiet=True)
    cb_opts = ["-cms_method", "cb", "-interface", "x0", "-cms_nmodes", 4]
    given = fr.run(args + cb_opts + ["-cms_dependent_tol", "1e-10"], ranks=np_, expect_rc=None, quiet=True)
    c.true("-cms_dependent_tol 1e-10 given: exit 2 naming -cms_dependent_tol, no result",
           given.rc == 2 and "-cms_dependent_tol" in error_line(given) and "/modes/frequency" not in given, error_line(given)[:200])
    cb = fr.run(args + cb_opts, ranks=np_, expect_rc=None, quiet=True)
    c.equal("default -cms_dependent_tol: exit code", cb.rc, 0, error_line(cb))
    c.true("default: the note of the repeated orthonormalization", "orthonormalized again with -cms_dependent_tol 1e-14" in cb.stderr)
    if cb.rc == 0:
        c.equal("rigid modes", cb.attrs["/modes"]["rigid_modes"], 6, "a free plate")
        c.equal("modal: rigid modes", modal.attrs["/modes"]["rigid_modes"], 6)
        fc, fm = elastic(cb), elastic(modal)
        print(f"  cb {' '.join(f'{x:.6g}' for x in fc[:4])}; modal {' '.join(f'{x:.6g}' for x in fm[:4])}")
        c.greater("min over the first 3 elastic of f_cb / f_modal - 1", float(np.min(fc[:3] / fm[:3] - 1)), -1e-3,
                  "Rayleigh-Ritz upper bounds, up to the round-off floor u lambda_max / lambda_1 = 3e-4 (lambda_max 6e14)")
        c.less("f_cb / f_modal - 1 of the first elastic mode", float(fc[0] / fm[0] - 1), 5e-2, "4 fixed-edge modes")


def diag_ratio_max(d):
    K = fr.read_petsc_aij(os.path.join(d, "K.petsc"))
    M = fr.read_petsc_aij(os.path.join(d, "M.petsc"))

    def diag(A):
        out = np.zeros(A.shape[0])
        for i in range(A.shape[0]):
            cols = A.indices[A.indptr[i]:A.indptr[i + 1]]
            v = A.values[A.indptr[i]:A.indptr[i + 1]][cols == i]
            out[i] = v[0] if len(v) else 0.0
        return out
    k, m = diag(K), diag(M)
    return float(np.max(k[m > 0] / m[m > 0]))


def test_singular_cb(c, np_, tmp):
    print("-- 2c. Craig-Bampton of models singular to working precision: needle a/L = 1e-4, plate t/L = 1e-5")
    plate5 = os.path.join(tmp, "plate_t1e-5.msh")
    scaled_mesh(fr.mesh("plate_thin_hex20"), (1.0, 1.0, 1e-2), plate5)
    a, t = 1e-4, 1e-5
    EI, rA = E * a**4 / 12, RHO * a * a
    D = E * t**3 / (12 * (1 - NU**2))
    cases = [("needle", fr.mesh("needle_hex20"), "z0", (1.8751040687**2) ** 2 * EI / rA, "Euler-Bernoulli cantilever"),
             ("plate t/L = 1e-5", plate5, "x0", (3.4917 ** 2) * D / (RHO * t), "Kirchhoff square cantilever plate (Leissa 3.49)")]
    for name, msh, itf, lam1, why in cases:
        mdir = os.path.join(tmp, f"matrices_{name.split()[0]}")
        res = fr.run(["-mesh", msh, *fr.material(E, NU, RHO), "-cms_method", "cb", "-interface", itf, "-cms_nmodes", 4,
                      "-write_matrices", mdir], ranks=np_, expect_rc=None, quiet=True)
        floor = 100 * U * diag_ratio_max(mdir)
        print(f"  {name}: lambda_1 = {lam1:.3e} (rad/s)^2 ({why}), 100 u max(K_jj/M_jj) = {floor:.3e}")
        c.less(f"{name}: lambda_1 / (100 u max K_jj/M_jj)", lam1 / floor, 1e-2, "the first interior eigenvalue is lost to the rounding of K")
        c.equal(f"{name}: exit code", res.rc, 3, "numerical failure")
        c.true(f"{name}: message says numerically singular, no result file",
               "numerically singular" in res.stderr and "/modes/frequency" not in res, error_line(res)[:160])


# ---------------------------------------------------------------------------------------- 3
def test_fmax(c, np_):
    print("-- 3. -cms_fmax above every eigenvalue, overflowing, infinite")
    mat = ["-mesh", fr.mesh("cube_tet10"), *fr.material(E, NU, RHO)]
    for name, opts in (("modal", ["-cms_method", "modal"]), ("cb", ["-cms_method", "cb", "-interface", "xmin"]),
                       ("cc", ["-cms_method", "cc", "-interface", "xmin"])):
        res = fr.run(mat + opts + ["-cms_fmax", "1e6"], ranks=np_, expect_rc=None, quiet=True)
        msg = error_line(res)
        c.true(f"{name} -cms_fmax 1e6: exit 2, names -cms_fmax and not -cms_nmodes, no result",
               res.rc == 2 and "-cms_fmax" in msg and "above every eigenvalue" in msg and "-cms_nmodes" not in msg
               and "/modes/frequency" not in res, msg[:200])
    for value, what in (("1e200", "overflows"), ("inf", "not a finite number")):
        res = fr.run(mat + ["-cms_method", "modal", "-cms_fmax", value], ranks=np_, expect_rc=None, quiet=True)
        msg = error_line(res)
        c.true(f"-cms_fmax {value}: exit 2 naming the option ({what})", res.rc == 2 and "-cms_fmax" in msg and what in msg and "MUMPS" not in msg, msg[:200])


def main():
    import time
    args = fr.parse_args(lambda p: p.add_argument("--only", type=int, nargs="*", help="run only these sections (1-3)"))
    c = fr.Checks(f"numerical robustness: scale and conditioning, {args.np} rank(s)")
    tmp = tempfile.mkdtemp(prefix="numerics_")
    try:
        for i, tests in ((1, (lambda: test_scales(c, args.np, tmp),)),
                         (2, (lambda: test_contrast_cb(c, args.np), lambda: test_thin_plate_cb(c, args.np), lambda: test_singular_cb(c, args.np, tmp))),
                         (3, (lambda: test_fmax(c, args.np),))):
            if args.only and i not in args.only:
                continue
            for t in tests:
                t0 = time.time()
                t()
                print(f"   ({time.time() - t0:.1f} s)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    c.finish()


if __name__ == "__main__":
    main()
