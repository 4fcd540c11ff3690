add_executable(twin_bench twin_bench.cpp)
target_link_libraries(twin_bench PRIVATE hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
set_target_properties(twin_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_executable(recon_bench recon_bench.cpp)
target_link_libraries(recon_bench PRIVATE hcsl_recon hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
set_target_properties(recon_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_executable(recon_noise_study recon_noise_study.cpp)
target_link_libraries(recon_noise_study PRIVATE hcsl_recon hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
set_target_properties(recon_noise_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(${CMAKE_CURRENT_SOURCE_DIR}/nn_bench.cmake)

add_executable(optics_bench optics_bench.cpp)
target_link_libraries(optics_bench PRIVATE hcsl_optics TBB::tbb hcsl_warnings)
target_compile_definitions(optics_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(optics_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(raymarch_bench raymarch_bench.cpp)
target_link_libraries(raymarch_bench PRIVATE hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
set_target_properties(raymarch_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(recon_perspective_bench recon_perspective_bench.cpp)
target_link_libraries(recon_perspective_bench PRIVATE hcsl_recon hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
set_target_properties(recon_perspective_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(fidelity_bench fidelity_bench.cpp)
target_link_libraries(fidelity_bench PRIVATE hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
target_compile_definitions(fidelity_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(fidelity_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_executable(spc_bench spc_bench.cpp)
target_link_libraries(spc_bench PRIVATE hcsl_spc hcsl_warnings)
target_compile_definitions(spc_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(spc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Joint spectral unmixing (three dyes, 64^3): simulate + unmix, time vs J.
add_executable(unmixing_bench unmixing_bench.cpp)
target_link_libraries(unmixing_bench PRIVATE hcsl_recon hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
target_compile_definitions(unmixing_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(unmixing_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Joint unmixing error against band count, noise and condition number (docs/results.md).
add_executable(unmixing_band_study unmixing_band_study.cpp)
target_link_libraries(unmixing_band_study PRIVATE hcsl_recon hcsl_twin hcsl_scene hcsl_optics TBB::tbb hcsl_warnings)
target_compile_definitions(unmixing_band_study PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(unmixing_band_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# --fidelity auto on every shipped scene against the reference and everything on (docs/fidelity.md).
add_executable(fidelity_auto_bench fidelity_auto_bench.cpp)
target_link_libraries(fidelity_auto_bench PRIVATE hcsl_twin hcsl_scene TBB::tbb fmt::fmt hcsl_warnings)
target_compile_definitions(fidelity_auto_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(fidelity_auto_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Attenuation correction through the operator (v2 captures, joint unmixing): time, iterations.
add_executable(attenuation_bench attenuation_bench.cpp)
target_link_libraries(attenuation_bench PRIVATE hcsl_recon hcsl_twin hcsl_scene TBB::tbb hcsl_warnings)
target_compile_definitions(attenuation_bench PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(attenuation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
