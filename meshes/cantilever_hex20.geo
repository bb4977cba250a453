// Cantilever bar along x: L = 1.0, square section 0.02 x 0.02 (y, z in [0, 0.02]),
// structured 50 x 2 x 2 hex20 (serendipity). Units: the mesh's own (m).
// gmsh -3 -format msh41 cantilever_hex20.geo -o cantilever_hex20.msh
L = 1.0;
h = 0.02;
Point(1) = {0, 0, 0};
ly[] = Extrude {0, h, 0} { Point{1}; Layers{2}; };                  // edge along y
sr[] = Extrude {0, 0, h} { Line{ly[1]}; Layers{2}; Recombine; };    // root face x = 0
vb[] = Extrude {L, 0, 0} { Surface{sr[1]}; Layers{50}; Recombine; }; // vb[0] tip face x = L
Physical Volume("bar") = {vb[1]};
Physical Surface("root") = {sr[1]};
Physical Surface("tip") = {vb[0]};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
