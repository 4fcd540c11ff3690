add_library(hcsl_optics STATIC
  stripe_codes.cpp
  white_projector.cpp
  camera.cpp
  spectrum.cpp
  spectral_selection.cpp
  glass.cpp
  grating.cpp
  halogen.cpp
  achromat.cpp
  dmd.cpp
  dove_prism.cpp
  projector_design.cpp
  projector.cpp
  pattern_compiler.cpp
  design_metrics.cpp
  design_sweep.cpp
  band_design.cpp
  pattern_file.cpp
  bit_planes.cpp
)
target_link_libraries(hcsl_optics PUBLIC hcsl_core TBB::tbb PRIVATE fmt::fmt hcsl_warnings)
