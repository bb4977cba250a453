"""Modal stresses against closed-form fields.
(1) The exact (Lame) shear mode of the free unit cube (cube_hex20 and cube6_hex20, 4^3 and 6^3 hex20): in the plane
    (i, j), u_i = -cos(pi x_i) sin(pi x_j), u_j = sin(pi x_i) cos(pi x_j), divergence-free, with
    eps_ii = -eps_jj = pi sin(pi x_i) sin(pi x_j) and no shear strain: the stress is a pure shear
    (at 45 degrees), sigma_ii = -sigma_jj = 2 G eps_ii, every other component zero. The three
    modes nearest f = c_s / (sqrt 2 a) span the three planes' fields (a mix of them, the
    frequency being triple): each FE mode is fitted by the three fields (least squares on its
    shape) and its stress compared with the fitted combination of the analytic stresses; the
    error must fall at second order from the coarse to the fine mesh.
(2) The clamped cantilever (cantilever_hex20, L = 1, square 0.02 section, 50 x 2 x 2 hex20):
    the first axial mode u = A sin(pi x / 2L) has sigma_xx = E u' = E A pi/(2L) cos(pi x/2L)
    (uniaxial), and the first bending pair w = C (cosh bx - cos bx - s (sinh bx - sin bx)),
    bL = 1.8751, has sigma_xx = -E w'' (y - y_c) in each plane (Euler-Bernoulli), compared away
    from the clamped root, whose 3D restraint the beam theories do not model."""
import math

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E, NU, RHO = 200e9, 0.3, 8000.0
G = E / (2 * (1 + NU))
F_LAME = math.sqrt(G / RHO) / math.sqrt(2)
L, H = 1.0, 0.02
BL = 1.875104068711961
# Tolerances relative to the largest stress of the mode. The FE stresses at the nodes carry the
# discretization error of the gradients, one order lower than that of the displacements; the
# measured values are about half of these: Lame 6x6x6 hex20 0.9e-2; axial 1.5e-3 (x > 0.1 L);
# bending 4e-3 (0.2 L < x < 0.8 L). The Lame stresses: the gradient of a quadratic interpolant
# at its own nodes is O(h^2) off (h^2/12 times the third derivative at both ends of a 1D element,
# the same sign at both, so the node mean does not cancel it): rms errors measured 7.5e-2
# (4 x 4 x 4) and 3.8e-2 (6 x 6 x 6), the ratio 2.0 close to (6/4)^2 = 2.25; checked as an order.
TOL_LAME = {"cube_hex20": 0.15, "cube6_hex20": 8e-2}
TOL_LAME_RMS = {"cube_hex20": 0.12, "cube6_hex20": 6e-2}
LAME_RATIO = 1.8  # rms error ratio 4x4x4 / 6x6x6: second order gives 2.25, first order 1.5
TOL_AXIAL, TOL_BEND = 4e-3, 1e-2
TOL_OTHER = 2e-2  # the components the closed forms say are zero, relative to the largest


def by_dof(res, comp):
    """Node-wise arrays of the mode shapes: S[mode, node of /mesh, component]."""
    ids = res["/mesh/node_ids"]
    pos = {n: k for k, n in enumerate(ids)}
    S = np.zeros((res["/modes/shapes"].shape[0], len(ids), 3))
    nd = np.array([pos[n] for n in res["/dofs/node"]])
    c = res["/dofs/component"]
    t = c < 3
    S[:, nd[t], c[t]] = res["/modes/shapes"][:, t]
    return S


def lame(c, args, name):
    """The largest rms stress error of the three Lame modes on the mesh."""
    worst = 0.0
    res = fr.run(["-mesh", fr.mesh(name), *fr.material(E, NU, RHO), "-cms_method", "modal", "-cms_nmodes", 30, "-output_stress"], ranks=args.np)
    x = res["/mesh/coordinates"]
    S = by_dof(res, 3)
    sig = res["/modes/stress"]
    fields, stresses = [], []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        u = np.zeros_like(x)
        u[:, i] = -np.cos(np.pi * x[:, i]) * np.sin(np.pi * x[:, j])
        u[:, j] = np.sin(np.pi * x[:, i]) * np.cos(np.pi * x[:, j])
        s = np.zeros((len(x), 6))
        s[:, i] = 2 * G * np.pi * np.sin(np.pi * x[:, i]) * np.sin(np.pi * x[:, j])
        s[:, j] = -s[:, i]
        fields.append(u.ravel())
        stresses.append(s)
    B = np.column_stack(fields)
    near = np.argsort(abs(res.freq - F_LAME))[:3]
    for k in near:
        coef, *_ = np.linalg.lstsq(B, S[k].ravel(), rcond=None)
        fit = np.linalg.norm(B @ coef - S[k].ravel()) / np.linalg.norm(S[k].ravel())
        c.less(f"{name}: Lame mode {k + 1} ({res.freq[k]:.2f} Hz, exact {F_LAME:.2f}): shape outside the three exact fields", fit, 5e-3)
        pred = sum(a * s for a, s in zip(coef, stresses))
        c.less(f"{name}: Lame mode {k + 1}: max |sigma - sigma_exact| / max |sigma_exact|", fr.rel_diff(pred, sig[k]), TOL_LAME[name], "pure shear, closed form")
        rms = np.sqrt(np.mean((pred - sig[k]) ** 2)) / np.sqrt(np.mean(pred**2))
        c.less(f"{name}: Lame mode {k + 1}: rms |sigma - sigma_exact| / rms |sigma_exact|", rms, TOL_LAME_RMS[name])
        worst = max(worst, rms)
        c.less(f"{name}: Lame mode {k + 1}: von Mises: max |vm - vm(sigma_exact)| / max vm(sigma_exact)", fr.rel_diff(von_mises(pred), res[f"/modes/von_mises/mode_{k + 1:03d}"]), TOL_LAME[name])
    return worst


