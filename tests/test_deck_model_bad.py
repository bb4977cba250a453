#!/usr/bin/env python3
"""Decks the model cannot take as they stand (src/mesh/deckmesh.c): flexcms exits 2 before any
heavy work, with a message naming the file, the line and the card, and leaves no output file.
Shell sections flexcms' homogeneous isotropic Kirchhoff shell cannot take (PSHELL MID1 or MID2
blank, MID2 or MID3 other than MID1, 12I/T^3 or TS/T other than the defaults, NSM; element
offsets ZOFFS, corner thicknesses, MID4; Abaqus *SHELL SECTION offsets, layers, orientations,
composites), RBE2 with a partial CM, RBE3 with weighted components that name no translation or
REFC other than 123456, CONM2 with an offset or with inertia on a node of solid elements only,
PBAR non-structural mass, MAT1 with
inconsistent E, G, nu, an SPC in a rotated displacement system on a part of a triple, a partial
ASET on a node of solid elements, several SPC sets without a case control SPC; and -deck_spc
chooses among them."""
import os
import tempfile

import flexcms_run as fr

HEAD = ("BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nGRID,4,,0.,0.,1.\nGRID,5,,1.,1.,1.\n"
        "GRID,9,,2.,2.,2.\nPSOLID,1,1\nMAT1,1,2.1+11,,.3,7800.\nCTETRA,1,1,1,2,3,4\nCTETRA,2,1,2,3,4,5\n")
QUAD = "CQUAD4,7,2,1,2,5,3\n"
TRIA = "CTRIA3,7,2,1,2,3\n"
SHELL_INP = ("*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n*ELEMENT, TYPE=S4, ELSET=PLATE\n1, 1, 2, 3, 4\n"
             "*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7800.\n*SHELL SECTION, ELSET=PLATE, MATERIAL=STEEL\n0.01\n")
CASES = [
    ("pshell_mid2_blank.bdf", HEAD + "PSHELL,2,1,.01\n" + QUAD, "PSHELL,2", ["PSHELL 2", "MID2 is blank", "membrane without bending"]),
    ("pshell_mid1_blank.bdf", HEAD + "PSHELL,2,,.01,1\n" + QUAD, "PSHELL,2", ["PSHELL 2", "MID1 is blank"]),
    ("pshell_mid2.bdf", HEAD + "MAT1,4,7.+10,,.33,2700.\nPSHELL,2,1,.01,4\n" + QUAD, "PSHELL,2", ["PSHELL 2", "MID2 = 4 differs from MID1 = 1"]),
    ("pshell_12i.bdf", HEAD + "PSHELL,2,1,.01,1,2.\n" + QUAD, "PSHELL,2", ["PSHELL 2", "12I/T^3 = 2"]),
    ("pshell_mid3.bdf", HEAD + "MAT1,4,7.+10,,.33,2700.\nPSHELL,2,1,.01,1,,4\n" + TRIA, "PSHELL,2", ["PSHELL 2", "MID3 = 4 differs from MID1 = 1"]),
    ("pshell_tst.bdf", HEAD + "PSHELL,2,1,.01,1,,1,.5\n" + QUAD, "PSHELL,2", ["PSHELL 2", "TS/T = 0.5"]),
    ("pshell_nsm.bdf", HEAD + "PSHELL,2,1,.01,1,,,,.5\n" + QUAD, "PSHELL,2", ["PSHELL 2", "non-structural mass"]),
    ("pshell_mid4.bdf", HEAD + "PSHELL,2,1,.01,1\n,,,1\n" + QUAD, ",,,1\n", ["PSHELL", "MID4"]),
    ("cquad4_zoffs.bdf", HEAD + "PSHELL,2,1,.01,1\nCQUAD4,7,2,1,2,5,3,,.002\n", "CQUAD4,7", ["CQUAD4", "ZOFFS", "offsets are not supported"]),
    ("ctria3_ti.bdf", HEAD + "PSHELL,2,1,.01,1\nCTRIA3,7,2,1,2,3\n,,,.01,.01,.01\n", ",,,.01", ["CTRIA3", "thickness at the corners"]),
    ("shell_offset.inp", SHELL_INP.replace("MATERIAL=STEEL", "MATERIAL=STEEL, OFFSET=0.5"), "*SHELL SECTION", ["SHELL SECTION", "OFFSET=0.5", "offsets are not supported"]),
    ("shell_layers.inp", SHELL_INP + "0.010\n", "0.010\n", ["SHELL SECTION", "more than one data line"]),
    ("shell_orient.inp", SHELL_INP.replace("MATERIAL=STEEL", "MATERIAL=STEEL, ORIENTATION=OR1"), "*SHELL SECTION", ["SHELL SECTION", "ORIENTATION"]),
    ("shell_composite.inp", SHELL_INP.replace("MATERIAL=STEEL", "MATERIAL=STEEL, COMPOSITE"), "*SHELL SECTION", ["SHELL SECTION", "composite"]),
    ("shell_zero_t.inp", SHELL_INP.replace("\n0.01\n", "\n0.0\n"), "0.0\n", ["thickness 0 must be positive"]),
    ("rbe2_cm.bdf", HEAD + "RBE2,10,9,12,1,2,3\n", "RBE2,10", ["RBE2 10", "CM = 3", "dependent node"]),
    ("rbe3_c.bdf", HEAD + "RBE3,10,,9,123456,1.,123,1,2\n,2.,456,3\n", "RBE3,10", ["RBE3 10", "components 456 of node 3", "name no translation"]),
    ("rbe3_refc.bdf", HEAD + "RBE3,10,,9,123,1.,123,1,2,3\n", "RBE3,10", ["RBE3 10", "REFC = 7"]),
    ("conm2_offset.bdf", HEAD + "CONM2,11,5,,1.,.1\n", "CONM2,11", ["CONM2 11", "offset from node 5", "no rotational DOF"]),
    ("conm2_inertia.bdf", HEAD + "CONM2,11,5,,1.\n,1.,,1.,,,1.\n", "CONM2,11", ["CONM2 11", "rotary inertia", "no rotational DOF"]),
    ("conm2_free.bdf", HEAD + "CONM2,11,9,,1.\n", "CONM2,11", ["CONM2 11", "node 9 belongs to no element"]),
    ("pbar_nsm.bdf", HEAD + "PBAR,3,1,1.,1.,1.,1.,.5\nCBAR,20,3,1,9,0.,1.,0.\n", "PBAR,3", ["PBAR 3", "non-structural mass"]),
    ("mat1_incons.bdf", HEAD.replace("MAT1,1,2.1+11,,.3,7800.", "MAT1,1,2.1+11,5.+10,.3,7800."), "MAT1,1", ["material 1", "disagree"]),
    ("spc_cd.bdf", HEAD + "CORD2R,5,,0.,0.,0.,0.,0.,1.\n,0.,1.,0.\nGRID,6,,0.,0.,-1.,5\nCTETRA,3,1,1,2,3,6\nSPC1,1,12,6\n", "SPC1,1", ["node 6", "rotated displacement system", "whole triples"]),
    ("aset_part.bdf", HEAD + "ASET1,12,1\n", "ASET1", ["node 1", "boundary components 3"]),
    ("two_spc.bdf", HEAD + "SPC1,1,123,1\nSPC1,2,123,2\n", None, ["SPC sets 1, 2", "-deck_spc"]),
    ("spcadd.bdf", "SPC = 3\n" + HEAD + "SPC1,1,123,1\nSPCADD,3,1\n", None, ["SPC set 3", "SPCADD"]),
]


