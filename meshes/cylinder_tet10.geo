// Solid cylinder, radius 0.1 m, length 0.5 m along z from z = 0, tet10 (curved second-order
// boundary). For the inertia-invariant test.
SetFactory("OpenCASCADE");
Cylinder(1) = {0, 0, 0, 0, 0, 0.5, 0.1};
Physical Volume("cyl") = {1};
Mesh.CharacteristicLengthMax = 0.05;
Mesh.ElementOrder = 2;
Mesh.HighOrderOptimize = 0;
