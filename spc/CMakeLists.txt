# Single-pixel-camera captures and image reconstruction: the SPC capture kind, its readers
# (.mat through libmatio, .npy), the pattern operators (dense, FWHT) and the image solvers
# (CGLS least squares, PDHG for TV and wavelet/DCT L1). Uses core, nn (FWHT), recon's operator
# interface; never twin/.
find_path(MATIO_INCLUDE_DIR matio.h REQUIRED)
find_library(MATIO_LIBRARY matio REQUIRED)
add_library(hcsl_spc STATIC
  phantom.cpp
  npy_file.cpp
  mat_file.cpp
  spc_capture.cpp
  dense_pattern_operator.cpp
  dmd_frame_patterns.cpp
  hadamard_pattern_operator.cpp
  fwht_parallel.cpp
  image_gradient.cpp
  haar_wavelet.cpp
  cdf97_wavelet.cpp
  dct_2d.cpp
  image_pdhg.cpp
  image_least_squares.cpp
  noise_estimate.cpp
  spc_problem.cpp
  spc_reconstruct.cpp
  spc_import.cpp
  spc_output.cpp
  spc_dataset.cpp
)
target_include_directories(hcsl_spc PRIVATE ${MATIO_INCLUDE_DIR})
target_link_libraries(hcsl_spc PUBLIC hcsl_core hcsl_nn hcsl_recon Eigen3::Eigen
  PRIVATE ${MATIO_LIBRARY} fmt::fmt hcsl_warnings)
