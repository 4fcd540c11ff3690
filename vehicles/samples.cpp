#include "vehicles/samples.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"
#include "vehicles/background.hpp"
#include "vehicles/sensor_noise.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::vehicles {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kChipZero = 0.2;  // stored value of a zero radiance difference
// Stream tags for mix_seed (distinct per kind; video laps have their own).
constexpr std::uint64_t kChipStream = 1, kVideoStream = 2, kCompositeStream = 3, kLapStream = 102,
                        kSensorStream = 999;

double deg(double rad) {
  return rad * 180.0 / kPi;
}

// Half-extents of a vehicle's bounding box in its own frame (mirrors and exhaust included).
glm::dvec3 half_extent(const VehicleDims& d) {
  return {0.5 * d.length_m + 0.06, 0.5 * d.width_m + 0.18, d.height_m};
}

// Does the vehicle stay at least one pixel inside the image along the whole ellipse (a, b)?
bool route_fits(const OrthoCamera& cam, const VehicleDims& d, double a, double b) {
  const glm::dvec3 h = half_extent(d);
  constexpr int kSteps = 720;
  for (int k = 0; k < kSteps; ++k) {
    const double phi = 2.0 * kPi * k / kSteps;
    const double px = a * std::cos(phi), py = b * std::sin(phi);
    const double heading = std::atan2(b * std::cos(phi), -a * std::sin(phi));
    const double c = std::cos(heading), s = std::sin(heading);
    for (int corner = 0; corner < 8; ++corner) {
      const double x = (corner & 1) ? h.x : -h.x, y = (corner & 2) ? h.y : -h.y;
      const double z = (corner & 4) ? h.z : 0.0;
      const glm::dvec2 p = cam.project({px + c * x - s * y, py + s * x + c * y, z});
      if (p.x < 1.0 || p.x > cam.width_px - 1.0 || p.y < 1.0 || p.y > cam.height_px - 1.0)
        return false;
    }
  }
  return true;
}

std::pair<double, double> fit_route(const OrthoCamera& cam, const VehicleDims& d) {
  const glm::dvec3 h = half_extent(d);
  const double a = 0.5 * cam.width_px * cam.pixel_size_m - std::hypot(h.x, h.y) - cam.pixel_size_m;
  const double sin_e = std::sin(cam.elevation_deg * kPi / 180.0);
  if (a > 0.5)
    for (double b = 0.5 * cam.height_px * cam.pixel_size_m / sin_e; b > 0.3; b *= 0.97)
      if (route_fits(cam, d, a, b)) return {a, b};
  throw ValueError("the video patch (" + std::to_string(cam.width_px) + " x " +
                   std::to_string(cam.height_px) +
                   " px) cannot contain an elliptical route of this vehicle; raise --pixel-m");
}

// Where the ray through pixel (col, row) meets the horizontal plane z = z_m.
glm::dvec3 pixel_on_plane(const OrthoCamera& cam, double col, double row, double z_m) {
  glm::dvec3 o, d;
  cam.ray(col, row, o, d);
  return o + d * ((z_m - o.z) / d.z);
}

nlohmann::json temperatures_json(const ThermalSignature& s) {
  nlohmann::json t;
  for (int p = 0; p < kPartCount; ++p)
    if (static_cast<Part>(p) != Part::Occluder)
      t[part_name(static_cast<Part>(p))] = std::round(s.parts[p].temperature_k * 1000.0) / 1000.0;
  return t;
}

nlohmann::json dims_json(const VehicleDims& d) {
  return {{"length_m", d.length_m}, {"width_m", d.width_m}, {"height_m", d.height_m}};
}

// One vehicle instance: shape, temperatures and its radiance table.
struct Instance {
  VehicleDims dims;
  ThermalSignature signature;
};

