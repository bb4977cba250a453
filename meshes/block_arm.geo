// A solid block 0.2 x 0.1 x 0.1 (tet4: beams need first-order lines) with a beam arm: 0.5 m
// of 2-node beam elements (20) on the axis y = z = 0.05 from x = 0.2 to x = 0.7. The arm's
// root point is a separate node at the centre of the block's face x = 0.2 (node tag 1: the
// point is defined first), to be tied to the face by an RBE2 spider
// (-spider xmax -spider_xmax_node 1).
// Groups: volume "block", surfaces "xmin", "xmax", curve "arm", points "arm_root", "arm_tip".
// gmsh -3 -format msh41 block_arm.geo -o block_arm.msh
SetFactory("OpenCASCADE");
Point(1) = {0.2, 0.05, 0.05};
Point(2) = {0.7, 0.05, 0.05};
Line(1) = {1, 2};
Box(1) = {0, 0, 0, 0.2, 0.1, 0.1};
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 0.1 + eps, 0.1 + eps};
xmax[] = Surface In BoundingBox {0.2 - eps, -eps, -eps, 0.2 + eps, 0.1 + eps, 0.1 + eps};
Transfinite Curve{1} = 21;
Physical Volume("block") = {1};
Physical Surface("xmin") = {xmin[]};
Physical Surface("xmax") = {xmax[]};
Physical Curve("arm") = {1};
Physical Point("arm_root") = {1};
Physical Point("arm_tip") = {2};
Mesh.CharacteristicLengthMax = 0.05;
Mesh.ElementOrder = 1;
Mesh.RandomSeed = 1;
