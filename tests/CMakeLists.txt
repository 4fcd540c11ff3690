include(doctest)

# One test executable per module, each with its own doctest main.
function(hcsl_add_test_exe name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} doctest::doctest hcsl_warnings)
  target_compile_definitions(${name} PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HCSL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  doctest_discover_tests(${name})
endfunction()

hcsl_add_test_exe(test_core
  SOURCES core/test_image.cpp core/test_atomic_file.cpp core/test_config.cpp core/test_capture.cpp core/test_capture_errors.cpp
  LIBS hcsl_core PNG::PNG)
hcsl_add_test_exe(test_optics
  SOURCES optics/test_camera.cpp optics/test_stripe_codes.cpp optics/test_grating_halogen.cpp
          optics/test_dmd_dove_achromat.cpp optics/test_projector.cpp optics/test_design_sweep.cpp
  LIBS hcsl_optics TBB::tbb)
hcsl_add_test_exe(test_scene
  SOURCES scene/test_bitmap_font.cpp scene/test_shapes.cpp scene/test_scene_file.cpp
  LIBS hcsl_scene)
hcsl_add_test_exe(test_twin
  SOURCES twin/test_aligned.cpp twin/test_full_projector.cpp twin/test_ray_march.cpp
          twin/test_volume_render_check.cpp
  LIBS hcsl_twin TBB::tbb OpenVDB::openvdb)

# The command line, end to end: bad input gives one clear error and leaves nothing behind.
add_test(NAME cli.errors
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_errors.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.simulate
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_simulate.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
hcsl_add_test_exe(test_recon
  SOURCES recon/test_problem.cpp recon/test_solvers.cpp recon/test_exact_lp.cpp recon/test_tv.cpp
          recon/test_evaluate.cpp recon/test_figures.cpp recon/test_spectral_sets.cpp
  LIBS hcsl_recon hcsl_twin TBB::tbb)
add_test(NAME cli.optics
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_optics.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.reconstruct
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_reconstruct.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})

# Compressive classification (nn/) and the synthetic vehicle data (scene/vehicles/).
include(${CMAKE_CURRENT_SOURCE_DIR}/nn/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/scene/vehicles/tests.cmake)
hcsl_add_test_exe(test_geometry
  SOURCES geometry/test_geometry.cpp
  LIBS hcsl_geometry hcsl_optics)

# Capture format version 2 (calibrated geometry, per-stripe spectra), and recon's refusal of it.
target_sources(test_core PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/test_capture_v2.cpp)
target_sources(test_recon PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/test_capture_v2_recon.cpp)
target_sources(test_scene PRIVATE scene/test_rig_file.cpp)
