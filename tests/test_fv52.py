"""NAFEMS FV52 thick square plate (10 x 10 x 1 m, E = 200 GPa, nu = 0.3, rho = 8000 kg/m^3) on
diaphragm supports: u_y = u_z = 0 on the faces x = 0, 10 and u_x = u_z = 0 on y = 0, 10
(-fix xfaces:yz,yfaces:xz), modal, 10 modes, against the exact 3D elasticity frequencies.
The problem also has modes that are not in the reference list (in-plane ones): each reference
value is matched to the nearest computed mode not used yet, the two members of a pair to two
different modes. Meshes: fv52_hex20 (8x8x2 hex20) and fv52_fine_hex20 (16x16x4), which must be
closer for every reference frequency."""
import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

REFERENCE = [45.9712, 109.8569, 109.8569, 155.0434, 155.0434, 168.8193, 205.8646, 205.8646]  # Hz
# Tolerances: conforming quadratic elements converge from above as O(h^4) in the eigenvalue; the
# measured errors are at most +0.73 % (mode (1,3), 205.86 Hz) on 8x8x2 and +0.05 % on 16x16x4
# (error ratio ~ 15, close to 2^4). The tolerances allow 1.4 and 2 times that.
TOL = {"fv52_hex20": 1e-2, "fv52_fine_hex20": 1e-3}
UPPER_TOL = 1e-6  # FE below the exact value by more than this (relative) would break the bound
# (the reference values are given to 7 digits: a relative rounding of up to 1e-6).


def match(freq, ref):
    """Greedy assignment of each reference value (in order) to the nearest unused mode."""
    used, out = set(), []
    for r in ref:
        order = np.argsort(abs(freq - r))
        k = next(int(i) for i in order if int(i) not in used)
        used.add(k)
        out.append(k)
    return out, sorted(set(range(len(freq))) - used)


def main():
    args = fr.parse_args()
    c = fr.Checks(f"NAFEMS FV52 with diaphragm supports vs exact 3D frequencies, {args.np} rank(s)")
    errors = {}
    for name in ("fv52_hex20", "fv52_fine_hex20"):
        res = fr.run(["-mesh", fr.mesh(name), *fr.material(200e9, 0.3, 8000), "-fix", "xfaces:yz,yfaces:xz",
                      "-cms_method", "modal", "-cms_nmodes", 10], ranks=args.np)
        f = np.sort(res.freq)
        print(f"{name}: frequencies [Hz] " + " ".join(f"{x:.4f}" for x in f))
        c.equal(f"{name}: rigid modes", res.attrs["/modes"]["rigid_modes"], 0, "diaphragms suppress every rigid motion")
        idx, rest = match(f, REFERENCE)
        errors[name] = []
        for r, k in zip(REFERENCE, idx):
            c.close(f"{name}: reference {r} Hz <- mode {k + 1}", f[k], r, rtol=TOL[name], why="hex20, O(h^4)")
            c.greater(f"{name}: mode {k + 1} (f - f_ref)/f_ref", f[k] / r - 1, -UPPER_TOL, "Rayleigh-Ritz upper bound")
            errors[name].append(f[k] / r - 1)
        print(f"{name}: not in the reference list: " + " ".join(f"mode {k + 1} {f[k]:.4f} Hz" for k in rest))
    for r, e0, e1 in zip(REFERENCE, errors["fv52_hex20"], errors["fv52_fine_hex20"]):
        # 155.0434 (in-plane) is already at the reference's last digit on the coarse mesh
        bound = max(abs(e0), 2 * UPPER_TOL)
        c.less(f"{r} Hz: |error| 16x16x4 ({e1:+.2e}) vs 8x8x2 ({e0:+.2e})", abs(e1), bound, "refinement converges")
    c.finish()


if __name__ == "__main__":
    main()
