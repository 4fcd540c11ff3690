#include "recon/light_transport.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/errors.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

using geometry::Ray;
using geometry::Vec3;

namespace {

// The build's peak per merged entry: the per-row lists (voxel + weight) and the forward storage
// they are copied into (16 bytes), or, once the rows are freed, the forward and transposed
// storage (16 bytes). Per run: the row lists' stripe and length (8) and the forward stripe and
// start (12). Per voxel: the transposed start and its fill cursor (16).
constexpr double kBytesPerEntryPeak = 16.0;
constexpr double kBytesPerRunPeak = 20.0;

std::uint32_t voxel_index(const std::array<int, 3>& n, int i, int j, int k) {
  return static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(i) +
      static_cast<std::uint64_t>(n[0]) *
          (static_cast<std::uint64_t>(j) + static_cast<std::uint64_t>(n[1]) * k));
}

// The ray through continuous superpixel sample (sx, sy) of S x S in superpixel (col, row).
Ray sample_ray(const geometry::Rig& rig, int col, int row, int sx, int sy, int S) {
  const double b = rig.camera.binning;
  return rig.camera.ray(b * (col + (sx + 0.5) / S), b * (row + (sy + 0.5) / S));
}

struct Piece {
  std::uint32_t stripe, voxel;
  double weight;
};

struct Scratch {
  std::vector<geometry::VoxelSegment> segments;
  std::vector<geometry::StripePiece> pieces;
  std::vector<Piece> entries;
};

// The pieces of superpixel (col, row): S x S rays walked through the grid, cut at stripe edges,
// then stably sorted by (stripe, voxel) (equal keys stay in ray order). Returns how many of the
// rays hit the volume's box; adds the voxel segments visited to `segments`.
std::uint64_t pixel_pieces(const geometry::Rig& rig, int col, int row, int S, Scratch& s,
                           std::uint64_t& segments) {
  const auto n = rig.volume.voxels;
  const double inv_h = 1.0 / rig.volume.voxel_size_mm;
  const double per_ray = 1.0 / (static_cast<double>(S) * S);
  const geometry::Box box = rig.volume.local_box_mm();
  std::uint64_t hits = 0;
  s.entries.clear();
  for (int sy = 0; sy < S; ++sy)
    for (int sx = 0; sx < S; ++sx) {
      const Ray ray = sample_ray(rig, col, row, sx, sy, S);
      if (box.intersect(rig.volume.to_local(ray))) ++hits;
      s.segments.clear();
      geometry::walk_voxels(rig.volume, nullptr, ray, 0.0, HUGE_VAL, s.segments);
      segments += s.segments.size();
      for (const auto& seg : s.segments) {
        const double length = seg.t1 - seg.t0;
        s.pieces.clear();
        rig.projector.segment_coverage(ray.at(seg.t0), ray.at(seg.t1), s.pieces);
        const std::uint32_t v = voxel_index(n, seg.i, seg.j, seg.k);
        for (const auto& piece : s.pieces) {
          const double l = (piece.t1 - piece.t0) * length;
          const Vec3 mid = ray.at(seg.t0 + 0.5 * (piece.t0 + piece.t1) * length);
          const double w = l * inv_h * rig.projector.relative_irradiance(mid) * per_ray;
          if (w > 0.0) s.entries.push_back({static_cast<std::uint32_t>(piece.stripe), v, w});
        }
      }
    }
  // Merge equal (stripe, voxel) keys: stable, so the sums run in ray order.
  std::stable_sort(s.entries.begin(), s.entries.end(), [](const Piece& a, const Piece& b) {
    return a.stripe != b.stripe ? a.stripe < b.stripe : a.voxel < b.voxel;
  });
  return hits;
}

// One superpixel row of B before concatenation.
struct RowOut {
  std::vector<std::uint32_t> pixel_runs;  // runs per pixel
  std::vector<std::uint32_t> run_stripe, run_length;
  std::vector<std::uint32_t> voxel;
  std::vector<float> weight;
  std::uint64_t segments = 0, hits = 0;
};

std::string bytes_text(double bytes) {
  return scene::format_bytes(bytes);
}

// Dispatch over fixed blocks of `count` items; each item is computed by one thread on its own.
template <typename F>
void parallel_items(std::int64_t count, F&& f) {
  constexpr std::int64_t kBlock = 256;
  const std::int64_t blocks = (count + kBlock - 1) / kBlock;
  tbb::parallel_for(
      tbb::blocked_range<std::int64_t>(0, blocks, 1),
      [&](const tbb::blocked_range<std::int64_t>& range) {
        for (std::int64_t blk = range.begin(); blk != range.end(); ++blk)
          for (std::int64_t i = blk * kBlock; i < std::min(count, (blk + 1) * kBlock); ++i) f(i);
      },
      tbb::simple_partitioner());
}

}  // namespace

