// hcsl.measure, hcsl.read_dataset and hcsl.read_model / Model.classify: compressive
// measurement and classification of images (nn/; docs/classification.md).
// Images are (count, height, width) or (count, pixels) arrays, pixels row-major: exactly the
// layout of nn's pixels x count column-major matrices, so they are copied once with memcpy
// (nn's functions take an owning Eigen matrix); measurements come back as (count, M) float64
// arrays that own the result without a further copy.
#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>

#include <pybind11/stl.h>
#include <Eigen/Dense>

#include "core/errors.hpp"
#include "nn/classifier.hpp"
#include "nn/dataset.hpp"
#include "nn/measurement.hpp"
#include "nn/model_io.hpp"
#include "python/bindings.hpp"
#include "python/conversions.hpp"

namespace hcsl::python {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

Eigen::MatrixXf images_matrix(const py::handle& images) {
  FloatArray a = FloatArray::ensure(images);
  if (!a || (a.ndim() != 2 && a.ndim() != 3))
    throw ValueError("images: expected an array (count, height, width) or (count, pixels)");
  const py::ssize_t count = a.shape(0);
  const py::ssize_t pixels = a.size() / std::max<py::ssize_t>(count, 1);
  Eigen::MatrixXf m(pixels, count);
  if (a.size() > 0)
    std::memcpy(m.data(), a.data(), sizeof(float) * static_cast<std::size_t>(a.size()));
  return m;
}

// (count, M) array owning the matrix (M x count, column-major): no copy.
py::array_t<double> measurements_array(Eigen::MatrixXd&& y) {
  auto* owned = new Eigen::MatrixXd(std::move(y));
  py::capsule base(owned, [](void* p) { delete static_cast<Eigen::MatrixXd*>(p); });
  return py::array_t<double>(
      {static_cast<py::ssize_t>(owned->cols()), static_cast<py::ssize_t>(owned->rows())},
      owned->data(), base);
}

nn::NoiseOptions noise_options(double snr_db, const std::string& domain, std::uint64_t seed) {
  nn::NoiseOptions noise;
  noise.snr_db = snr_db;
  noise.domain = nn::noise_domain_from_string(domain);
  noise.seed = seed;
  return noise;
}

py::array_t<double> measure_with(const nn::MeasurementSpec& spec, const py::handle& images,
                                 const nn::NoiseOptions& noise) {
  Eigen::MatrixXf x = images_matrix(images);
  Eigen::MatrixXd y;
  {
    py::gil_scoped_release release;
    nn::Measurement op(spec);
    if (x.rows() != op.pixels())
      throw ValueError("images: " + std::to_string(x.rows()) + " pixels per image, the " +
                       "measurement is for " + std::to_string(op.pixels()));
    y = op.measure(x, noise);
  }
  return measurements_array(std::move(y));
}

}  // namespace

