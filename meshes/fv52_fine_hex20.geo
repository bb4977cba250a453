// NAFEMS FV52 free thick square plate 10 x 10 x 1 (x, y in [0,10], z in [0,1]),
// structured 16 x 16 x 4 hex20 (serendipity): the refinement of fv52_hex20.
// gmsh -3 -format msh41 fv52_fine_hex20.geo -o fv52_fine_hex20.msh
a = 10.0;
t = 1.0;
Point(1) = {0, 0, 0};
lx[] = Extrude {a, 0, 0} { Point{1}; Layers{16}; };
sy[] = Extrude {0, a, 0} { Line{lx[1]}; Layers{16}; Recombine; };
vz[] = Extrude {0, 0, t} { Surface{sy[1]}; Layers{4}; Recombine; };
eps = 1e-6;
x0[] = Surface In BoundingBox {-eps, -eps, -eps, eps, a + eps, t + eps};
x1[] = Surface In BoundingBox {a - eps, -eps, -eps, a + eps, a + eps, t + eps};
y0[] = Surface In BoundingBox {-eps, -eps, -eps, a + eps, eps, t + eps};
y1[] = Surface In BoundingBox {-eps, a - eps, -eps, a + eps, a + eps, t + eps};
Physical Volume("plate") = {vz[1]};
Physical Surface("xfaces") = {x0[], x1[]};
Physical Surface("yfaces") = {y0[], y1[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
