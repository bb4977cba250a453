// A straight line of 2-node beam elements: 1 m along x, 100 elements (finer than beam_line for
// the Euler-Bernoulli frequency checks). Groups: curve "beam", points "root" (x=0), "tip" (x=1).
// gmsh -1 -format msh41 beam_line100.geo -o beam_line100.msh
Point(1) = {0, 0, 0};
Point(2) = {1, 0, 0};
Line(1) = {1, 2};
Transfinite Curve{1} = 101;
Physical Curve("beam") = {1};
Physical Point("root") = {1};
Physical Point("tip") = {2};
Mesh.ElementOrder = 1;
