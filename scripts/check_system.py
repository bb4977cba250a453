#!/usr/bin/env python3
"""How accurate is a flexcms reduced model once it is attached to the rest of the mechanism?

    python3 scripts/check_system.py part.h5 --matrices DIR [--stiffness 1e2:1e12] [--length L]
                                   [--nodes ID,ID] [--masses M,M] [--chain ID_A,ID_B] [--k 10]

part.h5 is the result file, DIR the -write_matrices directory of the same run (or of a run of the
same model and options): K and M of the full model. The reduced body is what a multibody code
loads: the modes that /modes/enabled selects, plus the rigid-body motion (its floating frame).
It is attached at the attachment nodes (--nodes, default the spider nodes, else the nodes of the
boundary DOF) to

  - ground springs on every attachment node, 6 x 6 diagonal: --stiffness on the translations
    (N/m, or the model's units), --stiffness times L^2 on the rotations; a range a:b (every decade)
    or a:b:s (every s decades) or a comma list;
  - with --masses: a point mass of each value (mass units) on every attachment node, with rotary
    inertia m (L/10)^2 about each axis (a heavy neighbour);
  - with --chain A,B: a second copy of the part whose node A is joined rigidly to node B of the
    first (the copy translated so that they coincide; free chain).

For each system: the largest relative error of the first k system frequencies (after the zero
ones: the 6 rigid-body modes of a system without ground springs, and those on springs so soft
that their frequency is below 1e-4 of the highest compared one) and the largest 1 - MAC of the system mode shapes
at the attachment nodes (rotations times L), against the full model of the same system (scipy).
Two columns each: the file's mode selection, and every mode (what disabling modes costs).
Exit 2 on bad input. Shared code: scripts/cms_system.py."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cms_system as cs  # noqa: E402  (re-runs the script under /usr/bin/python3 if h5py/scipy are missing)


def int_list(text, what, n=None):
    try:
        v = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise cs.InputError(f"{what} {text!r}: comma-separated node ids") from None
    if not v or (n is not None and len(v) != n):
        raise cs.InputError(f"{what} {text!r}: {n or 'one or more'} node ids")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result", help="flexcms result file (.h5)")
    ap.add_argument("--matrices", required=True, help="the -write_matrices directory of the model (K.petsc, M.petsc, dofmap.csv)")
    ap.add_argument("--stiffness", default="1e2:1e12:2", help="ground-spring stiffness range (default 1e2:1e12:2)")
    ap.add_argument("--length", type=float, default=None, help="L: rotational springs k L^2, rotations in the MAC times L (default: the bounding-box diagonal)")
    ap.add_argument("--nodes", default=None, help="attachment node ids (default: the spider nodes, else the boundary DOF's nodes)")
    ap.add_argument("--masses", default=None, help="point masses on the attachment nodes, e.g. 10,100")
    ap.add_argument("--chain", default=None, help="A,B: a second copy joined at its node A to node B of the first")
    ap.add_argument("--k", type=int, default=10, help="system frequencies compared (default 10)")
    ap.add_argument("--json", default=None, help="also write the numbers to this JSON file")
    a = ap.parse_args()
    try:
        h = cs.read_h5(a.result)
        K, M, dm = cs.read_matrices(a.matrices)
        nodes = int_list(a.nodes, "--nodes") if a.nodes else cs.attachment_nodes(h)
        L = a.length or cs.model_length(h)
        if L <= 0:
            raise cs.InputError(f"--length {a.length}: must be positive")
        if a.k < 1:
            raise cs.InputError(f"--k {a.k}: at least 1")
        chain = int_list(a.chain, "--chain", 2) if a.chain else None
        systems = cs.systems_for(nodes, L, cs.parse_range(a.stiffness), cs.parse_range(a.masses, "--masses") if a.masses else (), chain)
        full = cs.full_body(K, M, dm, sorted(set(nodes) | set(chain or [])), L)
        sel = cs.reduced_body(h, nodes + [n for n in (chain or []) if n not in nodes], "file", L)
        every = cs.reduced_body(h, nodes + [n for n in (chain or []) if n not in nodes], "all", L)
    except cs.InputError as e:
        print(f"check_system: error: {e}", file=sys.stderr)
        return 2
    if K.shape[0] < len(dm["equation"]):
        print(f"check_system: error: {a.matrices}: K has {K.shape[0]} rows, the DOF map {len(dm['equation'])}", file=sys.stderr)
        return 2
    info = cs.describe(h)
    cache = {}
    r_sel = cs.evaluate(sel, full, systems, a.k, cs.default_sigma(h), cache)
    r_all = cs.evaluate(every, full, systems, a.k, cs.default_sigma(h), cache)
    print(f"{a.result}: {info['method']}, {info['modes']} modes ({info['rigid']} rigid), {info['used']} used "
          f"(enabled + rigid motion), reduction {info['total_s'] if info['total_s'] is not None else '?'} s; "
          f"attachment nodes {', '.join(map(str, nodes))}; L = {L:.4g}; full model {K.shape[0]} equations")
    print()
    print(f"| system | zero modes | k | first system frequency [Hz] | max freq. error, selected | 1 - MAC, selected | max freq. error, all {info['modes']} modes | 1 - MAC, all |")
    print("|---|---|---|---|---|---|---|---|")
    for s in systems:
        x, y = r_sel[s.label], r_all[s.label]
        f1 = x["ref_hz"][0] if x["ref_hz"] else float("nan")
        print(f"| {s.label} | {x['zero_modes']} | {x['k']} | {f1:.4g} | {x['max_rel_error']:.2e} | {x['max_one_minus_mac']:.1e} | "
              f"{y['max_rel_error']:.2e} | {y['max_one_minus_mac']:.1e} |")
    print()
    print("springs: kt on the translations, kt L^2 on the rotations of every attachment node; masses: m and m (L/10)^2 rotary inertia;"
          " 'selected': the file's enabled modes; 'all': every mode (the difference is what the selection costs)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"result": a.result, "info": info, "nodes": nodes, "length": L, "selected": r_sel, "all": r_all}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
