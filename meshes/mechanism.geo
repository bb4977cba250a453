// Two unit cubes touching at a single corner point: joined by one node, a mechanism
// (3 extra zero-energy rotations about the shared node). For the Craig-Chang mechanism test.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 1, 1, 1, 1, 1};
BooleanFragments{ Volume{1}; Delete; }{ Volume{2}; Delete; }
Physical Volume("parts") = {1, 2};
Physical Surface("face_a") = {1};
Physical Surface("face_b") = {Surface In BoundingBox{1.99, 0.99, 0.99, 2.01, 2.01, 2.01}};
Mesh.CharacteristicLengthMax = 0.5;
Mesh.ElementOrder = 1;
