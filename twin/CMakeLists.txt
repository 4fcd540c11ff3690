add_library(hcsl_twin STATIC
  stripe_basis.cpp
  aligned_integrator.cpp
  ray_march.cpp
  stripe_filter.cpp
  voxel_coefficients.cpp
  surface_optics.cpp
  simulate.cpp
  path_tracer.cpp
  tradeoff.cpp
  fidelity_auto.cpp
  spc_scene.cpp
  dmd_footprint.cpp
  spc_simulate.cpp
  spc_dataset.cpp
)
target_link_libraries(hcsl_twin PUBLIC hcsl_core hcsl_optics hcsl_geometry hcsl_scene hcsl_spc hcsl_nn TBB::tbb PRIVATE hcsl_vehicles hcsl_warnings)
