"""Point masses (-pointmass) end to end:
 8. Euler-Bernoulli cantilever (beam_line100) with a tip mass m on the point group "tip": beta L
    against the roots of the frequency equation
        1 + cos(bL) cosh(bL) + mu bL (cos(bL) sinh(bL) - sin(bL) cosh(bL)) = 0,  mu = m / (rho A L),
    for mu = 0.5 and 2, first 2 roots (bisection here), 1e-4; and a shaft with a tip inertia
    (-pointmass_tip_inertia on a beam node) against kL tan kL = rho Ip L / J_t.
 9. A point mass with rotary inertia on an RBE2 spider (bar_tet10, spider on end_b, the point-mass
    group is the spider's group, so the mass sits on the spider node): with -write_matrices, the
    rigid-body mass of the assembled M, t_a' M t_b for the 6 geometric rigid motions, equals the
    exact rigid-body inertia of the box (rho V and the box's inertia tensor) plus the point mass
    and its inertia placed at the spider position; the free model keeps 6 rigid modes."""
import math

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E, NU = 2e11, 0.3


def tip_mass_equation(b, mu):
    return 1 + math.cos(b) * math.cosh(b) + mu * b * (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b))


def roots(fun, lo, hi, n, step=1e-3):
    """The first n sign changes of fun on [lo, hi] (scan with the given step), refined by bisection
    to machine precision."""
    out, a, fa = [], lo, fun(lo)
    while a < hi and len(out) < n:
        b = a + step
        fb = fun(b)
        if fa * fb < 0:
            x0, x1, f0 = a, b, fa
            for _ in range(200):
                xm = 0.5 * (x0 + x1)
                fm = fun(xm)
                if fm == 0 or x1 - x0 < 1e-15 * xm:
                    break
                if (fm < 0) == (f0 < 0):
                    x0, f0 = xm, fm
                else:
                    x1 = xm
            out.append(0.5 * (x0 + x1))
        a, fa = b, fb
    return out


def test_tip_mass(c, np_):
    rho, L, A, I = 7850.0, 1.0, 1e-4, 1e-12
    # Slender section (r = 1e-4 m): rotary inertia of the beam changes beta L by ~(1/4)(beta r)^2
    # < 1e-7. Bending in the x-y plane only: every node keeps uy and rz (ux, uz, rx, ry fixed),
    # the root is clamped. The point mass has no rotary inertia, as in the frequency equation.
    # Cubic Hermite elements, 100 per metre: discretization error < 1e-6 (test_beams). 1e-4.
    bo = ["-beams", "beam", "-beam_beam_A", repr(A), "-beam_beam_Iy", repr(I), "-beam_beam_Iz", repr(I), "-beam_beam_J", repr(2 * I)]
    for mu in (0.5, 2.0):
        ref = roots(lambda b: tip_mass_equation(b, mu), 0.1, 12.0, 2)
        print(f"mu = {mu}: roots of the frequency equation beta L = {ref}")
        m = mu * rho * A * L
        res = fr.run(["-mesh", fr.mesh("beam_line100"), *fr.material(E, NU, rho), *bo, "-fix", "root,beam:xzrxry",
                      "-pointmass", "tip", "-pointmass_tip_m", repr(m), "-cms_method", "modal", "-cms_nmodes", 4], ranks=np_)
        c.close(f"mu = {mu}: model mass [kg]", res.attrs["/"]["mass"], rho * A * L + m, rtol=1e-12, why="rho A L + m")
        f = np.sort(res.freq)
        for n, bl in enumerate(ref):
            got = L * math.sqrt(2 * math.pi * f[n]) * (rho * A / (E * I)) ** 0.25
            c.close(f"mu = {mu}: mode {n + 1} beta L", got, bl, rtol=1e-4, why="tip-mass frequency equation; h^4, rotary inertia < 1e-7")


def test_tip_inertia(c, np_):
    # Rotary inertia of a point mass on a beam node: a clamped-free shaft (torsion only: every
    # node keeps rx) with a tip disc of inertia J_t about the axis (-pointmass_tip_inertia
    # J_t,0,0,0,0,0; m = 0). theta = sin(k x), G J theta'(L) = w^2 J_t theta(L) and
    # w^2 = k^2 G J / (rho Ip) give kL tan(kL) = rho Ip L / J_t; with J_t = rho Ip L / 2: roots
    # 1.0769, 3.6436. Linear torsion elements, consistent mass, h = L/100: error ~(kh)^2/24 = 5.5e-5
    # in f for mode 2 (measured 2e-6, 4.4e-5). Tolerance 2e-4.
    rho, L, A, I = 7850.0, 1.0, 1e-4, 1e-9
    Ip = 2 * I  # the element's torsional inertia per length is rho (Iy + Iz)
    Jt = rho * Ip * L / 2
    bo = ["-beams", "beam", "-beam_beam_A", repr(A), "-beam_beam_Iy", repr(I), "-beam_beam_Iz", repr(I), "-beam_beam_J", repr(2 * I)]
    res = fr.run(["-mesh", fr.mesh("beam_line100"), *fr.material(E, NU, rho), *bo, "-fix", "root,beam:xyzryrz",
                  "-pointmass", "tip", "-pointmass_tip_m", "0", "-pointmass_tip_inertia", f"{Jt!r},0,0,0,0,0",
                  "-cms_method", "modal", "-cms_nmodes", 2], ranks=np_)
    ref = roots(lambda b: b * math.sin(b) - rho * Ip * L / Jt * math.cos(b), 0.01, 6.0, 2)
    G = E / (2 * (1 + NU))
    f = np.sort(res.freq)
    for n, kl in enumerate(ref):
        fe = kl / (2 * math.pi * L) * math.sqrt(G * 2 * I / (rho * Ip))
        c.close(f"shaft with tip inertia J_t = rho Ip L / 2: torsion mode {n + 1} [Hz]", f[n], fe, rtol=2e-4,
                why="kL tan kL = rho Ip L / J_t; linear elements O(h^2)")


