// Two unit cubes stacked along z, one physical volume each (material ids
// 1 and 2); the outer faces of the lower cube form physical surface 7.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {0, 0, 1, 1, 1, 1};
Coherence;
Physical Volume(1) = {1};
Physical Volume(2) = {2};
Physical Surface(7) = {1,2,3,4,5};
Mesh.MeshSizeMax = 0.5;
