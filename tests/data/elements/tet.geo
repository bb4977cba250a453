// One straight-sided tetrahedron in general position (flexcms element node-order test).
Point(1) = {0.1, -0.2, 0.05, 10};
Point(2) = {1.3, 0.1, -0.1, 10};
Point(3) = {0.2, 1.1, 0.15, 10};
Point(4) = {0.35, 0.25, 0.95, 10};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};
Line(4) = {1, 4}; Line(5) = {2, 4}; Line(6) = {3, 4};
Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};
Curve Loop(2) = {1, 5, -4}; Plane Surface(2) = {2};
Curve Loop(3) = {2, 6, -5}; Plane Surface(3) = {3};
Curve Loop(4) = {3, 4, -6}; Plane Surface(4) = {4};
Surface Loop(1) = {1, 2, 3, 4}; Volume(1) = {1};
Physical Volume("solid") = {1};
Mesh.MeshSizeMin = 10; Mesh.MeshSizeMax = 10;
