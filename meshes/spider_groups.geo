// Small block 0.2 x 0.1 x 0.1 (tet10, coarse) with groups for the spider input checks:
// volume "block"; surfaces "xmin" (x = 0) and "xmax" (x = 0.2); curve "xmax_edge" (the edge
// y = z = 0 of the xmax face, so its nodes are also in "xmax"); point "far" at (1, 1, 1), not
// part of any element (its node is dropped with the other nodes outside the solids).
// gmsh -3 -format msh41 spider_groups.geo -o spider_groups.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.2, 0.1, 0.1};
Point(100) = {1, 1, 1};
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 0.1 + eps, 0.1 + eps};
xmax[] = Surface In BoundingBox {0.2 - eps, -eps, -eps, 0.2 + eps, 0.1 + eps, 0.1 + eps};
edge[] = Curve In BoundingBox {0.2 - eps, -eps, -eps, 0.2 + eps, 0.1 + eps, eps};
Physical Volume("block") = {1};
Physical Surface("xmin") = {xmin[]};
Physical Surface("xmax") = {xmax[]};
Physical Curve("xmax_edge") = {edge[]};
Physical Point("far") = {100};
Mesh.CharacteristicLengthMax = 0.05;
Mesh.ElementOrder = 2;
Mesh.RandomSeed = 1;
