// The Python module `hcsl` (docs/python.md): one bind_* function per library area, and the
// objects the areas pass between them.
//   Scene        scene::Scene, held by shared_ptr (a Simulation keeps its scene alive)
//   Simulation   twin::SimulatedFrames of a scene, all in memory
//   Capture      a capture: read from a directory (frames on disk, loaded on demand), or in memory
//                (a simulation's, or arrays given from Python)
// Long calls release the GIL (py::gil_scoped_release) around the library call only; Python
// objects are touched with the GIL held.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <vector>

#include <pybind11/pybind11.h>

#include "core/capture.hpp"
#include "core/image.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

namespace hcsl::python {

namespace py = pybind11;

struct Simulation {
  std::shared_ptr<scene::Scene> scene;
  twin::SimulatedFrames frames;
  // When the library call ran, on time.monotonic()'s clock (CLOCK_MONOTONIC), measured
  // after the GIL was released and before it was taken back.
  double native_start_s = 0.0, native_end_s = 0.0;
};

// A private temporary directory (mkdtemp), removed with everything in it on destruction.
struct TempDirectory {
  TempDirectory();
  ~TempDirectory();
  TempDirectory(const TempDirectory&) = delete;
  TempDirectory& operator=(const TempDirectory&) = delete;
  std::filesystem::path path;
};

struct CaptureObject {
  Capture capture;  // capture.directory is set when it was read from disk
  bool on_disk = false;
  std::shared_ptr<const Simulation> simulation;  // the frames, dark frames and truth in memory
  std::vector<Image> frames, dark_frames;        // arrays given from Python (replace the others)
  std::shared_ptr<TempDirectory> temp;           // where a capture built from a dict lives

  // Frame i in DN, from wherever it lives (loads from disk for a read capture).
  Image frame(std::size_t i) const;
  std::vector<Image> all_frames() const;
};

// Writes `c` as a capture directory (atomically; overwrite as the command line's --overwrite).
// A simulation's capture without replaced frames is written exactly as `hcsl simulate` writes it.
void write_capture_directory(const CaptureObject& c, const std::filesystem::path& dir,
                             bool overwrite);

inline double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void bind_scene(py::module_& m);
void bind_simulate(py::module_& m);
void bind_capture(py::module_& m);
void bind_recon(py::module_& m);
void bind_optics(py::module_& m);
void bind_nn(py::module_& m);

}  // namespace hcsl::python
