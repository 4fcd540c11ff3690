add_library(hcsl_core STATIC
  errors.cpp
  atomic_file.cpp
  image.cpp
  config.cpp
  json_lines.cpp
  capture.cpp
  capture_geometry.cpp
  progress.cpp
  log.cpp
  hash.cpp
  bitmap_font.cpp
)
target_include_directories(hcsl_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(hcsl_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath PNG::PNG fmt::fmt hcsl_warnings)
configure_file(${PROJECT_SOURCE_DIR}/core/version.hpp.in ${PROJECT_BINARY_DIR}/generated/core/version.hpp @ONLY)
