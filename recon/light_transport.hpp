// The light-transport measurement operator of a calibrated (capture format v2) rig: single
// scattering without attenuation (the dilute model, thesis eq. 8) at any pose, built inside
// recon/ from the capture's geometry through geometry/ (never twin/).
//
// Light transport B[(p, s), v]: the superpixel footprint average of the radiance,
//   B[(p, s), v] = (1 / A_p) int_{pixel p} du dv int dt 1[x in v, s(x) = s] E_rel(x) / h
// (h voxel size, E_rel the projector's relative irradiance: 1 collimated, inverse square
// divergent), so that with per-voxel scattering depth x_v = sigma_s h (recon/problem.hpp)
// sum_v B x_v is the twin's B(s, p) with T1 = T2 = 1 in the limit of many rays per superpixel.
// Two footprint models (LightTransportOptions::footprint):
//
// frustum (the default): exact. The pixel's rays fill a frustum bounded by four planes (through
// the pinhole and two adjacent corner rays; orthographic: through two adjacent corner rays'
// origins along the viewing direction), stripe s is the region between two planes (through the
// divergent projector's pinhole), a voxel is a box: their overlap is a convex polyhedron
// (geometry/convex_polyhedron.hpp: the frustum clipped to the volume, split at every voxel and
// stripe boundary it crosses). Changing variables from (u, v, t) to the point x,
//   du dv dt = t / (k^2 z^3) dV   (pinhole: t = |x - o|, z = depth along the optical axis,
//                                  k = pitch / focal length),   du dv dt = dV / q^2 (orthographic),
// so each piece P adds
//   B[(p, s), v] += V_P E_rel(c_P) t(c_P) / (A_n z(c_P)^3 h)   (pinhole; A_n = the footprint's
//                                                               area in normalised image
//                                                               coordinates)
//   B[(p, s), v] += V_P E_rel(c_P) / (A h)                     (orthographic; A in mm^2)
// with V_P its volume and c_P its centroid (the integrand is smooth across a piece: the midpoint
// error is O((piece / distance)^2), ~1e-5 here). Radial distortion: the footprint is taken as
// the frustum of the four corner rays, each undistorted exactly, the edges between them
// straightened (exact without distortion): at k1 = -8 (a 9 % radial shift at the corners of
// the test rig) it differs from point samples at S = 16 by 1.23 % (1.14 % undistorted: the
// samples' own error), row sums by 1.5e-3 (4e-4 undistorted; tests/recon/test_footprint.cpp).
//
// point_samples: S x S rays r spread evenly over the footprint (the twin's own sampler,
// twin/ray_march.hpp) walked through the grid (geometry::walk_voxels); each voxel segment is
// cut where the stripe coordinate crosses a stripe edge (ProjectorGeometry::segment_coverage)
// and a piece of length l' (mm) lit by stripe s adds
//   B[(p, s), v] += (1 / S^2) (l' / h) E_rel(mid).
// Across voxel and stripe edges inside a footprint this converges as 1 / S
// (docs/performance.md).
//
// A pattern set with codes C (M x N, 0/1) and per-stripe relative irradiance g_s
// (PatternSet::stripe_irradiance_relative, empty = 1) measures
//   A[(m, p), v] = sum_s C[m][s] g_s B[(p, s), v],     y[m + M p] = (A x)[m + M p]
// (Y = C B(x), exactly as the twin renders a frame; p = row * columns + col).
//
// Storage (compact CSR; codes are combined on the fly, A itself is never formed): per pixel a
// list of runs, each run one stripe s and the voxels it lights in p with float weights (the
// stripe index is stored once per run of entries sharing it); the transpose per voxel lists
// (run, weight). 8 bytes per entry each way plus 12 bytes per run. apply: per run the partial
// t = sum w x_v, then y[m + M p] += C[m][s] g_s t; adjoint: per run u = sum_m C[m][s] g_s y,
// then x_v = sum over v's entries w u. Both run in parallel over pixels (voxels), each output
// summed in a fixed order: bit-identical for any thread count.
//
// Not modelled here: attenuation (T1, T2 = 1: the dilute operator; the attenuation correction
// scales its columns by per-voxel transmittances, recon/attenuation.hpp) and the projector's
// defocus. The per-superpixel footprint pieces are computed in recon/pixel_footprint.hpp.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/rig.hpp"
#include "recon/operator.hpp"

