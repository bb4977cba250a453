#!/usr/bin/env python3
"""Plot mode shapes of a flexcms result file (HDF5) to a PNG.

    python3 scripts/plot_mode.py FILE.h5 --mode N [--mode M ...] [--out PNG] [--scale S]
                                 [--view 3d|xy|xz|yz|ELEV,AZIM] [--cols C] [--dpi D]

N is the 1-based mode number of the summary table (/modes row N-1). One panel per --mode.
Solid (and mixed) models: the undeformed model in light grey, the model displaced by S times the
mode's translations coloured by the displacement magnitude, boundary (interface) nodes marked
black; drawn as the edges of the outer element faces when the mesh file (the file's `mesh`
attribute, or --mesh; MSH 4.1, ASCII or binary) can be read, else as nodes; --view picks a 3-D view
(default, or ELEV,AZIM in degrees) or a 2-D projection.
Beam models (every node on one straight line): line plots of the translations (solid) and
rotations (dashed, right axis) against the position along the axis, with the deformed axis
(undeformed in grey) in the plane of the largest transverse translation.
The title of each panel: mode number, kind (/modes/kind) and natural frequency (/modes/frequency).
--scale: deformation scale factor (default: the largest displacement drawn as 10 % of the
model's size). --out: default FILE_modeN[_M...].png next to FILE. Uses matplotlib's Agg backend
(no display needed), numpy and h5py.
"""
import argparse
import os
import sys


def _imports():
    try:
        import h5py  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        py = "/usr/bin/python3"  # Debian's python3-h5py/numpy/matplotlib belong to it
        if os.path.exists(py) and os.path.realpath(py) != os.path.realpath(sys.executable):
            os.execv(py, [py] + sys.argv)
        sys.exit("plot_mode.py: needs numpy, h5py and matplotlib (use /usr/bin/python3)")


_imports()
import h5py  # noqa: E402
import numpy as np  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COMP = ["ux", "uy", "uz", "rx", "ry", "rz"]


def _str(a):
    return [s.decode() if isinstance(s, bytes) else str(s) for s in a]


class Model:
    """The mesh, DOF table and modes of one result file."""

    def __init__(self, path):
        with h5py.File(path, "r") as f:
            for need in ("/mesh/coordinates", "/mesh/node_ids", "/dofs/node", "/dofs/component", "/modes/shapes"):
                if need not in f:
                    raise SystemExit(f"plot_mode.py: {path}: no dataset {need} (not a flexcms result file?)")
            self.xyz = f["/mesh/coordinates"][()]
            self.ids = f["/mesh/node_ids"][()]
            self.dnode = f["/dofs/node"][()]
            self.dcomp = f["/dofs/component"][()]
            self.bnd = f["/dofs/boundary"][()] if "/dofs/boundary" in f else np.zeros(len(self.dnode), int)
            self.shapes = f["/modes/shapes"]
            self.nmodes = self.shapes.shape[0]
            self.freq = f["/modes/frequency"][()] if "/modes/frequency" in f else np.full(self.nmodes, np.nan)
            self.kind = _str(f["/modes/kind"][()]) if "/modes/kind" in f else ["?"] * self.nmodes
            self.method = f.attrs.get("method", b"?")
            self.method = self.method.decode() if isinstance(self.method, bytes) else str(self.method)
            m = f.attrs.get("mesh", b"")
            self.mesh = m.decode() if isinstance(m, bytes) else str(m)
            self._shapes = {}
            self._file = path
        row = {int(t): i for i, t in enumerate(self.ids)}
        miss = [int(t) for t in np.unique(self.dnode) if int(t) not in row]
        if miss:
            raise SystemExit(f"plot_mode.py: {path}: /dofs/node refers to node {miss[0]} not in /mesh/node_ids")
        self.drow = np.array([row[int(t)] for t in self.dnode], dtype=np.int64)
        self.ncomp = np.zeros(len(self.ids), int)
        np.maximum.at(self.ncomp, self.drow, self.dcomp + 1)
        self.is_bnd_node = np.zeros(len(self.ids), bool)
        self.is_bnd_node[self.drow[self.bnd != 0]] = True
        c = self.xyz - self.xyz.mean(axis=0)
        sv = np.linalg.svd(c, compute_uv=False) if len(c) > 1 else np.zeros(3)
        self.size = float(np.max(np.ptp(self.xyz, axis=0))) if len(c) > 1 else 1.0
        self.is_line = bool(len(c) > 1 and np.all(self.ncomp == 6) and sv[1] <= 1e-9 * sv[0])

    def field(self, j):
        """(nnodes x 6) translations and rotations of mode j (0-based); zeros where absent."""
        with h5py.File(self._file, "r") as f:
            s = f["/modes/shapes"][j]
        u = np.zeros((len(self.ids), 6))
        u[self.drow, self.dcomp] = s
        return u

    def title(self, j):
        f = self.freq[j]
        fs = "n/a" if not np.isfinite(f) else (f"{f:.4g} Hz" if f >= 1e-3 else f"{f:.2g} Hz")
        return f"mode {j + 1}: {self.kind[j]}, {fs}"


