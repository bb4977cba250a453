// Bar 1.0 x 0.1 x 0.05 (x, y, z), unstructured tet10, CharacteristicLengthMax 0.025.
// gmsh -3 -format msh41 bar_tet10.geo -o bar_tet10.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1.0, 0.1, 0.05};
eps = 1e-6;
end_a[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 0.1 + eps, 0.05 + eps};
end_b[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 0.1 + eps, 0.05 + eps};
Physical Volume("bar") = {1};
Physical Surface("end_a") = {end_a[]};
Physical Surface("end_b") = {end_b[]};
Mesh.CharacteristicLengthMax = 0.025;
Mesh.ElementOrder = 2;
Mesh.RandomSeed = 1;