def line_of(text, at):
    return text[: text.find(at)].count("\n") + 1


def main():
    args = fr.parse_args()
    chk = fr.Checks(f"decks the model refuses, on {args.np} rank(s)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, text, at, frags in CASES:
            path = os.path.join(tmp, name)
            open(path, "w").write(text)
            r = fr.run(["-mesh", path, "-cms_method", "modal", "-cms_nmodes", 2], ranks=args.np, expect_rc=None, quiet=True)
            msg = r.stderr
            where = f"{name}:{line_of(text, at)}:" if at else name
            ok = r.rc == 2 and where in msg and all(f in msg for f in frags) and "/modes/frequency" not in r.data
            chk.true(f"{name}: exit 2, message names {where} and {frags}, no output", ok, "" if ok else f"exit {r.rc}: {msg[-600:]}")
        # -deck_spc chooses one of several SPC sets; 0 none
        path = os.path.join(tmp, "two_spc.bdf")
        r = fr.run(["-mesh", path, "-deck_spc", "2", "-cms_method", "modal", "-cms_nmodes", 2, "-write_matrices", os.path.join(tmp, "m")], ranks=args.np, expect_rc=None, quiet=True)
        chk.true("two_spc.bdf -deck_spc 2: runs, SPC set 2 applied (3 fixed DOF)", r.rc == 0 and "SPC set 2 (-deck_spc)" in r.stdout and "3 fixed" in r.stdout,
                 "" if r.rc == 0 else r.stdout[-800:] + r.stderr[-800:])
        # -deck_spc is for Nastran decks: refused with a Gmsh mesh and an Abaqus deck
        for mesh, what in ((fr.mesh("cube_tet10"), "gmsh"), (os.path.join(os.path.dirname(fr.mesh("bar_deck")), "bar_deck.inp"), "Abaqus")):
            extra = fr.material(2.1e11, 0.3, 7800.0) if what == "gmsh" else []
            r = fr.run(["-mesh", mesh, "-deck_spc", "1", *extra, "-cms_method", "modal", "-cms_nmodes", 2], ranks=args.np, expect_rc=None, quiet=True)
            chk.true(f"-deck_spc with a {what} mesh: exit 2 naming the option", r.rc == 2 and "-deck_spc applies to Nastran decks" in r.stderr, r.stderr[-400:])
    chk.finish()


if __name__ == "__main__":
    main()
