#!/usr/bin/env python3
"""Modal effective mass (/effective_mass, docs/theory/effective-mass.md).

1. A 3-mass chain worked by hand (-matrices, Matrix Market, a DOF map with positions): node 1
   (mass m0) is the Craig-Bampton interface, springs k join it to node 2 and node 2 to node 3
   (masses m each); both fixed-boundary modes kept. K_ii = k [[2, -1], [-1, 1]], M_ii = m I:
   mu = lambda m / k = (3 -+ sqrt 5) / 2, phi = (1, 2 - mu), and the rigid motion of the
   interface is the unit translation of every node, so L = m (1 + 2 - mu) and the effective mass
   m (3 - mu)^2 / (1 + (2 - mu)^2) = m (1 +- 2 / sqrt 5); the two sum to 2 m, the mass of the
   fixed-interface problem; the residual (constraint mode) is m0; the rigid mass m0 + 2 m.
2. The steel bar (bar_tet10, RBE2 spiders at both ends as the interface, 10 fixed-boundary
   modes): from -write_matrices K, M, scipy computes the fixed-boundary modes of (K_ii, M_ii), the
   static extension Psi R_b of the interface rigid motions about the centroid of the two
   attachment nodes and L = phi^T M (Psi R_b): every effective mass and M_rr agree to 1e-6 of the
   mass; the final modes about the centre of mass carry the box's mass and its inertia
   m (b^2 + c^2) / 12 (the rigid modes: 100 %).
3. All modes of a small 3-D model: the free beam of 40 elements (beam_line, 240 interior DOF, Iy != Iz)
   with the interface at its root, every fixed-boundary mode kept (-fixed_eps_type lapack): the
   sum of the 6 x 6 effective masses equals the mass of the fixed-interface problem
   (Psi R_b)^T M_:i M_ii^-1 M_i: (Psi R_b) by scipy (1e-8), in translation and rotation; M_rr is
   the beam's rigid mass about the root, rho A L and rho A L^3 / 3 (+ the rotary inertia of the
   section, 3e-5).
4. A supported part (the hex20 cantilever clamped at its root, modal, 8 modes): the final modes'
   effective masses about the centre of mass of the free DOF against L = Phi^T M R_cm from the
   -write_matrices M and the file's shapes, the centre from the first moment 1_d^T M x_d / m
   (1e-8); the part is supported: its retained fraction is checked.
5. Supported model (cb with few modes): the retained fraction below -cms_mass_fraction_warn is a
   WARNING naming the option; none with the threshold 0; a threshold outside [0, 1] is exit 2."""
import os
import shutil
import tempfile

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np
import scipy.io
import scipy.sparse as sp
import scipy.sparse.linalg as sla

RHO, A, B, C = 7850.0, 1.0, 0.1, 0.05  # the bar: 1.0 x 0.1 x 0.05 m


def near(chk, what, measured, expected, rtol=None, atol=None, why=""):
    """Arrays: max |measured - expected| relative to max |expected| (rtol) or absolute (atol)."""
    m, e = np.asarray(measured, float), np.asarray(expected, float)
    if m.shape != e.shape:
        return chk.true(what, False, f"shape {m.shape}, expected {e.shape}")
    err = float(np.max(np.abs(m - e))) if m.size else 0.0
    if rtol is not None:
        return chk.less(what + " (max rel. error)", err / max(float(np.max(np.abs(e))), 1e-300), rtol, why)
    return chk.less(what + " (max abs. error)", err, atol, why)