namespace hcsl::recon {

// How the operator integrates a superpixel's footprint (see above).
enum class FootprintModel { frustum, point_samples };
const char* to_string(FootprintModel model);
// "frustum" or "point-samples"; ValueError naming the text otherwise.
FootprintModel footprint_model_from_string(const std::string& text);

struct LightTransportOptions {
  FootprintModel footprint = FootprintModel::frustum;
  int subpixel_samples = 1;  // point_samples: S x S rays per superpixel, 1..16
  // Refuse up front when the estimated peak build memory exceeds this; empty = the memory the
  // machine has available (scene::available_memory_bytes).
  std::optional<double> memory_limit_bytes;
};

struct LightTransportStats {
  std::uint64_t camera_rays = 0;     // point_samples; frustum: the superpixels
  std::uint64_t voxel_segments = 0;  // voxel segments visited by camera rays (frustum: pieces)
  std::uint64_t entries = 0;         // stored non-zeros of B
  std::uint64_t runs = 0;            // (pixel, stripe) runs
  double estimated_bytes = 0.0;      // the up-front estimate of the build's peak
  std::size_t memory_bytes = 0;      // held by the operator
  double build_seconds = 0.0;
};

// The estimated peak bytes of building B for `rig` with `options` (its footprint model and S):
// up to 64 x 64 superpixels are computed exactly as the build computes them; the distinct entries
// and runs, scaled to all superpixels, cost 16 bytes per entry and 20 per run at the build's peak,
// plus 16 per voxel and 8 per superpixel (the measured ratio to the held memory is in
// docs/performance.md).
double estimate_light_transport_bytes(const geometry::Rig& rig,
                                      const LightTransportOptions& options);

// B of a rig (the camera's superpixels x the projector's stripes x the volume's voxels).
class LightTransport {
 public:
  // Throws ValueError: S out of range; the estimate above the limit (naming both); more than
  // 2^32 voxels or runs; a camera that sees none of the volume; a projector that lights none of
  // what the camera sees.
  static LightTransport build(const geometry::Rig& rig, const LightTransportOptions& options = {},
                              LightTransportStats* stats = nullptr);

  std::int64_t pixels() const { return static_cast<std::int64_t>(m_pixel_runs.size()) - 1; }
  int stripes() const { return m_stripes; }
  std::int64_t voxels() const { return static_cast<std::int64_t>(m_voxel_start.size()) - 1; }
  std::uint64_t entries() const { return m_voxel.size(); }
  std::uint64_t runs() const { return m_run_stripe.size(); }
  std::size_t memory_bytes() const;
  // The dense B as (pixel, stripe) x voxel, row p * N + s (small problems and tests only).
  Eigen::MatrixXd dense() const;
  // B restricted to the voxels `columns` (increasing indices; column k of the result is voxel
  // columns[k]); runs left empty are dropped. ValueError for an index out of range or out of
  // order.
  LightTransport restricted(const std::vector<std::uint32_t>& columns) const;

 private:
  void build_transpose(std::size_t voxel_count);
  friend class LightTransportOperator;
  int m_stripes = 0;
  std::vector<std::uint64_t> m_pixel_runs;   // pixels + 1: runs of pixel p
  std::vector<std::uint32_t> m_run_stripe;   // per run
  std::vector<std::uint64_t> m_run_start;    // runs + 1: entries of run r
  std::vector<std::uint32_t> m_voxel;        // per entry
  std::vector<float> m_weight;               // per entry
  std::vector<std::uint64_t> m_voxel_start;  // voxels + 1: transposed entries of voxel v
  std::vector<std::uint32_t> m_t_run;        // per transposed entry, in increasing run order
  std::vector<float> m_t_weight;
};

// A = (C diag(g)) B as a MeasurementOperator (x: voxels, index i + nx (j + ny k); y[m + M p]).
class LightTransportOperator final : public MeasurementOperator {
 public:
  // codes: M x N (N = B's stripes); irradiance: N values >= 0 or empty (= 1). ValueError on
  // mismatched sizes.
  LightTransportOperator(LightTransport b, const std::vector<std::vector<std::uint8_t>>& codes,
                         const std::vector<double>& stripe_irradiance_relative = {});
  // A = K B for any real M x N code matrix K (e.g. W C diag(g), the whitened codes of
  // recon/code_whitening.hpp). ValueError when K has N != B's stripes columns or a non-finite
  // value.
  LightTransportOperator(LightTransport b, const Matrix& code_matrix);
  // Replaces K (any number of rows M'; the measurements become M' per superpixel).
  void set_code_matrix(const Matrix& code_matrix);
  Eigen::Index measurements() const override { return m_patterns * m_b.pixels(); }
  Eigen::Index voxels() const override { return m_b.voxels(); }
  Eigen::Index group_size() const override { return m_patterns; }
  void apply(const Vector& x, Vector& y) const override;
  void adjoint(const Vector& y, Vector& x) const override;
  Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;
  bool nonnegative() const override { return m_nonnegative; }  // weights > 0, K >= 0
  const LightTransport& transport() const { return m_b; }
  Matrix code_matrix() const;  // K (M x N)
  // A restricted to `columns`: the same codes over B.restricted(columns) (cost of a product
  // proportional to the runs and entries those voxels touch).
  std::unique_ptr<MeasurementOperator> restricted(
      const std::vector<std::uint32_t>& columns) const override;

 private:
  LightTransport m_b;
  Eigen::Index m_patterns = 0;
  std::vector<double> m_code_t;  // N x M: K[m][s] = C[m][s] g_s at s * M + m
  bool m_nonnegative = true;
  // The adjoint's per-run sums, reused across calls (a copy starts with its own, empty).
  struct RunSums {
    std::vector<double> values;
    std::atomic<bool> busy{false};
    RunSums() = default;
    RunSums(const RunSums&) {}
    RunSums& operator=(const RunSums&) { return *this; }
  };
  mutable RunSums m_run_sums;
};

}  // namespace hcsl::recon