# corner-node faces of the solid elements (Gmsh ordering; mid-edge nodes are not needed)
_TET = [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
_HEX = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
_WEDGE = [(0, 1, 2), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)]
FACES = {4: _TET, 11: _TET, 5: _HEX, 17: _HEX, 12: _HEX, 6: _WEDGE, 18: _WEDGE}
NNODES = {1: 2, 2: 3, 3: 4, 4: 4, 5: 8, 6: 6, 7: 5, 8: 3, 9: 6, 10: 9, 11: 10, 12: 27, 13: 18, 14: 14, 15: 1,
          16: 8, 17: 20, 18: 15, 19: 13, 26: 4, 21: 10}


def _elements_ascii(text):
    """(element type, node tags) of every element of an ASCII MSH 4.1 $Elements section."""
    lines = iter(text.splitlines())
    for line in lines:
        if line.strip() != "$Elements":
            continue
        for _ in range(int(next(lines).split()[0])):
            _, _, etype, n = (int(x) for x in next(lines).split())
            rows = [next(lines).split() for _ in range(n)]
            if rows:
                yield etype, np.array(rows, dtype=np.int64)[:, 1:]
        return


def _elements_binary(raw, dsize):
    """The same for a binary MSH 4.1 file (little-endian, size_t of dsize bytes)."""
    at = raw.find(b"\n$Elements\n")
    if at < 0:
        return
    st = "<u8" if dsize == 8 else "<u4"
    o = at + len(b"\n$Elements\n")
    nblocks = int(np.frombuffer(raw, st, 1, o)[0])
    o += 4 * dsize
    for _ in range(nblocks):
        etype = int(np.frombuffer(raw, "<i4", 3, o)[2])
        n = int(np.frombuffer(raw, st, 1, o + 12)[0])
        o += 12 + dsize
        nn = NNODES[etype]
        a = np.frombuffer(raw, st, n * (1 + nn), o).reshape(n, 1 + nn).astype(np.int64)
        o += n * (1 + nn) * dsize
        yield etype, a[:, 1:]


