#include "core/capture_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "core/capture.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl {

namespace {

const std::vector<std::string> kCameraModels = {"pinhole", "orthographic"};
const std::vector<std::string> kProjectorModels = {"collimated", "divergent"};

// Version-1 geometry keys that a version-2 file must not have (their v2 places in brackets).
const std::vector<std::pair<std::string, std::string>> kVersion1Keys = {
    {"volume_voxels", "geometry.volume.voxels"},
    {"voxel_size_mm", "geometry.volume.voxel_size_mm"},
    {"light_direction", "geometry.projector.rotation"},
    {"view_direction", "geometry.camera.rotation"},
    {"stripe_axis", "geometry.projector.rotation"},
    {"frame_rows_axis", "geometry.camera.rotation"},
    {"frame_cols_axis", "geometry.camera.rotation"},
    {"binning", "geometry.camera.binning"},
    {"frame_width_px", "geometry.camera.width_px"},
    {"frame_height_px", "geometry.camera.height_px"}};

std::string number_text(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& msg) {
  throw ConfigError(source, 0, key, msg);
}

void check_finite(const std::string& source, const std::string& key, double v) {
  if (!std::isfinite(v)) fail(source, key, "must be a finite number, got " + number_text(v));
}

void check_positive(const std::string& source, const std::string& key, double v) {
  check_finite(source, key, v);
  if (!(v > 0.0)) fail(source, key, "must be > 0, got " + number_text(v));
}

void check_vec3(const std::string& source, const std::string& key, const Vec3d& v) {
  for (int a = 0; a < 3; ++a) check_finite(source, key + "[" + std::to_string(a) + "]", v[a]);
}

void check_rotation(const std::string& source, const std::string& key, const Rotation3d& r) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      check_finite(source, key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]", r[i][j]);
  const double err = rotation_orthonormality_error(r);
  if (err > kRotationTolerance)
    fail(source, key,
         "is not a rotation: max |R R^T - I| = " + number_text(err) +
             " (must be <= 1e-6; rows are the matrix rows, world <- local)");
  const double det = rotation_determinant(r);
  if (std::fabs(det - 1.0) > kRotationTolerance)
    fail(source, key,
         "is not a rotation: det = " + number_text(det) + " (must be +1; -1 is a reflection)");
}

// A key of the other model must be unset in memory (it would be lost on writing).
void check_unset(const std::string& source, const std::string& key, bool is_set,
                 const std::string& belongs_to, const std::string& actual) {
  if (is_set) fail(source, key, "is only for " + belongs_to + "; the model is '" + actual + "'");
}

nlohmann::json vec3_json(const Vec3d& v) {
  return nlohmann::json::array({v[0], v[1], v[2]});
}

nlohmann::json rotation_json(const Rotation3d& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r) rows.push_back(nlohmann::json::array({row[0], row[1], row[2]}));
  return rows;
}

Vec3d read_vec3(const ConfigNode& node, const std::string& key) {
  auto v = node.child(key).as_numbers(3);
  return {v[0], v[1], v[2]};
}

Rotation3d read_rotation(const ConfigNode& node, const std::string& key) {
  auto rows = node.child(key).elements();
  if (rows.size() != 3)
    node.fail_key(key,
                  "expected 3 rows of 3 numbers, got " + std::to_string(rows.size()) + " rows");
  Rotation3d r{};
  for (int i = 0; i < 3; ++i) {
    auto row = rows[i].as_numbers(3);
    for (int j = 0; j < 3; ++j) r[i][j] = row[j];
  }
  return r;
}

// Keys of the other model, present in the file: one error naming the key.
void refuse_keys(const ConfigNode& node, const std::vector<std::string>& keys,
                 const std::string& belongs_to, const std::string& actual) {
  for (const auto& key : keys)
    if (node.has(key))
      node.fail_key(key, "is only for " + belongs_to + "; the model is '" + actual + "'");
}

Vec3d unit_axis(int axis, double sign) {
  Vec3d v{0.0, 0.0, 0.0};
  v[axis] = sign;
  return v;
}

int axis_of(const std::string& name) {
  return name[name.size() - 1] - 'x';
}

}  // namespace

std::string to_string(CalibratedCameraModel model) {
  return model == CalibratedCameraModel::pinhole ? "pinhole" : "orthographic";
}

