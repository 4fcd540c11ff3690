#include "study/study_spec.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "study/classification_point.hpp"
#include "study/point_run.hpp"
#include "study/spc_point.hpp"

namespace hcsl::study {

std::size_t StudySpec::grid_size() const {
  std::size_t n = 1;
  for (const auto& p : grid) n *= p.second.size();
  return n;
}

Changes StudySpec::point_changes(std::size_t point) const {
  const std::size_t g = grid_size();
  Changes changes = list.at(point / g);
  std::size_t rest = point % g;
  Changes from_grid;
  for (auto it = grid.rbegin(); it != grid.rend(); ++it) {
    from_grid.emplace_back(it->first, it->second[rest % it->second.size()]);
    rest /= it->second.size();
  }
  std::reverse(from_grid.begin(), from_grid.end());
  for (auto& c : from_grid) {
    auto same = std::find_if(changes.begin(), changes.end(),
                             [&](const auto& e) { return e.first == c.first; });
    if (same != changes.end())
      same->second = c.second;
    else
      changes.push_back(std::move(c));
  }
  return changes;
}

std::vector<std::string> StudySpec::changed_keys() const {
  std::vector<std::string> keys;
  auto add = [&](const std::string& k) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  };
  for (const auto& p : grid) add(p.first);
  for (const auto& entry : list)
    for (const auto& c : entry) add(c.first);
  return keys;
}

bool StudySpec::records(Figure figure) const {
  return std::find(figures.begin(), figures.end(), figure) != figures.end();
}

namespace {

void check_key(const ConfigNode& node, const std::string& key) {
  try {
    (void)parse_key_path(key);
  } catch (const ValueError& e) {
    node.fail_key(key, e.what());
  }
}

}  // namespace

