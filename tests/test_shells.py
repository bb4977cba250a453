"""Flat shells (-shells, tri3 and quad4, 6 DOF per node) end to end through the flexcms executable,
against independent truth:
  * a free doubly curved shell (hyperbolic paraboloid, warped quads and triangles): exactly 6
    zero modes in the dense generalized eigenproblem of the written K and M (scipy), the first
    elastic frequency equal to flexcms's and within the mesh-convergence band of a mesh twice as
    fine (a spurious low mode would fall far below it); mass against the surface integral;
  * thin square plates, simply supported and clamped, quads and triangles, a/h = 100 and 1000,
    against Leissa's exact (SS) and series (clamped) Kirchhoff values (NASA SP-160);
  * NAFEMS FV12 (free thin square plate, x, y and rz held at every node): modes 4-9 against the
    published values on the benchmark's 8 x 8 mesh and on 16 x 16;
  * rotary inertia of the shell nodes in the invariants: I1 and I7 of a thick flat plate against
    the exact box integrals (the drilling rotary inertia adds rho t^3 A / 12 about the normal);
  * Craig-Bampton with an RBE2 spider on a shell edge: the reduced frequencies lie above the full
    model's and decrease to them as fixed-boundary modes are added;
  * 1, 2 and 3 ranks agree to 1e-9 (modal and cb);
  * a shell plate against the hex20 solid plate of the same geometry (free-free);
  * the XDMF sidecar's triangle and quadrilateral cells read back by meshio;
  * bad input: no thickness, zero and negative thickness, a degenerate and a folded element, a
    second-order triangle in a shell group, an unknown group, and the unused-surface warning."""
import math
import os
import subprocess
import tempfile

import numpy as np
import scipy.linalg

import flexcms_run as fr

E, NU, RHO = 2.0e11, 0.3, 8000.0
MAT = fr.material(E, NU, RHO)

# Leissa (NASA SP-160): lambda = omega a^2 sqrt(rho t / D) of the square plate, modes 1-4.
LEISSA_SS = [2 * math.pi ** 2, 5 * math.pi ** 2, 5 * math.pi ** 2, 8 * math.pi ** 2]  # exact (m^2 + n^2) pi^2
LEISSA_CC = [35.992, 73.413, 73.413, 108.27]
# NAFEMS FV12 (R0015), modes 4-9 [Hz]
FV12 = [1.622, 2.360, 2.922, 4.233, 4.233, 7.416]


def gmsh_mesh(geo, tmp, **numbers):
    """Mesh meshes/<geo>.geo with gmsh (-setnumber name value ...) into tmp; returns the path."""
    out = os.path.join(tmp, geo + "".join(f"_{k}{v}" for k, v in numbers.items()) + ".msh")
    cmd = ["gmsh", "-2", "-format", "msh41", os.path.join(os.path.dirname(fr.mesh("x")), geo + ".geo"), "-o", out]
    for k, v in numbers.items():
        cmd += ["-setnumber", k, str(v)]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


def shell_opts(group, t):
    return ["-shells", group, f"-shell_{group}_t", repr(float(t))]


def plate_freq(lam, a, t):
    """Frequency [Hz] of frequency parameter lam for a square plate a x a of thickness t."""
    D = E * t ** 3 / (12 * (1 - NU ** 2))
    return lam / (a * a) * math.sqrt(D / (RHO * t)) / (2 * math.pi)


def hypar_area(c, n=400):
    """Area of z = c x y over the unit square (midpoint rule, converged far below the tests' bands)."""
    s = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(s, s)
    return float(np.mean(np.sqrt(1 + (c * y) ** 2 + (c * x) ** 2)))