// The ground's leaving radiance with the reflected sky term computed once.
GroundRadiance ground_radiance(const ThermalBand& band, const GroundTexture& ground, double sky_k) {
  const double eps = ground.model().emissivity;
  const double reflected = sky_k > 0.0 ? (1.0 - eps) * band.radiance(sky_k) : 0.0;
  // The cache lives in the (copied) closure: each render call owns one, on one thread.
  return [&band, &ground, eps, reflected, cache = GroundCache{}](double x, double y) mutable {
    return eps * band.radiance(ground.temperature_k(x, y, &cache)) + reflected;
  };
}

Instance draw_instance(VehicleClass vc, const DatasetOptions& o, Rng& rng) {
  Instance v;
  v.dims = jitter_dims(nominal_dims(vc), o.dims_jitter, rng);
  v.signature = jitter_signature(nominal_signature(vc), o.thermal, rng);
  return v;
}

}  // namespace

SampleRenderer::SampleRenderer(const DatasetOptions& options)
    : m_options(options), m_band(options.band_lo_um, options.band_hi_um) {
  // Fixed, dataset-wide maps so that images stay comparable: chips span a difference from
  // -0.2 / 0.8 of [L(400 K) - L(300 K)] up to that difference; video and composites span the
  // black-body radiances of 280 K to 400 K (a 16-bit step is ~2 mW/(m^2 sr), far below the noise).
  const double l300 = m_band.radiance(300.0), l400 = m_band.radiance(400.0);
  if (m_options.kind == DatasetKind::Chips) {
    m_value_zero = kChipZero;
    m_value_scale = (l400 - l300) / (1.0 - kChipZero);
  } else {
    const double l280 = m_band.radiance(280.0);
    m_value_scale = l400 - l280;
    m_value_zero = -l280 / m_value_scale;
  }
  const double per_k = m_band.radiance_per_kelvin(m_options.ground.temperature_k);
  m_netd_sigma = m_options.netd_mk * 1e-3 * per_k;
  if (m_options.fpn_mk > 0.0)
    m_fixed_pattern =
        fixed_pattern(image_width_px(m_options), image_height_px(m_options),
                      m_options.fpn_mk * 1e-3 * per_k, mix_seed(m_options.seed, kSensorStream));
}

OrthoCamera SampleRenderer::camera(double elevation_deg, double pixel_size_m) const {
  OrthoCamera cam;
  cam.width_px = image_width_px(m_options);
  cam.height_px = image_height_px(m_options);
  cam.pixel_size_m = pixel_size_m;
  cam.elevation_deg = elevation_deg;
  cam.azimuth_deg = 90.0;
  return cam;
}

Sample SampleRenderer::render(int class_index, int index) const {
  switch (m_options.kind) {
    case DatasetKind::Chips:
      return chip(class_index, index);
    case DatasetKind::Video:
      return video_frame(class_index, index);
    case DatasetKind::Composite:
      return composite(class_index, index);
  }
  throw ValueError("unknown data set kind");
}

void SampleRenderer::finish(Sample& sample, Image observed, const Image* background,
                            std::uint64_t noise_seed) const {
  const std::size_t n = observed.data.size();
  Image clean = observed;
  if (background)
    for (std::size_t k = 0; k < n; ++k) clean.data[k] -= background->data[k];
  // Temporal noise and the fixed pattern act on the sensor frame; the background estimate of a
  // chip comes from the same sensor (a long average), so its fixed pattern cancels.
  add_gaussian_noise(observed, m_netd_sigma, mix_seed(noise_seed, 1));
  Image physical = observed;
  for (std::size_t k = 0; k < n; ++k) {
    if (!m_fixed_pattern.data.empty() && !background) physical.data[k] += m_fixed_pattern.data[k];
    if (background) physical.data[k] -= background->data[k];
  }
  const auto to_value = [&](float v) {
    return static_cast<float>(m_value_zero + static_cast<double>(v) / m_value_scale);
  };
  sample.clean = clean;
  sample.value = physical;
  for (std::size_t k = 0; k < n; ++k) {
    sample.clean.data[k] = to_value(clean.data[k]);
    sample.value.data[k] = to_value(physical.data[k]);
  }
  if (m_options.snr_db)
    add_gaussian_noise(sample.value, snr_noise_sigma(sample.clean, *m_options.snr_db),
                       mix_seed(noise_seed, 2));
  for (float& v : sample.value.data) v = std::clamp(v, 0.0f, 1.0f);
}

