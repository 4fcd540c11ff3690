#include "recon/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "scene/vdb_io.hpp"

namespace hcsl::recon {
namespace {

constexpr double kPsnrCapDb = 999.0;

std::string size_text(const DenseGrid& grid) {
  return std::to_string(grid.size[0]) + " x " + std::to_string(grid.size[1]) + " x " +
         std::to_string(grid.size[2]);
}

std::size_t expected_count(const DenseGrid& grid) {
  return static_cast<std::size_t>(std::max(grid.size[0], 0)) *
         static_cast<std::size_t>(std::max(grid.size[1], 0)) *
         static_cast<std::size_t>(std::max(grid.size[2], 0));
}

// (i, j, k) of a linear index, as text.
std::string voxel_text(const DenseGrid& grid, std::size_t index) {
  const auto nx = static_cast<std::size_t>(grid.size[0]);
  const auto ny = static_cast<std::size_t>(grid.size[1]);
  return "(" + std::to_string(index % nx) + ", " + std::to_string((index / nx) % ny) + ", " +
         std::to_string(index / (nx * ny)) + ")";
}

// Throws ValueError when the grid's value count does not match its size, or a value is not finite.
void check_grid(const DenseGrid& grid, const char* what) {
  if (grid.size[0] < 0 || grid.size[1] < 0 || grid.size[2] < 0 ||
      grid.values.size() != expected_count(grid)) {
    throw ValueError(std::string("evaluate: the ") + what + " grid is " + size_text(grid) +
                     " voxels but holds " + std::to_string(grid.values.size()) + " values");
  }
  std::size_t bad = 0;
  std::size_t first = 0;
  for (std::size_t n = 0; n < grid.values.size(); ++n) {
    if (!std::isfinite(grid.values[n])) {
      if (bad == 0) first = n;
      ++bad;
    }
  }
  if (bad > 0) {
    throw ValueError(std::string("evaluate: the ") + what + " has " + std::to_string(bad) +
                     " non-finite voxel value(s), the first at voxel " + voxel_text(grid, first));
  }
}

std::string format(const char* fmt, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, value);
  return buffer;
}

}  // namespace

std::vector<Structure> planes_along_x(const DenseGrid& truth) {
  check_grid(truth, "truth");
  const int nx = truth.size[0], ny = truth.size[1], nz = truth.size[2];
  std::vector<char> slab_occupied(static_cast<std::size_t>(std::max(nx, 0)), 0);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        if (truth.at(i, j, k) > 0.0f) slab_occupied[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  std::vector<Structure> planes;
  int i = 0;
  while (i < nx) {
    if (!slab_occupied[static_cast<std::size_t>(i)]) {
      ++i;
      continue;
    }
    const int first = i;
    while (i < nx && slab_occupied[static_cast<std::size_t>(i)]) ++i;
    const int last = i - 1;
    Structure plane;
    plane.name = "plane " + std::to_string(planes.size() + 1) + " (x " + std::to_string(first) +
                 "-" + std::to_string(last) + ")";
    for (int k = 0; k < nz; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int x = first; x <= last; ++x) {
          if (truth.at(x, j, k) > 0.0f) plane.voxels.push_back(truth.index(x, j, k));
        }
      }
    }
    planes.push_back(std::move(plane));
  }
  return planes;
}

std::vector<Structure> structures_from_labels(const DenseGrid& labels) {
  check_grid(labels, "labels");
  std::map<long long, std::vector<std::size_t>> by_label;
  for (std::size_t n = 0; n < labels.values.size(); ++n) {
    const float value = labels.values[n];
    if (value < 0.0f || std::floor(value) != value) {
      throw ValueError("structures_from_labels: voxel " + voxel_text(labels, n) + " has label " +
                       format("%g", static_cast<double>(value)) +
                       "; labels are non-negative integers (0 = background)");
    }
    if (value > 0.0f) by_label[static_cast<long long>(value)].push_back(n);
  }
  std::vector<Structure> structures;
  for (auto& [label, voxels] : by_label) {
    structures.push_back(Structure{"label " + std::to_string(label), std::move(voxels)});
  }
  return structures;
}

