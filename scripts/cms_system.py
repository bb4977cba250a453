"""The reduced body inside an assembly: system frequencies and attachment shapes of a flexcms
reduced model attached to springs, to a second copy of itself or to point masses, against the
full finite-element model of the same system.

A multibody code loads the reduced model as it is written (docs/user/output.md): the
M-orthonormal modes Phi with eigenvalues Lambda from /modes/*, only those that /modes/enabled
selects, and the rigid-body motion, which its floating frame supplies (the modes of kind `rigid`,
spanning the same motions). Attached at its attachment nodes, the body's generalized coordinates
q (u = Phi q) see

    K_sys = Lambda + sum_a Phi_aT K_a Phi_a,     M_sys = I + sum_a Phi_aT M_a Phi_a,

with Phi_a the 6 rows of Phi at attachment node a (translations, rotations) and K_a, M_a its 6 x 6
ground-spring stiffness and attached mass (point mass and rotary inertia about the node). Two
bodies joined rigidly at node a of one and node b of the other share the motion there,
Phi_a q_1 = Phi_b q_2, eliminated by a null-space basis. The same system built on the full K and
M of the part (flexcms -write_matrices) is the reference: the same springs and masses on the
attachment equations, the joint by merging the equations, solved by shift-invert Lanczos (scipy).

Compared: the first k system frequencies (after the zero ones) index by index, and the MAC of
the system mode shapes at the attachment nodes of every body (rotations multiplied by a length L
so that all entries are displacements; a multiple frequency's shapes against the span of the
reduced shapes of the same cluster).

Used by scripts/check_system.py (a user's own part), bench/system.py and tests/test_system.py."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import flexcms_run as fr  # noqa: E402  (first: re-runs under /usr/bin/python3 without h5py; PETSc-binary and dofmap readers)
import h5py  # noqa: E402
import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402
import scipy.sparse as sp  # noqa: E402
import scipy.sparse.linalg as spl  # noqa: E402

NCOMP = 6
NRIGID = 6  # zero-frequency modes of a system without ground springs
ZERO_RATIO = 1e-4  # a system frequency below this times the highest compared one counts as zero
CLUSTER_TOL = 1e-3  # reference frequencies closer than this (relative) form one multiple eigenvalue for the MAC


class InputError(ValueError):
    """A file or an argument that does not fit; the message names it."""


def strings(a):
    return [s.decode() if isinstance(s, bytes) else str(s) for s in a]


def dof_key(node, comp):
    return np.asarray(node, dtype=np.int64) * 8 + np.asarray(comp, dtype=np.int64)


# ---- the bodies ---------------------------------------------------------------------------------

class Body:
    """One body in generalized coordinates: K, M (dense or sparse, n x n) and, per attachment node,
    the 6 x n map from the coordinates to the node's 6 DOF (rows of components the body does not
    have are zero: a solid node's rotations, a fixed component)."""

    def __init__(self, K, M, rows, length):
        self.K, self.M, self.rows, self.length = K, M, rows, length
        self.n = K.shape[0]

    @property
    def nodes(self):
        return list(self.rows)

    def node_rows(self, node):
        if node not in self.rows:
            raise InputError(f"node {node} is not an attachment node of the model (attachment nodes: {', '.join(map(str, self.rows))})")
        return self.rows[node]