def test_free_curved(c, np_, tmp):
    t = 0.01
    res = fr.run(["-mesh", fr.mesh("hypar_shell"), *shell_opts("shell", t), *MAT, "-cms_method", "modal", "-cms_nmodes", 10],
                 ranks=np_, matrices=True)
    kinds = res.kinds
    c.equal("free hypar shell: rigid modes found by flexcms", kinds.count("rigid"), 6)
    K, M = res.K.dense(), res.M.dense()
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    lam7 = lam[6]
    nzero = int(np.sum(np.abs(lam) < 1e-8 * lam7))
    c.equal("free hypar shell: zero eigenvalues of the dense (K, M) (|lambda| < 1e-8 lambda_7)", nzero, 6,
            why="3 translations + 3 rotations; a drilling or warping mechanism would add more")
    # the rigid modes as written: translations t + theta x x fitted by least squares, and the
    # rotation DOF of every shell node equal to that same theta
    sh, dn, dc = res["/modes/shapes"], res["/dofs/node"], res["/dofs/component"]
    ids, xyz = res["/mesh/node_ids"], res["/mesh/coordinates"]
    pos = {int(n): i for i, n in enumerate(ids)}
    worst = 0.0
    for j in [k for k, kind in enumerate(kinds) if kind == "rigid"]:
        T, Rr = np.zeros((len(ids), 3)), np.zeros((len(ids), 3))
        for v, n, cc in zip(sh[j], dn, dc):
            (T if cc < 3 else Rr)[pos[int(n)], cc % 3] = v
        A = np.zeros((3 * len(ids), 6))
        for a, x in enumerate(xyz):
            A[3 * a:3 * a + 3, :3] = np.eye(3)
            A[3 * a:3 * a + 3, 3:] = -np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])  # theta x x = -[x]x theta
        sol, *_ = np.linalg.lstsq(A, T.reshape(-1), rcond=None)
        scale = max(np.max(np.abs(T)), np.max(np.abs(Rr)) * np.max(np.abs(xyz)))
        worst = max(worst, np.max(np.abs(A @ sol - T.reshape(-1))) / scale, np.max(np.abs(Rr - sol[3:])) * np.max(np.abs(xyz)) / scale)
    c.less("free hypar shell: written rigid modes are rigid motions, node rotations = the body's rotation", worst, 1e-8)
    f7 = math.sqrt(lam7) / (2 * math.pi)
    fel = fr.elastic_frequencies(res)
    c.close("free hypar shell: first elastic frequency, flexcms vs dense scipy [Hz]", fel[0], f7, rtol=1e-7)
    fine = fr.run(["-mesh", gmsh_mesh("hypar_shell", tmp, m=16), *shell_opts("shell", t), *MAT, "-cms_method", "modal", "-cms_nmodes", 10], ranks=np_)
    ffine = fr.elastic_frequencies(fine)
    for k in range(3):
        c.close(f"free hypar shell: elastic mode {k + 1}, 8 x 16 + triangles vs twice as fine [Hz]", fel[k], ffine[k], rtol=0.03,
                why="discretization error of the coarse mesh; a spurious mode would be far off")
    c.greater("free hypar shell: first elastic frequency / largest sqrt|eigenvalue| / 2 pi of the rigid modes", fel[0] / max(np.max(res.computed_freq[np.array(kinds) == "rigid"]), 1e-300), 1e5)
    c.close("free hypar shell: mass I1 = rho t * surface area", float(res["/invariants/I1"][0]), RHO * t * hypar_area(0.3), rtol=2e-3,
            why="flat facets inscribed in the curved surface")


def test_leissa(c, np_, tmp):
    for mesh, what in (("plate_shell_quad", "16 x 16 quad4"), ("plate_shell_tri", "triangles h = 1/20")):
        for bc, ref, fix in (("simply supported", LEISSA_SS, "edges:xyz"), ("clamped", LEISSA_CC, "edges")):
            for a_h in (100, 1000):
                t = 1.0 / a_h
                res = fr.run(["-mesh", fr.mesh(mesh), *shell_opts("plate", t), *MAT, "-fix", fix, "-cms_method", "modal", "-cms_nmodes", 4], ranks=np_)
                f = np.sort(res.freq)
                for k in range(4):
                    c.close(f"{bc} plate a/h {a_h}, {what}, mode {k + 1} vs Leissa [Hz]", f[k], plate_freq(ref[k], 1.0, t),
                            rtol=0.01 if k == 0 else 0.025, why="Kirchhoff plate, discretization error of this mesh")