std::string to_string(CalibratedProjectorModel model) {
  return model == CalibratedProjectorModel::collimated ? "collimated" : "divergent";
}

CalibratedCameraModel calibrated_camera_model_from_string(const std::string& text) {
  if (text == "pinhole") return CalibratedCameraModel::pinhole;
  if (text == "orthographic") return CalibratedCameraModel::orthographic;
  throw ValueError("unknown camera model '" + text + "' (expected 'pinhole' or 'orthographic')");
}

CalibratedProjectorModel calibrated_projector_model_from_string(const std::string& text) {
  if (text == "collimated") return CalibratedProjectorModel::collimated;
  if (text == "divergent") return CalibratedProjectorModel::divergent;
  throw ValueError("unknown projector model '" + text + "' (expected 'collimated' or 'divergent')");
}

double rotation_orthonormality_error(const Rotation3d& r) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = r[i][0] * r[j][0] + r[i][1] * r[j][1] + r[i][2] * r[j][2];
      double e = std::fabs(dot - (i == j ? 1.0 : 0.0));
      if (!(e <= worst)) worst = e;  // NaN propagates
    }
  return worst;
}

double rotation_determinant(const Rotation3d& r) {
  return r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
         r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
         r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
}

std::array<double, 2> principal_point_px(const CaptureGeometry& g) {
  if (g.calibrated && g.calibrated->camera.principal_point_px)
    return *g.calibrated->camera.principal_point_px;
  return {0.5 * g.frame_width_px, 0.5 * g.frame_height_px};
}

CalibratedGeometry calibrated_from_aligned(const CaptureGeometry& g, int stripes,
                                           double collection_solid_angle_sr) {
  if (g.model != "aligned-orthographic" || g.calibrated)
    throw ValueError("calibrated_from_aligned: the geometry is '" + g.model +
                     "', not 'aligned-orthographic'");
  if (stripes < 1) throw ValueError("calibrated_from_aligned: stripes must be >= 1");
  if (!(collection_solid_angle_sr > 0.0) || !std::isfinite(collection_solid_angle_sr))
    throw ValueError("calibrated_from_aligned: collection_solid_angle_sr must be > 0");
  for (int a = 0; a < 3; ++a)
    if (g.volume_voxels[a] < 1)
      throw ValueError("calibrated_from_aligned: volume_voxels must be positive");
  if (!(g.voxel_size_mm > 0.0) || g.binning < 1)
    throw ValueError("calibrated_from_aligned: voxel_size_mm and binning must be positive");
  auto check_name = [](const std::string& key, const std::string& value, bool signed_direction) {
    const bool ok = signed_direction ? value.size() == 2 && (value[0] == '+' || value[0] == '-') &&
                                           value[1] >= 'x' && value[1] <= 'z'
                                     : value.size() == 1 && value[0] >= 'x' && value[0] <= 'z';
    if (!ok) throw ValueError("calibrated_from_aligned: " + key + " '" + value + "' is not valid");
  };
  check_name("light_direction", g.light_direction, true);
  check_name("view_direction", g.view_direction, true);
  check_name("stripe_axis", g.stripe_axis, false);
  check_name("frame_rows_axis", g.frame_rows_axis, false);
  check_name("frame_cols_axis", g.frame_cols_axis, false);
  if (axis_of(g.light_direction) == axis_of(g.view_direction) ||
      axis_of(g.stripe_axis) == axis_of(g.light_direction))
    throw ValueError(
        "calibrated_from_aligned: the light must be orthogonal to the view and to "
        "the stripe axis");
  const double h = g.voxel_size_mm;
  const Vec3d centre{0.5 * h * g.volume_voxels[0], 0.5 * h * g.volume_voxels[1],
                     0.5 * h * g.volume_voxels[2]};
  auto direction = [](const std::string& d) {
    return unit_axis(axis_of(d), d[0] == '-' ? -1.0 : 1.0);
  };
  auto columns_to_rotation = [](const Vec3d& x, const Vec3d& y, const Vec3d& z) {
    Rotation3d r{};
    for (int i = 0; i < 3; ++i) r[i] = {x[i], y[i], z[i]};
    return r;
  };

  CalibratedGeometry out;
  out.volume.origin_mm = {0.0, 0.0, 0.0};
  out.volume.rotation = kIdentityRotation;

  // Camera: z = view direction, x = frame columns, y = frame rows; the central ray through the
  // volume's centre, the position one volume extent before the centre along the view.
  const Vec3d view = direction(g.view_direction);
  const int view_axis = axis_of(g.view_direction);
  auto& cam = out.camera;
  cam.model = CalibratedCameraModel::orthographic;
  cam.pixel_pitch_at_object_um = 1000.0 * h / g.binning;
  cam.collection_solid_angle_sr = collection_solid_angle_sr;
  cam.rotation = columns_to_rotation(unit_axis(axis_of(g.frame_cols_axis), 1.0),
                                     unit_axis(axis_of(g.frame_rows_axis), 1.0), view);
  if (std::fabs(rotation_determinant(cam.rotation) - 1.0) > kRotationTolerance)
    throw ValueError("calibrated_from_aligned: view_direction " + g.view_direction +
                     " with frame rows along " + g.frame_rows_axis + " and columns along " +
                     g.frame_cols_axis +
                     " is a mirror image: no camera rotation gives these frame axes");
  for (int a = 0; a < 3; ++a)
    cam.position_mm[a] = centre[a] - view[a] * h * g.volume_voxels[view_axis];

  // Projector: z = light direction, x = stripe axis, y = z cross x; stripe s covers
  // [s, s+1) pitches from the volume's face, so the central ray passes through the centre.
  const Vec3d light = direction(g.light_direction);
  const int light_axis = axis_of(g.light_direction);
  const Vec3d sx = unit_axis(axis_of(g.stripe_axis), 1.0);
  const Vec3d sy{light[1] * sx[2] - light[2] * sx[1], light[2] * sx[0] - light[0] * sx[2],
                 light[0] * sx[1] - light[1] * sx[0]};
  auto& proj = out.projector;
  proj.model = CalibratedProjectorModel::collimated;
  proj.stripes = stripes;
  proj.stripe_pitch_mm = h * g.volume_voxels[axis_of(g.stripe_axis)] / stripes;
  proj.dove_angle_deg = 0.0;
  proj.rotation = columns_to_rotation(sx, sy, light);
  for (int a = 0; a < 3; ++a)
    proj.position_mm[a] = centre[a] - light[a] * h * g.volume_voxels[light_axis];
  return out;
}

