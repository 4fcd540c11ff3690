#include "scene/rig_file.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace hcsl::scene {

using geometry::Vec3;

namespace {

Vec3 vec3(const ConfigNode& node, const std::string& key) {
  const auto v = node.child(key).as_numbers(3);
  for (double x : v)
    if (!std::isfinite(x)) node.fail_key(key, "expected three finite numbers");
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace

geometry::RigidTransform parse_pose(const ConfigNode& node, const Vec3& centre_offset_mm) {
  if (!node.is_object()) node.fail("expected a pose object (position_mm and an orientation)");
  geometry::RigidTransform pose;
  const int orientations =
      node.has("look_at_mm") + node.has("rotation") + node.has("rotation_axis");
  if (orientations > 1)
    node.fail("give one orientation: look_at_mm (+ up), rotation, or rotation_axis + rotation_deg");
  const bool centred = node.has("centre_mm");
  if (centred && node.has("position_mm")) node.fail("give position_mm or centre_mm, not both");
  if (centred && centre_offset_mm == Vec3(0.0))
    node.fail_key("centre_mm", "only a volume pose takes centre_mm");
  const Vec3 where = centred                   ? vec3(node, "centre_mm")
                     : node.has("position_mm") ? vec3(node, "position_mm")
                                               : Vec3(0.0);
  if (node.has("look_at_mm")) {
    const Vec3 up = node.has("up") ? vec3(node, "up") : Vec3(0.0, 0.0, 1.0);
    try {
      pose = geometry::look_at(where, vec3(node, "look_at_mm"), up);
    } catch (const ValueError& e) {
      node.fail_key("look_at_mm", e.what());
    }
  } else if (node.has("rotation")) {
    auto rows = node.child("rotation").elements();
    if (rows.size() != 3) node.fail_key("rotation", "expected 3 rows of 3 numbers");
    geometry::RowMatrix3 m{};
    for (int r = 0; r < 3; ++r) {
      const auto v = rows[static_cast<std::size_t>(r)].as_numbers(3);
      for (int c = 0; c < 3; ++c) m[r][c] = v[static_cast<std::size_t>(c)];
    }
    pose.rotation = geometry::from_rows(m);
    const std::string defect = geometry::rotation_defect(pose.rotation);
    if (!defect.empty()) node.fail_key("rotation", "the matrix " + defect);
    pose.translation = where;
  } else if (node.has("rotation_axis")) {
    const Vec3 axis = vec3(node, "rotation_axis");
    if (!(glm::length(axis) > 0.0)) node.fail_key("rotation_axis", "must not be the zero vector");
    const double angle = node.number_in("rotation_deg", -360.0, 360.0);
    pose.rotation = geometry::axis_angle_rotation(axis, angle);
    pose.translation = where;
  } else {
    pose.translation = where;
  }
  if (node.has("up") && !node.has("look_at_mm")) node.fail_key("up", "'up' goes with look_at_mm");
  if (centred) pose.translation = where - pose.rotation * centre_offset_mm;
  return pose;
}

geometry::Rig parse_rig(const ConfigNode& root, const RigInput& in) {
  geometry::Rig rig =
      geometry::aligned_rig(in.voxels, in.voxel_size_mm, in.stripes, in.camera->binning,
                            in.camera->collection_solid_angle_sr);
  const Vec3 half_size = 0.5 * Vec3(in.voxels[0], in.voxels[1], in.voxels[2]) * in.voxel_size_mm;
  auto volume = root.child("volume");
  if (auto pose = volume.optional_child("pose")) rig.volume.pose = parse_pose(*pose, half_size);

  if (auto camera = root.optional_child("camera")) {
    auto& c = rig.camera;
    if (camera->has("model")) {
      c.projection = geometry::camera_projection_from_string(
          camera->choice("model", {"pinhole", "orthographic"}));
      if (c.projection == geometry::CameraProjection::pinhole || camera->has("width_px")) {
        c.width_px = static_cast<int>(camera->integer_in("width_px", 1, 1 << 16));
        c.height_px = static_cast<int>(camera->integer_in("height_px", 1, 1 << 16));
      }
      if (c.projection == geometry::CameraProjection::pinhole) {
        c.focal_length_mm = camera->number_in("focal_length_mm", 1e-3, 1e6);
        c.pixel_pitch_um = camera->number_in("pixel_pitch_um", 1e-3, 1e6);
        c.f_number = camera->number_in("f_number", 0.5, 1e3, c.f_number);
        c.radial_k1 = camera->number_in("radial_k1", -10.0, 10.0, 0.0);
        c.radial_k2 = camera->number_in("radial_k2", -10.0, 10.0, 0.0);
      } else {
        c.pixel_pitch_at_object_um =
            camera->number_in("pixel_pitch_at_object_um", 1e-3, 1e9, c.pixel_pitch_at_object_um);
      }
      if (camera->has("principal_point_px")) {
        const auto p = camera->child("principal_point_px").as_numbers(2);
        c.principal_point_px = glm::dvec2(p[0], p[1]);
      }
    }
    if (auto pose = camera->optional_child("pose")) c.pose = parse_pose(*pose, Vec3(0.0));
    try {
      c.validate();
    } catch (const ValueError& e) {
      camera->fail(e.what());
    }
  }

  auto projector = root.child("projector");
  auto& p = rig.projector;
  if (auto g = projector.optional_child("geometry")) {
    p.model = geometry::stripe_model_from_string(
        g->choice("model", {"collimated", "divergent"}, "collimated"));
    p.stripe_pitch_mm = g->number_in("stripe_pitch_mm", 1e-9, 1e9, p.stripe_pitch_mm);
    if (p.model == geometry::StripeModel::divergent)
      p.throw_distance_mm = g->number_in("throw_distance_mm", 1e-6, 1e9);
    if (g->has("stripe_length_mm"))
      p.stripe_length_mm = g->number_in("stripe_length_mm", 1e-9, 1e9);
    if (g->has("dove_angle_deg")) {
      if (in.design_sets_dove_angle)
        g->fail_key("dove_angle_deg",
                    "the projector design's dove_prism.rotation_deg sets the Dove angle; "
                    "remove one of the two");
      p.dove_angle_deg = g->number_in("dove_angle_deg", -360.0, 360.0);
    }
    if (auto pose = g->optional_child("pose")) p.pose = parse_pose(*pose, Vec3(0.0));
    try {
      p.validate();
    } catch (const ValueError& e) {
      g->fail(e.what());
    }
  }
  return rig;
}

}  // namespace hcsl::scene
