"""Beam elements (-beams) end to end, against independent truth:
 1. Euler-Bernoulli beam (beam_line100: 1 m, 100 elements, slender section) clamped-free,
    free-free and clamped-clamped: beta_n L of both bending planes against the roots of the
    frequency equations, 1e-4; Iy != Iz with -beam_beam_v, so each plane is checked against
    its own moment of inertia (local y = v = global z: u_z bends with Iz, u_y with Iy); the
    frequencies do not depend on the orientation of the beam or of v about its axis.
 2. NAFEMS FV5-like deep simply-supported Timoshenko beam (fv5_beam: 10 m, 100 elements, 2x2 m
    square): flexural, axial (and torsional) frequencies against the published values and
    against the exact Timoshenko solution of the simply-supported beam.
 3. NAFEMS FV2 pin-ended double cross (fv2_cross: 4 elements per arm, fv2_cross16: 16), in-plane:
    the published frequencies.
 4. Craig-Bampton of the beam with both ends as 6-DOF interfaces (beam_line, 40 elements): the raw
    constraint modes equal the exact static shapes (linear for axial/torsion, cubic Hermite for
    bending) node by node, and the raw fixed-boundary modes are the clamped-clamped ones."""
import math

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E, NU = 2e11, 0.3
G = E / (2 * (1 + NU))

# Roots of the Euler-Bernoulli frequency equations (beta_n L)
BL_CF = [1.875104068711961, 4.694091132974175, 7.854757438237613]   # 1 + cos cosh = 0
BL_FF = [4.730040744862704, 7.853204624095838]                      # 1 - cos cosh = 0 (+ 6 rigid)
BL_CC = BL_FF                                                       # the same equation


def beam_opts(group, A, Iy, Iz, J, v=None, ky=0.0, kz=0.0):
    o = ["-beams", group, f"-beam_{group}_A", repr(A), f"-beam_{group}_Iy", repr(Iy), f"-beam_{group}_Iz", repr(Iz),
         f"-beam_{group}_J", repr(J)]
    if v is not None:
        o += [f"-beam_{group}_v", ",".join(repr(float(x)) for x in v)]
    if ky or kz:
        o += [f"-beam_{group}_ky", repr(ky), f"-beam_{group}_kz", repr(kz)]
    return o


CLASSES = ("axial", "bend_y", "bend_z", "torsion")
COMPS = {"axial": (0,), "bend_y": (1, 5), "bend_z": (2, 4), "torsion": (3,), "bend": (1, 2, 4, 5)}


def classify(res, j, classes=CLASSES):
    """Kind of deformation of mode j of a straight beam along x: the class whose components
    ((ux), (uy, rz), (uz, ry), (rx), or (uy, uz, ry, rz) for both bending planes) hold the largest
    squared norm of the shape; returns it and the fraction of the norm outside it (the families
    are uncoupled for a straight beam of a doubly symmetric section, so that is round-off)."""
    comp = res["/dofs/component"]
    s = res["/modes/shapes"][j]
    e = [float(sum(np.sum(s[comp == cc] ** 2) for cc in COMPS[k])) for k in classes]
    k = int(np.argmax(e))
    return classes[k], (sum(e) - e[k]) / e[k]


def families(res, c, what, classes=CLASSES):
    """{class: ascending frequencies} of the non-rigid modes; checks the families are uncoupled."""
    out = {k: [] for k in classes}
    worst = 0.0
    kinds = res.kinds
    for j in range(len(res.freq)):
        if kinds[j] == "rigid":
            continue
        k, mix = classify(res, j, classes)
        worst = max(worst, mix)
        out[k].append(float(res.freq[j]))
    c.less(f"{what}: largest energy fraction outside a mode's family", worst, 1e-12,
           "straight beam, doubly symmetric section: axial, bending y, bending z and torsion are uncoupled")
    return {k: sorted(v) for k, v in out.items()}