Sample SampleRenderer::chip(int class_index, int index) const {
  const DatasetOptions& o = m_options;
  const VehicleClass vc = vehicle_class(class_index);
  Rng rng(o.seed, kChipStream, static_cast<std::uint64_t>(class_index),
          static_cast<std::uint64_t>(index));
  const Instance v = draw_instance(vc, o, rng);
  // Headings stratified over the class: one per 360/count degrees, jittered inside its slot.
  const int count = std::max(1, o.counts[static_cast<std::size_t>(class_index)]);
  const double heading_deg = 360.0 * (index + rng.uniform()) / count;
  const double elevation =
      o.elevation_deg + rng.uniform(-o.elevation_jitter_deg, o.elevation_jitter_deg);
  const double px = o.pixel_size_m * (1.0 + rng.uniform(-o.scale_jitter, o.scale_jitter));
  const GroundTexture ground(o.ground, rng.next());
  const std::uint64_t noise_seed = rng.next();

  OrthoCamera cam = camera(elevation, px);
  cam.target_m = {0.0, 0.0, 0.5 * v.dims.height_m};
  const RayScene scene(
      {build_vehicle_mesh(v.dims).transformed(heading_deg * kPi / 180.0, {0, 0, 0})});
  const auto ground_fn = ground_radiance(m_band, ground, o.sky_temperature_k);
  Rendering r =
      vehicles::render(cam, &scene, {part_radiances(m_band, v.signature, o.sky_temperature_k)},
                       ground_fn, o.supersampling, /*with_ground=*/true);

  Sample s;
  s.vehicle_mask = r.coverage[0];
  finish(s, std::move(r.radiance), &r.ground, noise_seed);
  s.meta = {{"class", class_index},       {"heading_deg", heading_deg},
            {"elevation_deg", elevation}, {"pixel_size_m", px},
            {"dims", dims_json(v.dims)},  {"temperatures_k", temperatures_json(v.signature)}};
  return s;
}

Sample SampleRenderer::video_frame(int class_index, int index) const {
  const DatasetOptions& o = m_options;
  const VehicleClass vc = vehicle_class(class_index);
  const int lap = index / o.frames_per_lap, frame = index % o.frames_per_lap;
  // Everything but the position and the noise is fixed per lap (one vehicle, one background).
  Rng rng(o.seed, kLapStream, static_cast<std::uint64_t>(class_index),
          static_cast<std::uint64_t>(lap));
  const Instance v = draw_instance(vc, o, rng);
  const double elevation =
      o.elevation_deg + rng.uniform(-o.elevation_jitter_deg, o.elevation_jitter_deg);
  const double px = o.pixel_size_m * (1.0 + rng.uniform(-o.scale_jitter, o.scale_jitter));
  const GroundTexture ground(o.ground, rng.next());
  const double phase0 = rng.uniform(0.0, 2.0 * kPi);
  const double direction = rng.uniform() < 0.5 ? 1.0 : -1.0;

  OrthoCamera cam = camera(elevation, px);
  const auto [a, b] = fit_route(cam, v.dims);
  const double phi = phase0 + direction * 2.0 * kPi * frame / o.frames_per_lap;
  const glm::dvec3 pos{a * std::cos(phi), b * std::sin(phi), 0.0};
  const double heading = std::atan2(direction * b * std::cos(phi), -direction * a * std::sin(phi));

  const RayScene scene({build_vehicle_mesh(v.dims).transformed(heading, glm::vec3(pos))});
  const auto ground_fn = ground_radiance(m_band, ground, o.sky_temperature_k);
  Rendering r =
      vehicles::render(cam, &scene, {part_radiances(m_band, v.signature, o.sky_temperature_k)},
                       ground_fn, o.supersampling);
  Sample s;
  s.vehicle_mask = r.coverage[0];
  finish(s, std::move(r.radiance), nullptr,
         mix_seed(o.seed, kVideoStream, static_cast<std::uint64_t>(class_index),
                  static_cast<std::uint64_t>(index)));
  const double hd = std::fmod(deg(heading) + 360.0, 360.0);
  s.meta = {{"class", class_index},
            {"sequence", lap},
            {"frame", frame},
            {"heading_deg", hd},
            {"position_m", {pos.x, pos.y}},
            {"route_semi_axes_m", {a, b}},
            {"elevation_deg", elevation},
            {"pixel_size_m", px},
            {"dims", dims_json(v.dims)},
            {"temperatures_k", temperatures_json(v.signature)}};
  return s;
}