def read_h5(path):
    """The datasets of a flexcms result file that the system needs, as numpy arrays."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    want = ("/modes/eigenvalue", "/modes/frequency", "/modes/kind", "/modes/enabled", "/modes/shapes", "/dofs/node", "/dofs/component",
            "/dofs/equation", "/dofs/boundary", "/mesh/coordinates", "/mesh/node_ids", "/spiders/node_id", "/spiders/group",
            "/reduced/stiffness", "/reduced/mass", "/reduced/transformation", "/reduced/kind", "/reduced/eigenvalue", "/reduced/boundary_dof")
    d = {}
    with h5py.File(path, "r") as f:
        for k in want:
            if k in f:
                d[k] = f[k][()]
        d["attrs"] = {k: f.attrs[k] for k in f.attrs}
        d["timing"] = {k: f["/timing"].attrs[k] for k in f["/timing"].attrs} if "/timing" in f else {}
    for k in ("/modes/eigenvalue", "/modes/kind", "/modes/enabled", "/dofs/node", "/dofs/component", "/dofs/equation"):
        if k not in d:
            raise InputError(f"{path}: no dataset {k} (not a flexcms result file?)")
    if "/modes/shapes" not in d:
        raise InputError(f"{path}: no /modes/shapes (written with -output_shapes false): the attachment rows of the modes are needed")
    d["kind"] = strings(d["/modes/kind"])
    d["path"] = path
    return d


def describe(h5):
    """method, mass, run time (the /timing total, s) and mode counts of a result."""
    a = h5["attrs"]
    method = a.get("method", b"?")
    sel = selection(h5)
    return {"method": method.decode() if isinstance(method, bytes) else str(method), "mass": float(a.get("mass", float("nan"))),
            "total_s": float(h5["timing"]["total"]) if "total" in h5["timing"] else None, "modes": len(h5["kind"]),
            "rigid": int(sum(k == "rigid" for k in h5["kind"])), "used": int(len(sel))}


def attachment_nodes(h5):
    """The attachment nodes of a result: its spider nodes, else the nodes of its boundary DOF."""
    if "/spiders/node_id" in h5 and len(h5["/spiders/node_id"]):
        return [int(n) for n in h5["/spiders/node_id"]]
    b = h5.get("/dofs/boundary")
    nodes = [] if b is None else sorted({int(n) for n in h5["/dofs/node"][b == 1]})
    if not nodes:
        raise InputError(f"{h5['path']}: no spider and no boundary DOF: name the attachment nodes")
    return nodes


def spider_node(h5, group):
    """Node id of the spider of a group."""
    groups = strings(h5.get("/spiders/group", []))
    if group not in groups:
        raise InputError(f"{h5['path']}: no spider of group {group!r} (spiders: {', '.join(groups) or 'none'})")
    return int(h5["/spiders/node_id"][groups.index(group)])


def model_length(h5):
    """A length of the part: the diagonal of the bounding box of its written nodes (1 without
    coordinates)."""
    x = h5.get("/mesh/coordinates")
    if x is None or not np.all(np.isfinite(x)) or len(x) == 0:
        return 1.0
    L = float(np.linalg.norm(x.max(axis=0) - x.min(axis=0)))
    return L if L > 0 else 1.0


def _shape_rows(h5, nodes):
    """{node: 6 x ndof-column selector} as index arrays into /dofs (-1: no free DOF there)."""
    node, comp, eq = h5["/dofs/node"], h5["/dofs/component"], h5["/dofs/equation"]
    out = {}
    for nd in nodes:
        idx = -np.ones(NCOMP, dtype=np.int64)
        here = np.nonzero(node == nd)[0]
        if not len(here):
            raise InputError(f"{h5['path']}: node {nd} has no DOF in /dofs (not written? see -output_nodes)")
        for i in here:
            if eq[i] >= 0 or eq[i] == -3:
                idx[comp[i]] = i
        out[nd] = idx
    return out


def selection(h5, which="file"):
    """Indices of the modes a multibody code uses. "file": /modes/enabled plus the modes of kind
    rigid (the floating frame's rigid-body motion); "all": every mode; or an explicit list."""
    n = len(h5["kind"])
    if isinstance(which, str):
        if which == "all":
            return np.arange(n)
        if which != "file":
            raise InputError(f"selection {which!r}: file, all or a list of mode indices")
        use = (np.asarray(h5["/modes/enabled"]) == 1) | np.array([k == "rigid" for k in h5["kind"]])
        return np.nonzero(use)[0]
    return np.asarray(which, dtype=np.int64)


def reduced_body(h5, nodes=None, which="file", length=None):
    """The reduced body from /modes/*: K = Lambda, M = I on the selected modes (as orthonormalized
    by flexcms), rows from /modes/shapes at the attachment nodes."""
    if int(h5["attrs"].get("orthonormalized", 1)) != 1:
        raise InputError(f"{h5['path']}: a raw basis (-cms_orthonormalize false): a multibody code loads orthonormalized modes")
    sel = selection(h5, which)
    nodes = attachment_nodes(h5) if nodes is None else nodes
    S = h5["/modes/shapes"][sel]
    rows = {}
    for nd, idx in _shape_rows(h5, nodes).items():
        R = np.zeros((NCOMP, len(sel)))
        R[idx >= 0] = S[:, idx[idx >= 0]].T
        rows[nd] = R
    lam = np.asarray(h5["/modes/eigenvalue"], float)[sel]
    return Body(np.diag(lam), np.eye(len(sel)), rows, length or model_length(h5))


def raw_body(h5, raw_h5, nodes=None, which="file", length=None):
    """The same reduced body from the raw CMS blocks: K = Q_sT K-hat Q_s, M = Q_sT M-hat Q_s with
    Q_s the selected columns of /reduced/transformation, rows T_a Q_s with T_a the raw basis at
    the attachment node, read from raw_h5, the same model run with -cms_orthonormalize false
    (whose /modes/shapes are the raw basis T)."""
    for k in ("/reduced/stiffness", "/reduced/mass", "/reduced/transformation"):
        if k not in h5:
            raise InputError(f"{h5['path']}: no dataset {k}")
    if int(raw_h5["attrs"].get("orthonormalized", 1)) != 0:
        raise InputError(f"{raw_h5['path']}: not a raw basis (run it with -cms_orthonormalize false)")
    sel = selection(h5, which)
    Q = np.asarray(h5["/reduced/transformation"], float)[:, sel]
    Kh, Mh = np.asarray(h5["/reduced/stiffness"], float), np.asarray(h5["/reduced/mass"], float)
    if raw_h5["/modes/shapes"].shape[0] != Q.shape[0]:
        raise InputError(f"{raw_h5['path']}: {raw_h5['/modes/shapes'].shape[0]} raw vectors, /reduced/transformation of "
                         f"{h5['path']} has {Q.shape[0]} rows")
    nodes = attachment_nodes(h5) if nodes is None else nodes
    T = raw_h5["/modes/shapes"]
    rows = {}
    for nd, idx in _shape_rows(raw_h5, nodes).items():
        Ta = np.zeros((NCOMP, T.shape[0]))
        Ta[idx >= 0] = T[:, idx[idx >= 0]].T
        rows[nd] = Ta @ Q
    return Body(Q.T @ Kh @ Q, Q.T @ Mh @ Q, rows, length or model_length(h5))


def read_matrices(directory):
    """K, M (scipy CSR) and the DOF map of a -write_matrices directory."""
    for f in ("K.petsc", "M.petsc", "dofmap.csv"):
        if not os.path.exists(os.path.join(directory, f)):
            raise InputError(f"{directory}: no {f} (write it with flexcms -write_matrices {directory})")
    mats = []
    for f in ("K.petsc", "M.petsc"):
        A = fr.read_petsc_aij(os.path.join(directory, f))
        mats.append(sp.csr_matrix((A.values, A.indices, A.indptr), shape=A.shape))
    return mats[0], mats[1], fr.read_dofmap(os.path.join(directory, "dofmap.csv"))


def full_body(K, M, dofmap, nodes, length):
    """The full model as a body: its K and M, rows selecting the attachment equations. Rows
    beyond the DOF map (RBE3 multipliers) are kept: they have no mass, and the shift-invert solve
    handles the saddle point."""
    eq = {int(k): int(e) for k, e in zip(dof_key(dofmap["node"], dofmap["component"]), dofmap["equation"])}
    rows = {}
    for nd in nodes:
        R = sp.lil_matrix((NCOMP, K.shape[0]))
        found = False
        for c in range(NCOMP):
            e = eq.get(int(nd) * 8 + c)
            if e is not None:
                R[c, e] = 1.0
                found = True
        if not found:
            raise InputError(f"node {nd} has no equation in the DOF map of the matrices (another model?)")
        rows[nd] = R.tocsr()
    return Body(K.tocsr(), M.tocsr(), rows, length)


# ---- the systems --------------------------------------------------------------------------------

class System:
    """copies: bodies (copies of the part); springs, masses: [(copy, node, 6 x 6)]; joints:
    [((copy, node), (copy, node))] rigid; label: a name."""

    def __init__(self, label, copies=1, springs=(), masses=(), joints=()):
        self.label, self.copies = label, copies
        self.springs, self.masses, self.joints = list(springs), list(masses), list(joints)

    @property
    def nzero(self):
        """Zero-frequency modes: the 6 rigid-body motions without ground springs."""
        return 0 if self.springs else NRIGID


def spring_matrix(kt, length, kr=None):
    """6 x 6 diagonal ground spring: kt on the translations, kr (default kt L^2) on the rotations."""
    return np.diag([kt] * 3 + [kt * length ** 2 if kr is None else kr] * 3)


def mass_matrix(m, inertia):
    """6 x 6 mass of a point mass m with the 3 x 3 rotary inertia about the node."""
    A = np.zeros((NCOMP, NCOMP))
    A[:3, :3] = m * np.eye(3)
    A[3:, 3:] = np.asarray(inertia, float).reshape(3, 3)
    return A


def ground_springs(nodes, kt, length, label=None, kr=None):
    """A 6 x 6 ground spring (spring_matrix) on every attachment node."""
    K6 = spring_matrix(kt, length, kr)
    return System(label or f"springs {kt:.0e}", springs=[(0, nd, K6) for nd in nodes])


def heavy_neighbours(nodes, m, radius, label=None):
    """A point mass m with rotary inertia m r^2 about each axis on every attachment node."""
    A = mass_matrix(m, m * radius ** 2 * np.eye(3))
    return System(label or f"masses {m:.3g}", masses=[(0, nd, A) for nd in nodes])


def chain(node_a, node_b, label="chain"):
    """Two copies: node_b of the first joined rigidly to node_a of the second (the second copy
    translated by x_b - x_a, so that the two nodes coincide; the DOF axes are parallel)."""
    return System(label, copies=2, joints=[((0, node_b), (1, node_a))])


def _blockdiag(mats, sparse):
    return sp.block_diag(mats, format="csr") if sparse else sla.block_diag(*mats)


def _place(body, copy, node, copies, sparse):
    """The node's 6 rows in the coordinates of all copies."""
    R = body.node_rows(node)
    blocks = [R if c == copy else (sp.csr_matrix((NCOMP, body.n)) if sparse else np.zeros((NCOMP, body.n))) for c in range(copies)]
    return sp.hstack(blocks, format="csr") if sparse else np.hstack(blocks)


def assemble(body, system):
    """K, M of the system in the coordinates of its copies, before the joints; the observation
    matrix O (attachment DOF of every copy, rotations times L)."""
    sparse = sp.issparse(body.K)
    K = _blockdiag([body.K] * system.copies, sparse)
    M = _blockdiag([body.M] * system.copies, sparse)
    for c, nd, K6 in system.springs:
        R = _place(body, c, nd, system.copies, sparse)
        K = K + R.T @ (sp.csr_matrix(K6) @ R if sparse else K6 @ R)
    for c, nd, A in system.masses:
        R = _place(body, c, nd, system.copies, sparse)
        M = M + R.T @ (sp.csr_matrix(A) @ R if sparse else A @ R)
    scale = np.array([1.0] * 3 + [body.length] * 3)
    obs = [(sp.diags(scale) @ _place(body, c, nd, system.copies, sparse)) if sparse else scale[:, None] * _place(body, c, nd, system.copies, sparse)
           for c in range(system.copies) for nd in body.nodes]
    O = sp.vstack(obs, format="csr") if sparse else np.vstack(obs)
    return K, M, O


def _joint_basis_dense(body, system):
    """Null-space basis Z of the joint constraints R_a q_1 - R_b q_2 = 0 (None without joints)."""
    if not system.joints:
        return None
    C = np.vstack([_place(body, ca, na, system.copies, False) - _place(body, cb, nb, system.copies, False)
                   for (ca, na), (cb, nb) in system.joints])
    _, s, Vt = np.linalg.svd(C)
    r = int(np.sum(s > 1e-10 * max(s[0], 1e-300)))
    return Vt[r:].T


def _joint_basis_sparse(body, system):
    """The joint on the full model: the equations of the second node's DOF are those of the
    first (a 0/1 matrix T, u = T u_kept); a component only one of the two has is held at zero."""
    if not system.joints:
        return None
    n = body.n * system.copies
    target = np.arange(n)
    for (ca, na), (cb, nb) in system.joints:
        Ra, Rb = body.node_rows(na), body.node_rows(nb)
        for c in range(NCOMP):
            ea, eb = Ra[c].indices, Rb[c].indices
            ia = ca * body.n + ea[0] if len(ea) else None
            ib = cb * body.n + eb[0] if len(eb) else None
            if ia is not None and ib is not None:
                target[ib] = ia
            elif ia is not None or ib is not None:
                target[ia if ia is not None else ib] = -1
    keep = np.unique(target[target >= 0])
    col = -np.ones(n, dtype=np.int64)
    col[keep] = np.arange(len(keep))
    ok = target >= 0
    return sp.csr_matrix((np.ones(int(ok.sum())), (np.nonzero(ok)[0], col[target[ok]])), shape=(n, len(keep)))


def solve_reduced(body, system):
    """Eigenvalues (ascending) and attachment shapes (columns) of the reduced system."""
    K, M, O = assemble(body, system)
    Z = _joint_basis_dense(body, system)
    if Z is not None:
        K, M = Z.T @ K @ Z, Z.T @ M @ Z
    lam, X = sla.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    X = Z @ X if Z is not None else X
    return lam, O @ X


def solve_full(body, system, nev, sigma):
    """The nev lowest eigenvalues and their attachment shapes of the full system: shift-invert
    Lanczos about sigma < 0 (K - sigma M is then regular also for a free system)."""
    K, M, O = assemble(body, system)
    T = _joint_basis_sparse(body, system)
    if T is not None:
        K, M = (T.T @ K @ T).tocsr(), (T.T @ M @ T).tocsr()
    nev = min(nev, K.shape[0] - 2)
    lu = spl.splu((K - sigma * M).tocsc())
    op = spl.LinearOperator(K.shape, matvec=lu.solve, dtype=float)
    lam, X = spl.eigsh(K, k=nev, M=M, sigma=sigma, which="LM", OPinv=op, tol=1e-13)
    order = np.argsort(lam)
    lam, X = lam[order], X[:, order]
    X = T @ X if T is not None else X
    return lam, O @ X


def frequencies(lam):
    return np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)


