#include "study/classification_point.hpp"

#include <cstdint>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "nn/dataset.hpp"
#include "vehicles/dataset_writer.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::study {

namespace fs = std::filesystem;

namespace {

vehicles::DatasetOptions parse_dataset(const ConfigNode& node) {
  vehicles::DatasetOptions o;
  o.kind = vehicles::parse_kind(node.choice("kind", {"chips", "video", "composite"}, "chips"));
  if (node.has("per_class") && node.has("counts"))
    node.fail_key("counts", "give either per_class or counts, not both");
  if (node.has("per_class"))
    o.counts.assign(vehicles::kVehicleClassCount,
                    static_cast<int>(node.integer_in("per_class", 1, 1000000)));
  if (node.has("counts"))
    for (auto c : node.child("counts").as_integers(vehicles::kVehicleClassCount)) {
      if (c < 0 || c > 1000000) node.fail_key("counts", "expected whole numbers 0 to 1000000");
      o.counts.push_back(static_cast<int>(c));
    }
  if (node.has("size")) o.size = static_cast<int>(node.integer_in("size", 1, 4096));
  if (node.has("pixel_size_m")) o.pixel_size_m = node.number_in("pixel_size_m", 1e-6, 1e3);
  o.seed = static_cast<std::uint64_t>(node.integer_in("seed", 0, INT64_MAX, 1));
  o.supersampling = static_cast<int>(node.integer_in("supersampling", 1, 16, o.supersampling));
  o.elevation_deg = node.number_in("elevation_deg", 1.0, 90.0, o.elevation_deg);
  o.elevation_jitter_deg =
      node.number_in("elevation_jitter_deg", 0.0, 45.0, o.elevation_jitter_deg);
  o.scale_jitter = node.number_in("scale_jitter", 0.0, 0.5, o.scale_jitter);
  o.dims_jitter = node.number_in("dims_jitter", 0.0, 0.5, o.dims_jitter);
  o.netd_mk = node.number_in("netd_mk", 0.0, 1e4, o.netd_mk);
  if (node.has("snr_db")) o.snr_db = node.number_in("snr_db", -100.0, 300.0);
  o.fpn_mk = node.number_in("fpn_mk", 0.0, 1e4, o.fpn_mk);
  o.translate_px = node.number_in("translate_px", 0.0, 1e4, o.translate_px);
  o.occlusion = node.number_in("occlusion", 0.0, 1.0, o.occlusion);
  vehicles::DatasetOptions resolved = vehicles::resolve(o);
  try {
    vehicles::validate(resolved);
  } catch (const ValueError& e) {
    node.fail(e.what());
  }
  return resolved;
}

nn::ClassifierConfig parse_classifier(const ConfigNode& node) {
  nn::ClassifierConfig c;
  try {
    c.kind = nn::measurement_kind_from_string(node.string("measurement", "hadamard"));
  } catch (const ValueError& e) {
    node.fail_key("measurement", e.what());
  }
  if (node.has("fraction") && node.has("measurements"))
    node.fail_key("measurements", "give either fraction or measurements, not both");
  if (node.has("fraction")) c.fraction = node.number_in("fraction", 1e-9, 1.0);
  if (node.has("measurements")) c.measurements = node.integer_in("measurements", 1, INT64_MAX);
  if (!node.has("fraction") && !node.has("measurements"))
    node.fail_key("fraction", "missing: give fraction (M/N) or measurements (M)");
  c.hidden = static_cast<int>(node.integer_in("hidden", 1, 100000, c.hidden));
  try {
    c.trainer = nn::trainer_from_string(node.string("trainer", "scg"));
  } catch (const ValueError& e) {
    node.fail_key("trainer", e.what());
  }
  c.exclude_dc = !node.boolean("keep_dc", false);
  const int epochs = static_cast<int>(node.integer_in("epochs", 1, 1000000, c.scg.epochs));
  c.scg.epochs = c.adam.epochs = epochs;
  c.split.stratified = node.boolean("stratified", false);
  return c;
}

}  // namespace

ClassificationSetup parse_classification_setup(const nlohmann::json& document,
                                               const std::string& label, std::uint64_t seed) {
  const ConfigNode root = ConfigNode::parse(document.dump(2), label);
  ClassificationSetup setup = parse_classification_setup(root, seed);
  root.reject_unknown_keys();
  return setup;
}

ClassificationSetup parse_classification_setup(const ConfigNode& root, std::uint64_t seed) {
  if (!root.is_object()) root.fail("expected an object with dataset, classifier and test");
  ClassificationSetup setup;
  setup.dataset = parse_dataset(root.child("dataset"));
  setup.classifier = parse_classifier(root.child("classifier"));
  setup.classifier.seed = seed;
  setup.test_noise.seed = seed + 1000;
  if (auto test = root.optional_child("test")) {
    if (test->has("snr_db")) setup.test_noise.snr_db = test->number_in("snr_db", -100.0, 300.0);
    try {
      setup.test_noise.domain = nn::noise_domain_from_string(test->string("noise_domain", "image"));
    } catch (const ValueError& e) {
      test->fail_key("noise_domain", e.what());
    }
  }
  // The measurement must fit the images (M <= N, a power-of-two N): checked now.
  const std::int64_t pixels = static_cast<std::int64_t>(vehicles::image_width_px(setup.dataset)) *
                              vehicles::image_height_px(setup.dataset);
  try {
    (void)nn::measurement_spec(setup.classifier, pixels);
  } catch (const ValueError& e) {
    root.child("classifier").fail(e.what());
  }
  return setup;
}

ClassificationFigures run_classification(const ClassificationSetup& setup,
                                         const fs::path& scratch) {
  vehicles::DatasetOptions options = setup.dataset;
  // The same images `hcsl dataset vehicles` writes (16-bit PNG), read back as `hcsl classify`
  // reads them, so a point equals the CLI's train + test of that data set.
  vehicles::write_vehicle_dataset(options, scratch, false);
  const nn::Dataset data = nn::read_dataset(scratch);
  nn::TrainOutput trained = nn::train_classifier(data, setup.classifier);
  ClassificationFigures figures;
  figures.measurements = trained.model.measurement.measurements;
  if (setup.test_noise.enabled()) {
    const nn::TestOutput tested =
        nn::test_classifier(trained.model, data, trained.model.split.test, setup.test_noise);
    figures.network_accuracy = tested.network.accuracy();
    figures.smashed_filter_accuracy = tested.smashed.accuracy();
    figures.test_samples = tested.network.total();
  } else {
    figures.network_accuracy = trained.network_test.accuracy();
    figures.smashed_filter_accuracy = trained.smashed_test.accuracy();
    figures.test_samples = trained.network_test.total();
  }
  return figures;
}

}  // namespace hcsl::study
