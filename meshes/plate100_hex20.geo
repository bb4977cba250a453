// Thin square plate 1 x 1 x 0.01 (aspect ratio 100), structured 16 x 16 x 1 hex20 (serendipity),
// one element through the thickness. Side faces "sides" (x = 0, 1 and y = 0, 1) for simple supports.
// gmsh -3 -format msh41 plate100_hex20.geo -o plate100_hex20.msh
t = 0.01;
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{16}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{16}; Recombine; };
vz[] = Extrude {0, 0, t} { Surface{sy[1]}; Layers{1}; Recombine; };
eps = 1e-7;
sx0[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, t + eps};
sx1[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, t + eps};
sy0[] = Surface In BoundingBox {-eps, -eps, -eps, 1 + eps, eps, t + eps};
sy1[] = Surface In BoundingBox {-eps, 1 - eps, -eps, 1 + eps, 1 + eps, t + eps};
Physical Volume("plate") = {vz[1]};
Physical Surface("sides") = {sx0[], sx1[], sy0[], sy1[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
