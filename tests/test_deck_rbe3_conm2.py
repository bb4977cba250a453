#!/usr/bin/env python3
"""Nastran RBE3 with unequal weights and CONM2 with an offset mass centre, as the model
(src/mesh/deckmesh.c, src/model/attach.c, src/elements/beam.c CmsElemPointMass).

1. RBE3 on the end face of the bar (tet10, 1 x 0.1 x 0.05) with three weight groups (WT 1.0,
   3.5, and 0.5 on nodes that are also in one of the others, so that they weigh the sum) and the
   reference node off the weighted centroid: in every free mode, and in every raw Craig-Bampton
   mode with the reference node as the interface (ASET1), the reference node's motion equals the
   weighted least-squares rigid fit of the face's translations, recomputed here with numpy from
   the card's weights (q = A^-1 sum_d w_d B_d^T u_d, A = sum_d w_d B_d^T B_d); the uniform fit
   does not match (the weights act); the constraint modes' boundary values are unit vectors.
   With weight groups of components Ci 13 and 2 besides 123, the fit is the one with a weight
   per node and component (W_d = diag, A = sum_d B_d^T W_d B_d), and not the component-blind one.
2. CONM2 with an offset (X1, X2, X3 in the basic system, CID 0) on the independent node of an RBE2
   on the end face gives the free-free frequencies of the same mass without offset on the RBE2
   node moved to the mass centre (the same rigid body), to 1e-10; so does the offset given as the
   centre's basic coordinates (CID -1) and in a rotated CORD2R (offset and inertia in that
   system), and the Gmsh mesh with the equivalent -pointmass_<group>_offset. The rigid-body mass properties of the model (-invariants rigid) are the bar's plus
   the point mass at its centre: total mass, first moment and the inertia about the origin
   (parallel-axis theorem), closed forms, to 1e-12.
Run with --np 1 and --np 2."""
import os
import sys
import tempfile

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_deck_nastran import VTK_TO_NAS, CARD  # noqa: E402

E, NU, RHO = 2.1e11, 0.3, 7850.0
DIMS = np.array([1.0, 0.1, 0.05])


def card(name, fields):
    """A free-field card with continuation lines (8 fields per line after the first's 9)."""
    f = [name] + ["" if v is None else (repr(float(v)) if isinstance(v, float) else str(v)) for v in fields]
    lines = [",".join(f[:9])]
    for k in range(9, len(f), 8):
        lines.append("," + ",".join(f[k:k + 8]))
    return "\n".join(lines) + "\n"


def bar_deck():
    """The bar's GRIDs (id = meshio index + 1), CTETRAs, PSOLID/MAT1, and the solid nodes of the
    end faces x = 0 and x = 1."""
    import meshio
    mesh = meshio.read(fr.mesh("bar_tet10"))
    used = sorted({int(n) for b in mesh.cells if b.type in CARD for n in b.data.ravel()})
    text = "BEGIN BULK\n"
    for i in used:
        text += card("GRID", [i + 1, None, *[float(v) for v in mesh.points[i]]])
    eid = 0
    for b in mesh.cells:
        if b.type in CARD:
            for conn in b.data:
                eid += 1
                text += card(CARD[b.type], [eid, 1, *[int(conn[j]) + 1 for j in VTK_TO_NAS[b.type]]])
    text += card("PSOLID", [1, 1]) + card("MAT1", [1, E, None, NU, RHO])
    x = mesh.points
    end = {s: [i for i in used if abs(x[i, 0] - s) < 1e-12] for s in (0.0, 1.0)}
    return text, x, end


