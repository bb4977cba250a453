// Two blocks of different materials: [0,1] x [0,1] x [0,0.5] ("lower") and [0,1] x [0,1] x [0.5,1]
// ("upper"), structured 4 x 4 x 2 hex20 (serendipity) each, sharing the nodes of the plane z = 0.5.
// Faces: "zmin" (z = 0), "zmax" (z = 1).
// gmsh -3 -format msh41 two_block_hex20.geo -o two_block_hex20.msh
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{4}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{4}; Recombine; };
v1[] = Extrude {0, 0, 0.5} { Surface{sy[1]}; Layers{2}; Recombine; };
v2[] = Extrude {0, 0, 0.5} { Surface{v1[0]}; Layers{2}; Recombine; };
Physical Volume("lower") = {v1[1]};
Physical Volume("upper") = {v2[1]};
Physical Surface("zmin") = {sy[1]};
Physical Surface("zmax") = {v2[0]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
