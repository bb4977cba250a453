#!/usr/bin/env python3
"""Bad input fails cleanly: a clear message naming the culprit, the documented exit code, no
output file left behind, and an earlier good result file untouched."""
import hashlib
import os
import subprocess
import sys
import tempfile
import time

import flexcms_run

EXE = os.environ.get("FLEXCMS", "flexcms")
MESHES = os.environ.get("FLEXCMS_MESHES", os.path.join(os.path.dirname(__file__), "..", "meshes"))
NP = int(sys.argv[sys.argv.index("--np") + 1]) if "--np" in sys.argv else 1
MAT = ["-material_E", "2e11", "-material_nu", "0.3", "-material_rho", "7850"]
BAR = os.path.join(MESHES, "bar_tet10.msh")
CANT = os.path.join(MESHES, "cantilever_hex20.msh")
# spider_groups: block with faces xmin, xmax, the edge xmax_edge (nodes also in xmax) and the
# point "far" outside every element (a group without a node of the model)
SPG = os.path.join(MESHES, "spider_groups.msh")
BEAM = os.path.join(MESHES, "beam_line.msh")
MISSING = os.path.join(MESHES, "no_such_mesh.msh")
SEC = ["-beam_beam_A", "1e-4", "-beam_beam_Iy", "1e-9", "-beam_beam_Iz", "1e-9", "-beam_beam_J", "2e-9"]
failures = []


