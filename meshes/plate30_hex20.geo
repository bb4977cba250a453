// Plate 1 x 1 x 0.05, structured 30 x 30 x 1 hex20 (serendipity): the whole face z = 0
// ("bottom", 2,821 nodes) carries an RBE3 spider with thousands of nodes; the end faces
// x = 0 ("side_a") and x = 1 ("side_b") are small attachment patches.
// gmsh -3 -format msh41 -bin plate30_hex20.geo -o plate30_hex20.msh
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{30}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{30}; Recombine; };
vz[] = Extrude {0, 0, 0.05} { Surface{sy[1]}; Layers{1}; Recombine; };
eps = 1e-6;
bot[] = Surface In BoundingBox {-eps, -eps, -eps, 1 + eps, 1 + eps, eps};
sa[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 0.05 + eps};
sb[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, 0.05 + eps};
Physical Volume("plate") = {vz[1]};
Physical Surface("bottom") = {bot[]};
Physical Surface("side_a") = {sa[]};
Physical Surface("side_b") = {sb[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