Sample SampleRenderer::composite(int class_index, int index) const {
  const DatasetOptions& o = m_options;
  const VehicleClass vc = vehicle_class(class_index);
  Rng rng(o.seed, kCompositeStream, static_cast<std::uint64_t>(class_index),
          static_cast<std::uint64_t>(index));
  const double elevation =
      o.elevation_deg + rng.uniform(-o.elevation_jitter_deg, o.elevation_jitter_deg);
  const double px = o.pixel_size_m * (1.0 + rng.uniform(-o.scale_jitter, o.scale_jitter));
  const GroundTexture ground(o.ground, rng.next());
  const std::uint64_t noise_seed = rng.next();
  OrthoCamera cam = camera(elevation, px);
  const double w = cam.width_px, h = cam.height_px;

  // Vehicles: the first centred plus the requested translation, the others placed at random
  // where they do not overlap.
  std::vector<TriangleMesh> meshes;
  std::vector<std::array<float, kPartCount>> radiances;
  nlohmann::json vehicles = nlohmann::json::array();
  std::vector<std::pair<glm::dvec3, double>> placed;  // ground position, footprint radius
  const int count = std::max(1, o.counts[static_cast<std::size_t>(class_index)]);
  const double tx = rng.uniform(-o.translate_px, o.translate_px);
  const double ty = rng.uniform(-o.translate_px, o.translate_px);
  float max_height_m = 0.0f;
  for (int k = 0; k < o.vehicles_per_image; ++k) {
    const Instance v = draw_instance(vc, o, rng);
    const double heading_deg =
        k == 0 ? 360.0 * (index + rng.uniform()) / count : rng.uniform(0.0, 360.0);
    const glm::dvec3 he = half_extent(v.dims);
    const double radius = std::hypot(he.x, he.y);
    double col = 0.5 * w + tx, row = 0.5 * h + ty;
    bool ok = k == 0;
    for (int attempt = 0; !ok && attempt < 100; ++attempt) {
      const double margin = radius / px + 1.0;
      if (w <= 2.0 * margin || h <= 2.0 * margin) break;
      col = rng.uniform(margin, w - margin);
      row = rng.uniform(margin, h - margin);
      const glm::dvec3 p = pixel_on_plane(cam, col, row, 0.5 * v.dims.height_m);
      ok = std::all_of(placed.begin(), placed.end(), [&](const auto& q) {
        return std::hypot(p.x - q.first.x, p.y - q.first.y) > radius + q.second + 0.3;
      });
    }
    if (!ok) continue;  // no room left for this one
    glm::dvec3 pos = pixel_on_plane(cam, col, row, 0.5 * v.dims.height_m);
    pos.z = 0.0;
    placed.emplace_back(pos, radius);
    meshes.push_back(
        build_vehicle_mesh(v.dims).transformed(heading_deg * kPi / 180.0, glm::vec3(pos)));
    max_height_m = std::max(max_height_m, meshes.back().bounds_max().z);
    radiances.push_back(part_radiances(m_band, v.signature, o.sky_temperature_k));
    vehicles.push_back({{"heading_deg", heading_deg},
                        {"position_m", {pos.x, pos.y}},
                        {"pixel_center", {col, row}},
                        {"dims", dims_json(v.dims)},
                        {"temperatures_k", temperatures_json(v.signature)}});
  }
  const auto ground_fn = ground_radiance(m_band, ground, o.sky_temperature_k);

  double target = 0.0, fraction = 0.0, edge_deg = 0.0;
  Rendering r;
  if (o.occlusion > 0.0) {
    // An occluding slab (canopy, camouflage net) above the vehicles whose straight edge is
    // placed so that the wanted fraction of the first vehicle's pixels lies behind it.
    target = o.occlusion;
    const double psi = rng.uniform(0.0, 2.0 * kPi);
    edge_deg = deg(psi);
    const glm::dvec2 nrm{std::cos(psi), std::sin(psi)};
    const Rendering free_view = [&] {
      const RayScene scene(meshes);
      return vehicles::render(cam, &scene, radiances, ground_fn, o.supersampling);
    }();
    const Image& cov = free_view.coverage[0];
    const double c0 = 0.5 * w + tx, r0 = 0.5 * h + ty;
    std::vector<std::pair<double, double>> along;  // (signed distance along nrm, coverage)
    double total = 0.0;
    for (int row = 0; row < cam.height_px; ++row)
      for (int col = 0; col < cam.width_px; ++col)
        if (cov.at(row, col) > 0.0f) {
          along.emplace_back(nrm.x * (col + 0.5 - c0) + nrm.y * (row + 0.5 - r0), cov.at(row, col));
          total += cov.at(row, col);
        }
    // The edge offset at which the covered fraction beyond it is the target, each pixel's
    // coverage spread over one pixel along the normal (bisection on a monotone function).
    const auto hidden = [&](double e) {
      double sum = 0.0;
      for (const auto& [dist, c] : along) sum += c * std::clamp(dist - e + 0.5, 0.0, 1.0);
      return sum;
    };
    double lo = -0.5 * (w + h), hi = 0.5 * (w + h);
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (hidden(mid) > target * total ? lo : hi) = mid;
    }
    const double edge = 0.5 * (lo + hi);
    // A straight strip (a tree line, an overpass) across the image: from the edge on, as wide
    // as the vehicle is long plus a metre, so it hides everything of the vehicle beyond the edge.
    const glm::dvec2 centre{c0 + nrm.x * edge, r0 + nrm.y * edge}, tangent{-nrm.y, nrm.x};
    const double big = 4.0 * (w + h);
    const double band_px = (2.0 * placed.front().second + 1.0) / px;
    const double z_occ = max_height_m + 0.6;
    const glm::dvec2 q[4] = {centre + tangent * big, centre - tangent * big,
                             centre - tangent * big + nrm * band_px,
                             centre + tangent * big + nrm * band_px};
    TriangleMesh occ;
    for (const auto& p : q) occ.vertices.push_back(glm::vec3(pixel_on_plane(cam, p.x, p.y, z_occ)));
    occ.triangles = {{0, 1, 2}, {0, 2, 3}};
    occ.parts = {Part::Occluder, Part::Occluder};
    meshes.push_back(occ);
    radiances.push_back(part_radiances(m_band, nominal_signature(vc), o.sky_temperature_k));
    const RayScene scene(meshes);
    r = vehicles::render(cam, &scene, radiances, ground_fn, o.supersampling);
    double seen = 0.0;
    for (float c : r.coverage[0].data) seen += c;
    fraction = total > 0.0 ? 1.0 - seen / total : 0.0;
  } else {
    const RayScene scene(meshes);
    r = vehicles::render(cam, &scene, radiances, ground_fn, o.supersampling);
  }
  Sample s;
  s.vehicle_mask = r.coverage[0];
  finish(s, std::move(r.radiance), nullptr, noise_seed);
  s.meta = {{"class", class_index},
            {"vehicles", vehicles},
            {"translation_px", {tx, ty}},
            {"elevation_deg", elevation},
            {"pixel_size_m", px}};
  if (o.occlusion > 0.0) {
    s.meta["occlusion_target"] = target;
    s.meta["occlusion_fraction"] = fraction;
    s.meta["occluder_edge_normal_deg"] = edge_deg;
  }
  return s;
}

}  // namespace hcsl::vehicles
