add_executable(hcsl hcsl_main.cpp cmd_simulate.cpp cmd_reconstruct.cpp cmd_evaluate.cpp cmd_demo.cpp
  cmd_patterns.cpp cmd_optics.cpp cmd_classify.cpp cmd_dataset.cpp)
target_link_libraries(hcsl PRIVATE hcsl_nn hcsl_vehicles hcsl_recon hcsl_twin hcsl_scene hcsl_optics hcsl_core CLI11::CLI11 TBB::tbb hcsl_warnings)
set_target_properties(hcsl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
