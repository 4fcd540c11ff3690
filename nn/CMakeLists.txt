# Compressive classification: double-permuted Walsh-Hadamard measurements, the 2-layer network
# trained by SCG (or Adam), the smashed filter, evaluation. Uses core, Eigen, TBB only (never
# twin/ or recon/, so it runs on real data); libpng for the confusion PNG, zlib for .gz input.
if(NOT TARGET ZLIB::ZLIB)
  find_package(ZLIB REQUIRED)
endif()
add_library(hcsl_nn STATIC
  fwht.cpp
  measurement.cpp
  detector_model.cpp
  dataset.cpp
  normalize.cpp
  mlp.cpp
  scg.cpp
  adam.cpp
  smashed_filter.cpp
  confusion.cpp
  classifier.cpp
  sweep.cpp
  model_io.cpp
)
target_link_libraries(hcsl_nn PUBLIC hcsl_core Eigen3::Eigen TBB::tbb
  PRIVATE PNG::PNG ZLIB::ZLIB fmt::fmt hcsl_warnings)
