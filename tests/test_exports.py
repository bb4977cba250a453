#!/usr/bin/env python3
"""-write_reduced: the PETSc binary dump (Khat, Mhat, Q, Phi) equals the HDF5 result, and Phi is
M-orthonormal with the exported M (-write_matrices): two independent outputs of the same run.
With -cms_check, /modes/residual of every non-rigid mode equals ||K phi - lambda M phi|| / ||K phi||
recomputed here from the exported K, M and the written shapes and eigenvalues. For these
Craig-Bampton modes they are about 1 (measured 0.94-1.9), far above round-off: the Euclidean
residual of a Ritz vector is dominated by its small high-frequency error, which K amplifies."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from flexcms_run import mpi_env, read_petsc_mats

EXE = os.environ.get("FLEXCMS", "flexcms")
MESHES = os.environ.get("FLEXCMS_MESHES", os.path.join(os.path.dirname(__file__), "..", "meshes"))
NP = int(sys.argv[sys.argv.index("--np") + 1]) if "--np" in sys.argv else 1


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out, rd, md = os.path.join(tmp, "r.h5"), os.path.join(tmp, "red"), os.path.join(tmp, "mat")
        cmd = ["mpiexec", "--oversubscribe", "-n", str(NP), EXE, "-mesh", os.path.join(MESHES, "bar_tet10.msh"), "-material_E", "2.1e11", "-material_nu", "0.3", "-material_rho", "7850",
               "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-cms_method", "cb", "-cms_nmodes", "6", "-output", out, "-write_reduced", rd, "-write_matrices", md, "-cms_progress", "0", "-cms_check"]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=mpi_env(NP))
        assert p.returncode == 0, p.stderr
        Kh, Mh, Q, Phi = read_petsc_mats(os.path.join(rd, "reduced.petsc"), 4)
        (M,) = read_petsc_mats(os.path.join(md, "M.petsc"), 1)
        (K,) = read_petsc_mats(os.path.join(md, "K.petsc"), 1)
        h = h5py.File(out, "r")
        eq = h["/dofs/equation"][()]
        S = np.zeros((M.shape[0], Phi.shape[1]))
        S[eq[eq >= 0]] = h["/modes/shapes"][()][:, eq >= 0].T
        errs = {
            "Khat vs /reduced/stiffness": np.abs(Kh - h["/reduced/stiffness"][()]).max() / np.abs(Kh).max(),
            "Mhat vs /reduced/mass": np.abs(Mh - h["/reduced/mass"][()]).max() / np.abs(Mh).max(),
            "Q vs /reduced/transformation": np.abs(Q - h["/reduced/transformation"][()]).max() / np.abs(Q).max(),
            "Phi vs /modes/shapes": np.abs(Phi - S).max() / np.abs(S).max(),
            "Phi^T M Phi - I (exported M)": np.abs(Phi.T @ M @ Phi - np.eye(Phi.shape[1])).max(),
        }
        kinds = np.array([k.decode() for k in h["/modes/kind"][()]])
        lam = h["/modes/eigenvalue"][()]
        KP, MP = K @ Phi, M @ Phi
        res = np.linalg.norm(KP - MP * lam, axis=0) / np.linalg.norm(KP, axis=0)
        el = kinds != "rigid"
        written = h["/modes/residual"][()]
        print(f"     residuals of the {int(el.sum())} non-rigid modes: {res[el].min():.1e} to {res[el].max():.1e}")
        errs["/modes/residual vs recomputed (non-rigid, relative)"] = float(np.max(np.abs(written[el] - res[el]) / res[el]))
        fails = 0
        for k, v in errs.items():
            ok = v < (1e-10 if "I (" in k else 1e-8 if "residual" in k else 1e-12)
            fails += not ok
            print(f"{'ok  ' if ok else 'FAIL'} {k}: {v:.1e}")
    print("all checks passed" if not fails else f"{fails} checks failed")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
