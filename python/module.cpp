// The Python module `hcsl` (docs/python.md).
#include <tbb/global_control.h>

#include <memory>

#include "core/progress.hpp"
#include "core/version.hpp"
#include "python/bindings.hpp"
#include "python/errors.hpp"

namespace py = pybind11;

PYBIND11_MODULE(hcsl, m) {
  m.doc() =
      "hcsl: hyperspectral compressive structured light (digital twin, reconstruction, optics "
      "design, compressive classification). docs/python.md.";
  m.attr("__version__") = hcsl::kVersion;
  hcsl::python::register_errors(m);
  hcsl::python::bind_scene(m);
  hcsl::python::bind_simulate(m);
  hcsl::python::bind_capture(m);
  hcsl::python::bind_recon(m);
  hcsl::python::bind_optics(m);
  hcsl::python::bind_nn(m);
  m.def(
      "set_threads",
      [](int threads) {
        static std::unique_ptr<tbb::global_control> control;
        control.reset();
        if (threads > 0)
          control = std::make_unique<tbb::global_control>(
              tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      },
      py::arg("threads"),
      "set_threads(n): at most n worker threads for hcsl's parallel kernels (hcsl --threads); "
      "0 = TBB's default. Results do not depend on it.");
  m.def(
      "set_progress", [](bool enabled) { hcsl::Progress::set_enabled(enabled); },
      py::arg("enabled"), "Progress bars on a terminal on (the default) or off (hcsl --quiet).");
}
