// Band design (issue 13): J spectral bands, each a contiguous range of DMD dispersion lines (one
// wavelength interval, what a pattern set's "band": {"min_nm", "max_nm"} compiles to:
// optics/pattern_compiler.hpp), chosen so that the materials' response matrix is best
// conditioned for joint unmixing (recon/unmixing.hpp).
//
// Response of band j to material k (the capture's material_responses, twin/simulate.cpp):
//   R_jk = sigma_s,k * int L_j(l) f_k(l) dl / int L_j(l) dl                        [1/mm]
// with L_j the lit stripe's photon spectrum of the band (photons / (s nm), every stripe ON, mean
// over stripes: optics/pattern_compiler.hpp lit_stripe_photon_spectrum) and f_k in [0, 1] the
// material's scattering spectrum. The projector is linear in the frame, so L_j is the sum of the
// spectra of its lines: the dispersion lines inside the design range are cut into S elementary
// segments (consecutive lines, wavelength-ordered), each projected once, and a band of segments
// [a, b) has R_jk = sigma_k sum_{s in [a, b)} N_sk / sum_{s in [a, b)} D_s (prefix sums: O(K)).
//
// Objective: the condition number of R with unit-norm columns, supplied by the caller (the same
// definition recon/response_matrix.hpp uses: optics does not depend on recon); ties (to 1e-9)
// go to the band set whose dimmest band has the most light.
// Optimiser:
//   1. exhaustive: every partition of the range into J adjacent bands whose cuts lie on a coarse
//      grid of G cells (G the largest with C(G - 1, J - 1) <= max_coarse_candidates, G <= S);
//   2. coordinate refinement at segment resolution from each of the refine_starts best coarse
//      partitions: each of the 2J band edges in turn moves to its best position between its
//      neighbours (gaps between bands may open), sweeps repeated until none improves (at most
//      max_sweeps); the best refined result wins.
// Every band is at least min_width_nm wide. Bands are disjoint and wavelength-ordered.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "optics/projector.hpp"
#include "optics/spectrum.hpp"

namespace hcsl::optics {

// A material as band design sees it.
struct BandMaterial {
  std::string name;
  double scattering_per_mm = 1.0;       // sigma_s at density 1, at f = 1
  SampledSpectrum scattering_spectrum;  // f(lambda) in [0, 1]; empty = grey (f = 1)
};

// A spectra file: {"materials": [{"name": "yellow", "scattering_per_mm": 0.1,
//   "scattering_spectrum": [[nm, f], ...] | "scattering_spectrum_csv": "f.csv"
//   | "scattering_per_mm_spectrum": [[nm, sigma_s], ...]}, ...]} (the scene file's material keys,
// docs/scene-format.md; the last one is normalised to its peak as scenes do). ConfigError naming
// the file and key.
std::vector<BandMaterial> load_band_materials(const std::filesystem::path& path);

// The design range's elementary segments and their per-material integrals.
class SegmentResponses {
 public:
  // Lines whose centred first-order wavelength lies in [min_nm, max_nm], cut into segments of
  // lines_per_segment lines (the last may be shorter). ValueError when the range holds no line.
  SegmentResponses(const ProjectorModel& model, std::vector<BandMaterial> materials, double min_nm,
                   double max_nm, int lines_per_segment);

  int segments() const { return static_cast<int>(m_edges_nm.size()) - 1; }
  int materials() const { return static_cast<int>(m_materials.size()); }
  const std::vector<BandMaterial>& material_list() const { return m_materials; }
  // Band = segments [a, b), 0 <= a < b <= segments(): per material R_k in 1/mm (0 for a band
  // without light).
  std::vector<double> response_per_mm(int a, int b) const;
  // int L dl of the band, photons / s (per stripe).
  double photons_per_s(int a, int b) const;
  // The band's [min_nm, max_nm]: midway between its outer lines and their outer neighbours, so
  // that band_between(min_nm, max_nm) passes exactly the band's lines.
  std::pair<double, double> band_nm(int a, int b) const;
  // The band's dispersion lines, [first, last] (ascending line index).
  std::pair<int, int> lines(int a, int b) const;
  int lines_per_segment() const { return m_lines_per_segment; }

 private:
  std::vector<BandMaterial> m_materials;
  int m_lines_per_segment = 1;
  std::vector<double> m_edges_nm;            // S + 1 segment edges, ascending
  std::vector<std::pair<int, int>> m_lines;  // per segment, [first, last] line index
  std::vector<double> m_photons;             // prefix sums of D_s, S + 1
  std::vector<std::vector<double>> m_numer;  // per material, prefix sums of N_sk, S + 1
};

// kappa of the J x K response matrix (row-major, J = bands, K = materials); +inf when singular.
using ConditionNumber =
    std::function<double(const std::vector<double>& responses_row_major, int bands, int materials)>;

struct BandDesignOptions {
  int bands = 0;                 // J >= K
  std::optional<double> min_nm;  // nullopt: the design's band_min_nm (within the DMD span)
  std::optional<double> max_nm;  // nullopt: the design's band_max_nm
  double min_width_nm = 10.0;    // narrowest band
  int lines_per_segment = 4;     // refinement resolution (4 lines ~ 1 nm on the thesis design)
  long max_coarse_candidates = 200000;
  int max_sweeps = 50;
  int refine_starts = 8;
};

struct DesignedBand {
  double min_nm = 0.0, max_nm = 0.0;      // the pattern set's "band"
  int first_line = 0, last_line = 0;      // DMD dispersion lines
  std::vector<double> scattering_per_mm;  // R_jk, per material
  double photons_per_s = 0.0;             // its lit stripe's photon rate (per stripe)
};

struct BandDesign {
  std::vector<std::string> materials;
  std::vector<DesignedBand> bands;       // wavelength order
  double condition_number = 0.0;         // refined
  double coarse_condition_number = 0.0;  // best of the exhaustive stage
  double range_min_nm = 0.0, range_max_nm = 0.0;
  int segments = 0;            // S
  int coarse_cells = 0;        // G
  long coarse_candidates = 0;  // partitions evaluated exhaustively
  long evaluations = 0;        // objective evaluations in all
  int sweeps = 0;              // refinement sweeps run, all starts
  double seconds = 0.0;
};

// ValueError: J < K (with the reason), no material, a band count the range cannot hold at
// min_width_nm, a range off the DMD.
BandDesign design_bands(const ProjectorModel& model, const std::vector<BandMaterial>& materials,
                        const BandDesignOptions& options, const ConditionNumber& condition);
// The same on precomputed segments (tests and studies reuse one table).
BandDesign design_bands(const SegmentResponses& table, const BandDesignOptions& options,
                        const ConditionNumber& condition);

}  // namespace hcsl::optics
