// hcsl.reconstruct, the Reconstruction object and hcsl.evaluate (recon/reconstruct.hpp,
// recon/evaluate.hpp).
#include <memory>
#include <optional>

#include <pybind11/stl.h>

#include "core/errors.hpp"
#include "python/bindings.hpp"
#include "python/conversions.hpp"
#include "recon/evaluate.hpp"
#include "recon/reconstruct.hpp"

namespace fs = std::filesystem;

namespace hcsl::python {

namespace {

struct ReconstructionObject {
  Capture capture;  // as reconstructed (its directory holds the frames and the truth)
  std::shared_ptr<TempDirectory> temp;  // an in-memory capture's directory, while needed
  recon::Reconstruction result;
};

std::shared_ptr<CaptureObject> capture_of(const py::handle& source) {
  if (is_path_like(source)) {
    auto c = std::make_shared<CaptureObject>();
    const fs::path dir = to_path(source);
    py::gil_scoped_release release;
    c->capture = read_capture(dir);
    c->on_disk = true;
    return c;
  }
  if (py::isinstance<Simulation>(source))
    return source.attr("capture").cast<std::shared_ptr<CaptureObject>>();
  if (py::isinstance<CaptureObject>(source)) return source.cast<std::shared_ptr<CaptureObject>>();
  throw py::type_error("reconstruct: expected a capture directory, a Capture or a Simulation");
}

std::shared_ptr<ReconstructionObject> reconstruct(
    const py::handle& source, const py::handle& frames, const std::string& solver,
    std::optional<double> epsilon, std::optional<double> tolerance, std::optional<double> tv_weight,
    const std::string& attenuation_correction, std::optional<double> extinction_ratio,
    std::vector<std::string> sets, bool flat_field, bool subtract_dark, bool mask_non_finite,
    bool censor_saturated, int max_iterations) {
  std::shared_ptr<CaptureObject> c = capture_of(source);
  if (!frames.is_none()) {
    auto replaced = std::make_shared<CaptureObject>(*c);
    replaced->frames = images_from_array(frames, "frames");
    if (replaced->frames.size() != c->capture.frames.size())
      throw ValueError("frames: the capture lists " + std::to_string(c->capture.frames.size()) +
                       ", got " + std::to_string(replaced->frames.size()) + " arrays");
    c = replaced;
  }
  recon::ReconstructOptions o;
  o.solver = recon::solver_from_string(solver);
  o.epsilon = epsilon;
  o.tolerance = tolerance;
  o.tv_weight = tv_weight;
  o.max_iterations = max_iterations;
  o.attenuation_correction = recon::attenuation_mode_from_string(attenuation_correction);
  o.extinction_per_scattering = extinction_ratio;
  o.sets = std::move(sets);
  o.preprocess.flat_field = flat_field;
  o.preprocess.subtract_dark = subtract_dark;
  o.preprocess.mask_non_finite = mask_non_finite;
  o.preprocess.censor_saturated = censor_saturated;
  recon::validate(o);
  auto out = std::make_shared<ReconstructionObject>();
  py::gil_scoped_release release;
  if (c->on_disk && c->frames.empty() && c->dark_frames.empty()) {
    out->capture = c->capture;
    out->temp = c->temp;
  } else {
    // recon/ reads a capture directory (it never sees the twin): an in-memory capture is
    // written to a private temporary directory first, exactly as write() would write it.
    out->temp = std::make_shared<TempDirectory>();
    const fs::path dir = out->temp->path / "capture";
    write_capture_directory(*c, dir, false);
    out->capture = read_capture(dir);
  }
  for (const auto& s : o.sets) {  // an unknown set: the command line's error
    bool found = false;
    std::string names;
    for (const auto& set : out->capture.pattern_sets) {
      found |= set.name == s;
      names += (names.empty() ? "'" : ", '") + set.name + "'";
    }
    if (!found)
      throw ValueError(out->capture.directory.string() +
                       "/capture.json: --set: no pattern set named '" + s + "' (the capture has " +
                       names + ")");
  }
  out->result = recon::reconstruct_capture(out->capture, o);
  return out;
}

py::object metrics_dict(const recon::Metrics& metrics) {
  return json_to_python(nlohmann::json::parse(recon::metrics_json(metrics)));
}

}  // namespace

void bind_recon(py::module_& m) {
  py::class_<ReconstructionObject, std::shared_ptr<ReconstructionObject>> cls(
      m, "Reconstruction",
      "A reconstruction (recon::Reconstruction): per pattern set the scattering depth "
      "sigma_s h per voxel, and the density when the capture's truth states sigma_s. volumes "
      "and densities are read-only float32 views (no copy), shape (nz, ny, nx).");
  cls.def_property_readonly("volumes",
                            [](py::object self) {
                              const auto& r = self.cast<const ReconstructionObject&>();
                              py::dict out;
                              for (const auto& s : r.result.sets)
                                out[py::str(s.name)] = grid_view(s.scattering_depth, self);
                              return out;
                            })
      .def_property_readonly("densities",
                             [](py::object self) {
                               const auto& r = self.cast<const ReconstructionObject&>();
                               py::dict out;
                               for (const auto& s : r.result.sets)
                                 if (!s.density.values.empty())
                                   out[py::str(s.name)] = grid_view(s.density, self);
                               return out;
                             })
      .def_property_readonly(
          "report",
          [](const ReconstructionObject& r) {
            return json_to_python(recon::to_json(r.result.report));
          },
          "reconstruction.json's content as a dict (docs/reconstruction.md)")
      .def(
          "write",
          [](const ReconstructionObject& r, const py::handle& dir, bool overwrite) {
            const fs::path path = to_path(dir);
            py::gil_scoped_release release;
            return recon::write_reconstruction(path, r.capture, r.result, overwrite);
          },
          py::arg("directory"), py::kw_only(), py::arg("overwrite") = false,
          "Writes what hcsl reconstruct writes (volume.vdb, reconstruction.json, figures, "
          "evaluation.json); returns the evaluation table text ('' without a ground truth).");

  m.def("reconstruct", &reconstruct, py::arg("source"), py::arg("frames") = py::none(),
        py::kw_only(), py::arg("solver") = "l1", py::arg("epsilon") = py::none(),
        py::arg("tolerance") = py::none(), py::arg("tv_weight") = py::none(),
        py::arg("attenuation_correction") = "auto", py::arg("extinction_ratio") = py::none(),
        py::arg("sets") = std::vector<std::string>{}, py::arg("flat_field") = false,
        py::arg("subtract_dark") = true, py::arg("mask_non_finite") = false,
        py::arg("censor_saturated") = true, py::arg("max_iterations") = 5000,
        "reconstruct(source, frames=None, *, solver='l1', ...) -> Reconstruction\n\n"
        "source: a capture directory, a Capture or a Simulation; frames: optional arrays "
        "(count, height, width) replacing the capture's frames. The options are hcsl "
        "reconstruct's (solver l1|ls|nnls|tv|tv3d|l1-constrained, epsilon/tolerance/tv_weight "
        "None = auto, attenuation_correction auto|on|off, ...). An in-memory capture is written "
        "to a private temporary directory first (recon/ reads capture directories). Releases the "
        "GIL.");
  m.def(
      "evaluate",
      [](const py::handle& volume, const py::handle& truth, std::optional<double> threshold) {
        scene::DenseGrid v = grid_from_array(volume, "volume");
        scene::DenseGrid t = grid_from_array(truth, "truth");
        recon::Metrics metrics;
        {
          py::gil_scoped_release release;
          metrics = recon::evaluate(v, t, threshold.value_or(-1.0));
        }
        return metrics_dict(metrics);
      },
      py::arg("volume"), py::arg("truth"), py::arg("threshold") = py::none(),
      "evaluate(volume, truth, threshold=None) -> dict: relative_l2, psnr_db, iou, threshold "
      "and the recovery per plane along x (recon/evaluate.hpp), as hcsl evaluate reports them. "
      "Both arrays (nz, ny, nx), copied.");
}

}  // namespace hcsl::python
