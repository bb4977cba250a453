#!/usr/bin/env python3
"""Interface compliance kept by the enabled modes (/flexibility, docs/theory/effective-mass.md),
on the free steel bar (bar_tet10, RBE2 spiders at both ends as the Craig-Bampton interface).

1. Band -cms_fmin 100 -cms_fmax 3000 (boundary modes above 3000 Hz disabled): one load pattern
   per boundary DOF, the unit load at one attachment node equilibrated by the rigid reaction at
   the other. Recomputed here from /modes/shapes (the boundary rows), /modes/eigenvalue,
   /modes/kind and /modes/enabled: every fraction and compliance to 1e-9. The compliance of all
   non-rigid modes against a static solve by scipy on the -write_matrices K with the other node
   clamped (the same self-equilibrated load: the clamp supplies the unique reaction): the
   Craig-Bampton basis holds the static response to interface loads, so to 1e-7. A fraction
   below -cms_flexibility_warn 0.95 is a WARNING naming the option and the nodes; a lower
   threshold silences it.
2. No non-rigid mode disabled (the default selection): no /flexibility, no lines in the summary.
3. -cms_disable of one mode: measured; one attachment point (interface end_a only): inertia
   relief (the rigid components dropped), recomputed from /modes as in 1.
4. A supported part (the hex20 cantilever clamped at its root, an RBE2 spider on its tip as the
   interface): the unit loads unbalanced; all non-rigid modes = e_j^T K^-1 e_j by scipy (1e-7).
5. modal without interface and a disabled mode: a WARNING that it is not measured."""
import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla


def boundary_rows(res):
    """Indices in /dofs of the boundary DOF in equation order, and their node, component, xyz."""
    eq, bd = res["/dofs/equation"], res["/dofs/boundary"]
    idx = np.nonzero(bd == 1)[0]
    idx = idx[np.argsort(eq[idx])]
    node = res["/dofs/node"][idx]
    xyz = res["/mesh/coordinates"][np.searchsorted(res["/mesh/node_ids"], node)] if np.all(np.diff(res["/mesh/node_ids"]) > 0) else \
        np.array([res["/mesh/coordinates"][list(res["/mesh/node_ids"]).index(n)] for n in node])
    return idx, node, res["/dofs/component"][idx], xyz


def fractions_from_modes(res):
    """(c_all, c_en, equilibration) per boundary DOF from the modes in the file."""
    idx, node, comp, xyz = boundary_rows(res)
    Pb = res["/modes/shapes"][:, idx].T  # [nb][nf]
    lam, en = res["/modes/eigenvalue"], res["/modes/enabled"].astype(bool)
    elastic = np.array(res.kinds) != "rigid"
    ref = np.mean([xyz[node == n][0] for n in np.unique(node)], axis=0)
    R = np.stack([fr.rigid_field(a, xyz, comp, ref) for a in range(6)], axis=1)
    out = []
    for j in range(len(idx)):
        f = np.zeros(len(idx))
        f[j] = 1.0
        other = node != node[j]
        A = R[other].T @ R[other]
        w = np.linalg.eigvalsh(A)
        eq = "inertia_relief" if np.any(~elastic) else "none"  # no rigid modes: the unit load itself
        if eq != "none" and w.min() > 1e-10 * w.max():
            f[other] += R[other] @ np.linalg.solve(A, -R[j])
            eq = "reactions"
        g = Pb.T @ f
        c = np.where(elastic, g ** 2 / np.where(elastic, lam, 1.0), 0.0)
        out.append((c.sum(), c[en].sum(), eq))
    return out


def check_against_modes(chk, res, label):
    ref = fractions_from_modes(res)
    call = np.array([r[0] for r in ref])
    cen = np.array([r[1] for r in ref])
    chk.less(f"{label}: compliance of all non-rigid modes vs /modes (max rel. error)", fr.rel_diff(call, res["/flexibility/compliance_all"]), 1e-9)
    chk.less(f"{label}: compliance of the enabled modes vs /modes (max rel. error)", fr.rel_diff(cen, res["/flexibility/compliance_enabled"]), 1e-9)
    chk.less(f"{label}: fraction vs /modes (max abs. error)", float(np.max(np.abs(cen / call - res["/flexibility/fraction"]))), 1e-9)
    chk.true(f"{label}: equilibration per pattern", [r[2] for r in ref] == res.strings("/flexibility/equilibration"), str(res.strings("/flexibility/equilibration")))
    return call


