// NAFEMS FV5 deep simply-supported beam as 2-node beam elements: 10 m along x, 100 elements.
// Groups: curve "beam", points "end_a" (x=0) and "end_b" (x=10).
// gmsh -1 -format msh41 fv5_beam.geo -o fv5_beam.msh
Point(1) = {0, 0, 0};
Point(2) = {10, 0, 0};
Line(1) = {1, 2};
Transfinite Curve{1} = 101;
Physical Curve("beam") = {1};
Physical Point("end_a") = {1};
Physical Point("end_b") = {2};
Mesh.ElementOrder = 1;