def test_fv12(c, np_, tmp):
    for mesh, n, tol, why in ((fr.mesh("fv12_shell"), 8, 0.055, "the benchmark's 8 x 8 mesh: published CQUAD4 results lie up to 5.2% high on mode 9"),
                              (gmsh_mesh("fv12_shell", tmp, n=16), 16, 0.01, "16 x 16 mesh")):
        res = fr.run(["-mesh", mesh, *shell_opts("plate", 0.05), *MAT, "-fix", "plate:xyrz", "-cms_method", "modal", "-cms_nmodes", 9], ranks=np_)
        c.equal(f"FV12 {n} x {n}: rigid modes (w, rx, ry)", res.kinds.count("rigid"), 3)
        f = fr.elastic_frequencies(res)
        for k, ref in enumerate(FV12):
            c.close(f"FV12 {n} x {n}: mode {k + 4} [Hz]", f[k], ref, rtol=tol, why=why)


def test_rotary_inertia(c, np_):
    # thick flat plate [0,1]^2 x [-t/2, t/2], t = 0.2: the t^3 terms are 4% of the in-plane ones
    t = 0.2
    res = fr.run(["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", t), *MAT, "-cms_method", "modal", "-cms_nmodes", 8,
                  "-invariants", "rigid"], ranks=np_)
    m = RHO * t
    I7 = res["/invariants/I7"].reshape(3, 3)
    c.close("thick shell plate: mass I1 [kg]", float(res["/invariants/I1"][0]), m, rtol=1e-12)
    c.close("thick shell plate: I7_xx = rho t (1/3 + t^2/12) (box about the origin)", I7[0, 0], m * (1 / 3 + t * t / 12), rtol=1e-12,
            why="translations rigid-exact, rotary inertia rho t^3/12 of the shell nodes")
    c.close("thick shell plate: I7_yy", I7[1, 1], m * (1 / 3 + t * t / 12), rtol=1e-12)
    c.close("thick shell plate: I7_zz = rho t (2/3 + t^2/12): exact 2/3 plus the drilling rotary inertia", I7[2, 2], m * (2 / 3 + t * t / 12), rtol=1e-12,
            why="documented: the drilling rotation carries rho t^3/12 too")
    c.close("thick shell plate: I7_xy = -rho t / 4", I7[0, 1], -m / 4, rtol=1e-12)


def test_cb_spider(c, np_):
    base = ["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", 0.01), *MAT, "-spider", "left"]
    full = fr.run([*base, "-cms_method", "modal", "-cms_nmodes", 24], ranks=np_)
    c.equal("plate on an RBE2 spider, free: rigid modes", full.kinds.count("rigid"), 6)
    ff = fr.elastic_frequencies(full)
    prev = None
    for nm in (4, 8, 16, 32):
        res = fr.run([*base, "-interface", "left", "-cms_method", "cb", "-cms_nmodes", nm], ranks=np_)
        fe = fr.elastic_frequencies(res)
        c.equal(f"CB nmodes {nm}: rigid modes of the reduced free model", res.kinds.count("rigid"), 6)
        above = all(fe[k] >= ff[k] * (1 - 1e-9) for k in range(4))
        c.true(f"CB nmodes {nm}: elastic modes 1-4 at or above the full model's", above, f"{fe[:4]} vs {ff[:4]}")
        if prev is not None:
            c.true(f"CB nmodes {nm}: modes 1-4 no higher than with fewer fixed-boundary modes", all(fe[k] <= prev[k] * (1 + 1e-9) for k in range(4)))
        prev = fe
    c.close("CB nmodes 32: elastic mode 1 vs the full model", prev[0], ff[0], rtol=1e-4, why="Rayleigh-Ritz bound from above")
    c.close("CB nmodes 32: elastic mode 4 vs the full model", prev[3], ff[3], rtol=1e-3)
    for nm in (4, 16):  # Craig-Chang: the retained free-interface modes are the full model's own; the rest are bounds from above
        f = fr.elastic_frequencies(fr.run([*base, "-interface", "left", "-cms_method", "cc", "-cms_nmodes", nm], ranks=np_))
        c.less(f"CC nmodes {nm}: the {nm} retained elastic modes = the full model's (rel.)", float(np.max(np.abs(f[:nm] - ff[:nm]) / ff[:nm])), 1e-8)
        if nm == 4:
            c.true("CC nmodes 4: elastic modes 5-8 (from the residual attachment modes) at or above the full model's",
                   len(f) >= 8 and all(f[k] >= ff[k] * (1 - 1e-9) for k in range(4, 8)), f"{f[4:8]} vs {ff[4:8]}")