def von_mises(s):
    return np.sqrt(0.5 * ((s[:, 0] - s[:, 1]) ** 2 + (s[:, 1] - s[:, 2]) ** 2 + (s[:, 2] - s[:, 0]) ** 2) + 3 * np.sum(s[:, 3:] ** 2, axis=1))


def cantilever(c, args):
    res = fr.run(["-mesh", fr.mesh("cantilever_hex20"), *fr.material(E, NU, RHO), "-fix", "root", "-cms_method", "modal", "-cms_nmodes", 14, "-output_stress"], ranks=args.np)
    x = res["/mesh/coordinates"]
    S = by_dof(res, 3)
    sig = res["/modes/stress"]
    share = np.array([np.sum(S[k, :, 0] ** 2) / np.sum(S[k] ** 2) for k in range(len(S))])
    # axial: the mode of mostly u_x
    k = int(np.argmax(share))
    c.true(f"axial mode: mode {k + 1} at {res.freq[k]:.1f} Hz, u_x share {share[k]:.3f}", share[k] > 0.9 and abs(res.freq[k] / (math.sqrt(E / RHO) / (4 * L)) - 1) < 0.01, f"c/(4L) = {math.sqrt(E / RHO) / (4 * L):.1f} Hz")
    phi = np.sin(np.pi * x[:, 0] / (2 * L))
    A = np.dot(phi, S[k, :, 0]) / np.dot(phi, phi)
    exact = E * A * np.pi / (2 * L) * np.cos(np.pi * x[:, 0] / (2 * L))
    away = x[:, 0] > 0.1 * L
    c.less(f"axial mode {k + 1}: max |sigma_xx - E u'| / max |E u'| (x > 0.1 L)", np.max(abs(sig[k, away, 0] - exact[away])) / np.max(abs(exact)), TOL_AXIAL, "sigma = E u'")
    c.less(f"axial mode {k + 1}: other components / max |sigma_xx| (x > 0.1 L)", np.max(abs(sig[k][away][:, 1:])) / np.max(abs(exact)), TOL_OTHER, "uniaxial stress")
    # bending: the lowest pair (equal frequencies: the square section), each in both planes
    s = (math.cosh(BL) + math.cos(BL)) / (math.sinh(BL) + math.sin(BL))
    b = BL / L
    bx = b * x[:, 0]
    w = np.cosh(bx) - np.cos(bx) - s * (np.sinh(bx) - np.sin(bx))
    w2 = b * b * (np.cosh(bx) + np.cos(bx) - s * (np.sinh(bx) + np.sin(bx)))
    mid = (x[:, 0] > 0.2 * L) & (x[:, 0] < 0.8 * L)
    for k in np.argsort(res.freq)[:2]:
        cy = np.dot(w, S[k, :, 1]) / np.dot(w, w)
        cz = np.dot(w, S[k, :, 2]) / np.dot(w, w)
        exact = -E * w2 * (cy * (x[:, 1] - H / 2) + cz * (x[:, 2] - H / 2))
        c.less(f"bending mode {k + 1} ({res.freq[k]:.2f} Hz): max |sigma_xx + E w'' y| / max (0.2 L < x < 0.8 L)", np.max(abs(sig[k, mid, 0] - exact[mid])) / np.max(abs(exact[mid])), TOL_BEND, "Euler-Bernoulli")


def main():
    args = fr.parse_args()
    c = fr.Checks(f"modal stresses against closed forms: Lame mode of the free cube, axial and bending modes of a cantilever, {args.np} rank(s)")
    e4 = lame(c, args, "cube_hex20")
    e6 = lame(c, args, "cube6_hex20")
    c.greater("Lame stresses: rms error 4x4x4 / 6x6x6", e4 / e6, LAME_RATIO, "second-order convergence of the node values: (6/4)^2 = 2.25")
    cantilever(c, args)
    c.finish()


if __name__ == "__main__":
    main()
