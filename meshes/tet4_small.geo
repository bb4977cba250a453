// Unit cube [0,1]^3, first-order tet4, coarse; saved with parametric node coordinates so
// the reader's handling of the parametric flag is exercised.
// gmsh -3 -format msh41 tet4_small.geo -o tet4_small.msh           (ASCII)
// gmsh -3 -format msh41 -bin tet4_small.geo -o tet4_small_bin.msh  (binary)
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 1 + eps};
Physical Volume("cube") = {1};
Physical Surface("xmin") = {xmin[]};
Mesh.CharacteristicLengthMin = 0.5;
Mesh.CharacteristicLengthMax = 0.5;
Mesh.ElementOrder = 1;
Mesh.RandomSeed = 1;
Mesh.SaveParametric = 1;
