# Synthetic infrared vehicles (thesis ch. 5): parametric meshes, LWIR emission, an elevated
# orthographic camera ray-cast with Embree 3, sensor noise, and the data set writer.
add_library(hcsl_vehicles STATIC
  vehicle_mesh.cpp
  thermal.cpp
  background.cpp
  sensor_noise.cpp
  ir_camera.cpp
  dataset_options.cpp
  samples.cpp
  dataset_writer.cpp
)
target_link_libraries(hcsl_vehicles PUBLIC hcsl_core hcsl_optics hcsl_geometry glm::glm TBB::tbb PRIVATE hcsl_warnings)
