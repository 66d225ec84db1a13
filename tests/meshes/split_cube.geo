// A unit cube cut at z = 0.5 into two conformal halves (materials 1 and 2):
// with 'broken material interfaces' the cut is a closed crack.
// Bottom z = 0: surface 1; top z = 1: surface 2.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 0.5};
Box(2) = {0, 0, 0.5, 1, 1, 0.5};
Coherence;
Physical Volume(1) = {1};
Physical Volume(2) = {2};
Physical Surface(1) = Surface In BoundingBox{-0.01, -0.01, -0.01, 1.01, 1.01, 0.01};
Physical Surface(2) = Surface In BoundingBox{-0.01, -0.01, 0.99, 1.01, 1.01, 1.01};
Physical Surface(3) = Surface In BoundingBox{-0.01, -0.01, -0.01, 1.01, 0.01, 1.01};
Physical Surface(4) = Surface In BoundingBox{-0.01, -0.01, -0.01, 0.01, 1.01, 1.01};
Mesh.MeshSizeMax = 0.25;