def beta_l(f, L, rhoA, EI):
    """beta L from f = (beta L)^2 / (2 pi L^2) sqrt(E I / (rho A))."""
    return L * math.sqrt(2 * math.pi * f) * (rhoA / EI) ** 0.25


def test_euler_bernoulli(c, np_):
    rho, L, A = 7850.0, 1.0, 1e-4
    # Slender section: radius of gyration r_z = 1e-4 m, r_y = 2e-4 m (Iy = 4 Iz, so the planes are
    # well separated and the orientation is exercised). The consistent mass includes rotary
    # inertia, which lowers mode n by about (1/2)(beta_n r)^2 (Rayleigh) <= 0.5 (7.86 * 2e-4)^2 =
    # 1.2e-6 in f, 6e-7 in beta L: negligible against the 1e-4 tolerance. Cubic Hermite elements
    # with consistent mass converge as h^4: with 100 elements the discretization error of
    # beta_3 L is about 1e-7 (measured below). Hence 1e-4 on beta L holds with a wide margin.
    Iz, Iy = 1e-12, 4e-12
    bo = beam_opts("beam", A, Iy, Iz, Iy + Iz, v=(0, 0, 1))
    EI = {"bend_z": E * Iz, "bend_y": E * Iy}  # local y = v = global z: u_z bends with Iz
    cases = [("clamped-free", ["-fix", "root"], BL_CF, 0, 10),
             # 20 modes, not 14: with 14 the run fails (exit 3, "eigenvalue -2.4e-06 of mode 1 is
             # negative beyond round-off"), a too tight rigid-eigenvalue check (reported)
             ("free-free", [], BL_FF, 6, 20),
             ("clamped-clamped", ["-fix", "root,tip"], BL_CC, 0, 8)]
    for name, fix, ref, nrigid, nmodes in cases:
        res = fr.run(["-mesh", fr.mesh("beam_line100"), *fr.material(E, NU, rho), *bo, *fix,
                      "-cms_method", "modal", "-cms_nmodes", nmodes], ranks=np_)
        c.equal(f"EB {name}: rigid modes", res.attrs["/modes"]["rigid_modes"], nrigid,
                "6 for the free beam (3 translations, 3 rotations), none when clamped")
        c.close(f"EB {name}: mass [kg]", res.attrs["/"]["mass"], rho * A * L, rtol=1e-12, why="rho A L")
        fam = families(res, c, f"EB {name}")
        for plane in ("bend_y", "bend_z"):
            got = fam[plane]
            c.true(f"EB {name} {plane}: at least {len(ref)} modes", len(got) >= len(ref), str(got))
            for n, bl in enumerate(ref[:len(got)]):
                m = beta_l(got[n], L, rho * A, EI[plane])
                c.close(f"EB {name} {plane} mode {n + 1}: beta L", m, bl, rtol=1e-4,
                        why="EB frequency equation; rotary inertia < 1e-6, h^4 discretization")


