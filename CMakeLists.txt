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

# Warnings for hcsl's own targets (link hcsl_warnings privately).
add_library(hcsl_warnings INTERFACE)
target_compile_options(hcsl_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(HCSL_WARNINGS_AS_ERRORS)
  target_compile_options(hcsl_warnings INTERFACE -Werror)
endif()

if(HCSL_SANITIZE)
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
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB 10 REQUIRED)

add_subdirectory(core)
add_subdirectory(optics)
add_subdirectory(scene)
add_subdirectory(twin)
add_subdirectory(recon)
add_subdirectory(tools)

if(HCSL_BUILD_TESTS)
  find_package(doctest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HCSL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
