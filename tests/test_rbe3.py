"""RBE3 interpolation spiders (-spider group:rbe3) end to end:
 1. no added stiffness: the free-free frequencies with RBE3 spiders (uniform and tributary-area
    weights; the bar's end faces and the whole face of a plate, 2,821 nodes) equal those
    without them to round-off, with the 6 rigid modes;
 2. the reference node's motion is the weighted least-squares rigid fit of its group's nodes in
    every written mode (free modes, raw Craig-Bampton constraint modes, orthonormalized modes),
    recomputed here independently from the mesh coordinates, the mode shapes and the weights
    (uniform, or the tributary areas from the element connectivity of -output_xdmf);
    the default reference point is the weighted centroid;
 3. Craig-Bampton with two RBE3 interfaces: 12 boundary DOF, unit boundary values of the
    constraint modes, 6 rigid modes, frequencies converge from above (nested subspaces) to the
    full model with the same spiders; Craig-Chang with them; the plate with its 2,821-node
    RBE3 face as the only interface (6 boundary DOF);
 4. results independent of the rank count (1 vs 2 ranks)."""
import time

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

E, NU, RHO = 2.1e11, 0.3, 7850.0


def bar(*extra):
    return ["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, RHO), *extra]


def plate(*extra):
    return ["-mesh", fr.mesh("plate30_hex20"), *fr.material(E, NU, RHO), *extra]


def dof_index(res):
    node, comp = res["/dofs/node"], res["/dofs/component"]
    return {(int(n), int(k)): i for i, (n, k) in enumerate(zip(node, comp))}


# element type of /mesh/topology: (corner nodes, nodes of a face), VTK order (corners first)
FACE = {"tet10": (4, 6), "hex20": (8, 8)}


def polygon_area(p):
    """Area of a planar convex polygon given by its corners in any order."""
    c = p.mean(axis=0)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    e1 = (p[0] - c) / np.linalg.norm(p[0] - c)
    e2 = np.cross(n / np.linalg.norm(n), e1)
    q = p[np.argsort(np.arctan2((p - c) @ e2, (p - c) @ e1))]
    return 0.5 * np.linalg.norm(sum(np.cross(q[k] - c, q[(k + 1) % len(q)] - c) for k in range(len(q))))


def area_weights(res, on_face):
    """Tributary areas, computed from the element connectivity written by -output_xdmf: every
    element with a whole face on the group (all its face nodes) gives the face's area (of its
    corner polygon) in equal shares to the face's nodes."""
    xyz = res["/mesh/coordinates"]
    w = np.zeros(len(xyz))
    for t, (ncorner, nface) in FACE.items():
        if f"/mesh/topology/{t}" not in res:
            continue
        for el in res[f"/mesh/topology/{t}"]:
            f = [i for i in el if on_face[i]]
            if len(f) == nface:
                w[f] += polygon_area(xyz[[i for i in el[:ncorner] if on_face[i]]]) / nface
    return w


def fit_error(res, s, on_face, w):
    """max over modes of |q_ref - fit(face motion)| / max|mode|, with fit = A^{-1} sum w B^T u."""
    xyz, ids = res["/mesh/coordinates"], res["/mesh/node_ids"]
    idx = dof_index(res)
    shapes = res["/modes/shapes"]
    x_s = res["/spiders/position"][s]
    sid = int(res["/spiders/node_id"][s])
    face = np.nonzero(on_face)[0]
    A = np.zeros((6, 6))
    Bt = []
    for a in face:
        r = xyz[a] - x_s
        R = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        B = np.hstack([np.eye(3), -R])
        A += w[a] * B.T @ B
        Bt.append(w[a] * B.T)
    cols = np.array([[idx[(int(ids[a]), k)] for k in range(3)] for a in face])
    ref = [idx[(sid, k)] for k in range(6)]
    worst = 0.0
    for phi in shapes:
        rhs = sum(Bt[j] @ phi[cols[j]] for j in range(len(face)))
        q = np.linalg.solve(A, rhs)
        worst = max(worst, float(np.max(np.abs(phi[ref] - q)) / np.max(np.abs(phi))))
    return worst


def test_no_stiffening(c, np_):
    nm = 12
    f0 = fr.run(bar("-cms_method", "modal", "-cms_nmodes", nm), ranks=np_)
    res = fr.run(bar("-spider", "end_a:rbe3,end_b:rbe3", "-spider_end_b_weights", "area", "-cms_method", "modal", "-cms_nmodes", nm,
                     "-output_xdmf"), ranks=np_)
    c.equal("bar, 2 RBE3 spiders: /spiders/type", res.strings("/spiders/type"), ["rbe3", "rbe3_area"])
    c.equal("bar, 2 RBE3 spiders: multiplier equations", int(res.attrs["/"]["rbe3_multipliers"]), 12)
    c.equal("bar, 2 RBE3 spiders, free: rigid modes", res.attrs["/modes"]["rigid_modes"], 6, "RBE3 adds no constraint to the part")
    a, b = fr.elastic_frequencies(f0), fr.elastic_frequencies(res)
    # the same elastic problem (the spider nodes are massless and carry no stiffness); only the
    # eigensolver tolerance (residual 1e-10) and round-off separate them
    c.less("bar: max rel. elastic frequency change with 2 RBE3 spiders", float(np.max(np.abs(b - a) / a)), 1e-9, "no added stiffness")
    xyz = res["/mesh/coordinates"]
    solid = res["/mesh/attachment"] == 0
    for s, x in enumerate((0.0, 1.0)):
        on = solid & (np.abs(xyz[:, 0] - x) < 1e-12)
        w = np.ones(len(xyz)) if s == 0 else area_weights(res, on)
        cen = (w[on, None] * xyz[on]).sum(axis=0) / w[on].sum()
        c.less(f"bar: RBE3 {'end_a' if s == 0 else 'end_b'} position - weighted centroid", float(np.max(np.abs(res["/spiders/position"][s] - cen))), 1e-14)
        # the fit is solved to round-off: a 6x6 system of condition ~1e3 on O(1) data
        c.less(f"bar: RBE3 {'end_a (uniform)' if s == 0 else 'end_b (area)'}: reference motion vs the weighted rigid fit, all {nm} modes",
               fit_error(res, s, on, w), 1e-10, "u_s = A^-1 sum w B^T u (RBE3 definition)")

    p0 = fr.run(plate("-cms_method", "modal", "-cms_nmodes", nm), ranks=np_)
    t0 = time.time()
    p1 = fr.run(plate("-spider", "bottom:rbe3", "-spider_bottom_weights", "area", "-cms_method", "modal", "-cms_nmodes", nm, "-output_xdmf"), ranks=np_)
    print(f"plate with a 2,821-node RBE3 face, modal: {time.time() - t0:.2f} s wall on {np_} rank(s)")
    a, b = fr.elastic_frequencies(p0), fr.elastic_frequencies(p1)
    c.less("plate: max rel. elastic frequency change with the RBE3 face", float(np.max(np.abs(b - a) / a)), 1e-9, "no added stiffness")
    xyz = p1["/mesh/coordinates"]
    on = (p1["/mesh/attachment"] == 0) & (np.abs(xyz[:, 2]) < 1e-12)
    c.equal("plate: nodes of the RBE3 face", int(on.sum()), 2821)
    w = area_weights(p1, on)
    c.close("plate: total tributary area", float(w.sum()), 1.0, rtol=1e-12, why="the 1 x 1 face")
    c.less("plate: RBE3 bottom (area): reference motion vs the weighted rigid fit, all modes", fit_error(p1, 0, on, w), 1e-10)
    return a


def test_craig_bampton(c, np_):
    sp = ["-spider", "end_a:rbe3,end_b:rbe3"]
    full = fr.run(bar(*sp, "-cms_method", "modal", "-cms_nmodes", 14), ranks=np_)
    fe = fr.elastic_frequencies(full)
    xyz = full["/mesh/coordinates"]
    raw = fr.run(bar(*sp, "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 4, "-cms_orthonormalize", 0), ranks=np_)
    c.equal("CB, 2 RBE3 interfaces: boundary DOF", int(raw.attrs["/"]["boundary_dofs"]), 12, "2 reference nodes x 6")
    bsel = np.nonzero(raw["/dofs/boundary"] == 1)[0]
    bd = raw["/reduced/boundary_dof"]
    worst = 0.0
    for k in range(len(bd)):
        unit = np.zeros(len(bsel))
        unit[list(bsel).index(bd[k])] = 1.0
        worst = max(worst, float(np.max(np.abs(raw["/modes/shapes"][k][bsel] - unit))))
    c.less("CB raw constraint modes: boundary values = unit vectors", worst, 1e-14)
    solid = raw["/mesh/attachment"] == 0
    xyz = raw["/mesh/coordinates"]
    for s, x in enumerate((0.0, 1.0)):
        on = solid & (np.abs(xyz[:, 0] - x) < 1e-12)
        c.less(f"CB raw modes (constraint and fixed-boundary): reference {s} vs the rigid fit of its face", fit_error(raw, s, on, np.ones(len(xyz))), 1e-10,
               "the constraint holds in the static solves and the constrained eigenproblem")
    prev = None
    ncmp = 6
    for nm in (2, 6, 20):
        res = fr.run(bar(*sp, "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", nm), ranks=np_)
        c.equal(f"CB {nm}: rigid modes", res.attrs["/modes"]["rigid_modes"], 6)
        err = (fr.elastic_frequencies(res)[:ncmp] - fe[:ncmp]) / fe[:ncmp]
        print(f"CB {nm}: rel. errors of the first {ncmp} elastic modes", " ".join(f"{x:.2e}" for x in err))
        c.greater(f"CB {nm}: min rel. error (upper bounds)", float(np.min(err)), -1e-9, "Rayleigh-Ritz")
        if prev is not None:
            c.less(f"CB {nm}: max increase of the errors vs the previous basis", float(np.max(err - prev)), 1e-9, "nested subspaces")
        prev = err
    c.less("CB 20: max rel. error of the first 6 elastic modes", float(np.max(prev)), 5e-3, "converged (RBE2 spiders: 1.1e-3)")
    cc = fr.run(bar(*sp, "-interface", "end_a,end_b", "-cms_method", "cc", "-cms_nmodes", 6), ranks=np_)
    err = (fr.elastic_frequencies(cc)[:ncmp] - fe[:ncmp]) / fe[:ncmp]
    print("CC 6: rel. errors", " ".join(f"{x:.2e}" for x in err))
    c.greater("CC 6 with RBE3 attachment: min rel. error (upper bounds)", float(np.min(err)), -1e-9)
    c.less("CC 6 with RBE3 attachment: max rel. error of the first 6 elastic modes", float(np.max(err)), 1e-6,
           "the free-interface modes contain them; residual attachment modes add the rest")
    other = 2 if np_ == 1 else 1
    a = fr.elastic_frequencies(fr.run(bar(*sp, "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 6), ranks=np_))
    b = fr.elastic_frequencies(fr.run(bar(*sp, "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 6), ranks=other))
    c.less(f"CB 6 with RBE3: {np_} vs {other} ranks, max rel. frequency difference", float(np.max(np.abs(a - b) / a)), 1e-9, "partition-independent")


def test_plate_interface(c, np_, fe_plate):
    t0 = time.time()
    res = fr.run(plate("-spider", "bottom:rbe3", "-spider_bottom_weights", "area", "-interface", "bottom", "-cms_method", "cb",
                       "-cms_nmodes", 12, "-output_xdmf"), ranks=np_)
    print(f"plate, CB with the 2,821-node RBE3 face as interface: {time.time() - t0:.2f} s wall on {np_} rank(s)")
    c.equal("plate CB: boundary DOF", int(res.attrs["/"]["boundary_dofs"]), 6, "one reference node")
    c.equal("plate CB: rigid modes", res.attrs["/modes"]["rigid_modes"], 6)
    xyz = res["/mesh/coordinates"]
    on = (res["/mesh/attachment"] == 0) & (np.abs(xyz[:, 2]) < 1e-12)
    c.less("plate CB: reference motion vs the weighted rigid fit, all modes", fit_error(res, 0, on, area_weights(res, on)), 1e-10)
    err = (fr.elastic_frequencies(res)[:4] - fe_plate[:4]) / fe_plate[:4]
    print("plate CB 12: rel. errors of the first 4 elastic modes", " ".join(f"{x:.2e}" for x in err))
    c.greater("plate CB: min rel. error (upper bounds on the free plate)", float(np.min(err)), -1e-9, "Rayleigh-Ritz")
    c.less("plate CB: max rel. error of the first 4 elastic modes", float(np.max(err)), 1e-6, "measured 6.9e-8: an RBE3 reference held fixed barely constrains the plate")


def test_point_mass(c, np_):
    # a CONM2-like point mass with inertia on an RBE3 reference node: it is carried by the
    # constraint only, so the rigid-body mass properties are the bar's (rho V, box centre and
    # inertia) plus the point's at x_s = (1, 0.05, 0.025) (the uniform end face's centroid);
    # closed forms, exact for the tet10 box (1e-12)
    m, J = 10.0, np.diag([0.1, 0.2, 0.3])
    res = fr.run(bar("-spider", "end_a:rbe3,end_b:rbe3", "-pointmass", "end_b", "-pointmass_end_b_m", m, "-pointmass_end_b_inertia", "0.1,0.2,0.3,0,0,0",
                     "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", 6, "-invariants", "rigid"), ranks=np_)
    mb, cb_, dims = RHO * 1.0 * 0.1 * 0.05, np.array([0.5, 0.05, 0.025]), np.array([1.0, 0.1, 0.05])
    xs = np.array([1.0, 0.05, 0.025])
    c.close("RBE3 + point mass: I1", float(res["/invariants/I1"][0]), mb + m, rtol=1e-12, why="rho V + m")
    c.less("RBE3 + point mass: I2 vs rho V c + m x_s", float(np.max(np.abs(res["/invariants/I2"] - (mb * cb_ + m * xs)))) / (mb + m), 1e-12)

    def about_origin(mass, x, Jc):
        return Jc + mass * (x @ x * np.eye(3) - np.outer(x, x))
    Jbox = mb / 12 * np.diag([dims[1] ** 2 + dims[2] ** 2, dims[0] ** 2 + dims[2] ** 2, dims[0] ** 2 + dims[1] ** 2])
    I7 = about_origin(mb, cb_, Jbox) + about_origin(m, xs, J)
    c.less("RBE3 + point mass: I7 vs the box's and the point's inertia about the origin", float(np.max(np.abs(res["/invariants/I7"] - I7)) / np.max(np.abs(I7))), 1e-12)
    c.equal("RBE3 + point mass: rigid modes", res.attrs["/modes"]["rigid_modes"], 6)


def main():
    args = fr.parse_args()
    c = fr.Checks(f"RBE3 spiders: no added stiffness, reference = weighted rigid fit, Craig-Bampton/Chang, {args.np} rank(s)")
    fe_plate = test_no_stiffening(c, args.np)
    test_craig_bampton(c, args.np)
    test_plate_interface(c, args.np, fe_plate)
    test_point_mass(c, args.np)
    c.finish()


if __name__ == "__main__":
    main()
