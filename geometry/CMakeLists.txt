# Geometry shared by the twin and the reconstruction: poses, rays, boxes, cameras, projectors,
# voxel traversal, ray casting against triangle meshes (Embree).
add_library(hcsl_geometry STATIC
  pose.cpp
  camera.cpp
  projector.cpp
  voxel_grid.cpp
  voxel_transmittance.cpp
  convex_polyhedron.cpp
  rig.cpp
  capture_rig.cpp
  triangle_scene.cpp
)
target_link_libraries(hcsl_geometry PUBLIC hcsl_core glm::glm PRIVATE TBB::tbb OpenVDB::openvdb embree hcsl_warnings)
