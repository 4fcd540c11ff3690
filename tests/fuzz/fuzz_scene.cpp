// Fuzz target: scene files (scene/scene_file.hpp load_scene): parsing, validation, the
// projector (white or the full design model), the camera, and the density grids (procedural
// shapes and glyphs, or a `.vdb`). The input is written as <scratch>/scenes/fuzz/scene.json
// beside a small grid file `paper.vdb` (one 8^3 float grid named "paper", voxel 1 mm), with
// <scratch>/scenes/optics linking to the shipped projector designs, so that the seeds' paths
// ("../optics/thesis-projector.json") resolve.
//
// Harness limits (not hcsl's): load_scene refuses up front what exceeds the machine's
// available memory, which is far more than the fuzzer's 2 GB and 1 s allow. So inputs asking
// for more than kMaxVoxels voxels, kMaxSamples supersampled voxels (all shapes) or kMaxCodeBytes
// of stripe codes are skipped before load_scene is called (read from the JSON as far as it
// parses). tests/fuzz/test_fuzz_regressions.cpp checks that load_scene refuses the oversized
// cases itself.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "scene/scene_file.hpp"
#include "scene/vdb_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr double kMaxVoxels = 1 << 16;         // e.g. 40^3
constexpr double kMaxSamples = 1 << 22;        // voxels x supersampling^3 x shapes
constexpr double kMaxCodeBytes = 1 << 24;      // patterns x stripes over all sets
constexpr double kMaxDesignStripes = 1 << 10;  // the full projector model works per stripe

double number_or(const nlohmann::json& j, double fallback) {
  return j.is_number() ? std::fabs(j.get<double>()) : fallback;
}

bool within_harness_limits(const std::uint8_t* data, std::size_t size) {
  auto j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false,
                                 /*ignore_comments=*/true);
  if (!j.is_object()) return true;  // load_scene refuses it
  double voxels = 1.0, supersampling = 4.0, stripes = 1.0, code_bytes = 0.0, shapes = 0.0;
  bool design = false;
  if (auto v = j.find("volume"); v != j.end() && v->is_object()) {
    if (auto n = v->find("voxels"); n != v->end() && n->is_array())
      for (const auto& e : *n) voxels *= std::max(1.0, number_or(e, 1.0));
    if (auto s = v->find("supersampling"); s != v->end())
      supersampling = std::min(16.0, number_or(*s, 4.0));  // the loader refuses more
    if (auto m = v->find("materials"); m != v->end() && m->is_array())
      for (const auto& material : *m)
        if (material.is_object() && material.contains("density") &&
            material["density"].is_object() && material["density"].contains("shapes"))
          shapes += static_cast<double>(material["density"]["shapes"].size());
  }
  if (auto p = j.find("projector"); p != j.end() && p->is_object()) {
    if (auto s = p->find("stripes"); s != p->end()) stripes = number_or(*s, 1.0);
    design = p->contains("design");
    if (auto sets = p->find("pattern_sets"); sets != p->end() && sets->is_array())
      for (const auto& set : *sets)
        if (set.is_object() && set.contains("patterns"))
          code_bytes += number_or(set["patterns"], 0.0) * stripes;
  }
  return voxels <= kMaxVoxels &&
         voxels * std::pow(supersampling, 3) * std::max(1.0, shapes) <= kMaxSamples &&
         code_bytes <= kMaxCodeBytes && (!design || stripes <= kMaxDesignStripes);
}

const std::filesystem::path& scene_path() {
  static const std::filesystem::path path = [] {
    namespace fs = std::filesystem;
    fs::path scenes = hcsl::fuzz::ScratchDir::path() / "scenes";
    fs::create_directories(scenes / "fuzz");
    std::error_code ec;
    fs::create_directory_symlink(fs::path(HCSL_SOURCE_DIR) / "scenes" / "optics", scenes / "optics",
                                 ec);
    hcsl::scene::DenseGrid grid({8, 8, 8});
    for (std::size_t i = 0; i < grid.values.size(); ++i)
      grid.values[i] = (i % 3 == 0) ? 1.0f : 0.0f;
    hcsl::scene::write_vdb(scenes / "fuzz" / "paper.vdb", {{"paper", &grid}}, 1.0);
    return scenes / "fuzz" / "scene.json";
  }();
  return path;
}

}  // namespace

// One-time setup (scratch tree, paper.vdb, OpenVDB's registries) outside the 1 s per input.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)scene_path();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = scene_path();
  if (!within_harness_limits(data, size)) return 0;
  hcsl::fuzz::write_bytes(path, data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] { (void)hcsl::scene::load_scene(path); });
  return 0;
}
