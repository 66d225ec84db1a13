// Two separate bodies with a 5 mm gap: a 1 x 1 x 0.4 m base (material 1)
// and a 0.4 m cube above it (material 2), meshed independently (no shared
// nodes). Bottom of the base: surface 1.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 0.4};
Box(2) = {0.3, 0.3, 0.405, 0.4, 0.4, 0.4};
Physical Volume(1) = {1};
Physical Volume(2) = {2};
Physical Surface(1) = Surface In BoundingBox{-0.01, -0.01, -0.01, 1.01, 1.01, 0.01};
Mesh.MeshSizeMax = 0.2;
