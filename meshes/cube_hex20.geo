// Unit cube [0,1]^3, structured 4 x 4 x 4 hex20 (serendipity).
// gmsh -3 -format msh41 cube_hex20.geo -o cube_hex20.msh
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{4}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{4}; Recombine; };
vz[] = Extrude {0, 0, 1} { Surface{sy[1]}; Layers{4}; Recombine; };
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 1 + eps};
xmax[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, 1 + eps};
Physical Volume("cube") = {vz[1]};
Physical Surface("xmin") = {xmin[]};
Physical Surface("xmax") = {xmax[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
