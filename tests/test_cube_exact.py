"""Free unit cube (a = 1 m), modal: six rigid modes, and the exact (Lame) mode of the free cube,
the divergence-free in-plane field u = (d psi/dy, -d psi/dx, 0), psi = cos(pi x/a) cos(pi y/a)
(and its two rotations to the yz and zx planes), traction-free on every face, at
    f = c_s / (sqrt(2) a),  c_s = sqrt(G / rho),  G = E / (2 (1 + nu)),
2192.645 Hz for E = 200 GPa, nu = 0.3, rho = 8000 kg/m^3. Being equivoluminal, it does not
depend on nu at fixed G, while the other modes (dilatational content) do.
Meshes: cube_hex20 (4x4x4), cube_tet10 (h ~ 0.25), cube6_hex20 (6x6x6, the refinement)."""
import math

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E0, NU0, RHO, A = 200e9, 0.3, 8000.0, 1.0
G = E0 / (2 * (1 + NU0))
F_EXACT = math.sqrt(G / RHO) / (math.sqrt(2) * A)
NMODES = 30
RIGID_REL = 1e-3  # rigid: f < 1e-3 f_max (the elastic modes start at 0.5 f_max here)
# Tolerances on the Lame frequency. Conforming elements with consistent mass converge from above
# (Rayleigh-Ritz), with eigenvalue error O(h^4) for quadratic elements: measured +5.5e-4 on
# hex20 4x4x4, +1.1e-4 on 6x6x6 (ratio (6/4)^4), +1.0e-3 on tet10 h = 0.25. The tolerances are
# about twice those.
TOL = {"cube_hex20": 1e-3, "cube6_hex20": 2.5e-4, "cube_tet10": 2e-3}
# Shapes: the analytic fields (three planes) sampled at the nodes must lie in the span of the
# three FE modes nearest f_exact, up to the discretization error of the eigenvectors: the part
# outside the span, relative, measured 3.4e-3 (hex20 4x4x4), 6.4e-4 (6x6x6), 1.8e-2 (tet10).
SHAPE_TOL = {"cube_hex20": 1e-2, "cube6_hex20": 2e-3, "cube_tet10": 5e-2}
# The frequency of the Lame mode may change with nu only through the discretization error
# (the FE field is not exactly divergence-free): |f(nu) - f(0.3)| <= f(0.3) - f_exact.
# The eight elastic modes below it move by at least ten times more (measured 0.7 %).


def modal(name, nu, ranks):
    E = 2 * G * (1 + nu)  # same shear modulus for every nu
    res = fr.run(["-mesh", fr.mesh(name), *fr.material(E, nu, RHO), "-cms_method", "modal", "-cms_nmodes", NMODES], ranks=ranks)
    return res, np.sort(res.freq)


def lame_fields(res):
    """The three exact shear fields u = (d psi/dy, -d psi/dx) in the planes (i, j), /dofs order."""
    pos = {n: k for k, n in enumerate(res["/mesh/node_ids"])}
    xyz = res["/mesh/coordinates"][[pos[n] for n in res["/dofs/node"]]] / A
    comp = res["/dofs/component"]
    out = []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        u = np.zeros(len(comp))
        u[comp == i] = -np.cos(np.pi * xyz[comp == i, i]) * np.sin(np.pi * xyz[comp == i, j])
        u[comp == j] = np.sin(np.pi * xyz[comp == j, i]) * np.cos(np.pi * xyz[comp == j, j])
        out.append(((i, j), u))
    return out


def main():
    args = fr.parse_args()
    c = fr.Checks(f"free cube: rigid modes and the exact shear mode f = c_s/(sqrt 2 a) = {F_EXACT:.3f} Hz, {args.np} rank(s)")
    err = {}
    for name in ("cube_hex20", "cube_tet10", "cube6_hex20"):
        res, f = modal(name, NU0, args.np)
        print(f"{name}: frequencies [Hz] " + " ".join(f"{x:.2f}" for x in f[6:]))
        nrig = int(np.sum(f < RIGID_REL * f.max()))
        c.equal(f"{name}: modes below 1e-3 f_max", nrig, 6, "free body: 3 translations + 3 rotations")
        c.equal(f"{name}: rigid modes flagged by flexcms", res.attrs["/modes"]["rigid_modes"], 6)
        c.close(f"{name}: mass [kg]", res.attrs["/"]["mass"], RHO * A**3, rtol=1e-12, why="rho a^3")
        k = int(np.argmin(abs(f - F_EXACT)))
        fk = f[k]
        err[name] = fk / F_EXACT - 1
        c.close(f"{name}: mode {k + 1} vs exact [Hz]", fk, F_EXACT, rtol=TOL[name], why="quadratic elements, O(h^4) eigenvalue error")
        c.greater(f"{name}: (f - f_exact)/f_exact", err[name], -1e-9, "conforming FE, consistent mass: an upper bound")
        if name.endswith("hex20"):
            # the three planes (xy, yz, zx) give three exact modes; the cubic mesh keeps them
            # together within the discretization error (split 2 + 1 by the cube's symmetry)
            near = f[abs(f / F_EXACT - 1) <= 2.5 * TOL[name]]
            c.equal(f"{name}: modes within {2.5 * TOL[name]:.1e} of exact", len(near), 3, "multiplicity 3: " + " ".join(f"{x:.3f}" for x in near))
        # the analytic shapes against the span of the three modes nearest f_exact
        near3 = np.argsort(abs(res.freq - F_EXACT))[:3]
        Q, _ = np.linalg.qr(res["/modes/shapes"][near3].T)
        for plane, u in lame_fields(res):
            out = np.linalg.norm(u - Q @ (Q.T @ u)) / np.linalg.norm(u)
            c.less(f"{name}: exact shape in plane {'xyz'[plane[0]]}{'xyz'[plane[1]]}, part outside the 3 FE modes", out, SHAPE_TOL[name], "eigenvector discretization error")
        if name == "cube6_hex20":
            continue
        # nu independence at fixed G
        lame0, others0 = fk, f[6:14]
        for nu in (0.2, 0.4):
            _, g = modal(name, nu, args.np)
            lame = g[np.argmin(abs(g - F_EXACT))]
            d_lame = abs(lame - lame0)
            d_other = np.max(abs(g[6:14] / others0 - 1))
            print(f"{name}, nu {nu}: shear mode {lame:.3f} Hz (moved {d_lame:.3f} Hz), lowest 8 elastic modes moved up to {100 * d_other:.2f} %")
            c.close(f"{name}, nu {nu}: shear mode [Hz]", lame, lame0, atol=fk - F_EXACT, why="nu-independent up to the FE error at nu 0.3")
            c.greater(f"{name}, nu {nu}: other modes' relative change / shear mode's", d_other / max(d_lame / lame0, 1e-300), 10.0, "dilatational modes depend on nu")
    # refinement 4x4x4 -> 6x6x6 hex20: error decreases, at the rate of quadratic elements
    order = math.log(err["cube_hex20"] / err["cube6_hex20"]) / math.log(6 / 4)
    c.less("hex20 6x6x6 error / 4x4x4 error", err["cube6_hex20"] / err["cube_hex20"], 0.5, "refinement converges")
    c.close("observed convergence order of the frequency", order, 4.0, atol=1.0, why="O(h^4) eigenvalue error of quadratic elements")
    c.finish()


if __name__ == "__main__":
    main()
