// Annular sector 1 <= r <= 2, 0 <= theta <= 60 deg, 0 <= z <= 0.5 (exact volume pi/4):
// curved second-order elements (edge nodes on the arcs). Mesh with -setnumber hex 1 for
// transfinite recombined hexahedra, otherwise tetrahedra.
DefineConstant[ hex = 0, lc = 0.6 ];
SetFactory("Built-in");
Point(1) = {0, 0, 0, lc};
Point(2) = {1, 0, 0, lc};
Point(3) = {2, 0, 0, lc};
Point(4) = {2 * Cos(Pi / 3), 2 * Sin(Pi / 3), 0, lc};
Point(5) = {Cos(Pi / 3), Sin(Pi / 3), 0, lc};
Line(1) = {2, 3}; Circle(2) = {3, 1, 4}; Line(3) = {4, 5}; Circle(4) = {5, 1, 2};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
If (hex)
  Transfinite Curve {1, 3} = 3;
  Transfinite Curve {2, 4} = 4;
  Transfinite Surface {1};
  Recombine Surface {1};
  out[] = Extrude {0, 0, 0.5} { Surface{1}; Layers{2}; Recombine; };
Else
  out[] = Extrude {0, 0, 0.5} { Surface{1}; };
EndIf
Physical Volume("solid") = {out[1]};
Mesh.SecondOrderIncomplete = 1;
