"""Static exactness of Craig-Bampton: for loads on the boundary DOFs only, the reduced model
reproduces the full model's static response to round-off (the constraint modes span the static
solutions). Cantilever (cantilever_hex20, -fix root), boundary = every DOF of the tip face
(-interface tip). Full model: K from -write_matrices (PETSc binary), solved densely here.
Reduced: (1) raw basis (-cms_orthonormalize 0): u_b = Khat_bb^{-1} f_b with Khat_bb the
constraint block of /reduced/stiffness, and the full field T q; (2) orthonormal basis:
u = sum_j phi_j phi_j^T f / lambda_j over all final modes (none rigid: the root is clamped).
Load cases: a transverse (y) force spread equally over the tip-face nodes, and a seeded random
load on all boundary DOFs."""
import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E, NU, RHO = 2e11, 0.3, 7850.0
L, a = 1.0, 0.02
P = 100.0  # N, total transverse tip force
# Round-off: "exact to round-off" means within the forward-error level of a double-precision
# solve, eps * kappa, kappa = lambda_max / lambda_min of the model (the slender cantilever:
# ~2e9, taken from the run's own eigenvalues: eps kappa ~ 4e-7). Measured: the raw CB boundary
# and full-field displacements differ from the full dense solve by ~1e-8 (the full solve itself
# is within ~4e-9 of an extended-precision refinement); the modal superposition over the
# orthonormal basis by ~6e-7, as its diagonal Lambda^-1 weights the O(eps lambda_max) round-off
# of the K-orthogonality by 1/lambda_min. Tolerances: eps kappa (raw), 4 eps kappa (orthonormal).
EPS = np.finfo(float).eps
# Beam theory for the transverse tip force: P L^3 / (3 E I) + P L / (kappa G A) (shear,
# kappa = 5/6): a sanity check of the solution, not of the reduction; the 3D clamped root and the
# nodal (not parabolic-shear) load distribution make the solid differ by a fraction of a percent.
BEAM_RTOL = 1e-2


def main():
    args = fr.parse_args()
    c = fr.Checks(f"Craig-Bampton static exactness, cantilever with tip interface, {args.np} rank(s)")
    model = ["-mesh", fr.mesh("cantilever_hex20"), *fr.material(E, NU, RHO), "-fix", "root", "-interface", "tip",
             "-cms_method", "cb", "-cms_nmodes", 10]
    raw = fr.run(model + ["-cms_orthonormalize", 0], ranks=args.np, matrices=True)
    orth = fr.run(model, ranks=args.np)

    dm = raw.dofmap
    n = len(dm["equation"])
    c.equal("free DOFs (dofmap.csv vs K)", (n, n), raw.K.shape)
    eq = raw["/dofs/equation"]
    bd = raw["/reduced/boundary_dof"]  # /dofs index of each constraint column
    beq = eq[bd]
    nb = len(bd)
    c.equal("boundary DOFs: constraint modes vs dofmap.csv boundary flags", nb, int(dm["boundary"].sum()))
    c.true("boundary equations of the file are the flagged rows of dofmap.csv", np.array_equal(np.sort(beq), np.nonzero(dm["boundary"])[0]))

    # load cases, in equation numbering
    tip_nodes = np.unique(dm["node"][dm["boundary"] == 1])
    f_y = np.zeros(n)
    f_y[(dm["boundary"] == 1) & (dm["component"] == 1)] = P / len(tip_nodes)
    rng = np.random.default_rng(12345)
    f_r = np.zeros(n)
    f_r[beq] = rng.standard_normal(nb)
    loads = {"tip force y": f_y, "random boundary load": f_r}

    K = raw.K.dense()
    c.less("K symmetric: max|K - K^T| / max|K|", np.max(abs(K - K.T)) / np.max(abs(K)), 1e-14)
    U = np.linalg.solve(K, np.column_stack(list(loads.values())))
    Kbb = raw["/reduced/stiffness"][:nb, :nb]
    S_raw = raw["/modes/shapes"]  # raw basis T, rows = modes in /dofs order
    S_orth = orth["/modes/shapes"]
    lam = orth["/modes/eigenvalue"]
    c.equal("orthonormal basis: rigid modes", orth.attrs["/modes"]["rigid_modes"], 0, "clamped root")
    free = eq >= 0
    kappa = lam.max() / lam.min()
    tol_raw, tol_orth = EPS * kappa, 4 * EPS * kappa
    print(f"lambda_max / lambda_min = {kappa:.3e}: tolerances {tol_raw:.1e} (raw), {tol_orth:.1e} (orthonormal)")
    for j, (name, f) in enumerate(loads.items()):
        u = U[:, j]
        c.less(f"{name}: full solve backward error ||K u - f|| / (||K|| ||u||) (inf-norms)", np.max(abs(K @ u - f)) / (np.max(abs(K).sum(axis=1)) * np.max(abs(u))), 1e-14, "LU with pivoting is backward stable")
        # (1) raw CB: boundary displacement from the constraint block, then the full field T q
        ub = np.linalg.solve(Kbb, f[beq])
        ub_full = u[beq]
        c.less(f"{name}: ||u_b(Khat_bb) - u_b(full)|| / ||u_b(full)||", np.linalg.norm(ub - ub_full) / np.linalg.norm(ub_full), tol_raw, "CB statics exact")
        q_n = np.zeros(S_raw.shape[0] - nb)  # Phi_n^T f = 0: the normal modes vanish on the boundary
        field = S_raw.T @ np.concatenate([ub, q_n])  # /dofs order
        u_dofs = np.zeros(len(eq))
        u_dofs[free] = u[eq[free]]
        c.less(f"{name}: full field ||T q - u|| / ||u|| (raw basis)", np.linalg.norm(field - u_dofs) / np.linalg.norm(u_dofs), tol_raw, "u_i = Psi u_b exactly")
        c.less(f"{name}: fixed DOFs of T q", np.max(abs(field[~free])), 0.0)
        # (2) orthonormal basis: modal superposition of the static response over all final modes
        f_dofs = np.zeros(len(eq))
        f_dofs[free] = f[eq[free]]
        u_modal = S_orth.T @ ((S_orth @ f_dofs) / lam)
        c.less(f"{name}: ||Phi Lambda^-1 Phi^T f - u|| / ||u|| (orthonormal basis)", np.linalg.norm(u_modal - u_dofs) / np.linalg.norm(u_dofs), tol_orth, "same subspace as T")
        if name == "tip force y":
            I, A, G = a**4 / 12, a**2, E / (2 * (1 + NU))
            d_beam = P * L**3 / (3 * E * I) + P * L / (5 / 6 * G * A)
            d_fe = float(np.mean(ub_full[(dm["component"][beq] == 1)]))
            c.close("mean tip deflection u_y [m] vs beam theory", d_fe, d_beam, rtol=BEAM_RTOL, why="Timoshenko beam, sanity of the load")
    c.finish()


if __name__ == "__main__":
    main()
