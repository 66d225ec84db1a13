// The strip of the paper's sec. 4.1: 20 m long (x), 0.8 m wide, 0.4 m thick,
// mesh size 0.4 m. Surface 1 is the left end (x = 0), where heat enters by
// convection; the other faces are insulated.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 20, 0.8, 0.4};
Mesh.MeshSizeMax = 0.4;
Mesh.MeshSizeMin = 0.4;
left[] = Surface In BoundingBox{-1e-6, -1, -1, 1e-6, 2, 2};
Physical Surface(1) = {left[]};
Physical Volume(1) = {1};
