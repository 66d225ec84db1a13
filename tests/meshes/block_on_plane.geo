// A 0.5 x 0.5 x 0.25 m block (material 2) on a 1 x 1 x 0.25 m base
// (material 1), meshed conformally: with 'broken material interfaces' the
// two bodies start in contact with coincident faces. Bottom: surface 1.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 0.25};
Box(2) = {0.25, 0.25, 0.25, 0.5, 0.5, 0.25};
Coherence;
Physical Volume(1) = {1};
Physical Volume(2) = {2};
Physical Surface(1) = Surface In BoundingBox{-0.01, -0.01, -0.01, 1.01, 1.01, 0.01};
Mesh.MeshSizeMax = 0.2;
