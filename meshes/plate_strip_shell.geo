// Plate strip 1 x 0.1 in the plane z = 0, structured 40 x 4 4-node quadrangles (flat shells).
// Groups: surface "strip", its short edges "root" (x = 0) and "tip" (x = 1).
// gmsh -2 -format msh41 plate_strip_shell.geo -o plate_strip_shell.msh
Point(1) = {0, 0, 0};
Point(2) = {1, 0, 0};
Point(3) = {1, 0.1, 0};
Point(4) = {0, 0.1, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 41;
Transfinite Curve{2, 4} = 5;
Transfinite Surface{1};
Recombine Surface{1};
Physical Surface("strip") = {1};
Physical Curve("root") = {4};
Physical Curve("tip") = {2};
Mesh.ElementOrder = 1;
