// beam_line along z: 1 m of 2-node beam elements from (0, 0, 0) to (0, 0, 1), 40 elements.
// Groups: curve "beam", points "root" (z=0) and "tip" (z=1). For the default orientation of a
// beam along z (local y = global y).
// gmsh -1 -format msh41 beam_line_z.geo -o beam_line_z.msh
Point(1) = {0, 0, 0};
Point(2) = {0, 0, 1};
Line(1) = {1, 2};
Transfinite Curve{1} = 41;
Physical Curve("beam") = {1};
Physical Point("root") = {1};
Physical Point("tip") = {2};
Mesh.ElementOrder = 1;