def test_ranks(c):
    base = ["-mesh", fr.mesh("hypar_shell"), *shell_opts("shell", 0.01), *MAT]
    runs = {}
    for r in (1, 2, 3):
        runs[r] = (fr.run([*base, "-cms_method", "modal", "-cms_nmodes", 12], ranks=r),
                   fr.run(["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", 0.01), *MAT, "-spider", "left", "-interface", "left",
                           "-cms_method", "cb", "-cms_nmodes", 8], ranks=r))
    for r in (2, 3):
        for i, what in ((0, "modal free hypar"), (1, "cb plate on a spider")):
            a, b = np.sort(runs[1][i].freq), np.sort(runs[r][i].freq)
            el = a > 1e-3 * a.max()
            c.less(f"{what}: 1 vs {r} ranks, elastic frequencies rel. diff.", float(np.max(np.abs(a[el] - b[el]) / a[el])), 1e-9)
        sa, sb = fr.shapes_sorted(runs[1][1]), fr.shapes_sorted(runs[r][1])
        c.less(f"cb plate on a spider: 1 vs {r} ranks, mode shapes (signs fixed)", fr.rel_diff(sa, sb), 1e-7)


def test_vs_hex20(c, np_):
    # the same plate 1 x 1 x 0.01 free-free: 16 x 16 quad4 shells vs 16 x 16 x 1 hex20 solids
    sh = fr.elastic_frequencies(fr.run(["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 10], ranks=np_))
    so = fr.elastic_frequencies(fr.run(["-mesh", fr.mesh("plate100_hex20"), *MAT, "-cms_method", "modal", "-cms_nmodes", 10], ranks=np_))
    for k in range(4):
        c.close(f"free plate a/h 100: shell vs hex20 elastic mode {k + 1} [Hz]", sh[k], so[k], rtol=0.01,
                why="modelling difference, measured 0.2-0.4%: Kirchhoff shell (no transverse shear) vs one layer of hex20 (3D stress)")


def test_exudyn_refuses(c):
    """scripts/flexcms_to_exudyn.py takes 3-DOF nodes only: a shell result is refused, naming a node."""
    tmp = tempfile.mkdtemp(prefix="flexcms_exu_")
    out = os.path.join(tmp, "out.h5")
    cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", "1", fr.executable(), "-mesh", fr.mesh("fv12_shell"),
           *shell_opts("plate", 0.05), *MAT, "-cms_method", "modal", "-cms_nmodes", 10, "-output", out, "-cms_progress", "0"]
    subprocess.run([str(a) for a in cmd], capture_output=True, text=True, env=fr.mpi_env(1), check=True)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "flexcms_to_exudyn.py")
    p = subprocess.run(["/usr/bin/python3", script, out], capture_output=True, text=True)
    c.true("Exudyn export of a shell result: exit 2 naming a 6-DOF shell node", p.returncode == 2 and "beam or shell node" in p.stderr, p.stderr.strip()[-300:])


def test_xdmf(c, np_):
    import meshio
    for mesh, cell, n in (("plate_shell_quad", "quad", 256), ("plate_shell_tri", "triangle", None)):
        tmp = tempfile.mkdtemp(prefix="flexcms_xdmf_")
        out = os.path.join(tmp, "out.h5")
        cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", str(np_), fr.executable(), "-mesh", fr.mesh(mesh),
               *shell_opts("plate", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 8, "-output", out, "-output_xdmf", "-cms_progress", "0"]
        p = subprocess.run([str(a) for a in cmd], capture_output=True, text=True, env=fr.mpi_env(np_))
        c.equal(f"XDMF {mesh}: exit code", p.returncode, 0)
        mm = meshio.read(os.path.join(tmp, "out.xmf"))
        blocks = {b.type: b.data for b in mm.cells}
        ok = cell in blocks and (n is None or len(blocks[cell]) == n)
        c.true(f"XDMF {mesh}: meshio reads {cell} cells", ok, str({k: len(v) for k, v in blocks.items()}))
        if ok:
            P = mm.points[blocks[cell]]
            nrm = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
            c.true(f"XDMF {mesh}: every cell counter-clockwise about +z (Gmsh order kept)", bool(np.all(nrm[:, 2] > 0)))


def write_block_fin(path, x_fin0):
    """MSH 4.1 of a hex8 block [0,1] x [0,1] x [-0.05, 0.05] (4 x 4 x 2, group "block") and a
    flat quad4 fin in the plane z = 0 from x = x_fin0 to x = 2 (group "fin"), conforming: the fin
    shares the block's mid-plane nodes where it lies inside the block (x_fin0 < 1), only the line
    x = 1 otherwise. Node tags 1.. of the block grid, then the fin's nodes outside the block."""
    nx, ny, nz = 4, 4, 2
    xs, ys, zs = np.linspace(0, 1, nx + 1), np.linspace(0, 1, ny + 1), np.linspace(-0.05, 0.05, nz + 1)
    tag, nodes = {}, []
    for k, z in enumerate(zs):
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                nodes.append((x, y, z))
                tag[("b", i, j, k)] = len(nodes)
    hexes = []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                hexes.append([tag[("b", i + a, j + b, k + c)] for c in (0, 1) for a, b in ((0, 0), (1, 0), (1, 1), (0, 1))])
    fx = [x for x in xs if x >= x_fin0 - 1e-12] + list(1 + np.linspace(0, 1, 5)[1:])
    ftag = {}
    for i, x in enumerate(fx):
        for j, y in enumerate(ys):
            if x <= 1 + 1e-12:
                ftag[i, j] = tag[("b", int(round(x * nx)), j, 1)]
            else:
                nodes.append((x, y, 0.0))
                ftag[i, j] = len(nodes)
    quads = [[ftag[i, j], ftag[i + 1, j], ftag[i + 1, j + 1], ftag[i, j + 1]] for i in range(len(fx) - 1) for j in range(ny)]
    with open(path, "w") as f:
        f.write('$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n2 2 "fin"\n3 1 "block"\n$EndPhysicalNames\n')
        f.write("$Entities\n0 0 1 1\n1 1 0 -1 2 1 1 1 2 0\n1 0 0 -1 1 1 1 1 1 0\n$EndEntities\n")
        f.write(f"$Nodes\n1 {len(nodes)} 1 {len(nodes)}\n3 1 0 {len(nodes)}\n")
        f.write("".join(f"{i + 1}\n" for i in range(len(nodes))) + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in nodes))
        ne = len(hexes) + len(quads)
        f.write(f"$EndNodes\n$Elements\n2 {ne} 1 {ne}\n3 1 5 {len(hexes)}\n")
        f.write("".join(f"{k + 1} " + " ".join(map(str, h)) + "\n" for k, h in enumerate(hexes)))
        f.write(f"2 1 3 {len(quads)}\n" + "".join(f"{len(hexes) + k + 1} " + " ".join(map(str, q)) + "\n" for k, q in enumerate(quads)))
        f.write("$EndElements\n")


