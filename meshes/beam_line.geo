// A straight line of 2-node beam elements: 1 m along x, 40 elements. Groups: curve "beam",
// points "root" (x=0) and "tip" (x=1).
Point(1) = {0, 0, 0};
Point(2) = {1, 0, 0};
Line(1) = {1, 2};
Transfinite Curve{1} = 41;
Physical Curve("beam") = {1};
Physical Point("root") = {1};
Physical Point("tip") = {2};
Mesh.ElementOrder = 1;