def test_orientation(c, np_):
    # Frequencies depend on the section, not on where its axes point: (a) a symmetric section
    # (Iy = Iz) along z uses the default orientation for a beam along z (local y = global y,
    # since global z is the axis) and gives the frequencies of the same beam along x; (b) with
    # Iy = 4 Iz, turning v about the axis (v = (0, 1, 1) instead of (0, 0, 1)) only rotates the
    # bending planes: the same frequencies. Same matrices up to an orthogonal transformation:
    # 1e-9 (eigensolver tolerance).
    rho, A = 7850.0, 1e-4
    common = [*fr.material(E, NU, rho), "-fix", "root", "-cms_method", "modal", "-cms_nmodes", 8]
    fx = np.sort(fr.run(["-mesh", fr.mesh("beam_line"), *beam_opts("beam", A, 1e-9, 1e-9, 2e-9), *common], ranks=np_).freq)
    fz = np.sort(fr.run(["-mesh", fr.mesh("beam_line_z"), *beam_opts("beam", A, 1e-9, 1e-9, 2e-9), *common], ranks=np_).freq)
    c.less("beam along z (default v = y) vs along x (default v = z): max rel. frequency difference", float(np.max(np.abs(fz - fx) / fx)), 1e-9,
           "rotated copy of the same model")
    f1 = np.sort(fr.run(["-mesh", fr.mesh("beam_line"), *beam_opts("beam", A, 4e-9, 1e-9, 5e-9, v=(0, 0, 1)), *common], ranks=np_).freq)
    f2 = np.sort(fr.run(["-mesh", fr.mesh("beam_line"), *beam_opts("beam", A, 4e-9, 1e-9, 5e-9, v=(0, 1, 1)), *common], ranks=np_).freq)
    c.less("Iy = 4 Iz, v = (0,1,1) vs (0,0,1): max rel. frequency difference", float(np.max(np.abs(f2 - f1) / f1)), 1e-9,
           "the bending planes turn with v, the frequencies do not")
    # f ~ sqrt(I): the first bending modes of the two planes are in the ratio sqrt(4), up to
    # the different rotary inertia, (1/2) beta^2 (r_y^2 - r_z^2) = 5e-5 (r^2 = I/A)
    c.close("Iy = 4 Iz: second / first frequency", float(f1[1] / f1[0]), 2.0, rtol=2e-4, why="sqrt(Iy/Iz); rotary inertia 5e-5")


