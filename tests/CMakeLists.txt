include(doctest)

# One test executable per module, each with its own doctest main.
function(hcsl_add_test_exe name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} doctest::doctest hcsl_warnings)
  target_compile_definitions(${name} PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HCSL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  doctest_discover_tests(${name})
  # CTest splits a discovered name at ';', so a case so named would filter to nothing and
  # "pass" without running: no case may hold one.
  add_test(NAME ${name}.case_names
    COMMAND sh -c "! $<TARGET_FILE:${name}> --list-test-cases | grep -n ';'")
endfunction()

hcsl_add_test_exe(test_core
  SOURCES core/test_image.cpp core/test_atomic_file.cpp core/test_config.cpp core/test_capture.cpp core/test_capture_errors.cpp
          core/test_bitmap_font.cpp core/test_random.cpp
  LIBS hcsl_core PNG::PNG)
hcsl_add_test_exe(test_optics
  SOURCES optics/test_camera.cpp optics/test_stripe_codes.cpp optics/test_grating_halogen.cpp
          optics/test_dmd_dove_achromat.cpp optics/test_projector.cpp optics/test_design_sweep.cpp
  LIBS hcsl_optics TBB::tbb)
hcsl_add_test_exe(test_scene
  SOURCES scene/test_shapes.cpp scene/test_scene_file.cpp scene/test_surfaces.cpp
  LIBS hcsl_scene)
hcsl_add_test_exe(test_twin
  SOURCES twin/test_aligned.cpp twin/test_full_projector.cpp twin/test_ray_march.cpp
          twin/test_surfaces.cpp twin/test_spectral_surfaces.cpp twin/test_stripe_filter.cpp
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
          recon/test_hardening.cpp recon/test_operator.cpp recon/test_attenuation.cpp
  LIBS hcsl_recon hcsl_twin TBB::tbb)
add_test(NAME cli.optics
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_optics.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.reconstruct
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_reconstruct.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})

# Compressive classification (nn/) and the synthetic vehicle data (vehicles/).
include(${CMAKE_CURRENT_SOURCE_DIR}/nn/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/vehicles/tests.cmake)

# Hostile input and faults (issue 9): JSON limits, .vdb reads, special files, signals.
target_sources(test_core PRIVATE core/test_json_lines.cpp)
target_sources(test_scene PRIVATE scene/test_vdb_io.cpp)
add_test(NAME cli.hostile_io
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_hostile_io.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})

