"""Static exactness of the modal stresses: a Craig-Bampton model of the unit cube (cube_hex20,
4 x 4 x 4 hex20), clamped on the face x = 0 (-fix xmin), its face x = 1 the interface
(-interface xmax), loaded by seeded random forces on every interface DOF. Loads on the boundary
DOFs only are reproduced exactly by the Craig-Bampton span (the constraint modes are the static
responses to the boundary displacements), so the stresses superposed from the modal stresses,
sigma = sum_k sigma_k q_k with q from the reduced static solve, must equal the stresses of the full
model's static solution. Full model: K from -write_matrices solved densely here; its stresses from
an independent recovery (tests/modal_stress_common.py: shape functions written from the textbook
formulas, gradients at the nodes, node means). Both the raw basis (-cms_orthonormalize 0:
q_b = Khat_bb^-1 f_b, normal-mode coordinates 0) and the orthonormal basis (q = Phi^T f / lambda)."""
import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np
from modal_stress_common import Hex20Mesh

E, NU, RHO = 2e11, 0.3, 7850.0
# relative to the largest stress component of the field: round-off of the dense solves of a
# model with lambda_max / lambda_min ~ 1e4 is far below it
TOL = 1e-9


def main():
    args = fr.parse_args()
    c = fr.Checks(f"modal stresses: Craig-Bampton static exactness, cube with a loaded interface, {args.np} rank(s)")
    model = ["-mesh", fr.mesh("cube_hex20"), *fr.material(E, NU, RHO), "-fix", "xmin", "-interface", "xmax",
             "-cms_method", "cb", "-cms_nmodes", 8, "-output_stress", "-output_strain"]
    raw = fr.run(model + ["-cms_orthonormalize", 0], ranks=args.np, matrices=True)
    orth = fr.run(model, ranks=args.np)
    mesh = Hex20Mesh(fr.mesh("cube_hex20"))

    dm = raw.dofmap
    n = len(dm["equation"])
    bnd = dm["boundary"] == 1
    rng = np.random.default_rng(2718)
    f = np.zeros(n)
    f[bnd] = rng.standard_normal(int(bnd.sum())) * 1e3
    u = np.linalg.solve(raw.K.dense(), f)
    # the full solution on the points of the mesh file
    upts = np.zeros((len(mesh.points), 3))
    upts[dm["node"] - 1, dm["component"]] = u
    sig_full, eps_full = mesh.nodal_stress(upts, E, NU)

    for name, res in (("raw basis", raw), ("orthonormal basis", orth)):
        idx = mesh.node_index(res["/mesh/node_ids"], res["/mesh/coordinates"])
        eq = res["/dofs/equation"]
        S = res["/modes/shapes"]
        fd = np.where(eq >= 0, f[np.maximum(eq, 0)], 0.0)  # the load in /dofs order
        rows = res["/modes/stress_modes"]
        c.true(f"{name}: stresses of every mode", np.array_equal(rows, np.arange(S.shape[0])), f"{len(rows)} of {S.shape[0]}")
        if name == "raw basis":
            bd = res["/reduced/boundary_dof"]
            nb = len(bd)
            q = np.zeros(S.shape[0])
            q[:nb] = np.linalg.solve(res["/reduced/stiffness"][:nb, :nb], fd[bd])
        else:
            c.equal(f"{name}: no rigid modes", res.attrs["/modes"]["rigid_modes"], 0, "clamped face")
            q = (S @ fd) / res["/modes/eigenvalue"]
        sig = np.einsum("k,knc->nc", q, res["/modes/stress"])
        eps = np.einsum("k,knc->nc", q, res["/modes/strain"])
        c.less(f"{name}: displacement: ||Phi q - u|| / ||u||", np.linalg.norm(S.T @ q - np.where(eq >= 0, u[np.maximum(eq, 0)], 0)) / np.linalg.norm(u), TOL)
        c.less(f"{name}: stress: max |sum_k sigma_k q_k - sigma_full| / max |sigma_full| (every node, component)", fr.rel_diff(sig_full[idx], sig), TOL, "Craig-Bampton statics exact, independent recovery")
        c.less(f"{name}: strain: max |sum_k eps_k q_k - eps_full| / max |eps_full|", fr.rel_diff(eps_full[idx], eps), TOL)
        c.true(f"{name}: the load stresses the part", np.max(abs(sig_full)) > 1e3, f"max |sigma| = {np.max(abs(sig_full)):.3e}")
    c.finish()


if __name__ == "__main__":
    main()
