// NAFEMS FV2 pin-ended double cross (see fv2_cross.geo) with 16 2-node beam elements per arm.
// gmsh -1 -format msh41 fv2_cross16.geo -o fv2_cross16.msh
n = 16;
Include "fv2_cross.geo";