Metrics evaluate(const DenseGrid& volume, const DenseGrid& truth,
                 const std::vector<Structure>& structures, double threshold) {
  if (volume.size != truth.size) {
    throw ValueError("evaluate: the volume is " + size_text(volume) + " voxels but the truth is " +
                     size_text(truth) + " voxels; they must be the same size");
  }
  check_grid(volume, "volume");
  check_grid(truth, "truth");
  if (std::isnan(threshold)) throw ValueError("evaluate: the threshold is NaN");

  const std::size_t count = truth.values.size();
  double error_sq = 0.0, truth_sq = 0.0, peak = 0.0;
  bool have_peak = false;
  for (std::size_t n = 0; n < count; ++n) {
    const double t = truth.values[n];
    const double d = static_cast<double>(volume.values[n]) - t;
    error_sq += d * d;
    truth_sq += t * t;
    if (!have_peak || t > peak) peak = t;
    have_peak = true;
  }

  Metrics metrics;
  metrics.threshold = threshold < 0.0 ? 0.5 * std::max(peak, 0.0) : threshold;
  const double thr = metrics.threshold;

  // Relative L2 error; all-zero truth: the absolute error ||v||_2 (= ||v - t||_2).
  metrics.relative_l2 = truth_sq > 0.0 ? std::sqrt(error_sq / truth_sq) : std::sqrt(error_sq);

  const double rmse = count > 0 ? std::sqrt(error_sq / static_cast<double>(count)) : 0.0;
  if (rmse == 0.0) {
    metrics.psnr_db = kPsnrCapDb;
  } else if (peak <= 0.0) {
    metrics.psnr_db = -kPsnrCapDb;
  } else {
    metrics.psnr_db = std::clamp(20.0 * std::log10(peak / rmse), -kPsnrCapDb, kPsnrCapDb);
  }

  std::size_t intersection = 0, union_count = 0;
  for (std::size_t n = 0; n < count; ++n) {
    const bool in_volume = volume.values[n] > thr;
    const bool in_truth = truth.values[n] > thr;
    intersection += (in_volume && in_truth) ? 1 : 0;
    union_count += (in_volume || in_truth) ? 1 : 0;
  }
  metrics.iou =
      union_count > 0 ? static_cast<double>(intersection) / static_cast<double>(union_count) : 1.0;

  for (const Structure& structure : structures) {
    StructureRecovery r;
    r.name = structure.name;
    r.voxels = structure.voxels.size();
    for (const std::size_t n : structure.voxels) {
      if (n >= count) {
        throw ValueError("evaluate: structure '" + structure.name + "' has voxel index " +
                         std::to_string(n) + ", outside the " + size_text(truth) + " grid");
      }
      const double t = truth.values[n];
      const double v = volume.values[n];
      r.true_mass += t;
      r.recovered_mass += v;
      if (t > thr) {
        ++r.occupied_voxels;
        if (v > thr) ++r.recovered_voxels;
      }
    }
    r.fraction_recovered = r.occupied_voxels > 0 ? static_cast<double>(r.recovered_voxels) /
                                                       static_cast<double>(r.occupied_voxels)
                                                 : 1.0;
    if (r.true_mass != 0.0) {
      r.mass_ratio = r.recovered_mass / r.true_mass;
    } else {
      r.mass_ratio = r.recovered_mass == 0.0 ? 1.0 : r.recovered_mass;
    }
    metrics.structures.push_back(std::move(r));
  }
  return metrics;
}

Metrics evaluate(const DenseGrid& volume, const DenseGrid& truth, double threshold) {
  if (volume.size != truth.size) {
    throw ValueError("evaluate: the volume is " + size_text(volume) + " voxels but the truth is " +
                     size_text(truth) + " voxels; they must be the same size");
  }
  return evaluate(volume, truth, planes_along_x(truth), threshold);
}

namespace {

std::string pick_grid(const std::filesystem::path& file, const std::string& wanted,
                      bool prefer_density) {
  if (!wanted.empty()) return wanted;
  const auto names = scene::vdb_grid_names(file);
  if (names.empty()) throw ValueError(file.string() + ": the file has no grids");
  if (prefer_density)
    for (const auto& n : names)
      if (n.size() > 8 && n.compare(n.size() - 8, 8, "_density") == 0) return n;
  return names.front();
}

std::string grid_text(const std::filesystem::path& file, const std::string& grid,
                      const scene::VdbGridInfo& info) {
  return file.string() + " (grid '" + grid + "', " + std::to_string(info.voxels[0]) + " x " +
         std::to_string(info.voxels[1]) + " x " + std::to_string(info.voxels[2]) + " voxels of " +
         format("%g", info.voxel_size_mm) + " mm)";
}

}  // namespace

