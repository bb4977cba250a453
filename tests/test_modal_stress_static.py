"""Static exactness of the modal stresses: a Craig-Bampton model of the unit cube (cube_hex20,
4 x 4 x 4 hex20), clamped on the face x = 0 (-fix xmin), its face x = 1 the interface
(-interface xmax), loaded by seeded random forces on every interface DOF. Loads on the boundary
DOFs only are reproduced exactly by the Craig-Bampton span (the constraint modes are the static
responses to the boundary displacements), so the stresses superposed from the modal stresses,
sigma = sum_k sigma_k q_k with q from the reduced static solve, must equal the stresses of the full
model's static solution. Full model: K from -write_matrices solved densely here; its stresses from
an independent recovery (tests/modal_stress_common.py: shape functions written from the textbook
formulas, gradients at the nodes, node means). Both the raw basis (-cms_orthonormalize 0:
q_b = Khat_bb^-1 f_b, normal-mode coordinates 0) and the orthonormal basis (q = Phi^T f / lambda).
Beams: the section forces of a cantilever beam under a tip load against statics."""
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
    beams(c, args)
    c.finish()


def beams(c, args):
    """The cantilever beam (beam_line: 40 beams along x, clamped at root, the tip node the
    interface) under a tip load P (force and moment, all 6 components): statically determinate,
    the section resultants on the face of normal +x at x are F(x) = P and
    M(x) = M_tip + (L - x) e_x x P, in the element axes (here Iy = 4 Iz, v = (0, 1, 1))."""
    L, A, Iy, Iz, J = 1.0, 1e-4, 4e-9, 1e-9, 5e-9
    v = np.array([0.0, 1.0, 1.0])
    sec = ["-beams", "beam", "-beam_beam_A", A, "-beam_beam_Iy", Iy, "-beam_beam_Iz", Iz, "-beam_beam_J", J, "-beam_beam_v", "0,1,1"]
    res = fr.run(["-mesh", fr.mesh("beam_line"), *fr.material(E, NU, RHO), *sec, "-fix", "root", "-interface", "tip",
                  "-cms_method", "cb", "-cms_nmodes", 6, "-output_stress"], ranks=args.np)
    P = np.array([120.0, -35.0, 50.0, 3.0, -7.0, 11.0])  # Fx Fy Fz Mx My Mz at the tip
    ids = res["/mesh/node_ids"]
    xyz = res["/mesh/coordinates"]
    tip = int(ids[np.argmax(xyz[:, 0])])
    fd = np.zeros(len(res["/dofs/node"]))
    for k, (n, comp) in enumerate(zip(res["/dofs/node"], res["/dofs/component"])):
        if n == tip:
            fd[k] = P[comp]
    S = res["/modes/shapes"]
    q = (S @ fd) / res["/modes/eigenvalue"]
    F = np.einsum("k,krc->rc", q, res["/modes/beam_forces"])
    ex = np.array([1.0, 0.0, 0.0])
    ey = v - v.dot(ex) * ex
    ey /= np.linalg.norm(ey)
    R = np.array([ex, ey, np.cross(ex, ey)])
    pos = {n: k for k, n in enumerate(ids)}
    x = xyz[[pos[n] for n in res["/modes/beam_force_node"]], 0]
    exact = np.array([np.concatenate([R @ P[:3], R @ (P[3:] + np.cross((L - xi) * ex, P[:3]))]) for xi in x])
    c.equal("beams: two rows per element (every end written)", len(x), 2 * 40)
    c.less("beams: section forces sum_k F_k q_k vs statics (N, Vy, Vz, T, My, Mz at every end)", fr.rel_diff(exact, F), TOL, "statically determinate cantilever, CB statics exact")
    c.true("beams: no solid stress at beam nodes (NaN)", np.isnan(res["/modes/stress"]).all())


if __name__ == "__main__":
    main()