StudySpec load_study(const std::filesystem::path& path) {
  ConfigNode root = ConfigNode::load_file(path);
  StudySpec spec;
  spec.file = path;
  spec.file_fnv1a64 = hex64(fnv1a64(read_text_file(path)));
  spec.description = root.string("description", "");
  if (root.has("spc")) {
    if (root.has("scene") || root.has("classification"))
      root.fail_key("spc", "give one of scene, classification and spc");
    const ConfigNode setup = root.child("spc");
    if (!setup.is_object())
      root.fail_key("spc", "expected an object with image, patterns, detector and solver");
    spec.spc = setup.json();
    (void)parse_spc_setup(setup, path.parent_path(), 1);  // the base set-up, with the file's lines
    if (root.has("solver"))
      root.fail_key("solver", "an spc study configures its solver in spc.solver");
  } else if (root.has("classification")) {
    if (root.has("scene"))
      root.fail_key("classification", "give either scene or classification, not both");
    const ConfigNode setup = root.child("classification");
    if (!setup.is_object())
      root.fail_key("classification", "expected an object with dataset, classifier and test");
    spec.classification = setup.json();
    (void)parse_classification_setup(setup, 1);  // the base set-up, with the file's lines
    if (root.has("solver"))
      root.fail_key("solver", "a classification study has no reconstruction to configure");
  } else {
    spec.scene_file = path.parent_path() / root.string("scene");
  }
  if (auto solver = root.optional_child("solver")) {
    if (!solver->is_object()) root.fail_key("solver", "expected an object of solver options");
    spec.solver = solver->json();
    // Read through parse_solver_options per point; the keys are checked there.
    for (const auto& [k, v] : solver->json().items()) (void)solver->child(k);
  }
  if (auto params = root.optional_child("parameters")) {
    if (!params->is_object())
      root.fail_key("parameters", "expected an object of \"key.path\": [values]");
    for (const auto& [key, value] : params->json().items()) {
      ConfigNode values = params->child(key);
      if (!values.is_array() || values.json().empty())
        params->fail_key(key, "expected a non-empty list of values");
      check_key(*params, key);
      spec.grid.emplace_back(key, std::vector<nlohmann::json>(value.begin(), value.end()));
    }
  }
  if (auto points = root.optional_child("points")) {
    if (!points->is_array() || points->json().empty())
      root.fail_key("points", "expected a non-empty list of {\"key.path\": value} objects");
    for (const auto& entry : points->elements()) {
      if (!entry.is_object()) entry.fail("expected an object of \"key.path\": value");
      Changes changes;
      for (const auto& [key, value] : entry.json().items()) {
        (void)entry.child(key);
        check_key(entry, key);
        changes.emplace_back(key, value);
      }
      spec.list.push_back(std::move(changes));
    }
  }
  if (spec.list.empty()) spec.list.emplace_back();
  if (spec.point_count() > 100000)
    root.fail_key("parameters",
                  fmt::format("{} points is too many (at most 100000)", spec.point_count()));
  if (root.has("seeds")) {
    for (auto s : root.child("seeds").as_integers()) {
      if (s < 0) root.fail_key("seeds", "expected integers >= 0");
      const auto seed = static_cast<std::uint64_t>(s);
      if (std::find(spec.seeds.begin(), spec.seeds.end(), seed) != spec.seeds.end())
        root.fail_key("seeds", "seed " + std::to_string(s) + " is listed twice");
      spec.seeds.push_back(seed);
    }
    if (spec.seeds.empty()) root.fail_key("seeds", "expected at least one seed");
  } else {
    spec.seeds = {1};
  }
  if (root.has("figures")) {
    for (const auto& f : root.child("figures").elements()) {
      Figure figure;
      try {
        figure = figure_from_string(f.as_string());
      } catch (const ValueError& e) {
        root.fail_key("figures", e.what());
      }
      const bool produced =
          spec.is_classification() ? figure == Figure::kClassificationAccuracy
          : spec.is_spc()
              ? (figure == Figure::kRelativeL2 || figure == Figure::kPsnrDb ||
                 figure == Figure::kAcquisitionSeconds || figure == Figure::kReconSeconds)
              : scene_study_produces(figure);
      if (!produced)
        root.fail_key(
            "figures",
            "'" + f.as_string() + "' cannot be produced by this set-up: " +
                (spec.is_classification() ? std::string("a classification study records "
                                                        "classification_accuracy")
                 : spec.is_spc() ? std::string("an spc study records relative_l2, psnr_db, "
                                               "acquisition_s, recon_seconds")
                                 : std::string("a scene study (simulate -> reconstruct -> "
                                               "evaluate) records relative_l2, psnr_db, iou, "
                                               "structures, acquisition_s, twin_seconds, "
                                               "recon_seconds, unmixing_error, "
                                               "response_condition")));
      if (!spec.records(figure)) spec.figures.push_back(figure);
    }
    if (spec.figures.empty()) root.fail_key("figures", "expected at least one figure of merit");
  } else if (spec.is_classification()) {
    spec.figures = {Figure::kClassificationAccuracy};
  } else if (spec.is_spc()) {
    spec.figures = {Figure::kRelativeL2, Figure::kPsnrDb, Figure::kAcquisitionSeconds};
  } else {
    spec.figures = {Figure::kRelativeL2, Figure::kPsnrDb, Figure::kIou, Figure::kStructures,
                    Figure::kAcquisitionSeconds};
  }
  // Default: relative_l2 when recorded, else the first recorded figure with a column of its own.
  std::string default_rank = "relative_l2";
  if (!spec.records(Figure::kRelativeL2))
    for (Figure f : spec.figures)
      if (f != Figure::kStructures) {
        default_rank = std::string(to_string(f));
        break;
      }
  spec.rank_by = root.string("rank_by", default_rank);
  {
    // The column's figure must be recorded: "relative_l2" or "<set>.relative_l2", etc.
    const auto dot = spec.rank_by.rfind('.');
    const std::string last = dot == std::string::npos ? spec.rank_by : spec.rank_by.substr(dot + 1);
    bool ok = false;
    for (Figure f : spec.figures) ok = ok || to_string(f) == last;
    if (spec.records(Figure::kStructures))
      ok = ok || last == "fraction_recovered" || last == "mass_ratio";
    if (!ok)
      root.fail_key("rank_by", "'" + spec.rank_by +
                                   "' is not a recorded figure of merit (add it to \"figures\")");
  }
  spec.keep = root.boolean("keep", false);
  root.reject_unknown_keys();
  check_points(spec);
  return spec;
}