def fit_error(res, x_s, face_ids, w):
    """max over modes of |q_ref - fit(face motion)| / max|mode|; w per face node: a weight, or
    one per translation component (W_d = diag(w_d))."""
    sid = int(res["/spiders/node_id"][0])
    node, comp = res["/dofs/node"], res["/dofs/component"]
    idx = {(int(n), int(k)): i for i, (n, k) in enumerate(zip(node, comp))}
    ids = res["/mesh/node_ids"]
    pos = {int(t): i for i, t in enumerate(ids)}
    xyz = res["/mesh/coordinates"]
    A = np.zeros((6, 6))
    Bt = []
    for nid, wd in zip(face_ids, w):
        r = xyz[pos[nid]] - x_s
        R = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        B = np.hstack([np.eye(3), -R])
        W = np.diag(np.broadcast_to(np.asarray(wd, dtype=float), (3,)))
        A += B.T @ W @ B
        Bt.append(B.T @ W)
    cols = [[idx[(nid, k)] for k in range(3)] for nid in face_ids]
    ref = [idx[(sid, k)] for k in range(6)]
    worst = 0.0
    for phi in res["/modes/shapes"]:
        q = np.linalg.solve(A, sum(Bt[j] @ phi[cols[j]] for j in range(len(face_ids))))
        worst = max(worst, float(np.max(np.abs(phi[ref] - q)) / np.max(np.abs(phi))))
    return worst


def test_rbe3_weights(c, tmp, np_):
    text, x, end = bar_deck()
    face = end[1.0]
    heavy = [i for i in face if x[i, 1] >= 0.05 - 1e-12]
    light = [i for i in face if x[i, 1] < 0.05 - 1e-12]
    extra = [i for i in face if x[i, 2] > 0.04 - 1e-12]  # also in heavy or light: weighs the sum
    w = {i: 0.0 for i in face}
    for group, wt in ((light, 1.0), (heavy, 3.5), (extra, 0.5)):
        for i in group:
            w[i] += wt
    cw = sum(w[i] * x[i] for i in face) / sum(w.values())
    p = cw + np.array([0.1, 0.02, -0.01])  # off the weighted centroid: the full 6x6 fit
    ref = 100001
    fields = [9001, None, ref, 123456]
    for group, wt in ((light, 1.0), (heavy, 3.5), (extra, 0.5)):
        fields += [wt, 123, *[i + 1 for i in group]]
    deck = text + card("GRID", [ref, None, *[float(v) for v in p]]) + card("RBE3", fields)
    free = os.path.join(tmp, "rbe3_free.bdf")
    open(free, "w").write(deck + "ENDDATA\n")
    ids = [i + 1 for i in face]
    wv = [w[i] for i in face]
    res = fr.run(["-mesh", free, "-cms_method", "modal", "-cms_nmodes", 12], ranks=np_)
    c.true("RBE3 with weight groups: the summary's deck options name them, one per distinct weight", "rbe3:9001/w1:0.5,rbe3:9001/w2:1,rbe3:9001/w3:3.5" in res.stdout,
           res.stdout[-1500:])
    c.equal("RBE3 (unequal weights), free: rigid modes", res.attrs["/modes"]["rigid_modes"], 6, "RBE3 adds no constraint")
    c.less("RBE3 reference position vs the REFGRID", float(np.max(np.abs(res["/spiders/position"][0] - p))), 1e-14)
    err = fit_error(res, p, ids, wv)
    c.less("RBE3 (weights 1, 3.5, +0.5), all free modes: reference motion vs the weighted rigid fit (numpy)", err, 1e-10, "u_ref = A^-1 sum w B^T u")
    c.greater("the same modes vs the uniform fit (the weights act)", fit_error(res, p, ids, np.ones(len(ids))), 1e-4)
    # Craig-Bampton with the reference node as the interface: raw constraint and fixed modes
    cb = os.path.join(tmp, "rbe3_cb.bdf")
    open(cb, "w").write(deck + card("ASET1", [123456, ref]) + "ENDDATA\n")
    raw = fr.run(["-mesh", cb, "-cms_method", "cb", "-cms_nmodes", 4, "-cms_orthonormalize", 0], ranks=np_)
    c.equal("RBE3 interface: boundary DOF", int(raw.attrs["/"]["boundary_dofs"]), 6)
    bsel = np.nonzero(raw["/dofs/boundary"] == 1)[0]
    bd = raw["/reduced/boundary_dof"]
    worst = 0.0
    for k in range(len(bd)):
        unit = np.zeros(len(bsel))
        unit[list(bsel).index(bd[k])] = 1.0
        worst = max(worst, float(np.max(np.abs(raw["/modes/shapes"][k][bsel] - unit))))
    c.less("RBE3 interface: raw constraint modes' boundary values = unit vectors", worst, 1e-14)
    c.less("RBE3 interface: raw constraint and fixed modes, reference motion vs the weighted rigid fit (numpy)", fit_error(raw, p, ids, wv), 1e-10,
           "a unit reference motion is the weighted average of the face's motion")


