// Near-mechanism: two unit cubes joined by one thin ligament, a bar 0.1 x 0.1 x 1 along x
// (cross-section 1/100 of the cubes' faces), fused into one part; tet10.
// gmsh -3 -format msh41 ligament_tet10.geo -o ligament_tet10.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0.45, 0.45, 1, 0.1, 0.1};
Box(3) = {2, 0, 0, 1, 1, 1};
BooleanUnion{ Volume{1}; Delete; }{ Volume{2}; Volume{3}; Delete; }
Physical Volume("part") = {Volume{:}};
eps = 1e-6;
Physical Surface("end_a") = {Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 1 + eps}};
Mesh.CharacteristicLengthMax = 0.35;
Field[1] = Box;
Field[1].VIn = 0.05; Field[1].VOut = 0.35;
Field[1].XMin = 0.95; Field[1].XMax = 2.05; Field[1].YMin = 0.4; Field[1].YMax = 0.6;
Field[1].ZMin = 0.4; Field[1].ZMax = 0.6; Field[1].Thickness = 0.3;
Background Field = 1;
Mesh.CharacteristicLengthExtendFromBoundary = 0;
Mesh.ElementOrder = 2;
Mesh.RandomSeed = 1;
