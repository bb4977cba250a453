"""Modal stresses across rank counts and output selections. The Craig-Bampton bar (bar_tet10,
RBE2 spiders at both ends as the interface, so the nodes eliminated by the spiders are in the
stress recovery), raw basis (-cms_orthonormalize 0), -output_stress -output_strain:
  - 1, 2 and 3 ranks, nodes matched by id: the constraint modes (static solutions, a direct solve
    each) give the same stresses to 1e-10 of the largest; the normal modes (eigenvectors, whose
    round-off depends on the partition: tests/test_parallel.py) to the level of their shapes'
    own difference, 1e-10 + 10 x the relative shape difference (a gradient of the field);
  - NaN exactly at the spider nodes (no solid element);
  - -output_nodes end_b (the face nodes as the interface): the written values are those of the
    full run at those nodes (to 1e-10: two runs differ by the factorization's rounding);
  - -output_stress_components zz,xy: those components only, the von Mises of the whole tensor;
  - -output_stress_modes enabled (orthonormal basis): only the enabled modes, each equal to its
    row of the full run; -output_stress_precision single: float32 datasets equal to the double
    ones rounded;
  - the XDMF sidecar names one von Mises attribute per mode with stresses, each a dataset of the
    file, read by ParaView's two XDMF readers (pvpython); the MBDyn export is the same file with and without stresses (numbers to 1e-9);
  - the shell fibre stresses (plate_strip_shell) on 1, 2 and 3 ranks, constraint modes, 1e-10;
  - the sums: sigma = D eps per node for a single material (the mean commutes with Hooke's law)."""
import json
import os
import shutil
import subprocess
import tempfile

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed
import h5py
import numpy as np

E, NU, RHO = 2.1e11, 0.3, 7850.0
TOL = 1e-10
BAR = ["-mesh", fr.mesh("bar_tet10"), *fr.material(E, NU, RHO), "-spider", "end_a,end_b", "-interface", "end_a,end_b",
       "-cms_method", "cb", "-cms_nmodes", 6]


