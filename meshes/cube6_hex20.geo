// Unit cube [0,1]^3, structured 6 x 6 x 6 hex20 (serendipity): the refinement of cube_hex20.
// gmsh -3 -format msh41 cube6_hex20.geo -o cube6_hex20.msh
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{6}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{6}; Recombine; };
vz[] = Extrude {0, 0, 1} { Surface{sy[1]}; Layers{6}; Recombine; };
eps = 1e-6;
xmin[] = Surface In BoundingBox {-eps, -eps, -eps, eps, 1 + eps, 1 + eps};
xmax[] = Surface In BoundingBox {1 - eps, -eps, -eps, 1 + eps, 1 + eps, 1 + eps};
Physical Volume("cube") = {vz[1]};
Physical Surface("xmin") = {xmin[]};
Physical Surface("xmax") = {xmax[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