def chain(chk, args):
    m0, m, k = 3.0, 2.0, 5.0e4
    K = np.array([[k, -k, 0], [-k, 2 * k, -k], [0, -k, k]])
    M = np.diag([m0, m, m])
    tmp = tempfile.mkdtemp(prefix="effmass_chain_")
    try:
        kp, mp, mapp = (os.path.join(tmp, f) for f in ("K.mtx", "M.mtx", "map.csv"))
        scipy.io.mmwrite(kp, sp.csr_matrix(K), symmetry="symmetric", precision=17)
        scipy.io.mmwrite(mp, sp.csr_matrix(M), symmetry="symmetric", precision=17)
        with open(mapp, "w") as fh:
            fh.write("equation,node,component,x,y,z\n")
            fh.writelines(f"{e},{e + 1},0,{float(e)},0,0\n" for e in range(3))
        res = fr.run(["-matrices", f"{kp},{mp}", "-matrices_dofmap", mapp, "-interface_nodes", "1", "-cms_method", "cb",
                      "-cms_nmodes", 2, "-fixed_eps_type", "lapack"], ranks=args.np)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    g = "/effective_mass/fixed_interface"
    eff = res[g + "/effective_mass"]
    mu = np.array([(3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2])
    hand = m * np.array([1 + 2 / np.sqrt(5), 1 - 2 / np.sqrt(5)])
    near(chk, "chain: effective mass in x of the 2 fixed-boundary modes", eff[:, 0], hand, rtol=1e-9,
              why="m (3 - mu)^2 / (1 + (2 - mu)^2) = m (1 +- 2 / sqrt 5)")
    near(chk, "chain: their frequencies [Hz]", res[g + "/frequency"], np.sqrt(mu * k / m) / (2 * np.pi), rtol=1e-9, why="sqrt(mu k / m) / 2 pi")
    near(chk, "chain: sum of the effective masses", eff[:, 0].sum(), 2 * m, rtol=1e-9, why="the interior mass: all fixed-boundary modes kept")
    near(chk, "chain: residual mass (constraint mode) in x", res[g + "/residual_mass"][0, 0], m0, rtol=1e-9, atol=1e-9 * m0,
              why="the interface node's mass")
    near(chk, "chain: rigid mass in x", res[g + "/rigid_mass"][0, 0], m0 + 2 * m, rtol=1e-12, why="R_b^T Mhat_bb R_b: every mass")
    near(chk, "chain: participation factors", np.abs(res[g + "/participation"][:, 0]),
              (3 - mu) * np.sqrt(m / (1 + (2 - mu) ** 2)), rtol=1e-9,
              why="L = phi^T M 1 = (3 - mu) sqrt(m / (1 + (2 - mu)^2)) at unit modal mass")


def bar_reference(res):
    """Fixed-boundary effective masses and M_rr of the bar from K, M alone (scipy)."""
    K = sp.csr_matrix((res.K.values, res.K.indices, res.K.indptr), shape=res.K.shape)
    M = sp.csr_matrix((res.M.values, res.M.indices, res.M.indptr), shape=res.M.shape)
    dm = res.dofmap
    b = np.nonzero(dm["boundary"] == 1)[0]
    i = np.nonzero(dm["boundary"] == 0)[0]
    xb = dm["xyz"][b]
    nodes = np.unique(dm["node"][b])
    ref = np.mean([xb[dm["node"][b] == n][0] for n in nodes], axis=0)
    Rb = np.stack([fr.rigid_field(a, xb, dm["component"][b], ref) for a in range(6)], axis=1)
    Kii, Kib = K[i][:, i].tocsc(), K[i][:, b]
    lu = sla.splu(Kii)
    U = np.zeros((K.shape[0], 6))  # Psi R_b: the static extension of the interface rigid motions
    U[b] = Rb
    U[i] = -lu.solve(np.asarray(Kib @ Rb))
    Mrr = U.T @ (M @ U)
    lam, V = sla.eigsh(Kii, k=10, M=M[i][:, i].tocsc(), sigma=0.0, which="LM")
    order = np.argsort(lam)
    lam, V = lam[order], V[:, order]
    L = V.T @ np.asarray(M[i] @ U)  # phi^T M (Psi R_b), phi of unit generalized mass
    return ref, Mrr, np.sqrt(lam) / (2 * np.pi), L ** 2


def bar(chk, args):
    res = fr.run(fr.bar_cb(), ranks=args.np, matrices=True)
    ref, Mrr, f, eff = bar_reference(res)
    g = "/effective_mass/fixed_interface"
    mass = RHO * A * B * C
    near(chk, "bar: reference point (centroid of the attachment nodes)", res.attrs[g]["reference_point"], ref, atol=1e-12)
    near(chk, "bar: rigid mass R_b^T Mhat_bb R_b", res[g + "/rigid_mass"], Mrr, atol=1e-8 * Mrr.max(), why="scipy: (Psi R_b)^T M (Psi R_b)")
    near(chk, "bar: fixed-boundary frequencies [Hz]", res[g + "/frequency"], f, rtol=1e-8, why="scipy eigsh of (K_ii, M_ii)")
    near(chk, "bar: effective masses [mode][6]", res[g + "/effective_mass"], eff, atol=1e-6 * mass,
              why="scipy: (phi^T M Psi R_b)^2 per mode and direction")
    cum = res[g + "/cumulative_fraction"]
    near(chk, "bar: cumulative fraction, last row", cum[-1], eff.sum(axis=0) / np.diag(Mrr), atol=1e-8)
    near(chk, "bar: effective masses + residual = rigid mass", res[g + "/residual_mass"] + np.einsum("kr,ks->rs", res[g + "/participation"], res[g + "/participation"]),
              res[g + "/rigid_mass"], atol=1e-9 * mass, why="the definition of the residual")
    chk.true("bar: the fixed-boundary modes are positive definite in the residual", np.all(np.linalg.eigvalsh(res[g + "/residual_mass"]) > -1e-9 * mass))
    fm = "/effective_mass/modes"
    box = np.diag([mass] * 3 + [mass * (B ** 2 + C ** 2) / 12, mass * (A ** 2 + C ** 2) / 12, mass * (A ** 2 + B ** 2) / 12])
    near(chk, "bar: final basis, rigid mass about the centre of mass", res[fm + "/rigid_mass"], box, atol=1e-9 * mass,
              why="the box's mass and inertia m (b^2 + c^2) / 12 ...")
    near(chk, "bar: centre of mass", res.attrs[fm]["centre_of_mass"], [A / 2, B / 2, C / 2], atol=1e-12)
    rigid = np.array(res.kinds) == "rigid"
    near(chk, "bar: the rigid modes carry the rigid mass", res[fm + "/effective_mass"][rigid].sum(axis=0), np.diag(box), rtol=1e-9,
              why="a free part: the elastic modes are M-orthogonal to the rigid motions")
    chk.true("bar: no mass-fraction warning for 10 modes (> 80 % in x, y, z)", "cms_mass_fraction_warn" not in res.stderr,
             f"retained {res.attrs['/effective_mass']['retained_fraction'][:3]}")
    chk.true("bar: summary table", "effective mass of the fixed-boundary modes" in res.stdout and "residual mass (constraint modes)" in res.stdout)


def beam_all_modes(chk, args):
    # Iy != Iz: no repeated eigenvalues, whose eigenvectors LAPACK's nonsymmetric path need not
    # return M-orthogonal (they would be dropped as dependent and the test would see fewer modes)
    rho, A, Iy, Iz = 7850.0, 1e-4, 8e-10, 5e-10
    beam = ["-beams", "beam", "-beam_beam_A", repr(A), "-beam_beam_Iy", repr(Iy), "-beam_beam_Iz", repr(Iz), "-beam_beam_J", repr(Iy + Iz),
            "-beam_beam_v", "0,0,1"]
    res = fr.run(["-mesh", fr.mesh("beam_line"), *fr.material(2.1e11, 0.3, rho), *beam, "-interface", "root", "-cms_method", "cb",
                  "-cms_nmodes", 240, "-fixed_eps_type", "lapack"], ranks=args.np, matrices=True)
    K = sp.csr_matrix((res.K.values, res.K.indices, res.K.indptr), shape=res.K.shape).toarray()
    M = sp.csr_matrix((res.M.values, res.M.indices, res.M.indptr), shape=res.M.shape).toarray()
    dm = res.dofmap
    b = np.nonzero(dm["boundary"] == 1)[0]
    i = np.nonzero(dm["boundary"] == 0)[0]
    root = dm["xyz"][b][0]
    Rb = np.stack([fr.rigid_field(a, dm["xyz"][b], dm["component"][b], root) for a in range(6)], axis=1)
    U = np.zeros((K.shape[0], 6))
    U[b] = Rb
    U[i] = -np.linalg.solve(K[np.ix_(i, i)], K[np.ix_(i, b)] @ Rb)
    F = M[i] @ U
    interior = F.T @ np.linalg.solve(M[np.ix_(i, i)], F)
    g = "/effective_mass/fixed_interface"
    Lk = res[g + "/participation"]
    mk = np.ones(len(Lk))  # unit modal mass
    chk.equal("beam: every interior mode kept", len(mk), len(i))
    mass = rho * A * 1.0
    near(chk, "beam: sum of the effective masses (6 x 6) = the fixed-interface problem's mass", np.einsum("kr,ks,k->rs", Lk, Lk, 1 / mk), interior,
         atol=1e-8 * mass, why="scipy: (Psi R_b)^T M_:i M_ii^-1 M_i: (Psi R_b)")
    near(chk, "beam: diagonal sum of /effective_mass (translations and rotations)", res[g + "/effective_mass"].sum(axis=0), np.diag(interior), atol=1e-8 * mass)
    near(chk, "beam: rigid mass, translations", np.diag(res[g + "/rigid_mass"])[:3], [mass] * 3, rtol=1e-9, why="rho A L")
    near(chk, "beam: rigid mass, rotations about the root (y, z)", np.diag(res[g + "/rigid_mass"])[4:], [mass / 3] * 2, rtol=3e-5,
         why="rho A L^3 / 3; the rotary inertia of the section adds at most 3 I / (A L^2) = 2.4e-5")


def cantilever(chk, args):
    res = fr.run(["-mesh", fr.mesh("cantilever_hex20"), *fr.material(2.1e11, 0.3, 7850.0), "-fix", "root", "-cms_method", "modal",
                  "-cms_nmodes", 8], ranks=args.np, matrices=True)
    M = sp.csr_matrix((res.M.values, res.M.indices, res.M.indptr), shape=res.M.shape)
    dm = res.dofmap
    xyz, comp = dm["xyz"], dm["component"]
    t = [fr.rigid_field(d, xyz, comp, np.zeros(3)) for d in range(3)]
    mass = t[0] @ (M @ t[0])
    cm = np.array([t[d] @ (M @ np.where(comp == d, xyz[:, d], 0.0)) / mass for d in range(3)])
    R = np.stack([fr.rigid_field(a, xyz, comp, cm) for a in range(6)], axis=1)
    Phi = res["/modes/shapes"][:, fr.free_dofs_by_equation(res)]
    eff = (Phi @ (M @ R)) ** 2
    fm = "/effective_mass/modes"
    near(chk, "cantilever: centre of mass of the free DOF", res.attrs[fm]["centre_of_mass"], cm, atol=1e-10)
    near(chk, "cantilever: effective masses of the 8 modes [mode][6]", res[fm + "/effective_mass"], eff, atol=1e-8 * mass,
         why="(phi^T M R_cm)^2 from the exported M")
    near(chk, "cantilever: rigid mass about the centre of mass", res[fm + "/rigid_mass"], R.T @ (M @ R), atol=1e-9 * mass)
    chk.equal("cantilever: supported", res.attrs["/effective_mass"]["supported"], 1)
    chk.true("cantilever: table in the summary", "effective mass of the modes, rigid motion about the centre of mass" in res.stdout)


def warning(chk, args):
    res = fr.run(fr.bar_cb("-cms_nmodes", 2), ranks=args.np)
    fx = res.attrs["/effective_mass"]["retained_fraction"]
    chk.true("2 modes: a translational fraction below 0.8", min(fx[:3]) < 0.8, f"{fx[:3]}")
    chk.true("2 modes: WARNING naming -cms_mass_fraction_warn", "WARNING" in res.stderr and "-cms_mass_fraction_warn 0.8" in res.stderr, res.stderr[-400:])
    res = fr.run(fr.bar_cb("-cms_nmodes", 2, "-cms_mass_fraction_warn", 0), ranks=args.np)
    chk.true("threshold 0: no warning", "cms_mass_fraction_warn" not in res.stderr, res.stderr[-400:])
    res = fr.run(fr.bar_cb("-cms_mass_fraction_warn", 1.5), ranks=args.np, expect_rc=2)
    chk.true("threshold 1.5: exit 2 naming the option", "-cms_mass_fraction_warn 1.5" in res.stderr, res.stderr[-300:])
    chk.true("threshold 1.5: no result file", not res.data)


def main():
    args = fr.parse_args()
    chk = fr.Checks(f"modal effective mass ({args.np} rank(s))")
    chain(chk, args)
    bar(chk, args)
    beam_all_modes(chk, args)
    cantilever(chk, args)
    warning(chk, args)
    chk.finish()


if __name__ == "__main__":
    main()