def rel_diff(a, b):
    """fr.rel_diff over the finite entries, NaN (a node of no solid element) required at the same places."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not np.array_equal(np.isnan(a), np.isnan(b)):
        return np.inf
    return fr.rel_diff(np.nan_to_num(a), np.nan_to_num(b))


def by_node(res, key):
    order = np.argsort(res["/mesh/node_ids"])
    return res[key][:, order], res["/mesh/node_ids"][order]


def columns(res):
    """Raw columns in a rank-independent order: constraint columns by (node id, component)."""
    bd = res["/reduced/boundary_dof"]
    nb = len(bd)
    keys = list(zip(res["/dofs/node"][bd], res["/dofs/component"][bd]))
    perm = sorted(range(nb), key=lambda k: keys[k])
    return perm + list(range(nb, res["/modes/shapes"].shape[0])), nb


def ranks(c):
    runs = {np_: fr.run(BAR + ["-cms_orthonormalize", 0, "-output_stress", "-output_strain"], ranks=np_) for np_ in (1, 2, 3)}
    ref = runs[1]
    sref, ids = by_node(ref, "/modes/stress")
    eref, _ = by_node(ref, "/modes/strain")
    cref, nb = columns(ref)
    for np_ in (2, 3):
        r = runs[np_]
        s, ids2 = by_node(r, "/modes/stress")
        e, _ = by_node(r, "/modes/strain")
        cols, _ = columns(r)
        c.true(f"{np_} ranks: the same nodes", np.array_equal(ids, ids2))
        dc = max(rel_diff(sref[a], s[b]) for a, b in zip(cref[:nb], cols[:nb]))
        de = max(rel_diff(eref[a], e[b]) for a, b in zip(cref[:nb], cols[:nb]))
        c.less(f"{np_} vs 1 rank: constraint-mode stresses, max over modes of max|diff| / max|sigma|", dc, TOL, "static solutions")
        c.less(f"{np_} vs 1 rank: constraint-mode strains", de, TOL)
        S1, S2 = fr.shapes_sorted(ref), fr.shapes_sorted(r)
        for k in range(nb, len(cref)):
            dphi = fr.rel_diff(S1[cref[k]], S2[cols[k]])
            c.less(f"{np_} vs 1 rank: normal mode {k - nb + 1} stresses (shape difference {dphi:.1e})", rel_diff(sref[cref[k]], s[cols[k]]), TOL + 10 * dphi)
    # Hooke's law commutes with the node mean (one material)
    lam, mu = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
    eps = ref["/modes/strain"]
    tr = eps[..., :3].sum(-1, keepdims=True)
    c.less("sigma = lambda tr(eps) I + 2 mu eps at every node (the written tensors)", rel_diff(ref["/modes/stress"], np.concatenate([lam * tr + 2 * mu * eps[..., :3], mu * eps[..., 3:]], -1)), 1e-12)
    spider = ref["/mesh/attachment"] == 1
    nan = np.isnan(ref["/modes/stress"]).any(axis=(0, 2))
    c.true("NaN exactly at the spider nodes (no solid element), every other node averaged", np.array_equal(nan, spider) and np.array_equal(ref["/modes/stress_elements"] == 0, spider), f"{spider.sum()} spider nodes")


def shell_ranks(c):
    """The plate strip of shells (raw Craig-Bampton basis): the fibre stresses of the constraint
    modes on 1, 2 and 3 ranks."""
    strip = ["-mesh", fr.mesh("plate_strip_shell"), *fr.material(E, NU, RHO), "-shells", "strip", "-shell_strip_t", 0.01,
             "-fix", "root", "-interface", "tip", "-cms_method", "cb", "-cms_nmodes", 4, "-cms_orthonormalize", 0, "-output_stress"]
    runs = {np_: fr.run(strip, ranks=np_) for np_ in (1, 2, 3)}
    ref = runs[1]
    cref, nb = columns(ref)
    for np_ in (2, 3):
        cols, _ = columns(runs[np_])
        for fib in ("bottom", "mid", "top"):
            a, _ = by_node(ref, f"/modes/shell_stress_{fib}")
            b, _ = by_node(runs[np_], f"/modes/shell_stress_{fib}")
            d = max(rel_diff(a[i], b[j]) for i, j in zip(cref[:nb], cols[:nb]))
            c.less(f"shells, {np_} vs 1 rank: {fib} fibre stresses of the constraint modes", d, TOL)


def selections(c):
    # the interface nodes themselves (no spider): -output_nodes end_b writes end_b and end_a
    faces = [a for a in BAR if a != "-spider" and a != "end_a,end_b"] + ["-interface", "end_a,end_b"]
    full = fr.run(faces + ["-output_stress", "-output_strain"], ranks=2)
    sub = fr.run(faces + ["-output_stress", "-output_strain", "-output_nodes", "end_b"], ranks=2)
    pos = {n: k for k, n in enumerate(full["/mesh/node_ids"])}
    idx = [pos[n] for n in sub["/mesh/node_ids"]]
    c.true("-output_nodes end_b: fewer nodes written", 0 < len(idx) < len(pos), f"{len(idx)} of {len(pos)}")
    for key in ("/modes/stress", "/modes/strain"):
        c.less(f"-output_nodes end_b: {key} = the full run's at those nodes", rel_diff(full[key][:, idx], sub[key]), TOL, "two runs: the factorization's rounding varies between runs")
    full = fr.run(BAR + ["-output_stress", "-output_strain"], ranks=2)
    en = fr.run(BAR + ["-output_stress", "-output_stress_modes", "enabled"], ranks=2)
    enabled = np.nonzero(en["/modes/enabled"])[0]
    c.true("-output_stress_modes enabled: the enabled modes only", np.array_equal(en["/modes/stress_modes"], enabled) and len(enabled) < len(en["/modes/enabled"]), f"{len(enabled)} of {len(en['/modes/enabled'])}")
    c.less("-output_stress_modes enabled: rows equal to the full run's", rel_diff(full["/modes/stress"][enabled], en["/modes/stress"]), TOL)
    sel = fr.run(BAR + ["-output_stress", "-output_strain", "-output_stress_components", "zz,xy"], ranks=2)
    c.true("-output_stress_components zz,xy: two components, named", sel["/modes/stress"].shape[2] == 2 and sel.attrs["/modes/stress"]["components"] == "zz,xy")
    c.less("-output_stress_components zz,xy: the full run's zz and xy", rel_diff(full["/modes/stress"][..., [2, 3]], sel["/modes/stress"]), TOL)
    c.less("-output_stress_components zz,xy: von Mises still of the whole tensor", rel_diff(full["/modes/von_mises/mode_007"], sel["/modes/von_mises/mode_007"]), TOL)
    tmp = tempfile.mkdtemp(prefix="flexcms_stress_")
    out = os.path.join(tmp, "single.h5")
    cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", "2", fr.executable()] + [str(a) for a in BAR] + ["-output_stress", "-output_strain", "-output_stress_precision", "single", "-output_xdmf", "-output", out, "-cms_summary", "0", "-cms_progress", "0"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=fr.mpi_env(2))
    c.equal("single precision run: exit code", p.returncode, 0, p.stderr[-300:])
    with h5py.File(out) as f:
        c.true("single precision: float32 datasets", f["/modes/stress"].dtype == np.float32 and f["/modes/strain"].dtype == np.float32 and f["/modes/von_mises/mode_001"].dtype == np.float32)
        c.less("single precision: values = double values rounded", rel_diff(full["/modes/stress"], f["/modes/stress"][()].astype(float)), 1e-7)
        names = [f"/modes/von_mises/mode_{k + 1:03d}" for k in range(full["/modes/stress"].shape[0])]
        xmf = open(os.path.join(tmp, "single.xmf")).read()
        ok = all(f"single.h5:{n}</DataItem>" in xmf and n in f for n in names)
        c.true("XDMF: a von Mises node attribute per mode, each a dataset of the file", ok and xmf.count("von_mises_") == len(names) * (xmf.count("<Grid Name=") - (1 if "Collection" in xmf else 0)))
        k = int(np.nonzero(full["/modes/enabled"])[0][0])  # an elastic mode (the rigid ones have round-off stresses)
        vm = f[f"/modes/von_mises/mode_{k + 1:03d}"][()]
        s = full["/modes/stress"][k]
        ref = np.sqrt(0.5 * ((s[:, 0] - s[:, 1]) ** 2 + (s[:, 1] - s[:, 2]) ** 2 + (s[:, 2] - s[:, 0]) ** 2) + 3 * (s[:, 3:] ** 2).sum(1))
        c.less(f"von Mises of mode {k + 1} (elastic) from its tensor", rel_diff(ref, vm), 1e-6)
    # ParaView's own XDMF readers show the von Mises arrays (single precision: Precision 4)
    pv = shutil.which("pvpython")
    c.true("ParaView's pvpython available (bash scripts/setup.sh installs python3-paraview)", pv is not None)
    if pv:
        p = subprocess.run([pv, os.path.join(os.path.dirname(os.path.abspath(__file__)), "pv_read_von_mises.py"), os.path.join(tmp, "single.xmf"), out],
                           capture_output=True, text=True, timeout=300)
        line = [ln for ln in p.stdout.splitlines() if ln.startswith("PVJSON ")]
        c.true(f"pvpython read the .xmf (exit {p.returncode})", p.returncode == 0 and len(line) == 1, (p.stderr.strip().splitlines() or [""])[-1])
        if line:
            for reader, v in json.loads(line[0][7:]).items():
                c.true(f"ParaView {reader}: every von Mises node array, equal to the file's", v["arrays"] == v["expected"] > 0 and v["err"] <= 1e-6, f"{v['arrays']} of {v['expected']}, max rel. diff {v['err']:.1e}")
    mb = {}
    for flag in ((), ("-output_stress",)):
        d = tempfile.mkdtemp(prefix="flexcms_stress_")
        cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", "2", fr.executable()] + [str(a) for a in BAR] + list(flag) + ["-output", os.path.join(d, "o.h5"), "-output_mbdyn", os.path.join(d, "o.fem"), "-cms_summary", "0", "-cms_progress", "0"]
        p = subprocess.run(cmd, capture_output=True, text=True, env=fr.mpi_env(2))
        mb[flag] = open(os.path.join(d, "o.fem")).read() if p.returncode == 0 else None
    a, b = (mb[k].split() if mb[k] else [] for k in ((), ("-output_stress",)))
    same_text, nums = len(a) == len(b) and len(a) > 0, []
    for x, y in zip(a, b):
        try:
            nums.append((float(x), float(y)))
        except ValueError:
            same_text = same_text and x == y
    nums = np.array(nums) if nums else np.zeros((1, 2))
    c.true("MBDyn export unchanged by -output_stress: the same text", same_text, f"{len(a)} tokens")
    c.less("MBDyn export unchanged by -output_stress: numbers, max |diff| / max", fr.rel_diff(nums[:, 0], nums[:, 1]), 1e-9, "two runs: the factorization's rounding varies between runs (tests/test_parallel.py)")


def main():
    args = fr.parse_args()
    c = fr.Checks("modal stresses: rank counts, node subsets, enabled modes, precision, exports")
    ranks(c)
    shell_ranks(c)
    selections(c)
    c.finish()


if __name__ == "__main__":
    main()
