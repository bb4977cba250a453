// NAFEMS FV2 pin-ended double cross: 8 arms of 5 m from the centre at 45 degree spacing in the
// x-y plane, n 2-node beam elements per arm (n = 4 as in NAFEMS; override: gmsh -setnumber n 8).
// Groups: curve "cross" (all arms), points "ends" (the 8 pinned arm ends), "centre".
// gmsh -1 -format msh41 fv2_cross.geo -o fv2_cross.msh
If (!Exists(n))
  n = 4;
EndIf
R = 5.0;
Point(1) = {0, 0, 0};
For k In {0:7}
  Point(2 + k) = {R * Cos(k * Pi / 4), R * Sin(k * Pi / 4), 0};
  Line(1 + k) = {1, 2 + k};
  Transfinite Curve{1 + k} = n + 1;
EndFor
Physical Curve("cross") = {1:8};
Physical Point("ends") = {2:9};
Physical Point("centre") = {1};
Mesh.ElementOrder = 1;
