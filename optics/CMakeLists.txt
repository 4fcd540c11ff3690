add_library(hcsl_optics STATIC
  stripe_codes.cpp
  white_projector.cpp
  camera.cpp
)
target_link_libraries(hcsl_optics PUBLIC hcsl_core TBB::tbb PRIVATE hcsl_warnings)
