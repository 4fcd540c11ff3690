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
#include "recon/pixel_footprint.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

using geometry::Ray;
using geometry::Vec3;

using footprint::FrustumContext;
using footprint::model_pixel_pieces;
using footprint::Scratch;

namespace {

// The build's peak per merged entry: the per-row lists (voxel + weight) and the forward storage
// they are copied into (16 bytes), or, once the rows are freed, the forward and transposed
// storage (16 bytes). Per run: the row lists' stripe and length (8) and the forward stripe and
// start (12). Per voxel: the transposed start and its fill cursor (16).
constexpr double kBytesPerEntryPeak = 16.0;
constexpr double kBytesPerRunPeak = 20.0;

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

const char* to_string(FootprintModel model) {
  return model == FootprintModel::frustum ? "frustum" : "point-samples";
}

FootprintModel footprint_model_from_string(const std::string& text) {
  if (text == "frustum") return FootprintModel::frustum;
  if (text == "point-samples") return FootprintModel::point_samples;
  throw ValueError("footprint model '" + text + "': expected 'frustum' or 'point-samples'");
}

double estimate_light_transport_bytes(const geometry::Rig& rig,
                                      const LightTransportOptions& options) {
  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  if (width <= 0 || height <= 0) return 0.0;
  const int S = std::clamp(options.subpixel_samples, 1, 16);
  std::optional<FrustumContext> frustum;
  if (options.footprint == FootprintModel::frustum) frustum.emplace(rig);
  const int step_x = std::max(1, width / 64), step_y = std::max(1, height / 64);
  Scratch s;
  std::uint64_t segments = 0;
  double entries = 0.0, runs = 0.0, sampled = 0.0;
  for (int row = step_y / 2; row < height; row += step_y)
    for (int col = step_x / 2; col < width; col += step_x) {
      model_pixel_pieces(rig, frustum ? &*frustum : nullptr, col, row, S, s, segments);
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
  const double estimate = estimate_light_transport_bytes(rig, options);
  std::optional<FrustumContext> frustum_context;
  if (options.footprint == FootprintModel::frustum) frustum_context.emplace(rig);
  const FrustumContext* frustum = frustum_context ? &*frustum_context : nullptr;
  const double limit = options.memory_limit_bytes
                           ? *options.memory_limit_bytes
                           : static_cast<double>(scene::available_memory_bytes());
  if (limit > 0 && estimate > limit)
    throw ValueError(
        "light transport: the operator for " + std::to_string(rig.camera.superpixel_columns()) +
        " x " + std::to_string(rig.camera.superpixel_rows()) + " superpixels (" +
        (frustum ? std::string("exact frustum footprints")
                 : std::to_string(S) + " x " + std::to_string(S) + " rays each") +
        "), " + std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) +
        " voxels and " + std::to_string(rig.projector.stripes) + " stripes needs about " +
        bytes_text(estimate) + ", but only " + bytes_text(limit) + " is available");

  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  std::vector<RowOut> rows(static_cast<std::size_t>(height));
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(0, height, [&](int row) {
    Scratch& s = scratch.local();
    RowOut& out = rows[static_cast<std::size_t>(row)];
    out.pixel_runs.assign(static_cast<std::size_t>(width), 0);
    for (int col = 0; col < width; ++col) {
      out.hits += model_pixel_pieces(rig, frustum, col, row, S, s, out.segments);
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
  b.build_transpose(static_cast<std::size_t>(voxel_count));
  if (stats) {
    stats->camera_rays = static_cast<std::uint64_t>(width) * height * (frustum ? 1 : S * S);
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

void LightTransport::build_transpose(std::size_t voxel_count) {
  // The transpose, by counting sort over voxels, filled in run order (deterministic).
  m_voxel_start.assign(voxel_count + 1, 0);
  for (std::uint32_t v : m_voxel) ++m_voxel_start[v + 1];
  for (std::size_t v = 0; v < voxel_count; ++v) m_voxel_start[v + 1] += m_voxel_start[v];
  m_t_run.resize(m_voxel.size());
  m_t_weight.resize(m_voxel.size());
  std::vector<std::uint64_t> next(m_voxel_start.begin(), m_voxel_start.end() - 1);
  const std::uint64_t total_runs = m_run_stripe.size();
  for (std::uint64_t r = 0; r < total_runs; ++r)
    for (std::uint64_t e = m_run_start[r]; e < m_run_start[r + 1]; ++e) {
      const std::uint64_t at = next[m_voxel[e]]++;
      m_t_run[at] = static_cast<std::uint32_t>(r);
      m_t_weight[at] = m_weight[e];
    }
}

LightTransport LightTransport::restricted(const std::vector<std::uint32_t>& columns) const {
  const auto nv = static_cast<std::size_t>(voxels());
  constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> index(nv, kDropped);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] >= nv || (k > 0 && columns[k] <= columns[k - 1]))
      throw ValueError("light transport: restricted columns must be increasing voxel indices");
    index[columns[k]] = static_cast<std::uint32_t>(k);
  }
  LightTransport out;
  out.m_stripes = m_stripes;
  out.m_pixel_runs.reserve(m_pixel_runs.size());
  out.m_pixel_runs.push_back(0);
  out.m_run_start.push_back(0);
  for (std::int64_t p = 0; p < pixels(); ++p) {
    for (std::uint64_t r = m_pixel_runs[p]; r < m_pixel_runs[p + 1]; ++r) {
      const std::size_t before = out.m_voxel.size();
      for (std::uint64_t e = m_run_start[r]; e < m_run_start[r + 1]; ++e)
        if (index[m_voxel[e]] != kDropped) {
          out.m_voxel.push_back(index[m_voxel[e]]);
          out.m_weight.push_back(m_weight[e]);
        }
      if (out.m_voxel.size() > before) {
        out.m_run_stripe.push_back(m_run_stripe[r]);
        out.m_run_start.push_back(out.m_voxel.size());
      }
    }
    out.m_pixel_runs.push_back(out.m_run_stripe.size());
  }
  out.build_transpose(columns.size());
  return out;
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

LightTransportOperator::LightTransportOperator(LightTransport b, const Matrix& code_matrix)
    : m_b(std::move(b)) {
  set_code_matrix(code_matrix);
}

void LightTransportOperator::set_code_matrix(const Matrix& code_matrix) {
  const int N = m_b.stripes();
  if (code_matrix.rows() == 0) throw ValueError("light transport operator: no stripe codes");
  if (code_matrix.cols() != N)
    throw ValueError("light transport operator: the code matrix has " +
                     std::to_string(code_matrix.cols()) + " columns, the projector " +
                     std::to_string(N) + " stripes");
  if (!code_matrix.allFinite())
    throw ValueError("light transport operator: the code matrix has a non-finite value");
  m_patterns = code_matrix.rows();
  m_code_t.assign(static_cast<std::size_t>(N) * m_patterns, 0.0);
  for (int s = 0; s < N; ++s)
    for (Eigen::Index m = 0; m < m_patterns; ++m)
      m_code_t[static_cast<std::size_t>(s) * m_patterns + m] = code_matrix(m, s);
  m_nonnegative = code_matrix.minCoeff() >= 0.0;
}

std::unique_ptr<MeasurementOperator> LightTransportOperator::restricted(
    const std::vector<std::uint32_t>& columns) const {
  auto out = std::make_unique<LightTransportOperator>(m_b.restricted(columns), code_matrix());
  return out;
}

Matrix LightTransportOperator::code_matrix() const {
  const int N = m_b.stripes();
  Matrix k(m_patterns, N);
  for (int s = 0; s < N; ++s)
    for (Eigen::Index m = 0; m < m_patterns; ++m)
      k(m, s) = m_code_t[static_cast<std::size_t>(s) * m_patterns + m];
  return k;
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
  // Per-run code sums (every entry is written below), in the operator's buffer unless another
  // call holds it: a fresh vector of runs doubles per product is mapped and zeroed by the
  // kernel each time (23 MB at 128^3).
  std::vector<double> local;
  const bool own = !m_run_sums.busy.exchange(true, std::memory_order_acquire);
  std::vector<double>& sums = own ? m_run_sums.values : local;
  if (sums.size() < b.runs()) sums.resize(b.runs());
  double* u = sums.data();
  parallel_items(b.pixels(), [&](std::int64_t p) {
    const double* in = y.data() + M * p;
    for (std::uint64_t r = b.m_pixel_runs[p]; r < b.m_pixel_runs[p + 1]; ++r) {
      const double* c = m_code_t.data() + static_cast<std::size_t>(b.m_run_stripe[r]) * M;
      // Eigen's dot: packet partial sums (a scalar chain of M dependent adds is latency-bound).
      u[r] = Eigen::Map<const Eigen::VectorXd>(c, M).dot(Eigen::Map<const Eigen::VectorXd>(in, M));
    }
  });
  x.resize(voxels());
  parallel_items(b.voxels(), [&](std::int64_t v) {
    double sum = 0.0;
    for (std::uint64_t e = b.m_voxel_start[v]; e < b.m_voxel_start[v + 1]; ++e)
      sum += static_cast<double>(b.m_t_weight[e]) * u[b.m_t_run[e]];
    x[v] = sum;
  });
  if (own) m_run_sums.busy.store(false, std::memory_order_release);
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