def test_shell_solid(c, np_, tmp):
    """A shell edge on solid nodes is a hinge (the solid has no rotations): 7 zero modes; the fin
    carried one element row into the block (nodes shared over a face) is attached: 6."""
    for x0, nzero, what in ((1.0, 7, "fin edge on the block: a hinge"), (0.75, 6, "fin one row into the block")):
        p = os.path.join(tmp, f"block_fin_{x0}.msh")
        write_block_fin(p, x0)
        res = fr.run(["-mesh", p, *shell_opts("fin", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 10, "-cms_max_rigid", 7],
                     ranks=np_, matrices=True, expect_rc=None)
        if res.K is None:
            c.true(f"shell + solid, {what}: run", False, res.stderr[-400:])
            continue
        lam = scipy.linalg.eigh(res.K.dense(), res.M.dense(), eigvals_only=True)
        n = int(np.sum(np.abs(lam) < 1e-6 * lam[7]))
        c.equal(f"shell + solid, {what}: zero eigenvalues of the dense (K, M) (|lambda| < 1e-6 lambda_8)", n, nzero)
        c.equal(f"shell + solid, {what}: rigid modes found by flexcms", res.kinds.count("rigid"), nzero)


def test_shell_beam(c, np_):
    """Beam and shell on the same nodes: K and M of the combined model are the sums of the shell's
    and the beam's, DOF by DOF (node, component) through the written DOF maps."""
    beam = ["-beams", "left", "-beam_left_A", "1e-4", "-beam_left_Iy", "1e-8", "-beam_left_Iz", "2e-8", "-beam_left_J", "3e-8", "-beam_left_v", "1,0,0"]
    plate = ["-mesh", fr.mesh("plate_shell_quad"), *MAT, "-cms_method", "modal", "-cms_nmodes", 8]
    both = fr.run([*plate, *shell_opts("plate", 0.01), *beam], ranks=np_, matrices=True)
    parts = [fr.run([*plate, *shell_opts("plate", 0.01)], ranks=np_, matrices=True), fr.run([*plate, *beam], ranks=np_, matrices=True)]
    key = {(int(n), int(cc)): i for i, (n, cc) in enumerate(zip(both.dofmap["node"], both.dofmap["component"]))}
    for name in ("K", "M"):
        A = getattr(both, name).dense()
        S = np.zeros_like(A)
        for r in parts:
            idx = np.array([key[(int(n), int(cc))] for n, cc in zip(r.dofmap["node"], r.dofmap["component"])])
            S[np.ix_(idx, idx)] += getattr(r, name).dense()
        c.less(f"shell + beam on shared nodes: {name} = {name}_shell + {name}_beam (rel. diff.)", fr.rel_diff(A, S), 1e-14)
    c.equal("shell + beam, free: rigid modes", both.kinds.count("rigid"), 6)


def test_rbe3(c, np_):
    """An RBE3 spider adds no stiffness and no mass: the free plate's elastic frequencies with an
    RBE3 spider on all its nodes (uniform and shell-area weights) equal those without it.
    (RBE3 averages translations only: a straight shell edge alone would leave the rotation
    about it undetermined, an input error.)"""
    plate = ["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", 0.01), *MAT]
    ref = fr.elastic_frequencies(fr.run([*plate, "-cms_method", "modal", "-cms_nmodes", 12], ranks=np_))
    for w in ("uniform", "area"):
        res = fr.run([*plate, "-spider", "plate:rbe3", "-spider_plate_weights", w, "-cms_method", "modal", "-cms_nmodes", 12], ranks=np_)
        f = fr.elastic_frequencies(res)
        c.equal(f"free plate with an RBE3 spider ({w} weights): rigid modes", res.kinds.count("rigid"), 6)
        c.less(f"free plate with an RBE3 spider ({w} weights): elastic frequencies = without it (rel.)", float(np.max(np.abs(f[:6] - ref[:6]) / ref[:6])), 1e-8)