void check_points(const StudySpec& spec) {
  if (spec.is_spc()) {
    for (std::size_t i = 0; i < spec.point_count(); ++i)
      (void)prepare_spc_point(spec, i, spec.seeds.front());
    if (spec.rank_by.find('.') != std::string::npos)
      throw ConfigError(spec.file.string(), 0, "rank_by",
                        "'" + spec.rank_by + "': an spc study has one image, no sets");
    return;
  }
  if (spec.is_classification()) {
    for (std::size_t i = 0; i < spec.point_count(); ++i)
      (void)prepare_classification_point(spec, i, spec.seeds.front());
    if (spec.rank_by != "classification_accuracy" &&
        spec.rank_by != "smashed_filter.classification_accuracy")
      throw ConfigError(spec.file.string(), 0, "rank_by",
                        "'" + spec.rank_by +
                            "': a classification study ranks by classification_accuracy or "
                            "smashed_filter.classification_accuracy");
    return;
  }
  const bool needs_unmixing =
      spec.records(Figure::kUnmixingError) || spec.records(Figure::kResponseCondition);
  std::vector<std::string> columns;
  bool any_unmixes = false;
  std::string why_not;  // of the first point that does not unmix
  for (std::size_t i = 0; i < spec.point_count(); ++i) {
    PointSetup setup = prepare_point(spec, i, spec.seeds.front());
    // Whether the point's capture will be unmixed: the twin writes material responses for a
    // set when it knows every material's factor, and unmixing needs J >= K such sets.
    const auto& scene = setup.scene;
    const std::size_t materials = scene.volume.materials.size();
    std::size_t sets_with_responses = 0;
    for (const auto& set : scene.projector.pattern_sets)
      sets_with_responses += set.material_scattering_factors.size() == materials ? 1 : 0;
    const bool unmixable = materials > 0 && sets_with_responses >= materials;
    const bool unmixes = setup.options.unmix.value_or(false) && unmixable;
    any_unmixes = any_unmixes || unmixes;
    if (!unmixes && why_not.empty())
      why_not = fmt::format(
          "point {}{}{}{} {}", i, spec.point_changes(i).empty() ? "" : " (",
          changes_label(spec.point_changes(i)), spec.point_changes(i).empty() ? "" : ")",
          !setup.options.unmix.value_or(false)
              ? "has solver.unmix false (set \"solver\": {\"unmix\": true})"
              : fmt::format("has {} materials but {} pattern sets with material responses "
                            "(spectral materials and J >= K sets are needed)",
                            materials, sets_with_responses));
    // rank_by "<name>.figure" must name a pattern set (or, unmixed, a material) of some point.
    if (unmixes)
      for (const auto& m : scene.volume.materials) columns.push_back(m.material.name);
    else
      for (const auto& set : scene.projector.pattern_sets) columns.push_back(set.name);
  }
  // The unmixing figures are recorded by the points that unmix; no such point: refused.
  if (needs_unmixing && !any_unmixes)
    throw ConfigError(
        spec.file.string(), 0, "figures",
        "unmixing_error and response_condition need a point that unmixes; " + why_not);
  const auto dot = spec.rank_by.find('.');
  if (dot != std::string::npos) {
    const std::string set = spec.rank_by.substr(0, dot);
    if (std::find(columns.begin(), columns.end(), set) == columns.end())
      throw ConfigError(spec.file.string(), 0, "rank_by",
                        "'" + spec.rank_by +
                            "': no point has a pattern set (or unmixed material) "
                            "named '" +
                            set + "'");
  }
}

}  // namespace hcsl::study