double estimate_light_transport_bytes(const geometry::Rig& rig, int subpixel_samples) {
  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  if (width <= 0 || height <= 0) return 0.0;
  const int S = std::clamp(subpixel_samples, 1, 16);
  const int step_x = std::max(1, width / 64), step_y = std::max(1, height / 64);
  Scratch s;
  std::uint64_t segments = 0;
  double entries = 0.0, runs = 0.0, sampled = 0.0;
  for (int row = step_y / 2; row < height; row += step_y)
    for (int col = step_x / 2; col < width; col += step_x) {
      pixel_pieces(rig, col, row, S, s, segments);
      // Distinct (stripe, voxel) keys and distinct stripes: the merged entries and runs.
      for (std::size_t e = 0; e < s.entries.size(); ++e) {
        const bool new_stripe = e == 0 || s.entries[e].stripe != s.entries[e - 1].stripe;
        if (new_stripe || s.entries[e].voxel != s.entries[e - 1].voxel) entries += 1.0;
        if (new_stripe) runs += 1.0;
      }
      sampled += 1.0;
    }
  const double pixels = static_cast<double>(width) * height;
  const double scale = sampled > 0 ? pixels / sampled : 0.0;
  const double voxels =
      static_cast<double>(rig.volume.voxels[0]) * rig.volume.voxels[1] * rig.volume.voxels[2];
  return kBytesPerEntryPeak * entries * scale + kBytesPerRunPeak * runs * scale + 16.0 * voxels +
         8.0 * pixels;
}