def test_lumped_invariants(c, np_):
    """-invariants_mass lumped on the thick plate: I7_xx = sum_p m_p y_p^2 + sum_p J_p with m_p the
    nodal row sums (the trapezoidal weights of the 16 x 16 grid) and J_p the diagonal of the
    rotational mass, rho t^3 / 12 int N_p^2 dA (4/9 of the tributary area on bilinear quads)."""
    t, n = 0.2, 16
    res = fr.run(["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", t), *MAT, "-cms_method", "modal", "-cms_nmodes", 8,
                  "-invariants", "rigid", "-invariants_mass", "lumped"], ranks=np_)
    w = np.full(n + 1, 1.0 / n)
    w[0] = w[-1] = 0.5 / n
    y = np.linspace(0, 1, n + 1)
    I7 = res["/invariants/I7"].reshape(3, 3)
    trap = float(np.sum(w * y * y))  # the x weights sum to 1
    c.close("thick shell plate, lumped invariants: I7_xx = rho t trapezoid(y^2) + (4/9) rho t^3/12", I7[0, 0], RHO * t * trap + RHO * t ** 3 / 12 * 4 / 9, rtol=1e-12)
    c.close("thick shell plate, lumped invariants: I1", float(res["/invariants/I1"][0]), RHO * t, rtol=1e-12)