# Usage errors of every subcommand (tools/cli_options.hpp): exit status 2, one line
# "hcsl: error: --opt: ...". The patterns file's compilers refuse a band off the DMD.
add_test(NAME cli.usage
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_usage.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
target_sources(test_optics PRIVATE ${PROJECT_SOURCE_DIR}/tests/optics/test_pattern_file.cpp)
target_link_libraries(test_optics PRIVATE fmt::fmt)
set_tests_properties(cli.usage PROPERTIES TIMEOUT 900)
hcsl_add_test_exe(test_geometry
  SOURCES geometry/test_geometry.cpp geometry/test_voxel_transmittance.cpp
  LIBS hcsl_geometry hcsl_optics)

# Capture format version 2 (calibrated geometry, per-stripe spectra), and recon's refusal of it.
target_sources(test_core PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/test_capture_v2.cpp)
target_sources(test_recon PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/test_capture_v2_recon.cpp)

# The light-transport operator of calibrated (v2) rigs (issue 11).
target_sources(test_recon PRIVATE ${PROJECT_SOURCE_DIR}/tests/recon/test_light_transport.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_volume_solvers.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_working_set.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_constrained_l1.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_masked_volume.cpp)
# The 128^3 perspective must-show case (issue 11): its own executable and one ctest entry
# (minutes on 2 cores), outside test_recon so that its quick cases stay quick.
add_executable(test_perspective_128 ${PROJECT_SOURCE_DIR}/tests/doctest_main.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_perspective_128.cpp)
target_link_libraries(test_perspective_128 PRIVATE hcsl_recon hcsl_twin TBB::tbb doctest::doctest
  hcsl_warnings)
target_compile_definitions(test_perspective_128 PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HCSL_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_test(NAME recon.perspective_128 COMMAND test_perspective_128)
set_tests_properties(recon.perspective_128 PROPERTIES TIMEOUT 600)

# The Python module (python/, docs/python.md): pytest from the build tree, one entry per file,
# and the module imported from a `cmake --install` prefix.
if(HCSL_BUILD_PYTHON)
  foreach(suite scene roundtrip gil optics_nn)
    add_test(NAME python.${suite}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
              --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${suite}
              ${PROJECT_SOURCE_DIR}/tests/python/test_${suite}.py)
    set_tests_properties(python.${suite} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;HCSL_CLI=$<TARGET_FILE:hcsl>;HCSL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  add_test(NAME python.install
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python/test_install.sh ${CMAKE_COMMAND}
            ${PROJECT_BINARY_DIR} ${HCSL_PYTHON_INSTALL_DIR} ${Python_EXECUTABLE})
endif()

# The multiple-scattering reference (issue 12): the Monte Carlo path tracer.
target_sources(test_twin PRIVATE ${PROJECT_SOURCE_DIR}/tests/twin/test_path_tracer.cpp
  ${PROJECT_SOURCE_DIR}/tests/twin/test_path_tracer_surfaces.cpp
  ${PROJECT_SOURCE_DIR}/tests/twin/test_tradeoff.cpp)
# End-to-end design studies (study/): unit tests, the command line (shards, merge, resume, bad
# input) and the regression suite against its shipped baseline (docs/studies.md).
hcsl_add_test_exe(test_study
  SOURCES study/test_study.cpp
  LIBS hcsl_study TBB::tbb)
add_test(NAME cli.study
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_study.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
add_test(NAME study.regression
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_study_regression.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
set_tests_properties(study.regression PROPERTIES TIMEOUT 300)
# The large half (128^3 scenes, surfaces, three-dye unmixing; one seed): about 70 s on an idle
# 2-core machine, 12 s for study.regression.
add_test(NAME study.regression_large
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_study_regression.sh $<TARGET_FILE:hcsl>
    ${PROJECT_SOURCE_DIR} regression-large)
set_tests_properties(study.regression_large PROPERTIES TIMEOUT 900)
set_tests_properties(cli.study PROPERTIES TIMEOUT 600)
target_sources(test_recon PRIVATE ${PROJECT_SOURCE_DIR}/tests/recon/test_footprint.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_attenuation_operator.cpp)
target_sources(test_twin PRIVATE ${PROJECT_SOURCE_DIR}/tests/twin/test_fidelity_auto.cpp)
# --fidelity auto within TOL of the reference on the shipped 64^3 and 128^3 scenes (the 32^3
# ones are unit cases): bench/fidelity_auto_bench exits 1 when one is over TOL. 110 s at load 9.
if(HCSL_BUILD_BENCH)
  add_test(NAME twin.fidelity_auto_scenes
    COMMAND $<TARGET_FILE:fidelity_auto_bench> --repeats 1 --skip-on
      ${PROJECT_SOURCE_DIR}/scenes/bench/milk-in-tank-64.json
      ${PROJECT_SOURCE_DIR}/scenes/spectral/three-dyes-64.json
      ${PROJECT_SOURCE_DIR}/scenes/thesis/bw-two-planes-128.json)
  set_tests_properties(twin.fidelity_auto_scenes PROPERTIES TIMEOUT 600)
endif()

# Single-pixel-camera captures and image reconstruction (issue 14).
# The twin's single-pixel camera (twin/spc_*.hpp, twin/dmd_footprint.hpp).
hcsl_add_test_exe(test_twin_spc
  SOURCES twin/test_spc_twin.cpp
  LIBS hcsl_twin hcsl_spc)
add_test(NAME cli.spc_twin
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_spc_twin.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
hcsl_add_test_exe(test_spc
  SOURCES spc/test_spc_io.cpp spc/test_spc_operators.cpp spc/test_spc_recon.cpp
  LIBS hcsl_spc matio)
add_test(NAME cli.spc
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_spc.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
# Spectral extinction, material responses, joint unmixing and response calibration (issue 13):
# twin and recon end to end on simulated spectral captures, its own executable (heavier).
hcsl_add_test_exe(test_spectral
  SOURCES recon/test_unmixing.cpp twin/test_spectral_extinction.cpp
  LIBS hcsl_recon hcsl_twin TBB::tbb)
# Band design (hcsl optics bands) with recon's condition number as its objective.
target_sources(test_spectral PRIVATE ${PROJECT_SOURCE_DIR}/tests/recon/test_band_design.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_unmixing_bands.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_unmixing_attenuation.cpp
  ${PROJECT_SOURCE_DIR}/tests/recon/test_response_matrix.cpp)
# Joint spectral unmixing and calibrate-response from the command line.
add_test(NAME cli.unmixing
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/test_cli_unmixing.sh $<TARGET_FILE:hcsl> ${PROJECT_SOURCE_DIR})
