// Mixed first-order mesh: two unit squares side by side in the plane z = 0, the left one
// quad-meshed and the right one triangle-meshed, extruded in z with Recombine, giving hex8
// in the volume "steel" (x in [0,1]) and wedge6 in "alu" (x in [1,2]).
// gmsh -3 -format msh41 mixed_small.geo -o mixed_small.msh           (ASCII)
// gmsh -3 -format msh41 -bin mixed_small.geo -o mixed_small_bin.msh  (binary)
Point(1) = {0, 0, 0};
Point(2) = {1, 0, 0};
Point(3) = {2, 0, 0};
Point(4) = {2, 1, 0};
Point(5) = {1, 1, 0};
Point(6) = {0, 1, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5};
Curve Loop(1) = {1, 7, 5, 6};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(2) = {2};
Transfinite Curve {1:7} = 3;
Transfinite Surface {1};
Transfinite Surface {2};
Recombine Surface {1};
v1[] = Extrude {0, 0, 1} { Surface{1}; Layers{2}; Recombine; };
v2[] = Extrude {0, 0, 1} { Surface{2}; Layers{2}; Recombine; };
Physical Volume("steel") = {v1[1]};
Physical Volume("alu") = {v2[1]};
Physical Surface("base") = {1, 2};
Physical Point("origin") = {1};