def run(args, out):
    cmd = ["mpiexec", "--oversubscribe", "-n", str(NP), EXE, "-cms_progress", "0", "-output", out] + args
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=flexcms_run.mpi_env(NP))
    return p.returncode, p.stdout, p.stderr


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def case(name, args, code, needle, tmp, good, early=False):
    """early: the error must come before the mesh is read, i.e. before any expensive work: the
    mesh file is replaced by one that does not exist, and still the option is named (and with
    progress on, no factorization line is on stderr)."""
    out = os.path.join(tmp, "result.h5")
    before = digest(out) if os.path.exists(out) else None
    if early:
        args = [MISSING if i and args[i - 1] == "-mesh" else a for i, a in enumerate(args)] + ["-cms_progress", "1"]
    t0 = time.time()
    rc, so, se = run(args, out)
    dt = time.time() - t0
    leftovers = [f for f in os.listdir(tmp) if ".tmp." in f]
    ok = rc == code and needle.lower() in se.lower() and not leftovers
    if early and "factorization of" in se:
        ok = False
        se += "\n[the error came after the factorization]"
    if before is not None and digest(out) != before:
        ok = False
        se += "\n[previous good result file was modified]"
    print(f"{'ok  ' if ok else 'FAIL'} {name}: exit {rc} (want {code}), message contains {needle!r}: {needle.lower() in se.lower()}, leftovers {leftovers} ({dt:.1f} s)")
    if not ok:
        print("   stderr:", se.strip().replace("\n", "\n   ")[:2000])
        failures.append(name)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "result.h5")
        # a good result first: every failing case below must leave it untouched
        rc, so, se = run(["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "4"] + MAT, out)
        assert rc == 0 and os.path.exists(out), f"good run failed: {rc}\n{se}"
        bad_mesh = os.path.join(tmp, "truncated.msh")
        with open(BAR, "rb") as f:
            data = f.read()
        with open(bad_mesh, "wb") as f:
            f.write(data[: len(data) // 2])
        bad_yml = os.path.join(tmp, "bad.yml")
        with open(bad_yml, "w") as f:
            f.write("cms:\n  nmodes: four\n")
        broken_yml = os.path.join(tmp, "broken.yml")  # an unclosed flow sequence: a YAML syntax error
        with open(broken_yml, "w") as f:
            f.write("cms:\n  method: modal\n  nmodes: [3\n")
        plain_opts = os.path.join(tmp, "job.opts")  # a plain options file with a line PETSc refuses,
        with open(plain_opts, "w") as f:  # after a line longer than the checker's read buffer (not two lines)
            f.write("# comment\n-cms_method modal # trailing comment\n-cms_disable " + "1," * 2500 + "1\ncms_nmodes 3\n")
        tab_yml = os.path.join(tmp, "tab.yaml")  # a tab in the indentation
        with open(tab_yml, "w") as f:
            f.write("cms:\n\tnmodes: 3\n")
        cases = [
            ("missing mesh file", ["-mesh", os.path.join(tmp, "nope.msh")] + MAT, 2, "nope.msh"),
            ("no -mesh", MAT, 2, "-mesh"),
            ("truncated mesh", ["-mesh", bad_mesh, "-interface", "end_a"] + MAT, 2, "truncated.msh"),
            ("unknown -fix group", ["-mesh", CANT, "-fix", "rooot", "-cms_method", "modal"] + MAT, 2, "rooot"),
            ("unknown -interface group", ["-mesh", BAR, "-interface", "end_c"] + MAT, 2, "end_c"),
            ("bad -fix component", ["-mesh", CANT, "-fix", "root:xq", "-cms_method", "modal"] + MAT, 2, "unknown component"),
            ("negative E", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_E", "-2e11", "-material_nu", "0.3", "-material_rho", "7850"], 2, "Young"),
            ("zero density", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_E", "2e11", "-material_nu", "0.3", "-material_rho", "0"], 2, "density"),
            ("nu = 0.5", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_E", "2e11", "-material_nu", "0.5", "-material_rho", "7850"], 2, "Poisson"),
            ("missing density", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_E", "2e11", "-material_nu", "0.3"], 2, "density rho not given"),
            ("missing Young's modulus", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_rho", "7850", "-material_nu", "0.3"], 2, "Young's modulus E not given (set -material_E"),
            ("infinite -cms_fmax", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_fmax", "inf"] + MAT, 2, "-cms_fmax inf"),
            ("bad group material", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-material_bar_E", "0"] + MAT, 2, "bar"),
            ("unknown method", ["-mesh", CANT, "-cms_method", "guyan"] + MAT, 2, "guyan"),
            ("cb without interface", ["-mesh", BAR, "-cms_method", "cb"] + MAT, 2, "-interface"),
            ("modes fail the residual tolerance", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "4", "-cms_residual_tol", "1e-15"] + MAT, 3, "residual tolerance"),
            ("negative -cms_fmax", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_fmax", "-5"] + MAT, 2, "-cms_fmax"),
            ("MBDyn file without shapes", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-output_mbdyn", os.path.join(tmp, "x.fem"), "-output_shapes", "false"] + MAT, 2, "-output_shapes"),
            ("cc without interface", ["-mesh", BAR, "-cms_method", "cc"] + MAT, 2, "-interface"),
            ("cc more modes than DOF", ["-mesh", CANT, "-fix", "root", "-interface", "tip", "-cms_method", "cc", "-cms_nmodes", "100000"] + MAT, 2, "100000"),
            ("cc interface on fixed DOF", ["-mesh", CANT, "-fix", "root", "-interface", "root", "-cms_method", "cc"] + MAT, 2, "root"),
            ("interface on fixed DOF", ["-mesh", CANT, "-fix", "root", "-interface", "root"] + MAT, 2, "root"),
            ("more modes than DOF", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "100000"] + MAT, 2, "100000"),
            ("negative mode count", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "-3"] + MAT, 2, "-3"),
            ("misspelled option", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodse", "4"] + MAT, 2, "unknown option -cms_nmodse 4 (did you mean -cms_nmodes?)"),
            ("misspelled eigensolver option", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-free_eps_tl", "1e-9"] + MAT, 2, "unknown option -free_eps_tl 1e-9 (did you mean -free_eps_tol?)"),
            ("an option of another method", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_cc_refactor", "0"] + MAT, 2, "unknown option -cms_cc_refactor 0"),
            # option values of the wrong type: PETSc names the value only; flexcms names the option
            ("non-integer option value", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2.5"] + MAT, 2, "option -cms_nmodes 2.5: not an integer"),
            ("non-numeric option value", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_modal_shift_rel", "x1"] + MAT, 2, "option -cms_modal_shift_rel x1: not a number"),
            ("non-boolean option value", ["-mesh", BAR, "-interface", "end_a", "-cms_method", "cc", "-cms_cc_refactor", "maybe"] + MAT, 2, "option -cms_cc_refactor maybe: not a boolean"),
            ("non-boolean -cms_spmm_node_blocks", ["-mesh", BAR, "-interface", "end_a", "-cms_spmm_node_blocks", "sometimes"] + MAT, 2, "option -cms_spmm_node_blocks sometimes: not a boolean"),
            # integers as written: PETSc's conversion wraps past the range of PetscInt
            ("integer past PetscInt", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "4294967304"] + MAT, 2, "option -cms_nmodes 4294967304: out of range"),
            ("spider node past PetscInt", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-spider_end_a_node", "4294967397"] + MAT, 2, "option -spider_end_a_node 4294967397: out of range (1 to"),
            ("negative spider node", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-spider_end_a_node", "-1"] + MAT, 2, "option -spider_end_a_node -1: out of range (1 to"),
            ("fractional spider node", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-spider_end_a_node", "100.7"] + MAT, 2, "option -spider_end_a_node 100.7: not an integer"),
            ("four values for a point", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-spider_end_a_point", "1,2,3,4"] + MAT, 2, "-spider_end_a_point takes 3 comma-separated values, got more than 3"),
            ("NaN in a point", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-spider_end_a_point", "1,nan,3"] + MAT, 2, "-spider_end_a_point: value 2 is not a finite number"),
            ("eigensolver basis past PetscInt", ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-fixed_eps_ncv", "4294967297"] + MAT, 2, "option -fixed_eps_ncv 4294967297: out of range"),
            # options files: PETSc reads them inside its initialization (a traceback, exit 1);
            # flexcms checks them before, naming the file, and for YAML the place of the error
            ("missing options file", ["-mesh", CANT, "-options_file", os.path.join(tmp, "nojob.yml")] + MAT, 2, "-options_file " + os.path.join(tmp, "nojob.yml") + ": cannot open the options file"),
            ("YAML syntax error in an options file", ["-mesh", CANT, "-options_file", broken_yml] + MAT, 2, "broken.yml: not valid YAML: did not find expected ',' or ']' at line 4, column 1 (while parsing a flow sequence begun at line 3, column 11)"),
            ("tab in a YAML options file", ["-mesh", CANT, "-options_file", tab_yml] + MAT, 2, "tab.yaml: not valid YAML: found character that cannot start any token at line 2, column 1"),
            ("plain options file, a line without an option", ["-mesh", CANT, "-options_file", plain_opts] + MAT, 2, 'job.opts, line 4: "cms_nmodes" is not an option'),
            ("options file without a name", ["-mesh", CANT] + MAT + ["-options_file"], 2, "-options_file needs a file name"),
            ("non-integer value in an options file", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-options_file", bad_yml] + MAT, 2, "option -cms_nmodes four: not an integer"),
            # spiders
            ("spider on an unknown group", ["-mesh", BAR, "-spider", "end_c", "-interface", "end_a"] + MAT, 2, "end_c"),
            ("spider on an empty group", ["-mesh", SPG, "-spider", "far", "-interface", "far"] + MAT, 2, 'spider group "far" has no node'),
            ("overlapping spiders", ["-mesh", SPG, "-spider", "xmax,xmax_edge", "-interface", "xmax"] + MAT, 2, '"xmax" and "xmax_edge" overlap'),
            # RBE3: collinear nodes (an edge group: the reference rotation is undefined), weights
            ("rbe3 spider on collinear nodes", ["-mesh", SPG, "-spider", "xmax_edge:rbe3", "-interface", "xmax_edge"] + MAT, 2, "collinear"),
            ("rbe3 area weights without faces", ["-mesh", SPG, "-spider", "xmax_edge:rbe3", "-spider_xmax_edge_weights", "area", "-interface", "xmax_edge"] + MAT, 2, "no solid element face"),
            ("rbe3 unknown weighting", ["-mesh", BAR, "-spider", "end_a:rbe3", "-spider_end_a_weights", "volume", "-interface", "end_a"] + MAT, 2, "unknown RBE3 weighting"),
            ("rbe3 weight group outside the spider's group", ["-mesh", BAR, "-spider", "end_a:rbe3", "-spider_end_a_weights", "end_a:1,end_b:2", "-interface", "end_a"] + MAT, 2, 'of weight group "end_b" is not in the spider\'s group'),
            ("rbe3 weight groups leaving a node out", ["-mesh", SPG, "-spider", "xmax:rbe3", "-spider_xmax_weights", "xmax_edge:2", "-interface", "xmax"] + MAT, 2, "is in none of its weight groups"),
            ("rbe3 weight group without a weight", ["-mesh", BAR, "-spider", "end_a:rbe3", "-spider_end_a_weights", "end_a:1,end_a", "-interface", "end_a"] + MAT, 2, "is not group:weight"),
            ("rbe3 negative group weight", ["-mesh", BAR, "-spider", "end_a:rbe3", "-spider_end_a_weights", "end_a:-1", "-interface", "end_a"] + MAT, 2, "negative or not a finite number"),
            ("weights on an rbe2 spider", ["-mesh", BAR, "-spider", "end_a", "-spider_end_a_weights", "area", "-interface", "end_a"] + MAT, 2, "RBE3 spiders only"),
            ("rbe2 interface on a mechanism", ["-mesh", os.path.join(MESHES, "mechanism.msh"), "-spider", "face_a", "-interface", "face_a", "-cms_method", "cb", "-cms_nmodes", "4"] + MAT, 3, "mechanism"),
            ("rbe3 interface on a mechanism", ["-mesh", os.path.join(MESHES, "mechanism.msh"), "-spider", "face_a:rbe3", "-interface", "face_a", "-cms_method", "cb", "-cms_nmodes", "4"] + MAT, 3, "RBE3 constraints"),
            ("overlapping rbe3 and rbe2 spiders", ["-mesh", SPG, "-spider", "xmax:rbe3,xmax_edge", "-interface", "xmax"] + MAT, 2, '"xmax" and "xmax_edge" overlap'),
            ("unknown spider type", ["-mesh", BAR, "-spider", "end_a:rbe5", "-interface", "end_a"] + MAT, 2, "rbe5"),
            ("fix of a dependent node's group", ["-mesh", SPG, "-spider", "xmax", "-fix", "xmax_edge", "-cms_method", "modal"] + MAT, 2, '-fix group "xmax_edge"'),
            ("interface on a dependent node's group", ["-mesh", SPG, "-spider", "xmax", "-interface", "xmax_edge"] + MAT, 2, '-interface group "xmax_edge"'),
            ("spider node inside its group", ["-mesh", SPG, "-spider", "xmax", "-spider_xmax_node", "6", "-interface", "xmax"] + MAT, 2, "independent node 6 is in its own group"),
            ("spider point and node", ["-mesh", SPG, "-spider", "xmax", "-spider_xmax_node", "1", "-spider_xmax_point", "1,0,0", "-interface", "xmax"] + MAT, 2, "-spider_xmax_point or -spider_xmax_node"),
            # beams
            ("beam without section properties", ["-mesh", BEAM, "-beams", "beam", "-beam_beam_Iy", "1e-9", "-beam_beam_Iz", "1e-9", "-beam_beam_J", "2e-9", "-fix", "root", "-cms_method", "modal"] + MAT, 2, "-beam_beam_A"),
            ("beam Iy != Iz without orientation", ["-mesh", BEAM, "-beams", "beam", "-beam_beam_A", "1e-4", "-beam_beam_Iy", "2e-9", "-beam_beam_Iz", "1e-9", "-beam_beam_J", "2e-9", "-fix", "root", "-cms_method", "modal"] + MAT, 2, "-beam_beam_v"),
            ("beam orientation along the axis", ["-mesh", BEAM, "-beams", "beam"] + SEC + ["-beam_beam_v", "1,0,0", "-fix", "root", "-cms_method", "modal"] + MAT, 2, "parallel to the element axis"),
            ("beam group of 3-node lines", ["-mesh", SPG, "-beams", "xmax_edge", "-beam_xmax_edge_A", "1", "-beam_xmax_edge_Iy", "1", "-beam_xmax_edge_Iz", "1", "-beam_xmax_edge_J", "1", "-cms_method", "modal"] + MAT, 2, 'beam group "xmax_edge"'),
            # point masses
            ("point inertia on a solid node", ["-mesh", BAR, "-pointmass", "end_a", "-pointmass_end_a_m", "1", "-pointmass_end_a_inertia", "1,1,1,0,0,0", "-interface", "end_b"] + MAT, 2, 'point-mass group "end_a"'),
            ("point mass on a dependent node", ["-mesh", SPG, "-spider", "xmax", "-pointmass", "xmax_edge", "-pointmass_xmax_edge_m", "1", "-interface", "xmax"] + MAT, 2, 'point-mass group "xmax_edge"'),
            ("point mass without m", ["-mesh", BEAM, "-beams", "beam"] + SEC + ["-fix", "root", "-pointmass", "tip", "-cms_method", "modal"] + MAT, 2, "-pointmass_tip_m"),
            ("point inertia not positive", ["-mesh", BEAM, "-beams", "beam"] + SEC + ["-fix", "root", "-pointmass", "tip", "-pointmass_tip_m", "1", "-pointmass_tip_inertia", "1,1,-1,0,0,0", "-cms_method", "modal"] + MAT, 2, "positive semi-definite"),
            # nearly incompressible: the automatic shift (scaled by the bulk modulus) lies far below the
            # wanted eigenvalues and the eigensolver stalls; the message says so and names the remedy
            ("nearly incompressible, automatic shift", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "3"] + MAT + ["-material_nu", "0.4999999"], 3, "the stiffest material sets the automatic shift, look for very stiff or nearly incompressible material"),
            ("output is a directory", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-output", tmp] + MAT, 2, f"-output {tmp} is a directory"),
            ("output directory missing", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-output", os.path.join(tmp, "no", "dir", "x.h5")] + MAT, 2, "no/dir"),
            # a regular file as the directory, and directories where nothing can be created even
            # by root (access() passes them): refused before any work, not exit 4 at the write
            ("output directory is a file", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-output", os.path.join(out, "x.h5")] + MAT, 2, f"{out} is not a directory"),
            ("MBDyn file in a file", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-output_mbdyn", os.path.join(out, "x.fem")] + MAT, 2, f"-output_mbdyn {out}/x.fem: {out} is not a directory"),
            ("output in /proc", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-output", "/proc/flexcms_result.h5"] + MAT, 2, "cannot create a file in directory /proc"),
        ]
        # the eigensolver's options are checked when the run starts, before any factorization
        CB = ["-mesh", BAR, "-spider", "end_a,end_b", "-interface", "end_a,end_b", "-cms_nmodes", "4"] + MAT
        early = [
            # a viewer type PETSc cannot open fails only when the viewer is opened (after the
            # eigensolver, for its error view), as an unsupported operation
            ("a viewer option with a value that is no viewer", CB + ["-fixed_eps_error_backward", "1"], 2, "option -fixed_eps_error_backward 1: not a viewer"),
            ("library-only method", CB + ["-cms_method", "user"], 2, "-cms_method user: the raw basis of this method is given by a program"),
            ("number of modes given to the eigensolver", CB + ["-fixed_eps_nev", "5"], 2, "-fixed_eps_nev: the number of modes is set by -cms_nmodes"),
            ("unknown eigensolver", CB + ["-fixed_eps_type", "nosuchsolver"], 2, "-fixed_eps_type nosuchsolver: unknown eigensolver type (available: "),
            ("zero eigensolver block size", CB + ["-fixed_eps_blocklanczos_block_size", "0"], 2, "-fixed_eps_blocklanczos_block_size 0: must be positive"),
            ("eigensolver tolerance above 1", CB + ["-fixed_eps_tol", "2"], 2, "-fixed_eps_tol 2"),
            ("negative eigensolver restarts", CB + ["-fixed_eps_max_it", "-1"], 2, "-fixed_eps_max_it -1: must be positive"),
            ("negative eigensolver basis", CB + ["-fixed_eps_ncv", "-3"], 2, "-fixed_eps_ncv -3: must be positive"),
            ("unknown Gram-Schmidt kind", CB + ["-fixed_eps_blocklanczos_orth", "mgs"], 2, "-fixed_eps_blocklanczos_orth"),
            # SLEPc features the block solver lacks (SLEPc itself refuses them only at the solve)
            ("refined extraction with the block solver", CB + ["-fixed_eps_refined"], 2, "-fixed_eps_type blocklanczos uses Rayleigh-Ritz extraction only"),
            ("balancing with the block solver", CB + ["-fixed_eps_balance", "twoside"], 2, "-fixed_eps_balance cannot be given"),
            ("two-sided with the block solver", CB + ["-fixed_eps_two_sided"], 2, "-fixed_eps_two_sided cannot be given"),
            ("absolute convergence test with the block solver", CB + ["-fixed_eps_conv_abs"], 2, "has its own relative convergence test"),
            ("unknown SLEPc solver type", CB + ["-fixed_eps_type", "krylovschur", "-fixed_eps_type", "arnoldo"], 2, "arnoldo"),
            ("negative -cms_max_rigid", CB + ["-cms_max_rigid", "-1"], 2, "-cms_max_rigid -1 must be non-negative"),
            ("negative -cms_dependent_tol", CB + ["-cms_dependent_tol", "-1"], 2, "-cms_dependent_tol -1"),
            ("zero -cms_residual_tol", CB + ["-cms_residual_tol", "0"], 2, "-cms_residual_tol 0"),
            ("negative -cms_cc_rigid_check_tol", CB + ["-cms_method", "cc", "-cms_cc_rigid_check_tol", "-1"], 2, "-cms_cc_rigid_check_tol -1"),
            ("modal: free-mode block size", ["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-free_eps_blocklanczos_block_size", "-2"] + MAT, 2, "-free_eps_blocklanczos_block_size -2: must be positive"),
            # MUMPS' controls: MUMPS itself would order with AMD for ICNTL(7) = 99 and fail only in
            # the numeric phase for a negative ICNTL(14)
            ("MUMPS ordering out of range", CB + ["-factor_mat_mumps_icntl_7", "99"], 2, "-factor_mat_mumps_icntl_7 99: out of range"),
            ("MUMPS ordering negative", CB + ["-factor_mat_mumps_icntl_7", "-1"], 2, "-factor_mat_mumps_icntl_7 -1: out of range"),
            ("MUMPS workspace relaxation negative", CB + ["-factor_mat_mumps_icntl_14", "-5"], 2, "-factor_mat_mumps_icntl_14 -5: out of range"),
            ("MUMPS memory limit negative", CB + ["-factor_mat_mumps_icntl_23", "-1"], 2, "-factor_mat_mumps_icntl_23 -1: out of range"),
            ("MUMPS analysis kind out of range", CB + ["-factor_mat_mumps_icntl_28", "3"], 2, "-factor_mat_mumps_icntl_28 3: out of range"),
            ("MUMPS control set by the interface", CB + ["-factor_mat_mumps_icntl_20", "0"], 2, "-factor_mat_mumps_icntl_20: ICNTL(20) is set by flexcms"),
            ("MUMPS control not an integer", CB + ["-factor_mat_mumps_icntl_7", "2.5"], 2, "-factor_mat_mumps_icntl_7 2.5: an integer is expected"),
            ("flexcms' ordering through PETSc's interface", CB + ["-factor_type", "petsc", "-factor_mat_mumps_icntl_7", "1"], 2, "-factor_mat_mumps_icntl_7 1: flexcms' own ordering needs"),
            ("two orderings", CB + ["-factor_vertex_ordering", "-factor_mat_mumps_icntl_7", "4"], 2, "both choose the ordering"),
            ("Sturm-count ordering out of range", CB + ["-cms_fmax", "5000", "-sturm_mat_mumps_icntl_7", "9"], 2, "-sturm_mat_mumps_icntl_7 9: out of range"),
            ("unknown MUMPS interface", CB + ["-factor_type", "pardiso"], 2, "-factor_type pardiso: unknown factorization type"),
        ]
        # orderings this MUMPS lacks: it would fall back to PORD without a word; known after its analysis
        cases += [
            ("METIS ordering of a MUMPS without METIS", CB + ["-factor_mat_mumps_icntl_7", "5"], 2, "-factor_mat_mumps_icntl_7 5: this MUMPS is built without METIS"),
            ("SCOTCH ordering of a MUMPS without SCOTCH, PETSc's interface", CB + ["-factor_type", "petsc", "-factor_mat_mumps_icntl_7", "3"], 2, "-factor_mat_mumps_icntl_7 3: this MUMPS is built without SCOTCH"),
        ]
        if NP > 1:  # a parallel analysis needs PT-SCOTCH or ParMETIS (1 rank: MUMPS analyses sequentially)
            cases.append(("parallel MUMPS analysis without PT-SCOTCH or ParMETIS", CB + ["-factor_mat_mumps_icntl_28", "2"], 2, "-factor_mat_mumps_icntl_28 2) needs PT-SCOTCH or ParMETIS"))
        for name, args, code, needle in cases:
            case(name, args, code, needle, tmp, out)
        for name, args, code, needle in early:
            case(name, args, code, needle, tmp, out, early=True)
        cases += early
        # good options files pass the check and are read: YAML by the suffix :yaml (not part of the
        # file's name) and by -options_file_yaml, whatever the name; a plain file with comments
        good_conf = os.path.join(tmp, "job.conf")
        with open(good_conf, "w") as f:
            f.write("cms:\n  method: modal\n  nmodes: 3\nfix: root\n")
        good_plain = os.path.join(tmp, "job.txt")
        with open(good_plain, "w") as f:
            f.write("# a job\n-cms_method modal  # the method\n\n-cms_nmodes 3\n-fix root\n")
        good = (("-options_file job.conf:yaml", ["-options_file", good_conf + ":yaml"]),
                ("-options_file_yaml job.conf", ["-options_file_yaml", good_conf]),
                ("-options_file job.txt (plain)", ["-options_file", good_plain]))
        for what, extra in good:
            rc, so, se = run(["-mesh", CANT] + MAT + extra, os.path.join(tmp, "g.h5"))
            ok = rc == 0 and "raw basis 3 (3 normal)" in so
            print(f"{'ok  ' if ok else 'FAIL'} {what}: read (exit {rc}, 3 normal modes from the file: {'raw basis 3 (3 normal)' in so})")
            if not ok:
                print("   stderr:", se.strip()[:500])
                failures.append(what)
        # nu = 0.4995 runs, with a warning naming the material and the bulk-to-shear ratio (999.7)
        rc, so, se = run(["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "3"] + MAT + ["-material_nu", "0.4995"], os.path.join(tmp, "nu.h5"))
        ok = rc == 0 and 'warning: material of volume group "bar": Poisson ratio nu = 0.4995 is nearly incompressible (bulk modulus 1e+03 times' in se
        print(f"{'ok  ' if ok else 'FAIL'} nearly incompressible material warns: exit {rc}")
        if not ok:
            print("   stderr:", se.strip()[:500])
            failures.append("nearly incompressible warning")
        # a misspelled option with -cms_allow_unknown_options is a warning, and the run succeeds
        rc, so, se = run(["-mesh", CANT, "-fix", "root", "-cms_method", "modal", "-cms_nmodes", "2", "-cms_nmodse", "4", "-cms_allow_unknown_options"] + MAT, os.path.join(tmp, "w.h5"))
        ok = rc == 0 and "warning: unknown option -cms_nmodse 4 (did you mean -cms_nmodes?)" in se
        print(f"{'ok  ' if ok else 'FAIL'} misspelled option with -cms_allow_unknown_options warns: exit {rc}")
        if not ok:
            failures.append("misspelled option warning")
    print(f"{len(cases) + len(good) + 2 - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