def timoshenko_ss(n, L, A, I, rho, kappa):
    """Exact Timoshenko frequency (Hz) of mode n of the simply supported beam, k = n pi / L:
    (rho^2 I / (kappa G)) w^4 - (rho A + rho I k^2 (1 + E / (kappa G))) w^2 + E I k^4 = 0 (lower root)."""
    k = n * math.pi / L
    a = rho**2 * I / (kappa * G)
    b = -(rho * A + rho * I * k * k * (1 + E / (kappa * G)))
    cc = E * I * k**4
    w2 = (-b - math.sqrt(b * b - 4 * a * cc)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


def test_fv5(c, np_):
    # NAFEMS FV5 "deep simply-supported beam": L = 10 m, 2 x 2 m square, steel. Section:
    # A = 4, I = a^4/12 = 4/3, J = 0.1406 a^4 = 2.25 (Saint-Venant torsion of a square), shear
    # factor kappa = 10 (1 + nu) / (12 + 11 nu) = 0.8497 (Cowper, rectangle): with it the exact
    # Timoshenko solution gives 42.645, 148.149, 283.468 Hz, the published 42.650, 148.15, 283.47.
    # Supports as in FV5: x = y = z = 0 and rx = 0 at end A, y = z = 0 at end B. rx at A removes
    # the free rigid rotation about the axis (a zero-energy mode of the supported beam); it does
    # not touch bending or axial motion (uncoupled for a straight doubly symmetric beam).
    rho, L, a = 8000.0, 10.0, 2.0
    A, I, J = a * a, a**4 / 12, 2.25
    kappa = 10 * (1 + NU) / (12 + 11 * NU)
    res = fr.run(["-mesh", fr.mesh("fv5_beam"), *fr.material(E, NU, rho), *beam_opts("beam", A, I, I, J, ky=kappa, kz=kappa),
                  "-fix", "end_a:xyzrx,end_b:yz", "-cms_method", "modal", "-cms_nmodes", 12], ranks=np_)
    c.equal("FV5: rigid modes", res.attrs["/modes"]["rigid_modes"], 0, "statically determinate supports")
    # The square section makes the two bending planes degenerate (pairs of equal frequencies, any
    # combination of the pair is an eigenvector), so bending is one family here.
    fam = families(res, c, "FV5", ("axial", "bend", "torsion"))
    print("FV5 families [Hz]:", {k: [round(x, 4) for x in v] for k, v in fam.items()})
    published = {"bend": [42.650, 148.15, 283.47], "axial": [125.00]}
    # Published values: 5 significant figures; 42.650 is 1.2e-4 above the exact Timoshenko value
    # 42.645 (the reference's rounding or its shear factor). The FE error (Timoshenko element,
    # consistent mass, 100 elements) is below 2e-4 at 283 Hz (measured against the exact value
    # below). 1e-3 covers both with a margin of 5.
    got = fam["bend"]
    c.true("FV5: 3 flexural pairs", len(got) >= 6, str(got))
    for n in range(min(3, len(got) // 2)):
        exact = timoshenko_ss(n + 1, L, A, I, rho, kappa)
        for m in (2 * n, 2 * n + 1):
            c.close(f"FV5 flexural mode {m + 1} vs NAFEMS [Hz]", got[m], published["bend"][n], rtol=1e-3,
                    why="published to 5 digits; FE error < 2e-4")
            # Exact Timoshenko solution of the same beam model: only the discretization error
            # remains (measured 4e-6, 4e-5, 1.5e-4 for n = 1, 2, 3 with h = L/100); 5e-4.
            c.close(f"FV5 flexural mode {m + 1} vs exact Timoshenko [Hz]", got[m], exact, rtol=5e-4,
                    why="FE discretization only")
        c.close(f"FV5 flexural pair {n + 1}: equal frequencies", got[2 * n + 1], got[2 * n], rtol=1e-9,
                why="square section: y <-> z symmetry; eigensolver tolerance")
    # Axial: fixed-free rod (x fixed at A only), f = c / (4 L), c = sqrt(E / rho); exact for the
    # published 125.00. Linear axial elements, consistent mass: error (k h)^2 / 24 = 1.03e-5
    # (k = pi / (2 L), h = L / 100).
    c.true("FV5: axial modes found", len(fam["axial"]) >= 1, str(fam["axial"]))
    if fam["axial"]:
        fa = math.sqrt(E / rho) / (4 * L)
        c.close("FV5 axial mode 1 vs NAFEMS [Hz]", fam["axial"][0], published["axial"][0], rtol=1e-4, why="published 125.00; c/(4L) = 125 exactly")
        c.close("FV5 axial mode 1 vs c/(4L) [Hz]", fam["axial"][0], fa, rtol=1e-4, why="linear elements, 100 per 10 m")
    # Torsion: not among the published values used here, so it is checked against the beam
    # model's own exact solution: rx fixed at A, free at B, a fixed-free
    # torsional rod, f_n = (2n - 1)/(4 L) sqrt(G J / (rho Ip)), Ip = Iy + Iz (the element's
    # torsional inertia). Linear elements: O(h^2), measured 1e-5, 9e-5 for n = 1, 2; tolerance 1e-3.
    tor = fam["torsion"]
    c.true("FV5: 2 torsion modes found", len(tor) >= 2, str(tor))
    for n in range(min(2, len(tor))):
        ft = (2 * n + 1) / (4 * L) * math.sqrt(G * J / (rho * 2 * I))
        c.close(f"FV5 torsion mode {n + 1} vs fixed-free rod [Hz]", tor[n], ft, rtol=1e-3, why="linear torsion element, O(h^2)")


def test_fv2(c, np_):
    # NAFEMS FV2 pin-ended double cross: 8 arms of 5 m, 0.125 m square section, steel; in-plane
    # vibration (u_z, rx, ry fixed everywhere), arm ends pinned (u_x = u_y = 0).
    rho, a = 8000.0, 0.125
    A, I, J = a * a, a**4 / 12, 0.1406 * a**4
    published = [11.336] + [17.709] * 7 + [45.345] + [57.390] * 7
    fix = ["-fix", "cross:zrxry,ends:xy", "-cms_method", "modal", "-cms_nmodes", 16]
    # (a) The reference is the Euler-Bernoulli solution of inextensible arms without rotary
    # inertia. The beam model reduces to it exactly when the arms are made inextensible and the
    # rotary inertia vanishes at unchanged bending stiffness EI and mass per length rho A:
    # A' = 1000 A, rho' = rho / 1000. With 16 cubic Hermite elements per arm the discretization
    # error is O(h^4): measured +1e-6 (mode 1) to +3e-5 (mode 16), from the 8- and 16-element
    # results. The published values have 5 digits (rounding <= 4.4e-5). Tolerance 1e-4.
    res = fr.run(["-mesh", fr.mesh("fv2_cross16"), *fr.material(E, NU, rho / 1000), *beam_opts("cross", 1000 * A, I, I, J), *fix], ranks=np_)
    f = np.sort(res.freq)
    print("FV2 idealized (EA x 1000, rho / 1000), 16 elements per arm [Hz]:", " ".join(f"{x:.4f}" for x in f))
    c.equal("FV2: modes", len(f), 16)
    for n, (m, p) in enumerate(zip(f, published)):
        c.close(f"FV2 inextensible, no rotary inertia, mode {n + 1} [Hz]", m, p, rtol=1e-4, why="same idealization as the reference; 5 digits, h^4")
    # (b) The NAFEMS model itself: the published data, 4 elements per arm. The beam model adds
    # what the reference leaves out: rotary inertia (about -(1/2)(beta r)^2: -0.04 % at 17.7 Hz,
    # -0.13 % at 57 Hz) and axial flexibility of the arms (the centre can move: -0.2 % for the
    # two 17.68 Hz and -0.66 % for the two 57.01 Hz modes, 16-element values); 4 elements per arm
    # add +0.03 % (mode 1) to +0.62 % (mode 16). Measured deviations are -0.13 % ... +0.51 %;
    # tolerance 1 %.
    res = fr.run(["-mesh", fr.mesh("fv2_cross"), *fr.material(E, NU, rho), *beam_opts("cross", A, I, I, J), *fix], ranks=np_)
    f = np.sort(res.freq)
    print("FV2 NAFEMS data, 4 elements per arm [Hz]:", " ".join(f"{x:.4f}" for x in f))
    c.close("FV2: mass [kg]", res.attrs["/"]["mass"], rho * A * 40.0, rtol=1e-12, why="8 arms x 5 m")
    for n, (m, p) in enumerate(zip(f, published)):
        c.close(f"FV2 NAFEMS data, 4 el/arm, mode {n + 1} [Hz]", m, p, rtol=1e-2, why="rotary inertia, extensible arms, coarse mesh")


def test_cb_static_shapes(c, np_):
    # Craig-Bampton with both ends of beam_line (40 elements, L = 1) as 6-DOF interfaces. An
    # Euler-Bernoulli element (k = 0) with cubic Hermite bending and linear axial/torsion
    # interpolation reproduces the exact static solution at the nodes, so the constraint mode of
    # each root DOF (the other root DOFs and the tip clamped) is, with xi = x/L:
    #   ux = 1 - xi, rx = 1 - xi;  unit uy: v = 1 - 3 xi^2 + 2 xi^3, rz = v';
    #   unit rz: v = L xi (1 - xi)^2, rz = v';  unit uz: w = 1 - 3 xi^2 + 2 xi^3, ry = -w';
    #   unit ry: w = -L xi (1 - xi)^2, ry = -w'.
    # Only round-off of the K_ii solve remains (measured <= 7e-12 on O(1) shapes): 1e-10.
    rho, L, A = 7850.0, 1.0, 1e-4
    # r_z = 1e-3, r_y = 1.5e-3: rotary inertia lowers beta_2 L by about (1/4)(beta_2 r)^2 <= 3.5e-5.
    Iz, Iy = 1e-10, 2.25e-10
    res = fr.run(["-mesh", fr.mesh("beam_line"), *fr.material(E, NU, rho), *beam_opts("beam", A, Iy, Iz, Iy + Iz, v=(0, 0, 1)),
                  "-interface", "root,tip", "-cms_method", "cb", "-cms_nmodes", 8, "-cms_orthonormalize", 0], ranks=np_)
    nodes, comp = res["/dofs/node"], res["/dofs/component"]
    ids, xyz = res["/mesh/node_ids"], res["/mesh/coordinates"]
    x_of = dict(zip(ids.tolist(), xyz[:, 0].tolist()))
    bd = res["/reduced/boundary_dof"]
    kinds = res.kinds
    c.equal("CB beam: boundary DOF", int(res.attrs["/"]["boundary_dofs"]), 12, "2 nodes x 6")
    c.equal("CB beam: constraint modes", kinds.count("constraint"), 12, "one per boundary DOF")
    c.true("CB beam: constraint modes first", all(k == "constraint" for k in kinds[:12]), str(kinds[:14]))
    root = [k for k in range(len(bd)) if x_of[int(nodes[bd[k]])] == 0.0]
    c.equal("CB beam: root boundary DOF", len(root), 6)
    xi_all = np.array([x_of[int(n)] for n in nodes]) / L
    exact = {
        0: {0: lambda s: 1 - s},
        3: {3: lambda s: 1 - s},
        1: {1: lambda s: 1 - 3 * s**2 + 2 * s**3, 5: lambda s: (-6 * s + 6 * s**2) / L},
        5: {1: lambda s: L * s * (1 - s) ** 2, 5: lambda s: (1 - s) * (1 - 3 * s)},
        2: {2: lambda s: 1 - 3 * s**2 + 2 * s**3, 4: lambda s: -(-6 * s + 6 * s**2) / L},
        4: {2: lambda s: -L * s * (1 - s) ** 2, 4: lambda s: (1 - s) * (1 - 3 * s)},
    }
    names = ["ux", "uy", "uz", "rx", "ry", "rz"]
    for k in root:
        cb = int(comp[bd[k]])
        shape = res["/modes/shapes"][k]
        ref = np.zeros_like(shape)
        for cc, fn in exact[cb].items():
            sel = comp == cc
            ref[sel] = fn(xi_all[sel])
        err = float(np.max(np.abs(shape - ref)))
        c.less(f"CB beam: constraint mode of unit root {names[cb]}: max |phi - exact| over all nodes and components", err, 1e-10,
               "Hermite/linear elements are exact at the nodes for static end loads")
    # Raw fixed-boundary normal modes: the clamped-clamped beam. 40 elements: h^4 error of
    # beta_2 L ~ 1e-6; rotary inertia <= 3.5e-5 (measured total 2.5e-5); tolerance 1e-4.
    normal = [j for j in range(len(kinds)) if kinds[j] == "normal"]
    c.equal("CB beam: normal modes", len(normal), 8)
    EI = {"bend_z": E * Iz, "bend_y": E * Iy}
    fam = {"bend_y": [], "bend_z": []}
    for j in normal:
        k, _ = classify(res, j)
        if k in fam:
            fam[k].append(float(res.freq[j]))
    for plane in fam:
        got = sorted(fam[plane])
        c.true(f"CB beam fixed-boundary {plane}: 2 modes", len(got) >= 2, str(got))
        for n, bl in enumerate(BL_CC[:len(got)]):
            c.close(f"CB beam fixed-boundary {plane} mode {n + 1}: beta L", beta_l(got[n], L, rho * A, EI[plane]), bl, rtol=1e-4,
                    why="clamped-clamped EB; rotary inertia < 4e-5")


def main():
    args = fr.parse_args()
    c = fr.Checks(f"beam elements vs beam theory and NAFEMS FV5/FV2, {args.np} rank(s)")
    test_euler_bernoulli(c, args.np)
    test_orientation(c, args.np)
    test_fv5(c, args.np)
    test_fv2(c, args.np)
    test_cb_static_shapes(c, args.np)
    c.finish()


if __name__ == "__main__":
    main()
