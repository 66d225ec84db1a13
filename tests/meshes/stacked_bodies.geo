// Two separate 1 x 1 x 0.5 m blocks stacked along z with a 5 mm gap
// (materials 1 below and 2 above), meshed independently (no shared nodes):
// the Morton order's first cut (z at half the largest extent) falls in the
// gap, so that on two processes every pair across the gap lies between
// two parts. Bottom of the lower block: surface 1.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 0.5};
Box(2) = {0, 0, 0.505, 1, 1, 0.5};
Physical Volume(1) = {1};
Physical Volume(2) = {2};
Physical Surface(1) = Surface In BoundingBox{-0.01, -0.01, -0.01, 1.01, 1.01, 0.01};
Mesh.MeshSizeMax = 0.25;
