// Block 1 x 1 x 0.2, structured 10 x 10 x 1 hex20 (serendipity): the whole face z = 0 ("bottom",
// 341 nodes, 1023 DOF) as a Craig-Bampton interface with many boundary DOF.
// gmsh -3 -format msh41 bdof_block_hex20.geo -o bdof_block_hex20.msh
// n x n elements in the plane: gmsh -3 -setnumber n 15 ... (bench/many_boundary.py: 2,208 boundary DOF)
DefineConstant[ n = {10, Name "elements per side"} ];
Point(1) = {0, 0, 0};
lx[] = Extrude {1, 0, 0} { Point{1}; Layers{n}; };
sy[] = Extrude {0, 1, 0} { Line{lx[1]}; Layers{n}; Recombine; };
vz[] = Extrude {0, 0, 0.2} { Surface{sy[1]}; Layers{1}; Recombine; };
eps = 1e-6;
bot[] = Surface In BoundingBox {-eps, -eps, -eps, 1 + eps, 1 + eps, eps};
Physical Volume("block") = {vz[1]};
Physical Surface("bottom") = {bot[]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