def box_inertia(rho, dims, p, centroid):
    """Inertia tensor of a homogeneous box (edges dims along x, y, z) about the point p."""
    a, b, h = dims
    m = rho * a * b * h
    Ic = m / 12 * np.diag([b * b + h * h, a * a + h * h, a * a + b * b])
    d = np.asarray(centroid) - np.asarray(p)
    return Ic + m * (d @ d * np.eye(3) - np.outer(d, d)), m


rigid_field = fr.rigid_field


def test_spider_mass(c, np_):
    rho, dims = 7850.0, (1.0, 0.1, 0.05)
    m = 12.5
    Ipm = np.diag([0.3, 0.7, 0.5])
    res = fr.run(["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, rho), "-spider", "end_b", "-pointmass", "end_b",
                  "-pointmass_end_b_m", repr(m), "-pointmass_end_b_inertia", "0.3,0.7,0.5,0,0,0",
                  "-cms_method", "modal", "-cms_nmodes", 8], ranks=np_, matrices=True)
    rhoV = rho * np.prod(dims)
    c.close("model mass [kg]", res.attrs["/"]["mass"], rhoV + m, rtol=1e-12, why="rho V + m")
    c.equal("free body with a spider and a point mass: rigid modes", res.attrs["/modes"]["rigid_modes"], 6)
    xs = res["/spiders/position"][0]
    centroid = np.array(dims) / 2
    dm = res.dofmap
    # Rigid-body mass matrix of the assembled model, motions about the box centroid:
    #   translations: t' M t = rho V + m (t = 1 on every x DOF, spider node included);
    #   rotations: the box's inertia about its centroid, plus m (|d|^2 I - d d') with
    #   d = x_s - centroid (the mass sits on the spider node), plus the point inertia;
    #   translation-rotation coupling: total mass times the offset of the centre of mass.
    # The tet10 mesh is exact on the planar box and its consistent mass integrates the quadratic
    # |t|^2 exactly: round-off only, 1e-12 relative to the largest entry.
    T = np.column_stack([rigid_field(a, dm["xyz"], dm["component"], centroid) for a in range(6)])
    Mr = T.T @ res.M.matmat(T)
    Ib, mb = box_inertia(rho, dims, centroid, centroid)
    d = xs - centroid
    Mtot = mb + m
    ref = np.zeros((6, 6))
    ref[:3, :3] = Mtot * np.eye(3)
    ref[3:, 3:] = Ib + m * (d @ d * np.eye(3) - np.outer(d, d)) + Ipm
    # coupling: sum m_i (e_a . (e_b x r_i)) = (m d) . (e_a x e_b) ... built from the skew matrix
    S = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]]) * m  # m [d]x
    ref[:3, 3:] = -S
    ref[3:, :3] = S
    names = ["tx", "ty", "tz", "rx", "ry", "rz"]
    scale = float(np.max(np.abs(ref)))
    err = np.abs(Mr - ref) / scale
    i, j = np.unravel_index(int(np.argmax(err)), err.shape)
    print("rigid-body mass matrix T' M T about the box centroid:\n", np.array2string(Mr, precision=8, suppress_small=True))
    c.less(f"rigid-body mass matrix vs exact box + point mass (worst entry {names[i]},{names[j]}), relative to max", float(err[i, j]), 1e-12,
           "rho V, box inertia, m at the spider node, point inertia")
    c.close("t' M t, x translation [kg]", float(Mr[0, 0]), rhoV + m, rtol=1e-12, why="rho V + m")
    Izz_c = rhoV * (dims[0] ** 2 + dims[1] ** 2) / 12 + m * (d[0] ** 2 + d[1] ** 2) + Ipm[2, 2]
    c.close("t' M t, rotation about z through the centroid [kg m^2]", float(Mr[5, 5]), Izz_c, rtol=1e-12,
            why="rho V (a^2 + b^2)/12 + m d_xy^2 + Izz")
    # products of inertia: the option's Ixy, Iyz, Ixz are entries of the inertia tensor J
    # (J_xy = -integral x y dm; docs/beams.md, "Point mass"), and T'MT restricted to the
    # rotations is the rigid body's inertia tensor, so its (rx, ry) entry changes by exactly Ixy
    res2 = fr.run(["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, rho), "-spider", "end_b", "-pointmass", "end_b",
                   "-pointmass_end_b_m", repr(m), "-pointmass_end_b_inertia", "0.3,0.7,0.5,0.01,0.02,0.03",
                   "-cms_method", "modal", "-cms_nmodes", 8], ranks=np_, matrices=True)
    T2 = np.column_stack([rigid_field(a, res2.dofmap["xyz"], res2.dofmap["component"], centroid) for a in range(6)])
    D = T2.T @ res2.M.matmat(T2) - Mr
    prod = {"Ixy": (D[3, 4], 0.01), "Iyz": (D[4, 5], 0.02), "Ixz": (D[3, 5], 0.03)}
    for k, (got, want) in prod.items():
        c.close(f"change of the {k} entry of the rigid-body inertia [kg m^2]", float(got), want, atol=1e-12, why="tensor entry as given, round-off")


def main():
    args = fr.parse_args()
    c = fr.Checks(f"point masses: tip-mass cantilever, mass on a spider, {args.np} rank(s)")
    test_tip_mass(c, args.np)
    test_tip_inertia(c, args.np)
    test_spider_mass(c, args.np)
    c.finish()


if __name__ == "__main__":
    main()
