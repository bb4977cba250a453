"""An independent nodal stress recovery for the modal-stress tests: hex20 (serendipity) elements
of a structured, axis-aligned mesh read with meshio, the shape functions written here from their
textbook formulas (not flexcms' tables) and each element's reference coordinates of its nodes
found from the geometry (the box of the element mapped onto [-1, 1]^3), so the node order of the
file does not matter. The strain at a node of an element is the symmetric gradient of the
element's interpolated displacement at that node; the node value the plain mean over the
elements that contain it (the rule of docs/theory/stresses.md)."""
import meshio
import numpy as np


def hex20_gradients(p, ref):
    """dN_b/dxi_k at the reference point p (3,) for nodes with reference coordinates ref (20, 3)."""
    g = np.zeros((len(ref), 3))
    for b, r in enumerate(ref):
        if np.all(r != 0):  # corner: N = 1/8 prod(1 + p_k r_k) (sum_k p_k r_k - 2)
            f = 1 + p * r
            s = np.dot(p, r) - 2
            for k in range(3):
                o = [i for i in range(3) if i != k]
                g[b, k] = 0.125 * (r[k] * f[o[0]] * f[o[1]] * s + np.prod(f) * r[k])
        else:  # mid-edge, r_m = 0: N = 1/4 (1 - p_m^2) prod_{k != m} (1 + p_k r_k)
            m = int(np.nonzero(r == 0)[0][0])
            o = [i for i in range(3) if i != m]
            f = 1 + p * r
            g[b, m] = 0.25 * (-2 * p[m]) * f[o[0]] * f[o[1]]
            g[b, o[0]] = 0.25 * (1 - p[m] ** 2) * r[o[0]] * f[o[1]]
            g[b, o[1]] = 0.25 * (1 - p[m] ** 2) * f[o[0]] * r[o[1]]
    return g


class Hex20Mesh:
    def __init__(self, path):
        m = meshio.read(path)
        self.points = m.points
        self.cells = np.concatenate([c.data for c in m.cells if c.type == "hexahedron20"])
        # the physical group of every element, by name
        names = {int(v[0]): k for k, v in m.field_data.items() if int(v[1]) == 3}
        self.group = np.concatenate([[names.get(int(t), "") for t in tags] for c, tags in zip(m.cells, m.cell_data["gmsh:physical"]) if c.type == "hexahedron20"])
        self.grads = []  # per element: G[a] = dN_b/dx at node a, (20, 20, 3)
        for cell in self.cells:
            X = self.points[cell]
            lo, hi = X.min(0), X.max(0)
            t = 2 * (X - lo) / (hi - lo) - 1
            ref = np.rint(t)
            assert np.allclose(t, ref, atol=1e-9), "the element is not an axis-aligned box"
            self.grads.append(np.array([hex20_gradients(ref[a], ref) * (2 / (hi - lo)) for a in range(20)]))

    def node_index(self, ids, xyz):
        """Index into self.points of the nodes with these coordinates (checked to match)."""
        idx = np.asarray(ids) - 1
        assert np.allclose(self.points[idx], xyz, atol=1e-12), "node ids are not the point order of the file"
        return idx

    def nodal_stress(self, u, E, nu, only=None):
        """u (npoints, 3) -> (stress, strain) node averages (npoints, 6): xx yy zz xy yz zx,
        engineering shear strains. E, nu: numbers, or {group: value}; only: average over the
        elements of this group alone."""
        sig, eps, cnt = np.zeros((len(u), 6)), np.zeros((len(u), 6)), np.zeros(len(u))
        for cell, G, grp in zip(self.cells, self.grads, self.group):
            if only is not None and grp != only:
                continue
            Ee, ne = (E[grp] if isinstance(E, dict) else E), (nu[grp] if isinstance(nu, dict) else nu)
            lam, mu = Ee * ne / ((1 + ne) * (1 - 2 * ne)), Ee / (2 * (1 + ne))
            H = np.einsum("bi,abk->aik", u[cell], G)  # du_i/dx_k at each node a
            e = np.stack([H[:, 0, 0], H[:, 1, 1], H[:, 2, 2], H[:, 0, 1] + H[:, 1, 0], H[:, 1, 2] + H[:, 2, 1], H[:, 2, 0] + H[:, 0, 2]], axis=1)
            tr = e[:, :3].sum(1)
            s = np.concatenate([lam * tr[:, None] + 2 * mu * e[:, :3], mu * e[:, 3:]], axis=1)
            np.add.at(sig, cell, s)
            np.add.at(eps, cell, e)
            np.add.at(cnt, cell, 1)
        used = cnt > 0
        sig[used] /= cnt[used, None]
        eps[used] /= cnt[used, None]
        return sig, eps