def test_rbe3_components(c, tmp, np_):
    """Weight groups with components Ci other than 123: the nodes with z > 0.04 weigh 0.5 more in
    x and z only (C = 13), those with y < 0.05 2.0 more in y only (C = 2)."""
    text, x, end = bar_deck()
    face = end[1.0]
    top = [i for i in face if x[i, 2] > 0.04 - 1e-12]
    low = [i for i in face if x[i, 1] < 0.05 - 1e-12]
    groups = ((face, 1.0, 123), (top, 0.5, 13), (low, 2.0, 2))
    w = {i: np.zeros(3) for i in face}
    for nodes, wt, comp in groups:
        for i in nodes:
            for d in str(comp):
                w[i][int(d) - 1] += wt
    p = x[face].mean(axis=0) + np.array([0.05, -0.01, 0.02])
    ref = 100001
    fields = [9001, None, ref, 123456]
    for nodes, wt, comp in groups:
        fields += [wt, comp, *[i + 1 for i in nodes]]
    path = os.path.join(tmp, "rbe3_ci.bdf")
    open(path, "w").write(text + card("GRID", [ref, None, *[float(v) for v in p]]) + card("RBE3", fields) + card("ASET1", [123456, ref]) + "ENDDATA\n")
    ids = [i + 1 for i in face]
    res = fr.run(["-mesh", path, "-cms_method", "cb", "-cms_nmodes", 4, "-cms_orthonormalize", 0], ranks=np_)
    c.true("RBE3 with Ci 13 and 2: the deck's weight groups carry the components", "rbe3:9001/w1:0.5:xz,rbe3:9001/w2:1,rbe3:9001/w3:2:y" in res.stdout, res.stdout[-1500:])
    c.less("RBE3 with Ci 13 and 2, raw constraint and fixed modes: reference motion vs the fit with component weights (numpy)",
           fit_error(res, p, ids, [w[i] for i in face]), 1e-10, "A = sum_d B_d^T W_d B_d, W_d = diag of the node's component weights")
    c.greater("the same modes vs the fit with the components' weights summed (the components act)",
              fit_error(res, p, ids, [w[i].sum() for i in face]), 1e-4)


def conm2_fields(eid, g, cid, m, X, J):
    """CONM2 with the tensor J about the centre (I21, I31, I32 are minus its off-diagonal entries)."""
    return card("CONM2", [eid, g, cid, m, *[float(v) for v in X], None, J[0, 0], -J[1, 0], J[1, 1], -J[2, 0], -J[2, 1], J[2, 2]])


