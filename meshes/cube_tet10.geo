// Unit cube [0,1]^3, unstructured tet10, characteristic length 0.25.
// gmsh -3 -format msh41 cube_tet10.geo -o cube_tet10.msh           (ASCII)
// gmsh -3 -format msh41 -bin cube_tet10.geo -o cube_tet10_bin.msh  (binary)
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 1 + eps};
xmax[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, 1 + eps};
Physical Volume("cube") = {1};
Physical Surface("xmin") = {xmin[]};
Physical Surface("xmax") = {xmax[]};
Mesh.CharacteristicLengthMin = 0.25;
Mesh.CharacteristicLengthMax = 0.25;
Mesh.ElementOrder = 2;
Mesh.RandomSeed = 1;
