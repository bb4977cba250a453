"""The benchmarks read flexcms' summary (bench/methods.py parse_summary): every figure they report
must be found in the summary of a real run and agree with the run's own HDF5 file, so a change of
the summary's wording cannot leave a benchmark table with empty or stale columns."""
import os
import sys

import numpy as np

import flexcms_run as fr

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench"))
import methods  # noqa: E402


def main():
    args = fr.parse_args()
    res = fr.run(fr.bar_cb("-cms_orthonormalize", "true"), ranks=args.np)
    s = methods.parse_summary(res.stdout)
    missing = [k for k in ("stages", "total", "numeric_factor", "dof_free", "dof_fixed", "dof_boundary", "raw_basis",
                           "final_modes", "rigid_modes", "dependent_removed", "eig_residual", "eig_restarts", "blas") if k not in s]
    assert not missing, f"summary fields the benchmarks read and did not find: {missing}\n{res.stdout}"
    nmodes = len(res["/modes/frequency"])
    ndof_free = int(np.count_nonzero(res["/dofs/equation"] >= 0))
    checks = [("final modes", s["final_modes"], nmodes),
              ("raw basis = 12 constraint + 10 normal modes", s["raw_basis"], 22),
              ("boundary DOF of two 6-DOF spiders", s["dof_boundary"], 12),
              ("free DOF (equations in /dofs)", s["dof_free"], ndof_free),
              ("rigid modes of the free bar", s["rigid_modes"], int(np.count_nonzero(np.array(res.kinds) == "rigid")))]
    for what, got, want in checks:
        print(f"{what}: parsed {got}, expected {want}")
        assert got == want, what
    for name in ("read", "assemble", "factor", "eigensolve", "write"):
        assert name in s["stages"] and s["stages"][name] >= 0, f"stage {name} not parsed: {s['stages']}"
    assert s["total"] >= max(s["stages"].values()), "total below a stage time"
    assert 0 < s["numeric_factor"] <= s["total"] and s["eig_residual"] < 1e-6
    print("ok: the benchmarks' summary parser reads every field of this run")


if __name__ == "__main__":
    main()