def _clusters(f, tol):
    """Groups of consecutive indices of ascending f whose relative gaps are below tol."""
    groups, start = [], 0
    for i in range(1, len(f) + 1):
        if i == len(f) or f[i] - f[i - 1] > tol * max(abs(f[i]), 1e-300):
            groups.append(range(start, i))
            start = i
    return groups


def mac_subspace(A, B, f, tol=CLUSTER_TOL):
    """MAC of each reference shape B[:, i] with the reduced shapes A[:, j] of its frequency
    cluster (reference frequencies f within tol of each other: a multiple eigenvalue, whose
    shapes are any basis of their space): |P b_i|^2 / |b_i|^2, P the orthogonal projector onto
    the span of those A[:, j]; for a single mode the usual MAC (a'b)^2 / ((a'a)(b'b))."""
    mac = np.zeros(B.shape[1])
    for g in _clusters(f, tol):
        Qa, s, _ = np.linalg.svd(A[:, list(g)], full_matrices=False)
        Qa = Qa[:, s > 1e-12 * max(s[0], 1e-300)] if len(s) and s[0] > 0 else Qa[:, :0]
        for i in g:
            b = B[:, i]
            nb = float(b @ b)
            mac[i] = float(np.sum((Qa.T @ b) ** 2) / nb) if nb > 0 else 0.0
    return mac


