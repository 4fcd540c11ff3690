# Fuzz targets, one per input format hcsl reads (docs/reliability.md, "Fuzzing").
#   HCSL_FUZZ=ON (clang): fuzz_<target> libFuzzer executables with ASan + UBSan; run them with
#     tools/run-fuzzers.sh SECONDS.
#   otherwise (tests on): replay_<target>, the same harness with a plain main that runs every
#     file of tests/fuzz/corpus/<target>/ (seeds and reproducers), as the ctest fuzz.replay.<target>;
#     and test_fuzz, the regression tests of the bugs fuzzing found.
set(HCSL_FUZZ_TARGETS config capture scene png exr idx csv vdb)
set(HCSL_FUZZ_LIB_config hcsl_core)
set(HCSL_FUZZ_LIB_capture hcsl_core)
set(HCSL_FUZZ_LIB_scene hcsl_scene)
set(HCSL_FUZZ_LIB_png hcsl_core)
set(HCSL_FUZZ_LIB_exr hcsl_core)
set(HCSL_FUZZ_LIB_idx hcsl_nn)
set(HCSL_FUZZ_LIB_csv hcsl_nn)
set(HCSL_FUZZ_LIB_vdb hcsl_scene)

foreach(target ${HCSL_FUZZ_TARGETS})
  if(HCSL_FUZZ)
    set(exe fuzz_${target})
    add_executable(${exe} fuzz_${target}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe replay_${target})
    add_executable(${exe} fuzz_${target}.cpp replay_main.cpp)
    add_test(NAME fuzz.replay.${target}
      COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  endif()
  target_link_libraries(${exe} PRIVATE ${HCSL_FUZZ_LIB_${target}} hcsl_warnings)
  target_compile_definitions(${exe} PRIVATE HCSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

if(NOT HCSL_FUZZ)
  include(doctest)  # its discovery script variable is directory-scoped (tests/ is a sibling)
  hcsl_add_test_exe(test_fuzz
    SOURCES test_fuzz_regressions.cpp
    LIBS hcsl_scene hcsl_nn)
endif()

# The binary seeds' writer (run by hand once; its output is committed in corpus/).
if(NOT HCSL_FUZZ)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE hcsl_scene OpenEXR::OpenEXR Imath::Imath
    OpenVDB::openvdb)
  set_target_properties(fuzz_make_seeds PROPERTIES EXCLUDE_FROM_ALL ON
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