def static_compliance(res):
    """e_j^T K_c^{-1} e_j with the other attachment node clamped, per boundary DOF (scipy)."""
    K = sp.csr_matrix((res.K.values, res.K.indices, res.K.indptr), shape=res.K.shape)
    dm = res.dofmap
    b = np.nonzero(dm["boundary"] == 1)[0]
    out = []
    lus = {}
    for e in b:
        keep = np.nonzero(~((dm["boundary"] == 1) & (dm["node"] != dm["node"][e])))[0]
        key = dm["node"][e]
        if key not in lus:
            lus[key] = (keep, sla.splu(K[keep][:, keep].tocsc()))
        keep, lu = lus[key]
        rhs = np.zeros(len(keep))
        rhs[np.searchsorted(keep, e)] = 1.0
        out.append(lu.solve(rhs)[np.searchsorted(keep, e)])
    return np.array(out)


def band(chk, args):
    res = fr.run(fr.bar_cb("-cms_fmin", 100, "-cms_fmax", 3000), ranks=args.np, matrices=True)
    chk.true("band: non-rigid modes disabled", np.any(~res["/modes/enabled"].astype(bool) & (np.array(res.kinds) != "rigid")))
    call = check_against_modes(chk, res, "band")
    chk.less("band: all non-rigid modes = static compliance, other node clamped (max rel. error)",
             fr.rel_diff(static_compliance(res), call), 1e-7, "scipy splu of K; CB spans the static interface response")
    frac = res["/flexibility/fraction"]
    chk.true("band: some pattern keeps less than 95 %", frac.min() < 0.95, f"min {frac.min():.3f}")
    chk.true("band: WARNING naming -cms_flexibility_warn and the node", "WARNING" in res.stderr and "-cms_flexibility_warn 0.95" in res.stderr and "(end_a)" in res.stderr, res.stderr[-500:])
    chk.true("band: summary lines", "interface compliance kept by the enabled modes" in res.stdout)
    low = fr.run(fr.bar_cb("-cms_fmin", 100, "-cms_fmax", 3000, "-cms_flexibility_warn", round(0.9 * frac.min(), 3)), ranks=args.np)
    chk.true("band, threshold below the minimum: no warning", "-cms_flexibility_warn" not in low.stderr, low.stderr[-300:])


def default(chk, args):
    res = fr.run(fr.bar_cb(), ranks=args.np)
    chk.true("default selection: no /flexibility", "/flexibility/fraction" not in res)
    chk.true("default selection: nothing in the summary or on stderr", "interface compliance" not in res.stdout and "flexibility" not in res.stderr)


def disable_one(chk, args):
    res = fr.run(fr.bar_cb("-cms_disable", 22), ranks=args.np)
    check_against_modes(chk, res, "-cms_disable 22")
    res = fr.run(["-mesh", fr.mesh("bar_tet10"), *fr.material(2.1e11, 0.3, 7850.0), "-spider", "end_a,end_b", "-interface", "end_a",
                  "-cms_method", "cb", "-cms_nmodes", 10, "-cms_disable", 16], ranks=args.np)
    check_against_modes(chk, res, "one attachment point, -cms_disable 16")
    chk.true("one attachment point: inertia relief", set(res.strings("/flexibility/equilibration")) == {"inertia_relief"})


def supported(chk, args):
    res = fr.run(["-mesh", fr.mesh("cantilever_hex20"), *fr.material(2.1e11, 0.3, 7850.0), "-fix", "root", "-spider", "tip", "-interface", "tip",
                  "-cms_method", "cb", "-cms_nmodes", 6, "-cms_disable", 10], ranks=args.np, matrices=True)
    call = check_against_modes(chk, res, "supported cantilever, -cms_disable 10")
    chk.true("supported: unit loads, not balanced", set(res.strings("/flexibility/equilibration")) == {"none"})
    K = sp.csr_matrix((res.K.values, res.K.indices, res.K.indptr), shape=res.K.shape).tocsc()
    b = np.nonzero(res.dofmap["boundary"] == 1)[0]
    lu = sla.splu(K)
    stat = np.array([lu.solve(np.eye(K.shape[0], 1, -e).ravel())[e] for e in b])
    chk.less("supported: all non-rigid modes = e_j^T K^-1 e_j (max rel. error)", fr.rel_diff(stat, call), 1e-7,
             "scipy splu of the supported K; CB spans the static interface response")


def modal(chk, args):
    res = fr.run(["-mesh", fr.mesh("bar_tet10"), *fr.material(2.1e11, 0.3, 7850.0), "-cms_method", "modal", "-cms_nmodes", 8, "-cms_disable", 8], ranks=args.np)
    chk.true("modal without interface: WARNING, not measured", "not measured" in res.stderr and "/flexibility/fraction" not in res, res.stderr[-300:])


def main():
    args = fr.parse_args()
    chk = fr.Checks(f"interface compliance kept by the enabled modes ({args.np} rank(s))")
    band(chk, args)
    default(chk, args)
    disable_one(chk, args)
    supported(chk, args)
    modal(chk, args)
    chk.finish()


if __name__ == "__main__":
    main()