void validate_calibrated_geometry(const CaptureGeometry& g, const std::string& source) {
  if (!g.calibrated)
    fail(source, "geometry.model", "'calibrated' needs the calibrated geometry (none is set)");
  const auto& cal = *g.calibrated;
  // The frame is the sensor.
  if (g.frame_width_px < 1) fail(source, "geometry.camera.width_px", "must be a positive integer");
  if (g.frame_height_px < 1)
    fail(source, "geometry.camera.height_px", "must be a positive integer");
  if (g.frame_width_px % g.binning || g.frame_height_px % g.binning)
    fail(source, "geometry.camera.binning",
         std::to_string(g.binning) + " does not divide the sensor of " +
             std::to_string(g.frame_width_px) + " x " + std::to_string(g.frame_height_px) +
             " px (width_px and height_px must both be multiples of binning)");

  check_vec3(source, "geometry.volume.origin_mm", cal.volume.origin_mm);
  check_rotation(source, "geometry.volume.rotation", cal.volume.rotation);

  const auto& cam = cal.camera;
  const std::string c = "geometry.camera.";
  const std::string cam_model = to_string(cam.model);
  if (cam.model == CalibratedCameraModel::pinhole) {
    check_positive(source, c + "focal_length_mm", cam.focal_length_mm);
    check_positive(source, c + "pixel_pitch_um", cam.pixel_pitch_um);
    check_positive(source, c + "f_number", cam.f_number);
    if (cam.principal_point_px) {
      check_finite(source, c + "principal_point_px[0]", (*cam.principal_point_px)[0]);
      check_finite(source, c + "principal_point_px[1]", (*cam.principal_point_px)[1]);
    }
    check_finite(source, c + "radial_k1", cam.radial_k1);
    check_finite(source, c + "radial_k2", cam.radial_k2);
    const std::string only = "camera.model 'orthographic'";
    check_unset(source, c + "pixel_pitch_at_object_um", cam.pixel_pitch_at_object_um != 0.0, only,
                cam_model);
    check_unset(source, c + "collection_solid_angle_sr", cam.collection_solid_angle_sr != 0.0, only,
                cam_model);
  } else {
    check_positive(source, c + "pixel_pitch_at_object_um", cam.pixel_pitch_at_object_um);
    check_positive(source, c + "collection_solid_angle_sr", cam.collection_solid_angle_sr);
    if (cam.collection_solid_angle_sr > 4.0 * std::numbers::pi)
      fail(source, c + "collection_solid_angle_sr",
           "must be <= 4 pi sr, got " + number_text(cam.collection_solid_angle_sr));
    const std::string only = "camera.model 'pinhole'";
    check_unset(source, c + "focal_length_mm", cam.focal_length_mm != 0.0, only, cam_model);
    check_unset(source, c + "pixel_pitch_um", cam.pixel_pitch_um != 0.0, only, cam_model);
    check_unset(source, c + "f_number", cam.f_number != 0.0, only, cam_model);
    check_unset(source, c + "principal_point_px", cam.principal_point_px.has_value(), only,
                cam_model);
    check_unset(source, c + "radial_k1", cam.radial_k1 != 0.0, only, cam_model);
    check_unset(source, c + "radial_k2", cam.radial_k2 != 0.0, only, cam_model);
  }
  check_vec3(source, c + "position_mm", cam.position_mm);
  check_rotation(source, c + "rotation", cam.rotation);

  const auto& proj = cal.projector;
  const std::string p = "geometry.projector.";
  if (proj.stripes < 1) fail(source, p + "stripes", "must be a positive integer");
  check_positive(source, p + "stripe_pitch_mm", proj.stripe_pitch_mm);
  if (proj.model == CalibratedProjectorModel::divergent) {
    if (proj.throw_distance_mm == 0.0)
      fail(source, p + "throw_distance_mm",
           "a divergent projector needs throw_distance_mm > 0 (the distance of its stripe plane)");
    check_positive(source, p + "throw_distance_mm", proj.throw_distance_mm);
  } else {
    check_unset(source, p + "throw_distance_mm", proj.throw_distance_mm != 0.0,
                "projector.model 'divergent'", to_string(proj.model));
  }
  if (proj.stripe_length_mm) check_positive(source, p + "stripe_length_mm", *proj.stripe_length_mm);
  check_finite(source, p + "dove_angle_deg", proj.dove_angle_deg);
  check_vec3(source, p + "position_mm", proj.position_mm);
  check_rotation(source, p + "rotation", proj.rotation);
}