def outer_edges(path):
    """Edges (pairs of node tags) of the element faces on the outer surface of the solid elements
    and the 2-node line (beam) elements of a MSH 4.1 file (ASCII or binary), or None (plot the
    nodes only)."""
    try:
        raw = open(path, "rb").read()
        head = raw[:raw.index(b"$EndMeshFormat")].split(b"\n")[1].split()
        if head[0] != b"4.1":
            return None
        elems = _elements_ascii(raw.decode("ascii", "replace")) if head[1] == b"0" else _elements_binary(raw, int(head[2]))
        count = {}
        for etype, conn in elems:
            if etype == 1:  # 2-node line (beam) elements: drawn as they are
                for a, b in conn[:, :2]:
                    count[("line", int(a), int(b))] = 1, [int(a), int(b)]
                continue
            for fc in FACES.get(etype, []):
                sub = conn[:, list(fc)]
                for cyc, key in zip(sub.tolist(), map(tuple, np.sort(sub, axis=1).tolist())):
                    count[key] = count.get(key, (0, None))[0] + 1, cyc
    except (OSError, ValueError, IndexError, KeyError, StopIteration):
        return None
    edges = set()
    for c, cyc in count.values():
        if c == 1:
            for a, b in zip(cyc, cyc[1:] + cyc[:1]):
                edges.add((min(a, b), max(a, b)))
    return np.array(sorted(edges), dtype=np.int64).reshape(-1, 2) if edges else None


def _axes3d_labels(ax, ext):
    from matplotlib.ticker import MaxNLocator
    for axis, name, e in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", ext):
        axis.set_major_locator(MaxNLocator(2 if e < 0.2 * np.max(ext) else 5))
        axis.set_tick_params(labelsize=7)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def _finish_plane(ax, view):
    """A planar view: axis labels, equal scales."""
    ax.set_xlabel(view[0])
    ax.set_ylabel(view[1])
    ax.set_aspect("equal", adjustable="datalim")


def _finish_3d(ax, x0, x1, view, limits):
    """A 3D view of the undeformed x0 and deformed x1: box aspect of their extent (and the axis
    limits, for collections that do not autoscale), labels, the viewing angles."""
    lo = np.minimum(x0.min(axis=0), x1.min(axis=0))
    hi = np.maximum(x0.max(axis=0), x1.max(axis=0))
    if limits:
        for setlim, l, h in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), lo, hi):
            setlim(l, h if h > l else l + 1e-12)
    ax.set_box_aspect(np.maximum(hi - lo, 0.02 * np.max(hi - lo)))
    _axes3d_labels(ax, hi - lo)
    if isinstance(view, tuple):
        ax.view_init(*view)


def _finish_panel(fig, ax, mappable, view, model, j, s):
    """Colour bar of |u| and the panel title with the deformation scale."""
    fig.colorbar(mappable, ax=ax, shrink=0.6, pad=0.1 if view in ("xy", "xz", "yz") else 0.16, label="|u| (mode shape)")
    ax.set_title(f"{model.title(j)}\n(deformation x {s:.3g})", fontsize=9)
    return ax


def auto_scale(model, u):
    umax = float(np.max(np.linalg.norm(u[:, :3], axis=1)))
    return 0.1 * model.size / umax if umax > 0 else 1.0


def parse_view(v):
    if v in ("3d", "xy", "xz", "yz"):
        return v
    try:
        elev, azim = (float(x) for x in v.split(","))
        return (elev, azim)
    except ValueError:
        raise SystemExit(f"plot_mode.py: --view {v!r}: use 3d, xy, xz, yz or ELEV,AZIM (degrees)")


def plot_solid(fig, spec, model, j, scale, view, max_points, edges):
    u = model.field(j)
    s = auto_scale(model, u) if scale is None else scale
    mag = np.linalg.norm(u[:, :3], axis=1)
    if edges is not None:
        return plot_edges(fig, spec, model, j, u, s, mag, view, edges)
    idx = np.arange(len(model.ids))
    if len(idx) > max_points:  # subsample big meshes (fixed seed), keep the boundary nodes
        rng = np.random.default_rng(0)
        keep = rng.choice(idx, max_points, replace=False)
        idx = np.union1d(keep, idx[model.is_bnd_node])
    x0 = model.xyz[idx]
    x1 = x0 + s * u[idx, :3]
    b = model.is_bnd_node[idx]
    if view in ("xy", "xz", "yz"):
        a, c = "xyz".index(view[0]), "xyz".index(view[1])
        ax = fig.add_subplot(spec)
        ax.scatter(x0[:, a], x0[:, c], s=2, c="0.85", lw=0)
        sc = ax.scatter(x1[:, a], x1[:, c], s=4, c=mag[idx], cmap="viridis", lw=0)
        if b.any():
            ax.scatter(x1[b, a], x1[b, c], s=6, c="k", marker="x", lw=0.5)
        _finish_plane(ax, view)
    else:
        ax = fig.add_subplot(spec, projection="3d")
        ax.scatter(x0[:, 0], x0[:, 1], x0[:, 2], s=1, c="0.85", lw=0, depthshade=False)
        sc = ax.scatter(x1[:, 0], x1[:, 1], x1[:, 2], s=3, c=mag[idx], cmap="viridis", lw=0, depthshade=False)
        if b.any():
            ax.scatter(x1[b, 0], x1[b, 1], x1[b, 2], s=4, c="k", lw=0, depthshade=False)
        _finish_3d(ax, x0, x1, view, limits=False)
    return _finish_panel(fig, ax, sc, view, model, j, s)