def compare(red, full, k, nzero):
    """Errors of the reduced system (lam, shapes) against the full one, on the k system modes
    after the zero ones (nzero, and the leading reference modes below ZERO_RATIO times the
    highest compared frequency: rigid-body modes on springs too soft for their eigenvalues to
    rise above the round-off of the eigensolve): max relative frequency error (index by index),
    1 - MAC at the attachment nodes (mac_subspace), the frequencies. Fewer than k when the
    reduced system has fewer modes."""
    (lr, Xr), (lf, Xf) = red, full
    f_all = frequencies(lf)
    top = f_all[min(len(f_all), nzero + k) - 1]
    while nzero < len(f_all) and f_all[nzero] < ZERO_RATIO * top:
        nzero += 1  # springs so soft that the rigid-body modes on them are round-off: zero modes
    kk = min(k, len(lr) - nzero, len(lf) - nzero)
    fr_, ff = frequencies(lr)[nzero:nzero + kk], frequencies(lf)[nzero:nzero + kk]
    ferr = np.abs(fr_ - ff) / ff
    mac = mac_subspace(Xr[:, nzero:nzero + kk], Xf[:, nzero:nzero + kk], ff)
    return {"k": int(kk), "freq_hz": fr_.tolist(), "ref_hz": ff.tolist(), "rel_error": ferr.tolist(),
            "max_rel_error": float(ferr.max()) if kk else None, "one_minus_mac": (1 - mac).tolist(),
            "max_one_minus_mac": float(max(np.max(1 - mac), 0.0)) if kk else None,
            "zero_modes": int(nzero), "zero_hz": f_all[:nzero].tolist()}


