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
Two materials: the same with the node mean across a material interface. Beams: the section forces of a cantilever beam under a tip load against statics; shells: the
fibre stresses of a cantilever plate strip under tip loads against beam theory."""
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
    materials(c, args)
    beams(c, args)
    shells(c, args)
    c.finish()


def materials(c, args):
    """Two materials (two_block_hex20: two blocks of 4 x 4 x 2 hex20, steel below, aluminium
    above), clamped at z = 0, the face z = 1 the interface, random loads on it: the same static
    exactness, the node values at the material interface being the mean over the elements of
    both materials (the rule of the file); the per-material means differ there, which the
    comparison would see."""
    Em, num = {"lower": 2e11, "upper": 7e10}, {"lower": 0.3, "upper": 0.33}
    mats = ["-material_lower_E", Em["lower"], "-material_lower_nu", num["lower"], "-material_upper_E", Em["upper"], "-material_upper_nu", num["upper"]]
    res = fr.run(["-mesh", fr.mesh("two_block_hex20"), *fr.material(E, NU, RHO), *mats, "-fix", "zmin", "-interface", "zmax",
                  "-cms_method", "cb", "-cms_nmodes", 6, "-output_stress"], ranks=args.np, matrices=True)
    mesh = Hex20Mesh(fr.mesh("two_block_hex20"))
    dm = res.dofmap
    bnd = dm["boundary"] == 1
    f = np.zeros(len(dm["equation"]))
    f[bnd] = np.random.default_rng(31415).standard_normal(int(bnd.sum())) * 1e3
    u = np.linalg.solve(res.K.dense(), f)
    upts = np.zeros((len(mesh.points), 3))
    upts[dm["node"] - 1, dm["component"]] = u
    sig_full, _ = mesh.nodal_stress(upts, Em, num)
    idx = mesh.node_index(res["/mesh/node_ids"], res["/mesh/coordinates"])
    eq = res["/dofs/equation"]
    fd = np.where(eq >= 0, f[np.maximum(eq, 0)], 0.0)
    q = (res["/modes/shapes"] @ fd) / res["/modes/eigenvalue"]
    sig = np.einsum("k,knc->nc", q, res["/modes/stress"])
    c.less("two materials: max |sum_k sigma_k q_k - sigma_full| / max |sigma_full|", fr.rel_diff(sig_full[idx], sig), TOL, "node mean over both materials at their interface")
    lo, _ = mesh.nodal_stress(upts, Em, num, only="lower")
    up, _ = mesh.nodal_stress(upts, Em, num, only="upper")
    iface = np.isclose(mesh.points[:, 2], 0.5)
    c.greater("two materials: the per-material means at the interface differ (the rule matters)", np.max(abs(lo[iface] - up[iface])) / np.max(abs(sig_full)), 1e-3)
    c.true("two materials: interface nodes averaged over the elements of both blocks", np.all(res["/modes/stress_elements"][np.isclose(res["/mesh/coordinates"][:, 2], 0.5)] >= 2))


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


def shells(c, args):
    """A cantilever plate strip (plate_strip_shell: 1 x 0.1, t = 0.01, 40 x 4 quad4 shells),
    clamped at x = 0, the tip edge the interface, loaded at the tip by a force spread over the
    tip edge (edge-consistent weights): statics by beam theory away from the root (its clamp
    restrains the Poisson contraction) and the tip (the load's spread).
    Axial force P: sigma_xx = P / (b t) on both fibres and the mid-surface. Transverse force F (z):
    sigma_xx = -/+ 6 F (L - x) / (b t^2) on the top / bottom fibres (the top on the +z side, the
    normal of the counter-clockwise node order; free long edges, anticlastic curvature free),
    zero on the mid-surface."""
    L, b, t = 1.0, 0.1, 0.01
    res = fr.run(["-mesh", fr.mesh("plate_strip_shell"), *fr.material(E, NU, RHO), "-shells", "strip", "-shell_strip_t", t,
                  "-fix", "root", "-interface", "tip", "-cms_method", "cb", "-cms_nmodes", 6, "-output_stress"], ranks=args.np)
    xyz = res["/mesh/coordinates"]
    ids = res["/mesh/node_ids"]
    pos = {n: k for k, n in enumerate(ids)}
    tipn = ids[np.isclose(xyz[:, 0], L)]
    ys = np.sort(xyz[np.isclose(xyz[:, 0], L), 1])
    w = {n: (0.5 if np.isclose(xyz[pos[n], 1], ys[0]) or np.isclose(xyz[pos[n], 1], ys[-1]) else 1.0) / (len(ys) - 1) for n in tipn}
    S = res["/modes/shapes"]
    lam = res["/modes/eigenvalue"]
    bot, mid, top = (res[f"/modes/shell_stress_{f}"] for f in ("bottom", "mid", "top"))
    x = xyz[:, 0]
    away = (x > 0.2 * L) & (x < 0.8 * L)
    for name, comp, P in (("axial force", 0, 250.0), ("transverse force", 2, 3.0)):
        fd = np.array([P * w[n] if (n in w and k == comp) else 0.0 for n, k in zip(res["/dofs/node"], res["/dofs/component"])])
        q = (S @ fd) / lam
        sb, sm, st = (np.einsum("k,knc->nc", q, a) for a in (bot, mid, top))
        if comp == 0:
            exact = P / (b * t)
            for fib, v in (("bottom", sb), ("mid", sm), ("top", st)):
                c.less(f"shells, {name}: {fib} sigma_xx vs P/(b t), max rel. error (0.2 L < x < 0.8 L)", np.max(abs(v[away, 0] - exact)) / exact, 1e-3, "uniform tension (measured 1e-4)")
        else:
            exact = 6 * P * (L - x[away]) / (b * t**2)
            c.less(f"shells, {name}: top sigma_xx vs -6 F (L - x)/(b t^2), max error / max (0.2 L < x < 0.8 L)", np.max(abs(st[away, 0] + exact)) / np.max(exact), 5e-3, "beam theory of the strip (measured 7e-4)")
            c.less(f"shells, {name}: bottom sigma_xx vs +6 F (L - x)/(b t^2)", np.max(abs(sb[away, 0] - exact)) / np.max(exact), 5e-3)
            c.less(f"shells, {name}: mid-surface |sigma| / max fibre stress", np.max(abs(sm[away])) / np.max(exact), 1e-6, "pure bending: round-off")
        c.less(f"shells, {name}: zz, yz, zx components (plane stress in the z = 0 plane) / max", np.max(abs(np.concatenate([sb, sm, st])[:, [2, 4, 5]])) / np.max(abs(np.concatenate([sb, st]))), 1e-12)
    c.true("shells: every node averaged over its shells, no solid stress", np.all(res["/modes/shell_stress_elements"] > 0) and np.isnan(res["/modes/stress"]).all())


if __name__ == "__main__":
    main()