nlohmann::json calibrated_geometry_json(const CaptureGeometry& g) {
  using nlohmann::json;
  const auto& cal = *g.calibrated;
  json volume = {{"voxels", {g.volume_voxels[0], g.volume_voxels[1], g.volume_voxels[2]}},
                 {"voxel_size_mm", g.voxel_size_mm},
                 {"origin_mm", vec3_json(cal.volume.origin_mm)},
                 {"rotation", rotation_json(cal.volume.rotation)}};
  const auto& c = cal.camera;
  json camera = {{"model", to_string(c.model)},
                 {"width_px", g.frame_width_px},
                 {"height_px", g.frame_height_px},
                 {"binning", g.binning},
                 {"position_mm", vec3_json(c.position_mm)},
                 {"rotation", rotation_json(c.rotation)}};
  if (c.model == CalibratedCameraModel::pinhole) {
    camera["focal_length_mm"] = c.focal_length_mm;
    camera["pixel_pitch_um"] = c.pixel_pitch_um;
    camera["f_number"] = c.f_number;
    if (c.principal_point_px)
      camera["principal_point_px"] = {(*c.principal_point_px)[0], (*c.principal_point_px)[1]};
    camera["radial_k1"] = c.radial_k1;
    camera["radial_k2"] = c.radial_k2;
  } else {
    camera["pixel_pitch_at_object_um"] = c.pixel_pitch_at_object_um;
    camera["collection_solid_angle_sr"] = c.collection_solid_angle_sr;
  }
  const auto& p = cal.projector;
  json projector = {{"model", to_string(p.model)},
                    {"stripes", p.stripes},
                    {"stripe_pitch_mm", p.stripe_pitch_mm},
                    {"dove_angle_deg", p.dove_angle_deg},
                    {"position_mm", vec3_json(p.position_mm)},
                    {"rotation", rotation_json(p.rotation)}};
  if (p.model == CalibratedProjectorModel::divergent)
    projector["throw_distance_mm"] = p.throw_distance_mm;
  if (p.stripe_length_mm) projector["stripe_length_mm"] = *p.stripe_length_mm;
  return {
      {"model", "calibrated"}, {"volume", volume}, {"camera", camera}, {"projector", projector}};
}