def default_sigma(h5):
    """A shift below the spectrum: -1e-2 times the square of the lowest elastic angular frequency
    of the reduced model (the system's lowest nonzero eigenvalues are not far below it)."""
    lam = np.asarray(h5["/modes/eigenvalue"], float)
    el = lam[np.array([k != "rigid" for k in h5["kind"]])]
    el = el[el > 0]
    return -1e-2 * (float(el.min()) if len(el) else 1.0)


def clamped_reduced(body, nodes):
    """Eigenvalues of the reduced body with the attachment nodes clamped: the null space of the
    attachment rows (the limit of infinitely stiff ground springs)."""
    C = np.vstack([body.node_rows(nd) for nd in nodes])
    _, s, Vt = np.linalg.svd(C)
    Z = Vt[int(np.sum(s > 1e-10 * s[0])):].T
    return sla.eigh(Z.T @ body.K @ Z, Z.T @ body.M @ Z, eigvals_only=True)


def clamped_full(body, nodes, nev, sigma=0.0):
    """The nev lowest eigenvalues of the full model with the attachment equations removed."""
    drop = set()
    for nd in nodes:
        drop.update(int(i) for i in body.node_rows(nd).indices)
    keep = np.setdiff1d(np.arange(body.n), sorted(drop))
    K, M = body.K[keep][:, keep], body.M[keep][:, keep]
    lu = spl.splu((K - sigma * M).tocsc())
    op = spl.LinearOperator(K.shape, matvec=lu.solve, dtype=float)
    lam = spl.eigsh(K, k=nev, M=M, sigma=sigma, which="LM", OPinv=op, tol=1e-13, return_eigenvectors=False)
    return np.sort(lam)


