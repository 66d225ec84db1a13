// One octant of a spherical inclusion (radius a, physical volume 1) at the
// corner of a cube of matrix (side 4 a, physical volume 0); the three faces
// through the centre are symmetry planes (ids 0, 2, 4 at x, y, z = 0), the
// others free (id 9). Elements of a / 8 inside and near the interface.
SetFactory("OpenCASCADE");
a = 0.01;
L = 4 * a;
Box(1) = {0, 0, 0, L, L, L};
Sphere(2) = {0, 0, 0, a, 0, Pi / 2, Pi / 2};
BooleanFragments{ Volume{1}; Delete; }{ Volume{2}; Delete; }
e = 1e-6;
inner() = Volume In BoundingBox{-e, -e, -e, a + e, a + e, a + e};
all() = Volume{:};
outer() = all();
outer() -= inner();
Physical Volume(1) = {inner()};
Physical Volume(0) = {outer()};
Physical Surface(0) = Surface In BoundingBox{-e, -e, -e, e, L + e, L + e};
Physical Surface(2) = Surface In BoundingBox{-e, -e, -e, L + e, e, L + e};
Physical Surface(4) = Surface In BoundingBox{-e, -e, -e, L + e, L + e, e};
Physical Surface(9) = Surface In BoundingBox{L - e, -e, -e, L + e, L + e, L + e};
Physical Surface(9) += Surface In BoundingBox{-e, L - e, -e, L + e, L + e, L + e};
Physical Surface(9) += Surface In BoundingBox{-e, -e, L - e, L + e, L + e, L + e};
Field[1] = MathEval;
Field[1].F = Sprintf("%g + %g * Max(0, Sqrt(x*x + y*y + z*z) - %g)", a / 8, 0.25, 1.3 * a);
Background Field = 1;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