void read_calibrated_geometry(const ConfigNode& g, CaptureGeometry& out) {
  if (g.has("model") && g.child("model").is_string() && g.string("model") == "aligned-orthographic")
    g.fail_key("model",
               "'aligned-orthographic' is capture format version 1; this file says "
               "\"version\": 2");
  out.model = g.choice("model", {"calibrated"});
  for (const auto& [key, instead] : kVersion1Keys)
    if (g.has(key))
      g.fail_key(key,
                 "is a version-1 key; a version-2 capture (geometry.model 'calibrated') "
                 "states it as " +
                     instead);
  CalibratedGeometry cal;

  auto vol = g.child("volume");
  auto voxels = vol.child("voxels").as_integers(3);
  for (int a = 0; a < 3; ++a) {
    if (voxels[a] < 1 || voxels[a] > 1 << 16)
      vol.fail_key("voxels", "expected three integers in [1, 65536]");
    out.volume_voxels[a] = static_cast<int>(voxels[a]);
  }
  out.voxel_size_mm = vol.number_in("voxel_size_mm", 1e-9, 1e9);
  cal.volume.origin_mm = read_vec3(vol, "origin_mm");
  cal.volume.rotation = read_rotation(vol, "rotation");

  auto cam = g.child("camera");
  auto& c = cal.camera;
  const std::string cam_model = cam.choice("model", kCameraModels);
  c.model = calibrated_camera_model_from_string(cam_model);
  out.frame_width_px = static_cast<int>(cam.integer_in("width_px", 1, 1 << 20));
  out.frame_height_px = static_cast<int>(cam.integer_in("height_px", 1, 1 << 20));
  out.binning = static_cast<int>(cam.integer_in("binning", 1, 4096));
  if (c.model == CalibratedCameraModel::pinhole) {
    refuse_keys(cam, {"pixel_pitch_at_object_um", "collection_solid_angle_sr"},
                "camera.model 'orthographic'", cam_model);
    c.focal_length_mm = cam.number("focal_length_mm");
    c.pixel_pitch_um = cam.number("pixel_pitch_um");
    c.f_number = cam.number("f_number");
    if (auto pp = cam.optional_child("principal_point_px")) {
      auto v = pp->as_numbers(2);
      c.principal_point_px = std::array<double, 2>{v[0], v[1]};
    }
    c.radial_k1 = cam.number("radial_k1", 0.0);
    c.radial_k2 = cam.number("radial_k2", 0.0);
  } else {
    refuse_keys(cam,
                {"focal_length_mm", "pixel_pitch_um", "f_number", "principal_point_px", "radial_k1",
                 "radial_k2"},
                "camera.model 'pinhole'", cam_model);
    c.pixel_pitch_at_object_um = cam.number("pixel_pitch_at_object_um");
    c.collection_solid_angle_sr = cam.number("collection_solid_angle_sr");
  }
  c.position_mm = read_vec3(cam, "position_mm");
  c.rotation = read_rotation(cam, "rotation");

  auto proj = g.child("projector");
  auto& p = cal.projector;
  const std::string proj_model = proj.choice("model", kProjectorModels);
  p.model = calibrated_projector_model_from_string(proj_model);
  p.stripes = static_cast<int>(proj.integer_in("stripes", 1, 1 << 20));
  p.stripe_pitch_mm = proj.number("stripe_pitch_mm");
  if (p.model == CalibratedProjectorModel::divergent) {
    if (!proj.has("throw_distance_mm"))
      proj.fail_key("throw_distance_mm",
                    "is required for projector.model 'divergent' (the distance of the stripe "
                    "plane from the exit pupil, mm)");
    p.throw_distance_mm = proj.number("throw_distance_mm");
  } else {
    refuse_keys(proj, {"throw_distance_mm"}, "projector.model 'divergent'", proj_model);
  }
  if (proj.has("stripe_length_mm")) p.stripe_length_mm = proj.number("stripe_length_mm");
  p.dove_angle_deg = proj.number("dove_angle_deg");
  p.position_mm = read_vec3(proj, "position_mm");
  p.rotation = read_rotation(proj, "rotation");
  out.calibrated = cal;
}

}  // namespace hcsl
