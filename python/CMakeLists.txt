# The Python module `hcsl` (docs/python.md): pybind11 bindings of the library's public API.
# On by default when pybind11 is found (Debian: pybind11-dev, python3-pybind11, with python3-dev
# and python3-numpy; tools/install-deps.sh installs them). The module is built against Debian's
# /usr/bin/python3 (the one with numpy) unless -DPython_EXECUTABLE=... names another, so a
# pyenv or venv python3 earlier on PATH is not picked up by accident.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the hcsl module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
# Off by default in a sanitizer build: the interpreter would have to preload the ASan runtime.
set(hcsl_python_default ${pybind11_FOUND})
if(HCSL_SANITIZE)
  set(hcsl_python_default OFF)
endif()
option(HCSL_BUILD_PYTHON "Build the Python module hcsl (needs pybind11)" ${hcsl_python_default})
if(NOT HCSL_BUILD_PYTHON)
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "HCSL_BUILD_PYTHON needs pybind11 (Debian: apt-get install pybind11-dev "
                      "python3-pybind11 python3-dev; or run tools/install-deps.sh)")
endif()

# The static libraries end up in a shared object: position-independent code for all of them.
foreach(lib hcsl_core hcsl_optics hcsl_geometry hcsl_scene hcsl_twin hcsl_recon hcsl_nn)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

pybind11_add_module(hcsl_python MODULE NO_EXTRAS
  module.cpp
  errors.cpp
  conversions.cpp
  config_input.cpp
  scene_binding.cpp
  simulate_binding.cpp
  capture_binding.cpp
  recon_binding.cpp
  optics_binding.cpp
  nn_binding.cpp
)
set_target_properties(hcsl_python PROPERTIES OUTPUT_NAME hcsl
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(hcsl_python PRIVATE hcsl_twin hcsl_recon hcsl_nn hcsl_optics hcsl_scene
  hcsl_core TBB::tbb hcsl_warnings)
# numpy's headers are not needed: pybind11/numpy.h talks to numpy through its C API at run time.

# Where `cmake --install` puts the module: Debian's dist-packages under the prefix (on sys.path
# of /usr/bin/python3 for the default prefix /usr/local); elsewhere add it to PYTHONPATH.
set(HCSL_PYTHON_INSTALL_DIR
  "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Install folder of the hcsl Python module, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS hcsl_python LIBRARY DESTINATION ${HCSL_PYTHON_INSTALL_DIR} COMPONENT python)
