// Needle: square section 1e-4 x 1e-4, length 1 along z (slenderness 1e4), structured 1 x 1 x 12
// hex20 (serendipity); end faces "z0" (z = 0) and "z1" (z = 1).
// gmsh -3 -format msh41 needle_hex20.geo -o needle_hex20.msh
a = 1e-4;
Point(1) = {0, 0, 0};
lx[] = Extrude {a, 0, 0} { Point{1}; Layers{1}; };
sy[] = Extrude {0, a, 0} { Line{lx[1]}; Layers{1}; Recombine; };
vz[] = Extrude {0, 0, 1} { Surface{sy[1]}; Layers{12}; Recombine; };
Physical Volume("needle") = {vz[1]};
Physical Surface("z0") = {sy[1]};
Physical Surface("z1") = {vz[0]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