# ---- a check ------------------------------------------------------------------------------------

def parse_range(text, what="--stiffness"):
    """a:b (every decade), a:b:s (every s decades) or a comma list of positive numbers."""
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            lo, hi = parts[0], parts[1]
            step = parts[2] if len(parts) > 2 else 1.0
            if len(parts) > 3 or lo <= 0 or hi < lo or step <= 0:
                raise ValueError
            n = int(np.floor(np.log10(hi / lo) / step + 1e-9)) + 1
            return [float(lo * 10 ** (i * step)) for i in range(n)]
        vals = [float(x) for x in text.split(",") if x.strip()]
        if not vals or min(vals) <= 0:
            raise ValueError
        return vals
    except ValueError:
        raise InputError(f"{what} {text!r}: a:b, a:b:s (decades) or a comma list of positive numbers") from None


def systems_for(nodes, length, stiffnesses, neighbour_masses=(), chain_nodes=None):
    """The systems of a check: ground springs of each stiffness on every attachment node, point
    masses of each value on every attachment node (rotary inertia m (L/10)^2), and the chain."""
    out = [ground_springs(nodes, k, length, f"springs {k:.0e}") for k in stiffnesses]
    out += [heavy_neighbours(nodes, m, 0.1 * length, f"masses {m:.3g}") for m in neighbour_masses]
    if chain_nodes:
        out.append(chain(*chain_nodes, label=f"chain (1:{chain_nodes[1]} = 2:{chain_nodes[0]})"))
    return out


def evaluate(red_body, full_body_, systems, k, sigma, full_cache=None):
    """{system label: compare(...)} of the reduced body against the full body; full_cache
    (dict) keeps the full solutions across calls."""
    out = {}
    for s in systems:
        key = s.label
        if full_cache is None or key not in full_cache:
            sol = solve_full(full_body_, s, NRIGID + k + 4, sigma)  # NRIGID: soft springs may add zero modes
            if full_cache is not None:
                full_cache[key] = sol
        else:
            sol = full_cache[key]
        out[key] = compare(solve_reduced(red_body, s), sol, k, s.nzero)
    return out
