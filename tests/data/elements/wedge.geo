// One wedge (prism6) in general position (flexcms element node-order test): a triangle
// extruded along a skew vector in one recombined layer.
Point(1) = {0.0, 0.0, 0.0, 10};
Point(2) = {1.1, 0.2, 0.1, 10};
Point(3) = {0.3, 0.9, -0.1, 10};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};
Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};
out[] = Extrude {0.1, 0.15, 0.8} { Surface{1}; Layers{1}; Recombine; };
Physical Volume("solid") = {out[1]};
