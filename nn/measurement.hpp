// The double-permuted Walsh-Hadamard measurement (thesis ch. 5; Rice single-pixel camera):
//   Phi = first M rows of P_r H P_c / sqrt(N),   y = Phi x = picks(FWHT(x[perm])) / sqrt(N)
// H the N x N Sylvester-Hadamard matrix (natural order), P_c a seeded pixel permutation, P_r a
// seeded row permutation whose first M entries are the Hadamard rows used (the all-ones DC row
// 0 excluded by default). Applied with the in-place FWHT in O(N log N); the N x N matrix is never
// formed (65536^2 doubles would be 34 GB). Phi Phi^T = I (orthonormal rows).
//
// Kinds (all scaled by 1/sqrt(N) so that the features have comparable magnitudes):
//   hadamard:      y_k = (H x')_{r_k} / sqrt(N)                        x' = P_c x
//   binary:        y_k = (B x')_{r_k} / sqrt(N), B = (H + 1)/2, i.e. ((H x')_{r_k} + sum x) / 2
//                  (what a DMD showing 0/1 patterns measures)
//   complementary: two DMD frames per row, B x' and (1 - B) x', and y_k = their difference,
//                  which is (H x')_{r_k} / sqrt(N) (2 M detector readings for M features)
// Permutation seeds: P_c from Rng(seed, 1), P_r from Rng(seed, 2)
// (core/random.hpp: SplitMix64 streams and its own Fisher-Yates, identical on every platform).
//
// As an operator: apply (y = Phi x, noise-free) and adjoint (x = Phi^T y; binary:
// B^T y = ((H^T S^T y) + sum y) / 2 / sqrt(N); padded positions dropped), so <Phi x, y> =
// <x, Phi^T y>. The detector readings are separate from the features: readings() gives what a
// detector records (hadamard and binary: the M values of y; complementary: the 2 M frames B x'
// and (1 - B) x', interleaved +, -, each scaled by 1/sqrt(N)), features_from_readings() turns
// them into y (complementary: the pair differences).
//
// Noise at a given SNR, in dB as the thesis adds it ("Gaussian noise added in the fashion of
// SNR", Matlab awgn(x, snr, 'measured')): SNR_dB = 10 log10(mean(s^2) / sigma^2), per sample,
// with s the image pixels (domain image: the thesis' noise study, added to the image before the
// operator) or the detector readings (domain detector: nn/detector_model.hpp's SNR detector on
// readings(), the same detector model the twin's single-pixel camera uses). measure() applies
// it; apply() never adds noise.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "nn/detector_model.hpp"

namespace hcsl::nn {

enum class MeasurementKind { hadamard, binary, complementary };
std::string to_string(MeasurementKind kind);
MeasurementKind measurement_kind_from_string(const std::string& name);  // ValueError

struct MeasurementSpec {
  std::int64_t pixels = 0;        // image pixel count (before padding)
  std::int64_t measurements = 0;  // M
  std::uint64_t seed = 1;
  bool exclude_dc = true;
  bool zero_pad = false;  // pad a non-power-of-two pixel count with zeros to the next power of 2
  MeasurementKind kind = MeasurementKind::hadamard;
};

enum class NoiseDomain { image, detector };
std::string to_string(NoiseDomain domain);
NoiseDomain noise_domain_from_string(const std::string& name);  // ValueError

struct NoiseOptions {
  double snr_db = std::numeric_limits<double>::infinity();  // infinity = no noise
  NoiseDomain domain = NoiseDomain::image;
  std::uint64_t seed = 1;  // sample i draws from Rng(seed, 3, i)
  bool enabled() const { return snr_db < std::numeric_limits<double>::infinity(); }
};

class Measurement {
 public:
  // Validates the spec (ValueError): pixels >= 1; a power of two unless zero_pad; 1 <= M <= N
  // (N - 1 with the DC row excluded).
  explicit Measurement(const MeasurementSpec& spec);

  const MeasurementSpec& spec() const { return m_spec; }
  std::int64_t pixels() const { return m_spec.pixels; }
  std::int64_t n() const { return m_n; }  // transform length (padded)
  std::int64_t m() const { return m_spec.measurements; }
  // P_c: the transform input is x'[i] = x[column_permutation[i]] (indices >= pixels are zeros).
  const std::vector<std::int64_t>& column_permutation() const { return m_columns; }
  // The natural-order Hadamard row of each measurement (first M entries of P_r).
  const std::vector<std::int64_t>& rows() const { return m_rows; }
  // FNV-1a hash of the spec and both permutations (stored in models, checked on load).
  std::uint64_t fingerprint() const;

  // y[0..M) = Phi x for one image x[0..pixels) (no noise). `work` is resized to N.
  void apply(const float* x, double* y, std::vector<double>& work) const;
  void apply(const double* x, double* y, std::vector<double>& work) const;
  // x[0..pixels) = Phi^T y for y[0..M).
  void adjoint(const double* y, double* x, std::vector<double>& work) const;
  // The detector readings of one image: reading_count() values (2 M for complementary).
  std::int64_t reading_count() const;
  void readings(const double* x, double* r, std::vector<double>& work) const;
  // y[0..M) from the readings (complementary: r[2k] - r[2k+1]; else a copy).
  void features_from_readings(const double* r, double* y) const;
  // The detector the detector-domain noise of `noise` stands for: SNR noise at noise.snr_db, unit
  // gain and quantum efficiency (so readings stay in feature units).
  static DetectorModel detector_for(const NoiseOptions& noise);
  // Measures the columns of `images` (pixels x count) in parallel (TBB; results independent of
  // the thread count), with noise: image domain (added to the image, pixel order) or detector
  // domain (detector_for(noise) on readings(), then features_from_readings). Sample j draws
  // from Rng(noise.seed, 3, sample_ids[j]) (default 0..count-1).
  Eigen::MatrixXd measure(const Eigen::MatrixXf& images, const NoiseOptions& noise = {},
                          const std::vector<std::int64_t>& sample_ids = {}) const;

 private:
  MeasurementSpec m_spec;
  std::int64_t m_n = 0;
  std::vector<std::int64_t> m_columns;
  std::vector<std::int64_t> m_rows;
  std::vector<std::uint32_t> m_columns32;  // m_columns as 32-bit (a smaller gather table)

  // The transform of one image: work = H P_c x (unscaled); returns sum(x') (binary and
  // complementary only, else 0).
  template <typename T>
  double transform(const T* x, std::vector<double>& work) const;
  void measure_one(const float* x, double* y, const NoiseOptions& noise, std::uint64_t sample_id,
                   std::vector<double>& work, std::vector<double>& noisy,
                   std::vector<double>& r) const;
};

// M from a fraction of N: round(fraction * N), at least 1 (ValueError if fraction not in (0, 1]).
std::int64_t measurements_from_fraction(double fraction, std::int64_t n);

}  // namespace hcsl::nn