void bind_nn(py::module_& m) {
  const double inf = std::numeric_limits<double>::infinity();
  m.def(
      "measure",
      [](const py::handle& images, std::int64_t measurements, std::uint64_t seed,
         const std::string& kind, bool exclude_dc, bool zero_pad, double snr_db,
         const std::string& noise_domain, std::uint64_t noise_seed) {
        FloatArray a = FloatArray::ensure(images);
        if (!a || a.ndim() < 2) throw ValueError("images: expected a 2-D or 3-D array");
        nn::MeasurementSpec spec;
        spec.pixels = a.size() / std::max<py::ssize_t>(a.shape(0), 1);
        spec.measurements = measurements;
        spec.seed = seed;
        spec.kind = nn::measurement_kind_from_string(kind);
        spec.exclude_dc = exclude_dc;
        spec.zero_pad = zero_pad;
        return measure_with(spec, a, noise_options(snr_db, noise_domain, noise_seed));
      },
      py::arg("images"), py::arg("measurements"), py::kw_only(), py::arg("seed") = 1,
      py::arg("kind") = "hadamard", py::arg("exclude_dc") = true, py::arg("zero_pad") = false,
      py::arg("snr_db") = inf, py::arg("noise_domain") = "image", py::arg("noise_seed") = 1,
      "measure(images, measurements, *, seed=1, kind='hadamard'|'binary'|'complementary', ...) "
      "-> (count, M) float64: the double-permuted Walsh-Hadamard measurement of each image "
      "(nn/measurement.hpp), noise at snr_db when finite. Releases the GIL.");

  m.def(
      "read_dataset",
      [](const py::handle& path, const py::handle& labels) {
        const auto p = to_path(path);
        const auto l = labels.is_none() ? std::filesystem::path() : to_path(labels);
        nn::Dataset data;
        {
          py::gil_scoped_release release;
          data = nn::read_dataset(p, l);
        }
        py::array_t<float> images({static_cast<py::ssize_t>(data.size()),
                                   static_cast<py::ssize_t>(data.height),
                                   static_cast<py::ssize_t>(data.width)});
        if (data.images.size() > 0)
          std::memcpy(images.mutable_data(), data.images.data(),
                      sizeof(float) * static_cast<std::size_t>(data.images.size()));
        py::dict d;
        d["images"] = images;
        d["labels"] =
            py::array_t<int>(static_cast<py::ssize_t>(data.labels.size()), data.labels.data());
        d["classes"] = data.class_names;
        d["names"] = data.sample_names;
        return d;
      },
      py::arg("path"), py::arg("labels") = py::none(),
      "read_dataset(path, labels=None) -> dict(images (count, height, width) float32, labels, "
      "classes, names): a class-folder, IDX or CSV dataset (nn/dataset.hpp).");

  py::class_<nn::Classifier, std::shared_ptr<nn::Classifier>> model(
      m, "Model", "A trained compressive classifier (hcsl classify train's MODEL_DIR).");
  model.def_property_readonly("classes", [](const nn::Classifier& c) { return c.classes; })
      .def_property_readonly(
          "image_shape", [](const nn::Classifier& c) { return py::make_tuple(c.height, c.width); })
      .def_property_readonly("measurements",
                             [](const nn::Classifier& c) { return c.measurement.measurements; })
      .def_property_readonly("metrics",
                             [](const nn::Classifier& c) { return json_to_python(c.metrics); })
      .def(
          "measure",
          [](const nn::Classifier& c, const py::handle& images, double snr_db,
             const std::string& noise_domain, std::uint64_t noise_seed) {
            return measure_with(c.measurement, images,
                                noise_options(snr_db, noise_domain, noise_seed));
          },
          py::arg("images"), py::kw_only(), py::arg("snr_db") = inf,
          py::arg("noise_domain") = "image", py::arg("noise_seed") = 1,
          "The model's measurement of each image: (count, M) float64.")
      .def(
          "classify",
          [](const nn::Classifier& c, const py::handle& images, const std::string& method,
             double snr_db, const std::string& noise_domain, std::uint64_t noise_seed) {
            if (method != "network" && method != "smashed")
              throw ValueError("method: expected one of network, smashed, got " + method);
            Eigen::MatrixXf x = images_matrix(images);
            std::vector<int> labels;
            {
              py::gil_scoped_release release;
              nn::Measurement op(c.measurement);
              if (op.fingerprint() != c.measurement_fingerprint)
                throw ValueError(
                    "the measurement rebuilt from the model's seed differs from the "
                    "one it was trained with (fingerprint mismatch)");
              if (x.rows() != op.pixels())
                throw ValueError("images: " + std::to_string(x.rows()) +
                                 " pixels per image, the model takes " +
                                 std::to_string(op.pixels()));
              Eigen::MatrixXd y = op.measure(x, noise_options(snr_db, noise_domain, noise_seed));
              labels = method == "network" ? c.predict_network(y) : c.predict_smashed(y);
            }
            return py::array_t<int>(static_cast<py::ssize_t>(labels.size()), labels.data());
          },
          py::arg("images"), py::kw_only(), py::arg("method") = "network", py::arg("snr_db") = inf,
          py::arg("noise_domain") = "image", py::arg("noise_seed") = 1,
          "classify(images, *, method='network'|'smashed', snr_db=inf) -> int array of class "
          "indices into classes. Releases the GIL.");
  m.def(
      "read_model",
      [](const py::handle& dir) {
        const auto p = to_path(dir);
        py::gil_scoped_release release;
        return std::make_shared<nn::Classifier>(nn::read_model(p));
      },
      py::arg("directory"), "read_model(directory) -> Model (hcsl classify train's output).");
}

}  // namespace hcsl::python
