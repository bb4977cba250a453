// Thin square plate 1 x 1 x 0.001 (aspect ratio 1000), structured 6 x 6 x 1 hex20 (serendipity),
// one element through the thickness; side faces "x0" (x = 0) and "x1" (x = 1). Thinner plates
// for the tests scale its z coordinates (tests/test_numerics.py).
// gmsh -3 -format msh41 plate_thin_hex20.geo -o plate_thin_hex20.msh
t = 0.001;
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{6}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{6}; Recombine; };
vz[] = Extrude {0, 0, t} { Surface{sy[1]}; Layers{1}; Recombine; };
eps = 1e-9;
sx0[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, t + eps};
sx1[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, t + eps};
Physical Volume("plate") = {vz[1]};
Physical Surface("x0") = {sx0[]};
Physical Surface("x1") = {sx1[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
