// hcsl.simulate, the Simulation object and hcsl.stripe_basis: the twin in memory, nothing
// written (twin/simulate.hpp).
#include <memory>

#include <pybind11/stl.h>

#include "python/bindings.hpp"
#include "python/conversions.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::python {

namespace {

std::shared_ptr<Simulation> simulate(std::shared_ptr<scene::Scene> scene) {
  auto sim = std::make_shared<Simulation>();
  sim->scene = scene;
  {
    py::gil_scoped_release release;
    sim->native_start_s = monotonic_seconds();
    sim->frames = twin::simulate_frames(*scene);
    sim->native_end_s = monotonic_seconds();
  }
  return sim;
}

}  // namespace

void bind_simulate(py::module_& m) {
  py::class_<Simulation, std::shared_ptr<Simulation>> cls(
      m, "Simulation",
      "A simulated capture in memory (twin::simulate_frames): frames in camera DN, one per "
      "pattern, in capture order. frames and dark_frames are (count, height, width) float32 "
      "copies; frame(i) is a read-only view without a copy.");
  cls.def_property_readonly("scene", [](const Simulation& s) { return s.scene; })
      .def_property_readonly("frames",
                             [](const Simulation& s) { return images_copy(s.frames.frames); })
      .def_property_readonly("dark_frames",
                             [](const Simulation& s) { return images_copy(s.frames.dark_frames); })
      .def(
          "frame",
          [](py::object self, std::size_t i) {
            const auto& s = self.cast<const Simulation&>();
            if (i >= s.frames.frames.size())
              throw py::index_error("frame " + std::to_string(i) + " of " +
                                    std::to_string(s.frames.frames.size()));
            return image_view(s.frames.frames[i], self);
          },
          py::arg("index"))
      .def_property_readonly("frame_count",
                             [](const Simulation& s) { return s.frames.frames.size(); })
      .def_property_readonly(
          "frame_info",
          [](const Simulation& s) {
            py::list out;
            for (const auto& f : s.frames.capture.frames) {
              py::dict d;
              d["file"] = f.file;
              d["set"] = f.set;
              d["pattern"] = f.pattern;
              out.append(d);
            }
            return out;
          },
          "per frame: its file name in a written capture, its pattern set and pattern index")
      .def_property_readonly(
          "truth",
          [](const Simulation& s) -> py::object {
            py::object scene = py::cast(s.scene);
            return scene.attr("truth");
          },
          "the scene's density grids (read-only views, no copy)")
      .def_property_readonly("capture",
                             [](std::shared_ptr<Simulation> s) {
                               auto c = std::make_shared<CaptureObject>();
                               c->capture = s->frames.capture;
                               c->simulation = s;
                               return c;
                             })
      .def_property_readonly(
          "timings",
          [](const Simulation& s) {
            py::dict d;
            d["integrator_s"] = s.frames.integrator_seconds;
            d["basis_s"] = s.frames.basis_seconds;
            d["patterns_s"] = s.frames.patterns_seconds;
            d["camera_s"] = s.frames.camera_seconds;
            d["basis_nonzeros"] = s.frames.basis_nonzeros;
            d["native_start_s"] = s.native_start_s;
            d["native_end_s"] = s.native_end_s;
            return d;
          },
          "seconds per stage; native_start_s/native_end_s: when the library "
          "call ran without the GIL, on time.monotonic()'s clock")
      .def(
          "write",
          [](const Simulation& s, const py::handle& dir, bool overwrite) {
            const auto path = to_path(dir);
            py::gil_scoped_release release;
            twin::write_simulated_capture(*s.scene, s.frames, path, overwrite);
          },
          py::arg("directory"), py::kw_only(), py::arg("overwrite") = false,
          "Writes the capture directory exactly as `hcsl simulate` does (atomically).");

  m.def(
      "simulate", &simulate, py::arg("scene"),
      "simulate(scene) -> Simulation: every pattern of every set, in memory (no file "
      "written), deterministic for the scene's seed whatever the thread count. Releases the GIL.");

  m.def(
      "stripe_basis",
      [](std::shared_ptr<scene::Scene> scene) {
        std::vector<twin::StripeBasis> bases;
        {
          py::gil_scoped_release release;
          bases = twin::stripe_bases(*scene);
        }
        py::list out;
        for (const auto& b : bases) {
          py::array_t<double> dense({static_cast<py::ssize_t>(b.stripes),
                                     static_cast<py::ssize_t>(b.height),
                                     static_cast<py::ssize_t>(b.width)});
          std::fill(dense.mutable_data(), dense.mutable_data() + dense.size(), 0.0);
          double* d = dense.mutable_data();
          const std::size_t pixels = b.pixels();
          for (std::size_t p = 0; p < pixels; ++p)
            for (std::uint32_t e = b.row_start[p]; e < b.row_start[p + 1]; ++e)
              d[static_cast<std::size_t>(b.stripe[e]) * pixels + p] += b.weight[e];
          out.append(dense);
        }
        return out;
      },
      py::arg("scene"),
      "stripe_basis(scene) -> list of float64 arrays (stripes, height, width): B(s, row, col), "
      "the scattering depth a superpixel sees per unit irradiance of stripe s (one basis for a "
      "grey scene, one per material with spectral materials, then the surfaces' own when they "
      "need one; with spectral extinction each basis once per pattern set, basis-major). Dense "
      "copies of the sparse basis.");
}

}  // namespace hcsl::python