LightTransport LightTransport::build(const geometry::Rig& rig, const LightTransportOptions& options,
                                     LightTransportStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const int S = options.subpixel_samples;
  if (S < 1 || S > 16)
    throw ValueError("light transport: subpixel_samples must be in [1, 16], got " +
                     std::to_string(S));
  rig.camera.validate();
  rig.projector.validate();
  const auto n = rig.volume.voxels;
  const double voxel_count = static_cast<double>(n[0]) * n[1] * n[2];
  if (!(voxel_count > 0) || voxel_count >= 4294967295.0)
    throw ValueError("light transport: the volume needs between 1 and 2^32 - 1 voxels, got " +
                     std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " +
                     std::to_string(n[2]));
  const double estimate = estimate_light_transport_bytes(rig, S);
  const double limit = options.memory_limit_bytes
                           ? *options.memory_limit_bytes
                           : static_cast<double>(scene::available_memory_bytes());
  if (limit > 0 && estimate > limit)
    throw ValueError(
        "light transport: the operator for " + std::to_string(rig.camera.superpixel_columns()) +
        " x " + std::to_string(rig.camera.superpixel_rows()) + " superpixels (" +
        std::to_string(S) + " x " + std::to_string(S) + " rays each), " + std::to_string(n[0]) +
        " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) + " voxels and " +
        std::to_string(rig.projector.stripes) + " stripes needs about " + bytes_text(estimate) +
        ", but only " + bytes_text(limit) + " is available");

  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  std::vector<RowOut> rows(static_cast<std::size_t>(height));
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(0, height, [&](int row) {
    Scratch& s = scratch.local();
    RowOut& out = rows[static_cast<std::size_t>(row)];
    out.pixel_runs.assign(static_cast<std::size_t>(width), 0);
    for (int col = 0; col < width; ++col) {
      out.hits += pixel_pieces(rig, col, row, S, s, out.segments);
      std::size_t e = 0;
      while (e < s.entries.size()) {
        const std::uint32_t stripe = s.entries[e].stripe;
        std::uint32_t length = 0;
        while (e < s.entries.size() && s.entries[e].stripe == stripe) {
          const std::uint32_t v = s.entries[e].voxel;
          double w = 0.0;
          for (; e < s.entries.size() && s.entries[e].stripe == stripe && s.entries[e].voxel == v;
               ++e)
            w += s.entries[e].weight;
          const float wf = static_cast<float>(w);
          if (wf > 0.0f) {
            out.voxel.push_back(v);
            out.weight.push_back(wf);
            ++length;
          }
        }
        if (length) {
          out.run_stripe.push_back(stripe);
          out.run_length.push_back(length);
          ++out.pixel_runs[static_cast<std::size_t>(col)];
        }
      }
    }
  });

  std::uint64_t hits = 0, segments = 0, total_entries = 0, total_runs = 0;
  for (const auto& r : rows) {
    hits += r.hits;
    segments += r.segments;
    total_entries += r.voxel.size();
    total_runs += r.run_stripe.size();
  }
  if (hits == 0)
    throw ValueError(
        "light transport: the camera sees none of the volume (no superpixel's ray "
        "crosses it): check geometry.calibrated.camera.pose and volume.pose");
  if (total_entries == 0)
    throw ValueError(
        "light transport: the projector lights none of the voxels the camera sees: "
        "check geometry.calibrated.projector (pose, stripe pitch, stripe count)");
  if (total_runs >= std::numeric_limits<std::uint32_t>::max())
    throw ValueError("light transport: more than 2^32 (pixel, stripe) runs: use fewer superpixels");

  LightTransport b;
  b.m_stripes = rig.projector.stripes;
  b.m_pixel_runs.reserve(static_cast<std::size_t>(width) * height + 1);
  b.m_run_stripe.reserve(total_runs);
  b.m_run_start.reserve(total_runs + 1);
  b.m_voxel.reserve(total_entries);
  b.m_weight.reserve(total_entries);
  b.m_pixel_runs.push_back(0);
  b.m_run_start.push_back(0);
  for (auto& r : rows) {
    for (std::uint32_t c : r.pixel_runs) b.m_pixel_runs.push_back(b.m_pixel_runs.back() + c);
    for (std::size_t k = 0; k < r.run_stripe.size(); ++k) {
      b.m_run_stripe.push_back(r.run_stripe[k]);
      b.m_run_start.push_back(b.m_run_start.back() + r.run_length[k]);
    }
    b.m_voxel.insert(b.m_voxel.end(), r.voxel.begin(), r.voxel.end());
    b.m_weight.insert(b.m_weight.end(), r.weight.begin(), r.weight.end());
    r = RowOut();
  }
  // The transpose, by counting sort over voxels, filled in run order (deterministic).
  const auto nv = static_cast<std::size_t>(voxel_count);
  b.m_voxel_start.assign(nv + 1, 0);
  for (std::uint32_t v : b.m_voxel) ++b.m_voxel_start[v + 1];
  for (std::size_t v = 0; v < nv; ++v) b.m_voxel_start[v + 1] += b.m_voxel_start[v];
  b.m_t_run.resize(total_entries);
  b.m_t_weight.resize(total_entries);
  {
    std::vector<std::uint64_t> next(b.m_voxel_start.begin(), b.m_voxel_start.end() - 1);
    for (std::uint64_t r = 0; r < total_runs; ++r)
      for (std::uint64_t e = b.m_run_start[r]; e < b.m_run_start[r + 1]; ++e) {
        const std::uint64_t at = next[b.m_voxel[e]]++;
        b.m_t_run[at] = static_cast<std::uint32_t>(r);
        b.m_t_weight[at] = b.m_weight[e];
      }
  }
  if (stats) {
    stats->camera_rays = static_cast<std::uint64_t>(width) * height * S * S;
    stats->voxel_segments = segments;
    stats->entries = total_entries;
    stats->runs = total_runs;
    stats->estimated_bytes = estimate;
    stats->memory_bytes = b.memory_bytes();
    stats->build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return b;
}

std::size_t LightTransport::memory_bytes() const {
  return m_pixel_runs.size() * sizeof(std::uint64_t) + m_run_stripe.size() * sizeof(std::uint32_t) +
         m_run_start.size() * sizeof(std::uint64_t) + m_voxel.size() * sizeof(std::uint32_t) +
         m_weight.size() * sizeof(float) + m_voxel_start.size() * sizeof(std::uint64_t) +
         m_t_run.size() * sizeof(std::uint32_t) + m_t_weight.size() * sizeof(float);
}

Eigen::MatrixXd LightTransport::dense() const {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(pixels() * m_stripes, voxels());
  for (std::int64_t p = 0; p < pixels(); ++p)
    for (std::uint64_t r = m_pixel_runs[p]; r < m_pixel_runs[p + 1]; ++r)
      for (std::uint64_t e = m_run_start[r]; e < m_run_start[r + 1]; ++e)
        d(p * m_stripes + m_run_stripe[r], m_voxel[e]) += m_weight[e];
  return d;
}

LightTransportOperator::LightTransportOperator(LightTransport b,
                                               const std::vector<std::vector<std::uint8_t>>& codes,
                                               const std::vector<double>& irradiance)
    : m_b(std::move(b)), m_patterns(static_cast<Eigen::Index>(codes.size())) {
  const int N = m_b.stripes();
  if (codes.empty()) throw ValueError("light transport operator: no stripe codes");
  for (std::size_t m = 0; m < codes.size(); ++m)
    if (static_cast<int>(codes[m].size()) != N)
      throw ValueError("light transport operator: code " + std::to_string(m) + " has " +
                       std::to_string(codes[m].size()) + " stripes, the projector " +
                       std::to_string(N));
  if (!irradiance.empty() && static_cast<int>(irradiance.size()) != N)
    throw ValueError("light transport operator: stripe_irradiance_relative has " +
                     std::to_string(irradiance.size()) + " values, expected " + std::to_string(N));
  m_code_t.assign(static_cast<std::size_t>(N) * codes.size(), 0.0);
  for (int s = 0; s < N; ++s)
    for (std::size_t m = 0; m < codes.size(); ++m) {
      const double g = irradiance.empty() ? 1.0 : irradiance[static_cast<std::size_t>(s)];
      if (!(g >= 0.0) || !std::isfinite(g))
        throw ValueError("light transport operator: stripe_irradiance_relative[" +
                         std::to_string(s) + "] must be a finite number >= 0");
      m_code_t[static_cast<std::size_t>(s) * codes.size() + m] = codes[m][s] ? g : 0.0;
    }
}

void LightTransportOperator::apply(const Vector& x, Vector& y) const {
  if (x.size() != voxels()) throw ValueError("LightTransportOperator::apply: x has the wrong size");
  y.setZero(measurements());
  const Eigen::Index M = m_patterns;
  const LightTransport& b = m_b;
  parallel_items(b.pixels(), [&](std::int64_t p) {
    double* out = y.data() + M * p;
    for (std::uint64_t r = b.m_pixel_runs[p]; r < b.m_pixel_runs[p + 1]; ++r) {
      double t = 0.0;
      for (std::uint64_t e = b.m_run_start[r]; e < b.m_run_start[r + 1]; ++e)
        t += static_cast<double>(b.m_weight[e]) * x[b.m_voxel[e]];
      if (t == 0.0) continue;
      const double* c = m_code_t.data() + static_cast<std::size_t>(b.m_run_stripe[r]) * M;
      for (Eigen::Index m = 0; m < M; ++m) out[m] += c[m] * t;
    }
  });
}

void LightTransportOperator::adjoint(const Vector& y, Vector& x) const {
  if (y.size() != measurements())
    throw ValueError("LightTransportOperator::adjoint: y has the wrong size");
  const Eigen::Index M = m_patterns;
  const LightTransport& b = m_b;
  std::vector<double> u(b.runs());
  parallel_items(b.pixels(), [&](std::int64_t p) {
    const double* in = y.data() + M * p;
    for (std::uint64_t r = b.m_pixel_runs[p]; r < b.m_pixel_runs[p + 1]; ++r) {
      const double* c = m_code_t.data() + static_cast<std::size_t>(b.m_run_stripe[r]) * M;
      double sum = 0.0;
      for (Eigen::Index m = 0; m < M; ++m) sum += c[m] * in[m];
      u[r] = sum;
    }
  });
  x.resize(voxels());
  parallel_items(b.voxels(), [&](std::int64_t v) {
    double sum = 0.0;
    for (std::uint64_t e = b.m_voxel_start[v]; e < b.m_voxel_start[v + 1]; ++e)
      sum += static_cast<double>(b.m_t_weight[e]) * u[b.m_t_run[e]];
    x[v] = sum;
  });
}

Vector LightTransportOperator::gram_diagonal() const {
  const Eigen::Index M = m_patterns;
  const LightTransport& b = m_b;
  Vector d(voxels());
  tbb::enumerable_thread_specific<std::vector<double>> columns;
  parallel_items(b.voxels(), [&](std::int64_t v) {
    std::vector<double>& a = columns.local();
    a.assign(static_cast<std::size_t>(M), 0.0);
    double sum = 0.0;
    std::int64_t pixel = -1;
    auto flush = [&] {
      for (double value : a) sum += value * value;
      std::fill(a.begin(), a.end(), 0.0);
    };
    for (std::uint64_t e = b.m_voxel_start[v]; e < b.m_voxel_start[v + 1]; ++e) {
      const std::uint32_t r = b.m_t_run[e];
      // The pixel of run r: runs are numbered pixel by pixel.
      const auto it =
          std::upper_bound(b.m_pixel_runs.begin(), b.m_pixel_runs.end(), std::uint64_t{r});
      const std::int64_t p = (it - b.m_pixel_runs.begin()) - 1;
      if (p != pixel) {
        flush();
        pixel = p;
      }
      const double* c = m_code_t.data() + static_cast<std::size_t>(b.m_run_stripe[r]) * M;
      for (Eigen::Index m = 0; m < M; ++m) a[static_cast<std::size_t>(m)] += b.m_t_weight[e] * c[m];
    }
    flush();
    d[v] = sum;
  });
  return d;
}

std::size_t LightTransportOperator::memory_bytes() const {
  return m_b.memory_bytes() + m_code_t.size() * sizeof(double);
}

}  // namespace hcsl::recon
