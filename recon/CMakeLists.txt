# Reconstruction: reads capture directories only (never twin/).
add_library(hcsl_recon STATIC
  problem.cpp
  pixel_mask.cpp
  least_squares.cpp
  active_set.cpp
  nnls.cpp
  nonneg_l1.cpp
  exact_lp.cpp
  tv.cpp
  attenuation.cpp
  evaluate.cpp
  figures.cpp
  operator.cpp
  output.cpp
  volume_solvers.cpp
  volume_l1.cpp
  volume_tv.cpp
  volume_constrained_l1.cpp
  light_transport.cpp
  pixel_footprint.cpp
  code_whitening.cpp
  calibrated_reconstruction.cpp
  reconstruct.cpp
  reconstruct_report.cpp
  response_matrix.cpp
  set_operators.cpp
  response_calibration.cpp
  unmixing_operator.cpp
  unmixing.cpp
  unmixing_figures.cpp
  solver.cpp
)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
target_include_directories(hcsl_recon PRIVATE ${GLPK_INCLUDE_DIR})
target_link_libraries(hcsl_recon PUBLIC hcsl_core hcsl_optics hcsl_geometry hcsl_scene Eigen3::Eigen TBB::tbb
  PRIVATE ${GLPK_LIBRARY} glm::glm hcsl_warnings)
