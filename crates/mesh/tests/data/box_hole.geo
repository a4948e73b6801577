// A 1 x 1 x 0.6 m box with a vertical borehole (radius 0.1 m) through its full height.
// Physical surfaces name the boundaries as blockfrac expects (xmin..zmax, wall);
// physical volume "rock". Coarse on purpose: a test fixture.
// Regenerate: gmsh -3 -format msh41 box_hole.geo -o box_hole.msh
//             gmsh -3 -format msh41 -bin box_hole.geo -o box_hole_bin.msh
SetFactory("OpenCASCADE");
Box(1) = {-0.5, -0.5, 0, 1, 1, 0.6};
Cylinder(2) = {0, 0, 0, 0, 0, 0.6, 0.1};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };

eps = 1e-6;
s_xmin() = Surface In BoundingBox{-0.5-eps, -0.5-eps, -eps, -0.5+eps, 0.5+eps, 0.6+eps};
s_xmax() = Surface In BoundingBox{ 0.5-eps, -0.5-eps, -eps,  0.5+eps, 0.5+eps, 0.6+eps};
s_ymin() = Surface In BoundingBox{-0.5-eps, -0.5-eps, -eps,  0.5+eps, -0.5+eps, 0.6+eps};
s_ymax() = Surface In BoundingBox{-0.5-eps,  0.5-eps, -eps,  0.5+eps, 0.5+eps, 0.6+eps};
s_zmin() = Surface In BoundingBox{-0.5-eps, -0.5-eps, -eps,  0.5+eps, 0.5+eps, eps};
s_zmax() = Surface In BoundingBox{-0.5-eps, -0.5-eps, 0.6-eps,  0.5+eps, 0.5+eps, 0.6+eps};
s_wall() = Surface In BoundingBox{-0.1-eps, -0.1-eps, -eps,  0.1+eps, 0.1+eps, 0.6+eps};

Physical Surface("xmin") = {s_xmin()};
Physical Surface("xmax") = {s_xmax()};
Physical Surface("ymin") = {s_ymin()};
Physical Surface("ymax") = {s_ymax()};
Physical Surface("zmin") = {s_zmin()};
Physical Surface("zmax") = {s_zmax()};
Physical Surface("wall") = {s_wall()};
Physical Volume("rock") = {3};

Mesh.MeshSizeMin = 0.04;
Mesh.MeshSizeMax = 0.15;
MeshSize{ PointsOf{ Surface{s_wall()}; } } = 0.04;