FileEvaluation evaluate_files(const std::filesystem::path& volume_path,
                              const std::string& volume_grid,
                              const std::filesystem::path& truth_path,
                              const std::string& truth_grid, double threshold) {
  FileEvaluation out;
  out.volume_grid = pick_grid(volume_path, volume_grid, true);
  out.truth_grid = pick_grid(truth_path, truth_grid, false);
  const scene::VdbGridInfo v = scene::vdb_grid_info(volume_path, out.volume_grid);
  const scene::VdbGridInfo t = scene::vdb_grid_info(truth_path, out.truth_grid);
  const bool same_size = v.voxels == t.voxels;
  const bool same_voxel = std::abs(v.voxel_size_mm - t.voxel_size_mm) <=
                          1e-6 * std::max(std::abs(v.voxel_size_mm), std::abs(t.voxel_size_mm));
  if (!same_size || !same_voxel)
    throw ValueError("evaluate: the volume " + grid_text(volume_path, out.volume_grid, v) +
                     " and the truth grid " + grid_text(truth_path, out.truth_grid, t) +
                     " differ in " + (same_size ? "voxel size" : "size") +
                     "; evaluate compares them voxel by voxel, so they must match");
  out.voxels = t.voxels;
  out.voxel_size_mm = t.voxel_size_mm;
  const DenseGrid truth =
      scene::read_vdb_grid(truth_path, out.truth_grid, t.voxels, t.voxel_size_mm);
  const DenseGrid volume =
      scene::read_vdb_grid(volume_path, out.volume_grid, t.voxels, t.voxel_size_mm);
  out.metrics = evaluate(volume, truth, threshold);
  return out;
}

std::string metrics_json(const Metrics& metrics) {
  nlohmann::ordered_json j;
  j["relative_l2"] = metrics.relative_l2;
  j["psnr_db"] = metrics.psnr_db;
  j["iou"] = metrics.iou;
  j["threshold"] = metrics.threshold;
  j["structures"] = nlohmann::ordered_json::array();
  for (const StructureRecovery& r : metrics.structures) {
    nlohmann::ordered_json s;
    s["name"] = r.name;
    s["voxels"] = r.voxels;
    s["occupied_voxels"] = r.occupied_voxels;
    s["recovered_voxels"] = r.recovered_voxels;
    s["fraction_recovered"] = r.fraction_recovered;
    s["true_mass"] = r.true_mass;
    s["recovered_mass"] = r.recovered_mass;
    s["mass_ratio"] = r.mass_ratio;
    j["structures"].push_back(std::move(s));
  }
  return j.dump(2) + "\n";
}

std::string metrics_table(const Metrics& metrics) {
  std::string out;
  out += "relative L2   " + format("%.4g", metrics.relative_l2) + "\n";
  out += "PSNR          " + format("%.2f", metrics.psnr_db) + " dB\n";
  out += "IoU           " + format("%.4f", metrics.iou) + "  (threshold " +
         format("%.4g", metrics.threshold) + ")\n";
  if (metrics.structures.empty()) return out;

  std::size_t name_width = 9;  // "structure"
  for (const StructureRecovery& r : metrics.structures)
    name_width = std::max(name_width, r.name.size());
  auto pad = [](std::string text, std::size_t width) {
    if (text.size() < width) text.append(width - text.size(), ' ');
    return text;
  };
  auto right = [](std::string text, std::size_t width) {
    if (text.size() < width) text.insert(0, width - text.size(), ' ');
    return text;
  };
  out += pad("structure", name_width) + right("occupied", 10) + right("recovered", 11) +
         right("fraction", 10) + right("mass ratio", 12) + "\n";
  for (const StructureRecovery& r : metrics.structures) {
    out += pad(r.name, name_width) + right(std::to_string(r.occupied_voxels), 10) +
           right(std::to_string(r.recovered_voxels), 11) +
           right(format("%.4f", r.fraction_recovered), 10) +
           right(format("%.4f", r.mass_ratio), 12) + "\n";
  }
  return out;
}

}  // namespace hcsl::recon
