"""Bad input of the modal stresses and strains: exit 2 with a message naming the option, before
the model is read (the mesh or matrices replaced by files that do not exist, and still the option
is the error; a model from matrices: before K and M are factored), no result file left, an earlier result untouched."""
import hashlib
import os
import subprocess
import tempfile

import flexcms_run as fr  # first: it switches to an interpreter with h5py/numpy if needed

MISSING = fr.mesh("no_such_mesh")
BASE = ["-mesh", MISSING, *fr.material(2e11, 0.3, 7850), "-fix", "root", "-cms_method", "modal", "-cms_nmodes", 4]
CASES = [
    ("stress without shapes", BASE + ["-output_stress", "-output_shapes", "false"], "-output_shapes false"),
    ("strain without shapes", BASE + ["-output_strain", "-output_shapes", "0"], "-output_strain with -output_shapes false"),
    ("unknown mode selection", BASE + ["-output_stress", "-output_stress_modes", "elastic"], "-output_stress_modes"),
    ("unknown precision", BASE + ["-output_stress", "-output_stress_precision", "half"], "-output_stress_precision"),
    ("mode selection without stresses", BASE + ["-output_stress_modes", "enabled"], "give -output_stress or -output_strain"),
    ("precision without stresses", BASE + ["-output_stress_precision", "single"], "give -output_stress or -output_strain"),
    ("unknown component", BASE + ["-output_stress", "-output_stress_components", "xx,xz"], 'unknown component "xz"'),
    ("component twice", BASE + ["-output_strain", "-output_stress_components", "xx,yy,xx"], "component xx given twice"),
    ("components without stresses", BASE + ["-output_stress_components", "xx"], "give -output_stress or -output_strain"),
    ("not a boolean", BASE + ["-output_stress", "maybe"], "-output_stress"),
    # K, M and the map of the good run (-write_matrices): the check comes before K and M are read
    ("a model from matrices", ["-matrices", "{tmp}/m/K.petsc,{tmp}/m/M.petsc", "-matrices_dofmap", "{tmp}/m/dofmap.csv",
                               "-fix_nodes", "1", "-cms_method", "modal", "-cms_nmodes", 4, "-output_stress"], "needs the elements of a mesh"),
]


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def main():
    args = fr.parse_args()
    c = fr.Checks(f"modal stresses: bad input, {args.np} rank(s)")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "result.h5")
        good = [fr.mesh("cantilever_hex20") if a == MISSING else a for a in BASE]
        cmd = [os.environ.get("MPIEXEC", "mpiexec"), "--oversubscribe", "-n", str(args.np), fr.executable(), "-cms_progress", "1", "-cms_summary", "0", "-output", out]
        p = subprocess.run(cmd + [str(a) for a in good] + ["-write_matrices", os.path.join(tmp, "m")], capture_output=True, text=True, env=fr.mpi_env(args.np))
        c.equal("a good result first", p.returncode, 0, p.stderr[-300:])
        before = digest(out)
        for name, a, needle in CASES:
            p = subprocess.run(cmd + [str(x).format(tmp=tmp) for x in a], capture_output=True, text=True, env=fr.mpi_env(args.np))
            msg = [ln for ln in p.stderr.splitlines() if "error" in ln]
            c.equal(f"{name}: exit code", p.returncode, 2, msg[0] if msg else p.stderr[-300:])
            c.true(f"{name}: the message names {needle!r}", any(needle in ln for ln in msg), msg[0] if msg else "")
            c.true(f"{name}: before the model is read and any factorization", "no_such_mesh" not in p.stderr and "factorization of" not in p.stderr)
            c.true(f"{name}: the earlier result untouched, no temporary file", digest(out) == before and not [f for f in os.listdir(tmp) if ".tmp." in f])
    c.finish()


if __name__ == "__main__":
    main()
