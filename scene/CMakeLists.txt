add_library(hcsl_scene STATIC
  volume.cpp
  shapes.cpp
  vdb_io.cpp
  scene_file.cpp
  simulation_options.cpp
  rig_file.cpp
  mesh_file.cpp
  surfaces.cpp
  instrument.cpp
)
target_link_libraries(hcsl_scene PUBLIC hcsl_core hcsl_optics hcsl_geometry PRIVATE OpenVDB::openvdb TBB::tbb assimp::assimp hcsl_warnings)
