// A volume: a regular voxel grid with a physical voxel size, and one density grid per
// material. Voxel (i, j, k) covers [i h, (i+1) h] x [j h, (j+1) h] x [k h, (k+1) h] mm (h = voxel
// size) and holds a constant density: the piecewise-constant ("box") voxel model the aligned
// integrator is exact for.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>
#include "optics/spectrum.hpp"

namespace hcsl::scene {

// Dense float grid, x fastest: index = i + nx (j + ny k).
struct DenseGrid {
  std::array<int, 3> size{0, 0, 0};
  std::vector<float> values;

  DenseGrid() = default;
  explicit DenseGrid(std::array<int, 3> voxels, float fill = 0.0f);
  std::size_t voxel_count() const { return values.size(); }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(size[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(size[1]) * k);
  }
  float& at(int i, int j, int k) { return values[index(i, j, k)]; }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
};

// Optical properties of one material at unit density (scalar: black-and-white scenes).
// Coefficients scale linearly with density: sigma_s(x) = density(x) * scattering_per_mm.
struct Material {
  Material() = default;
  Material(std::string material_name, double scattering, double absorption,
           optics::SampledSpectrum spectrum = {})
      : name(std::move(material_name)),
        scattering_per_mm(scattering),
        absorption_per_mm(absorption),
        scattering_spectrum(std::move(spectrum)) {}
  std::string name;
  double scattering_per_mm = 0.0;  // sigma_s at density 1 (cross-section x number density)
  double absorption_per_mm = 0.0;  // sigma_a at density 1
  // Optional spectral scattering factor f(lambda) in [0, 1] (a dye): sigma_s(l) = sigma_s f(l)
  // and what is not scattered is absorbed, sigma_a(l) = sigma_a + sigma_s (1 - f(l)), so the
  // extinction stays grey. Empty = grey (f = 1). Needs the full projector (projector.design).
  optics::SampledSpectrum scattering_spectrum;
  // Optional spectral extinction (scene keys scattering_per_mm_spectrum and
  // absorption_per_mm_spectrum, docs/scene-format.md): sigma_a(lambda) in 1/mm at density 1
  // (empty: absorption_per_mm at every wavelength). With spectral_extinction the extinction is
  // sigma_t(lambda) = scattering_per_mm f(lambda) + sigma_a(lambda) (what a dye does not scatter
  // is not absorbed unless sigma_a says so); without it, it stays grey (above).
  optics::SampledSpectrum absorption_per_mm_spectrum;
  bool spectral_extinction = false;
  double extinction_per_mm() const { return scattering_per_mm + absorption_per_mm; }
};

struct MaterialGrid {
  Material material;
  DenseGrid density;  // dimensionless, >= 0
};

struct Volume {
  std::array<int, 3> voxels{0, 0, 0};  // nx, ny, nz
  double voxel_size_mm = 1.0;
  std::vector<MaterialGrid> materials;

  std::size_t voxel_count() const {
    return static_cast<std::size_t>(voxels[0]) * voxels[1] * voxels[2];
  }
};

// Bytes of RAM available to this process now (MemAvailable), or 0 when unknown.
std::uint64_t available_memory_bytes();
// "3.6 PB", "512 MiB", ...
std::string format_bytes(double bytes);

}  // namespace hcsl::scene