def plot_edges(fig, spec, model, j, u, s, mag, view, edges):
    from matplotlib.collections import LineCollection
    from mpl_toolkits.mplot3d.art3d import Line3DCollection
    x0 = model.xyz
    x1 = x0 + s * u[:, :3]
    e0, e1 = edges[:, 0], edges[:, 1]
    cval = 0.5 * (mag[e0] + mag[e1])
    norm = matplotlib.colors.Normalize(vmin=0, vmax=max(float(mag.max()), 1e-300))
    b = model.is_bnd_node
    if view in ("xy", "xz", "yz"):
        a, c = "xyz".index(view[0]), "xyz".index(view[1])
        ax = fig.add_subplot(spec)
        ax.add_collection(LineCollection(np.stack([x0[e0][:, [a, c]], x0[e1][:, [a, c]]], axis=1), colors="0.85", linewidths=0.5))
        lc = LineCollection(np.stack([x1[e0][:, [a, c]], x1[e1][:, [a, c]]], axis=1), cmap="viridis", norm=norm, linewidths=0.8)
        lc.set_array(cval)
        ax.add_collection(lc)
        if b.any():
            ax.scatter(x1[b, a], x1[b, c], s=5, c="k", lw=0)
        ax.autoscale()
        _finish_plane(ax, view)
    else:
        ax = fig.add_subplot(spec, projection="3d")
        ax.add_collection3d(Line3DCollection(np.stack([x0[e0], x0[e1]], axis=1), colors="0.85", linewidths=0.4))
        lc = Line3DCollection(np.stack([x1[e0], x1[e1]], axis=1), cmap="viridis", norm=norm, linewidths=0.7)
        lc.set_array(cval)
        ax.add_collection3d(lc)
        if b.any():
            ax.scatter(x1[b, 0], x1[b, 1], x1[b, 2], s=3, c="k", lw=0, depthshade=False)
        _finish_3d(ax, x0, x1, view, limits=True)
    return _finish_panel(fig, ax, lc, view, model, j, s)