def test_lumped_mass(c, np_, tmp):
    """-shell_mass lumped: the written M is diagonal on the shell DOFs, each node's translational
    mass rho t times its share of the area (int N_a dA: the trapezoidal weights of the 16 x 16
    grid) and rotational rho t^3/12 times the same, the totals those of the plate; FV12's
    frequencies lower than with the consistent mass, by the lumping error only (within 4 % on 16 x 16);
    -shell_<group>_mass consistent overrides -shell_mass lumped (M identical to the default)."""
    t, n = 0.05, 16
    base = ["-mesh", fr.mesh("plate_shell_quad"), *shell_opts("plate", t), *MAT, "-cms_method", "modal", "-cms_nmodes", 10]
    lum = fr.run([*base, "-shell_mass", "lumped"], ranks=np_, matrices=True)
    con = fr.run(base, ranks=np_, matrices=True)
    back = fr.run([*base, "-shell_mass", "lumped", "-shell_plate_mass", "consistent"], ranks=np_, matrices=True)
    M = lum.M.dense()
    off = M - np.diag(np.diag(M))
    c.less("lumped shell mass: off-diagonal entries of M", float(np.max(np.abs(off))), 1e-14 * float(np.max(np.abs(M))), "a diagonal matrix")
    comp = np.asarray(lum.dofmap["component"])
    d = np.diag(M)
    w1 = np.full(n + 1, 1.0 / n)
    w1[0] = w1[-1] = 0.5 / n
    c.close("lumped shell mass: total translational mass (x) = rho t A", float(np.sum(d[comp == 0])), RHO * t, rtol=1e-12)
    c.close("lumped shell mass: total rotary inertia (rx) = rho t^3/12 A", float(np.sum(d[comp == 3])), RHO * t ** 3 / 12, rtol=1e-12)
    weights = d[comp == 0] / (RHO * t)
    expect = np.unique(np.outer(w1, w1))
    off_grid = float(np.max(np.min(np.abs(weights[:, None] - expect[None, :]), axis=1)))
    c.less("lumped shell mass: every nodal mass is rho t times a tributary area of the grid (products of trapezoidal weights)", off_grid, 1e-13, "the mesh coordinates carry round-off")
    c.equal("lumped shell mass: nodes with each tributary area (4 corners, 60 edge nodes, 225 interior)",
            [int(np.sum(np.abs(weights - e) < 1e-13)) for e in expect], [4, 60, 225])
    c.less("-shell_plate_mass consistent overrides -shell_mass lumped: M equal to the default's", fr.rel_diff(con.M.dense(), back.M.dense()), 1e-15, "")
    mesh16 = gmsh_mesh("fv12_shell", tmp, n=16)
    fv = ["-mesh", mesh16, *shell_opts("plate", 0.05), *MAT, "-fix", "plate:xyrz", "-cms_method", "modal", "-cms_nmodes", 9]
    fl, fc = (fr.elastic_frequencies(fr.run([*fv, *extra], ranks=np_)) for extra in (["-shell_mass", "lumped"], []))
    for k in range(len(FV12)):
        c.true(f"FV12 16 x 16: mode {k + 4} lower with the lumped mass than with the consistent one", fl[k] < fc[k], (fl[k], fc[k]))
        c.close(f"FV12 16 x 16, lumped against consistent mass: mode {k + 4} [Hz]", fl[k], fc[k], rtol=0.04, why="the lumping error of this mesh")


MSH_HEAD = """$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 1 "skin"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 1 1 0
$EndEntities
"""


def write_msh(path, nodes, etype, elems):
    """A one-surface MSH 4.1 file: nodes [(x, y, z)], elements of Gmsh type etype in group "skin"."""
    with open(path, "w") as f:
        f.write(MSH_HEAD)
        f.write(f"$Nodes\n1 {len(nodes)} 1 {len(nodes)}\n2 1 0 {len(nodes)}\n")
        f.write("".join(f"{i + 1}\n" for i in range(len(nodes))))
        f.write("".join(f"{x} {y} {z}\n" for x, y, z in nodes))
        f.write(f"$EndNodes\n$Elements\n1 {len(elems)} 1 {len(elems)}\n2 1 {etype} {len(elems)}\n")
        f.write("".join(f"{10 + k} " + " ".join(str(n) for n in e) + "\n" for k, e in enumerate(elems)))
        f.write("$EndElements\n")


