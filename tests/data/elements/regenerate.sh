#!/usr/bin/env bash
# Regenerate the element node-order test meshes (ASCII MSH 2.2) with gmsh (4.8 used).
set -euo pipefail
cd "$(dirname "$0")"
gmsh -3 tet.geo -format msh22 -o tet4.msh
gmsh -3 tet.geo -order 2 -format msh22 -o tet10.msh
gmsh -3 hex.geo -format msh22 -o hex8.msh
gmsh -3 hex.geo -order 2 -format msh22 -o hex20.msh
gmsh -3 wedge.geo -format msh22 -o wedge6.msh
gmsh -3 curved.geo -order 2 -format msh22 -o curved_tet10.msh
gmsh -3 curved.geo -setnumber hex 1 -order 2 -format msh22 -o curved_hex20.msh