def plot_line(fig, spec, model, j, scale, view):
    u = model.field(j)
    c = model.xyz - model.xyz.mean(axis=0)
    axis = np.linalg.svd(c)[2][0]
    axis = axis * np.sign(axis[np.argmax(np.abs(axis))])
    sarc = (model.xyz - model.xyz[np.argmin(model.xyz @ axis)]) @ axis
    order = np.argsort(sarc)
    sarc = sarc[order]
    u = u[order]
    ax = fig.add_subplot(spec)
    ax.axhline(0, color="0.8", lw=3, zorder=0)
    ax2 = ax.twinx()
    tmax = max(float(np.max(np.abs(u[:, :3]))), 1e-300)
    rmax = max(float(np.max(np.abs(u[:, 3:]))), 1e-300)
    colors = ["C0", "C1", "C2"]
    for k in range(3):
        if np.max(np.abs(u[:, k])) > 1e-6 * tmax:
            ax.plot(sarc, u[:, k], "-", color=colors[k], label=COMP[k])
        if np.max(np.abs(u[:, 3 + k])) > 1e-6 * rmax:
            ax2.plot(sarc, u[:, 3 + k], "--", color=colors[k], label=COMP[3 + k])
    ax.set_xlabel("position along the beam axis")
    ax.set_ylabel("translation")
    ax2.set_ylabel("rotation [rad] (dashed)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    if h1 or h2:
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="best")
    for a in (ax, ax2):  # zero at the same height on both axes
        lim = np.max(np.abs(a.get_ylim()))
        a.set_ylim(-1.1 * lim, 1.1 * lim)
    ax.set_title(model.title(j), fontsize=9)
    return ax


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", help="flexcms result file (HDF5)")
    ap.add_argument("--mode", type=int, action="append", required=True, help="1-based mode number (repeatable)")
    ap.add_argument("--out", help="PNG file (default FILE_modeN.png)")
    ap.add_argument("--scale", type=float, help="deformation scale (solids; default: max displacement = 10%% of the model size)")
    ap.add_argument("--view", default="3d", help="3d (default), xy, xz, yz or ELEV,AZIM")
    ap.add_argument("--cols", type=int, default=0, help="panels per row (default: up to 2)")
    ap.add_argument("--dpi", type=int, default=110)
    ap.add_argument("--max-points", type=int, default=200000, help="subsample solid meshes above this many nodes")
    ap.add_argument("--title", help="figure title")
    ap.add_argument("--mesh", help="the run's mesh file (default: the file's mesh attribute) for the element edges")
    ap.add_argument("--points", action="store_true", help="solids: plot the nodes, not the element edges")
    a = ap.parse_args(argv)
    if not os.path.exists(a.file):
        raise SystemExit(f"plot_mode.py: {a.file}: no such file")
    view = parse_view(a.view)
    try:
        model = Model(a.file)
    except OSError as e:
        raise SystemExit(f"plot_mode.py: {a.file}: cannot read as HDF5 ({e})")
    for m in a.mode:
        if not 1 <= m <= model.nmodes:
            raise SystemExit(f"plot_mode.py: --mode {m}: the file has modes 1..{model.nmodes}")
    edges = None
    if not model.is_line and not a.points:
        mpath = a.mesh or model.mesh
        if mpath and not os.path.isabs(mpath) and not os.path.exists(mpath):
            mpath = os.path.join(os.path.dirname(os.path.abspath(a.file)), mpath)
        edges = outer_edges(mpath) if mpath and os.path.exists(mpath) else None
        if edges is not None:
            known = np.isin(edges, model.ids).all(axis=1)
            row = {int(t): i for i, t in enumerate(model.ids)}
            edges = np.vectorize(row.get)(edges[known]) if known.any() else None
        if edges is None:
            print(f"plot_mode.py: no readable mesh file for the element edges ({mpath or 'none'}): plotting nodes")
    n = len(a.mode)
    cols = a.cols or min(n, 2)
    rows = (n + cols - 1) // cols
    w, h = (5.2, 3.4) if model.is_line else (5.6, 4.4)
    fig = plt.figure(figsize=(w * cols, h * rows + (0.4 if a.title else 0)))
    gs = fig.add_gridspec(rows, cols)
    for i, m in enumerate(a.mode):
        spec = gs[i // cols, i % cols]
        if model.is_line:
            plot_line(fig, spec, model, m - 1, a.scale, view)
        else:
            plot_solid(fig, spec, model, m - 1, a.scale, view, a.max_points, edges)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    out = a.out or os.path.splitext(a.file)[0] + "_mode" + "_".join(str(m) for m in a.mode) + ".png"
    fig.savefig(out, dpi=a.dpi)
    plt.close(fig)
    print(f"plot_mode.py: wrote {out} ({', '.join(model.title(m - 1) for m in a.mode)})")
    return out


if __name__ == "__main__":
    main()