def test_bad_input(c, tmp):
    def bad(args, what, *needles, rc=2):
        res = fr.run(args, expect_rc=None, quiet=True)
        ok = res.rc == rc and all(n in res.stderr for n in needles)
        c.true(f"bad input: {what}: exit {rc}, message names it", ok, f"exit {res.rc}; stderr: {res.stderr.strip()[-400:]}")
        return res

    plate = ["-mesh", fr.mesh("plate_shell_quad"), *MAT, "-cms_method", "modal", "-cms_nmodes", 4]
    bad([*plate, "-shells", "plate"], "no thickness", 'shell group "plate"', "-shell_plate_t")
    bad([*plate, *shell_opts("plate", 0.0)], "zero thickness", 'shell group "plate"', "must be positive")
    bad([*plate, *shell_opts("plate", -0.01)], "negative thickness", 'shell group "plate"', "must be positive")
    bad([*plate, *shell_opts("nosuch", 0.01)], "unknown shell group", '-shells group "nosuch"')
    bad([*plate, *shell_opts("plate", 0.01), "-shell_mass", "diagonal"], "unknown -shell_mass value", "-shell_mass", "consistent lumped")
    bad([*plate, *shell_opts("plate", 0.01), "-shell_plate_mass", "diagonal"], "unknown -shell_<group>_mass value", "-shell_plate_mass", "consistent lumped")
    bad([*plate, *shell_opts("edges", 0.01)], "a curve group as shells", '-shells group "edges"', "no 3-node triangles or 4-node quadrangles")
    nodes = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0), (0.5, 0.5, 0), (2, 1, 0)]
    p = os.path.join(tmp, "degenerate.msh")
    write_msh(p, nodes, 2, [(1, 2, 3), (1, 3, 4), (2, 5, 7), (1, 6, 3)])  # element 13: 1, 6, 3 collinear
    bad(["-mesh", p, *shell_opts("skin", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 4], "degenerate triangle", "shell element 13", 'group "skin"')
    p = os.path.join(tmp, "folded.msh")
    write_msh(p, [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0), (2, 1, 0), (0.5, 0.5, 2.0)], 3, [(1, 2, 3, 4), (2, 5, 6, 3), (1, 2, 3, 7)])
    bad(["-mesh", p, *shell_opts("skin", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 4], "folded quad", "shell element 12", 'group "skin"')
    p = os.path.join(tmp, "tri6.msh")
    write_msh(p, [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0.5, 0, 0), (0.5, 0.5, 0), (0, 0.5, 0)], 9, [(1, 2, 3, 4, 5, 6)])
    bad(["-mesh", p, *shell_opts("skin", 0.01), *MAT, "-cms_method", "modal", "-cms_nmodes", 4], "6-node triangle in a shell group", 'shell group "skin"', "6-node triangle")
    # a surface group that is neither shells nor a node set: a warning naming it, the run goes on
    bad(["-mesh", fr.mesh("plate_shell_quad"), *MAT, "-cms_method", "modal"], "shell mesh without -shells", "no solid (3D) elements, no beam and no shell elements")
    res = fr.run(["-mesh", fr.mesh("plate100_hex20"), *MAT, "-cms_method", "modal", "-cms_nmodes", 8], quiet=True)
    c.true("unused face group of a solid: warning naming it", 'warning: surface group "sides"' in res.stderr and "not used" in res.stderr, res.stderr.strip()[-300:])
    res = fr.run(["-mesh", fr.mesh("hypar_shell"), *shell_opts("shell", 0.01), *MAT, "-shell_warp_limit", "0.5", "-cms_method", "modal", "-cms_nmodes", 8], quiet=True)
    c.true("warped quads above -shell_warp_limit: one warning with the count and the worst element", res.rc == 0 and "warped by more than 0.5 degrees" in res.stderr, res.stderr.strip()[-300:])


def main():
    args = fr.parse_args()
    c = fr.Checks(f"flat shells end to end, {args.np} rank(s)")
    tmp = tempfile.mkdtemp(prefix="flexcms_shells_")
    test_free_curved(c, args.np, tmp)
    test_leissa(c, args.np, tmp)
    test_fv12(c, args.np, tmp)
    test_rotary_inertia(c, args.np)
    test_cb_spider(c, args.np)
    test_vs_hex20(c, args.np)
    test_xdmf(c, args.np)
    test_shell_solid(c, args.np, tmp)
    test_shell_beam(c, args.np)
    test_rbe3(c, args.np)
    test_lumped_invariants(c, args.np)
    test_lumped_mass(c, args.np, tmp)
    if args.np == 1:
        test_ranks(c)
        test_bad_input(c, tmp)
        test_exudyn_refuses(c)
    c.finish()


if __name__ == "__main__":
    main()
