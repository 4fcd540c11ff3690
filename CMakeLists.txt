cmake_minimum_required(VERSION 3.20)
project(hcsl VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HCSL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HCSL_WARNINGS_AS_ERRORS "Treat warnings as errors in hcsl's own code" OFF)
option(HCSL_BUILD_TESTS "Build the doctest tests" ON)
option(HCSL_BUILD_BENCH "Build the bench executables" ON)
# libFuzzer targets (tests/fuzz/) with ASan + UBSan, clang only, in their own build folder
# (`make fuzz` -> build-fuzz/). Builds only the fuzz targets and the libraries they need.
option(HCSL_FUZZ "Build only the libFuzzer targets (clang; ASan + UBSan + libFuzzer)" OFF)

# Warnings for hcsl's own targets (link hcsl_warnings privately).
add_library(hcsl_warnings INTERFACE)
target_compile_options(hcsl_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(HCSL_WARNINGS_AS_ERRORS)
  target_compile_options(hcsl_warnings INTERFACE -Werror)
endif()

if(HCSL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HCSL_FUZZ needs clang with libFuzzer (Debian: clang, libclang-rt-14-dev): "
                        "cmake -DCMAKE_CXX_COMPILER=clang++ -DHCSL_FUZZ=ON ... (or `make fuzz`)")
  endif()
  # Coverage instrumentation and both sanitizers for everything hcsl compiles; the fuzz
  # executables add -fsanitize=fuzzer (libFuzzer's main) at link time (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
elseif(HCSL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies. Order matters: OpenVDB's Find module folder carries its own FindTBB/FindOpenEXR,
# so everything with a CMake config is found first (see docs/building.md).
find_package(TBB 2021 CONFIG REQUIRED COMPONENTS tbb)
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(assimp 5 CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB 10 REQUIRED)

if(HCSL_FUZZ)
  # Only what the fuzz targets link is built (EXCLUDE_FROM_ALL: a library is built when a fuzz
  # target needs it).
  foreach(module core optics geometry scene nn)
    add_subdirectory(${module} EXCLUDE_FROM_ALL)
  endforeach()
  # UBSan reports TBB's sentinel-pointer casts in the one file that includes OpenVDB.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/scene/vdb_io.cpp DIRECTORY scene
    PROPERTIES COMPILE_OPTIONS
    "-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/ubsan-ignorelist.txt")
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(core)
add_subdirectory(optics)
add_subdirectory(geometry)
add_subdirectory(scene)
add_subdirectory(vehicles)
add_subdirectory(twin)
add_subdirectory(recon)
add_subdirectory(nn)
add_subdirectory(study)
add_subdirectory(spc)
add_subdirectory(tools)
# The Python module `hcsl` (python/, docs/python.md): on when pybind11 is found.
add_subdirectory(python)

if(HCSL_BUILD_TESTS)
  find_package(doctest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
  # The fuzz harnesses as ordinary executables that replay the seed corpora and every
  # reproducer (tests/fuzz/corpus), plus the regression tests of the bugs fuzzing found.
  add_subdirectory(tests/fuzz)
endif()
if(HCSL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
