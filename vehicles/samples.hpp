// Renders the individual images of a vehicle data set: a background-subtracted chip, a frame of
// a vehicle driving an elliptical route, or a composite of vehicles (optionally translated and
// partly occluded) on a textured background. Every image draws its random choices from its own
// stream Rng(seed, kind, class, index) (video: per lap), so images can be rendered in any
// order on any number of threads with identical results.
#pragma once

#include <nlohmann/json.hpp>

#include "core/image.hpp"
#include "vehicles/dataset_options.hpp"
#include "vehicles/ir_camera.hpp"

namespace hcsl::vehicles {

struct Sample {
  Image value;          // stored values in [0, 1]; physical = (value - value_zero) * value_scale
  Image clean;          // the same before noise (not clamped)
  Image vehicle_mask;   // fraction of each pixel covered by the (first) vehicle
  nlohmann::json meta;  // pose and per-image parameters
};

class SampleRenderer {
 public:
  // `options` must be resolved and valid.
  explicit SampleRenderer(const DatasetOptions& options);
  Sample render(int class_index, int index) const;
  Sample chip(int class_index, int index) const;
  Sample video_frame(int class_index, int index) const;
  Sample composite(int class_index, int index) const;

  // The dataset-wide linear map: physical quantity = (value - value_zero) * value_scale, in
  // W / (m^2 sr). Chips: band radiance minus the background estimate; video and composites:
  // band radiance.
  double value_scale() const { return m_value_scale; }
  double value_zero() const { return m_value_zero; }
  // NETD noise sigma in radiance, W / (m^2 sr).
  double netd_sigma() const { return m_netd_sigma; }
  const ThermalBand& band() const { return m_band; }
  const DatasetOptions& options() const { return m_options; }

 private:
  OrthoCamera camera(double elevation_deg, double pixel_size_m) const;
  void finish(Sample& sample, Image observed, const Image* background,
              std::uint64_t noise_seed) const;

  DatasetOptions m_options;
  ThermalBand m_band;
  double m_value_scale = 1.0, m_value_zero = 0.0;
  double m_netd_sigma = 0.0;
  Image m_fixed_pattern;  // radiance offsets of this sensor (empty: none)
};

}  // namespace hcsl::vehicles