def test_conm2_offset(c, tmp, np_):
    text, x, end = bar_deck()
    face = end[1.0]
    cb_ = x[face].mean(axis=0)
    m, X = 12.0, np.array([0.3, -0.08, 0.15])
    J = np.array([[0.2, 0.01, -0.02], [0.01, 0.3, 0.03], [-0.02, 0.03, 0.25]])
    rbe2 = card("RBE2", [9001, 100001, 123456, *[i + 1 for i in face]])
    # a rotated rectangular system: origin elsewhere (offsets do not depend on it), axes Q
    th = 0.7
    Q = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, np.cos(0.4), -np.sin(0.4)], [0, np.sin(0.4), np.cos(0.4)]])
    o = np.array([0.5, -1.0, 2.0])
    cord = card("CORD2R", [7, 0, *[float(v) for v in o], *[float(v) for v in o + Q[:, 2]], *[float(v) for v in o + Q[:, 0]]])
    decks = {
        "offset, CID 0": card("GRID", [100001, None, *[float(v) for v in cb_]]) + rbe2 + conm2_fields(9002, 100001, 0, m, X, J),
        "centre, CID -1": card("GRID", [100001, None, *[float(v) for v in cb_]]) + rbe2 + conm2_fields(9002, 100001, -1, m, cb_ + X, J),
        "offset, CID 7 (CORD2R)": card("GRID", [100001, None, *[float(v) for v in cb_]]) + rbe2 + cord + conm2_fields(9002, 100001, 7, m, Q.T @ X, Q.T @ J @ Q),
        "no offset, RBE2 node at the centre": card("GRID", [100001, None, *[float(v) for v in cb_ + X]]) + rbe2 + conm2_fields(9002, 100001, 0, m, np.zeros(3), J),
    }
    runs = {}
    for name, cards in decks.items():
        path = os.path.join(tmp, "conm2_" + str(len(runs)) + ".bdf")
        open(path, "w").write(text + cards + "ENDDATA\n")
        runs[name] = fr.run(["-mesh", path, "-cms_method", "modal", "-cms_nmodes", 12, "-free_eps_tol", "1e-13", "-invariants", "rigid"], ranks=np_)
    # the same model from the Gmsh mesh with -pointmass_<group>_offset
    runs["Gmsh mesh, -pointmass_end_b_offset"] = fr.run(["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, RHO), "-spider", "end_b",
                                                         "-spider_end_b_point", ",".join(repr(float(v)) for v in cb_), "-pointmass", "end_b",
                                                         "-pointmass_end_b_m", repr(m), "-pointmass_end_b_offset", ",".join(repr(float(v)) for v in X),
                                                         "-pointmass_end_b_inertia", ",".join(repr(float(v)) for v in (J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[1, 2], J[0, 2])),
                                                         "-cms_method", "modal", "-cms_nmodes", 12, "-free_eps_tol", "1e-13", "-invariants", "rigid"], ranks=np_)
    ref = fr.elastic_frequencies(runs["no offset, RBE2 node at the centre"])
    for name in list(decks)[:3] + ["Gmsh mesh, -pointmass_end_b_offset"]:
        f = fr.elastic_frequencies(runs[name])
        c.equal(f"CONM2 {name}: elastic modes", len(f), len(ref))
        if len(f) == len(ref):
            c.less(f"CONM2 {name} vs the mass on the RBE2 node moved to its centre: max rel. frequency difference", float(np.max(np.abs(f - ref) / ref)), 1e-10,
                   "the same rigid body carries the same mass")
    # rigid-body mass properties: the bar (rho V, box centre and inertia) plus the point mass at cb + X
    mb, cbox = RHO * np.prod(DIMS), DIMS / 2
    xc = cb_ + X

    def about_origin(mass, xx, Jc):
        return Jc + mass * (xx @ xx * np.eye(3) - np.outer(xx, xx))
    Jbox = mb / 12 * np.diag([DIMS[1] ** 2 + DIMS[2] ** 2, DIMS[0] ** 2 + DIMS[2] ** 2, DIMS[0] ** 2 + DIMS[1] ** 2])
    I7 = about_origin(mb, cbox, Jbox) + about_origin(m, xc, J)
    for name in list(decks)[:3] + ["Gmsh mesh, -pointmass_end_b_offset"]:
        res = runs[name]
        c.close(f"CONM2 {name}: total mass I1", float(res["/invariants/I1"][0]), mb + m, rtol=1e-12, why="rho V + m")
        c.less(f"CONM2 {name}: first moment I2 vs rho V c_box + m x_centre", float(np.max(np.abs(res["/invariants/I2"] - (mb * cbox + m * xc)))) / (mb + m), 1e-12)
        c.less(f"CONM2 {name}: inertia about the origin I7 vs the box's and the offset mass's (parallel axes)", float(np.max(np.abs(res["/invariants/I7"] - I7)) / np.max(np.abs(I7))), 1e-12)


def main():
    args = fr.parse_args()
    c = fr.Checks(f"Nastran RBE3 weights and CONM2 offsets as the model, {args.np} rank(s)")
    with tempfile.TemporaryDirectory() as tmp:
        for f in (test_rbe3_weights, test_rbe3_components, test_conm2_offset):
            try:
                f(c, tmp, args.np)
            except fr.RunError as e:
                c.true(f"{f.__name__}: {e}", False)
    c.finish()


if __name__ == "__main__":
    main()
