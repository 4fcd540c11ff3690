# Python plot scripts travel inside the binary (tools/embedded_script.hpp.in).
foreach(HCSL_SCRIPT_NAME plot_optics_sweep plot_tradeoff plot_study)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${HCSL_SCRIPT_NAME}.py HCSL_SCRIPT_TEXT)
  configure_file(embedded_script.hpp.in ${PROJECT_BINARY_DIR}/generated/tools/${HCSL_SCRIPT_NAME}_script.hpp @ONLY)
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plot_optics_sweep.py
  ${CMAKE_CURRENT_SOURCE_DIR}/plot_tradeoff.py ${CMAKE_CURRENT_SOURCE_DIR}/plot_study.py)

add_executable(hcsl hcsl_main.cpp cmd_simulate.cpp cmd_reconstruct.cpp cmd_evaluate.cpp cmd_demo.cpp
  cmd_patterns.cpp cmd_optics.cpp python_script.cpp cmd_classify.cpp cmd_dataset.cpp
  cmd_study.cpp cli_options.cpp cmd_tradeoff.cpp cmd_import.cpp cmd_calibrate_response.cpp)
target_link_libraries(hcsl PRIVATE hcsl_spc hcsl_study hcsl_nn hcsl_vehicles hcsl_recon hcsl_twin hcsl_scene hcsl_optics hcsl_core CLI11::CLI11 TBB::tbb hcsl_warnings)
set_target_properties(hcsl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(hcsl PRIVATE ${PROJECT_BINARY_DIR}/generated)
