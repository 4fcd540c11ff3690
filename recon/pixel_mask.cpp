#include "recon/pixel_mask.hpp"

#include <cmath>
#include <cstdio>

#include "core/errors.hpp"

namespace hcsl::recon {

double saturation_level_dn(const CaptureCamera& camera) {
  if (!camera.noise) return 0.0;
  double level = camera.bits >= 1 && camera.bits < 53 ? std::ldexp(1.0, camera.bits) - 1.0 : 0.0;
  if (camera.full_well_electrons > 0) {
    const double full =
        camera.dark_offset_dn + camera.gain_dn_per_electron * camera.full_well_electrons;
    level = level > 0 ? std::min(level, full) : full;
  }
  return level;
}

MaskedFrame bin_masked(const Image& frame, int binning, const PixelPolicy& policy,
                       const std::string& file) {
  if (binning < 1 || frame.width % binning || frame.height % binning)
    throw ValueError(file + ": cannot bin a " + std::to_string(frame.width) + " x " +
                     std::to_string(frame.height) + " frame into " + std::to_string(binning) +
                     " x " + std::to_string(binning) + " superpixels");
  if (policy.dead && policy.dead->size() != frame.data.size())
    throw ValueError(file + ": the pixel mask has " + std::to_string(policy.dead->size()) +
                     " pixels, the frame " + std::to_string(frame.data.size()));
  MaskedFrame out;
  out.binned = Image(frame.width / binning, frame.height / binning, 0.0f);
  out.valid.assign(out.binned.data.size(), 0);
  const bool ceiling = policy.censor_saturated && policy.saturation_dn > 0;
  for (int r = 0; r < out.binned.height; ++r)
    for (int c = 0; c < out.binned.width; ++c) {
      double sum = 0.0;
      int count = 0;
      for (int dr = 0; dr < binning; ++dr)
        for (int dc = 0; dc < binning; ++dc) {
          const int row = r * binning + dr, col = c * binning + dc;
          const float v = frame.at(row, col);
          const std::size_t p = static_cast<std::size_t>(row) * frame.width + col;
          if (!std::isfinite(v)) {
            if (!policy.mask_non_finite) {
              char text[160];
              std::snprintf(text, sizeof text,
                            ": pixel (row %d, column %d) is %s (frames must be finite; the "
                            "mask-non-finite option excludes such pixels)",
                            row, col,
                            std::isnan(v) ? "nan"
                            : v > 0       ? "inf"
                                          : "-inf");
              throw ValueError(file + text);
            }
            ++out.non_finite;
          } else if (policy.dead && (*policy.dead)[p]) {
            ++out.dead;
          } else if (ceiling && v >= policy.saturation_dn) {
            ++out.saturated;
          } else {
            sum += v;
            ++count;
          }
        }
      if (count) {
        out.binned.at(r, c) = static_cast<float>(sum / count);
        out.valid[static_cast<std::size_t>(r) * out.binned.width + c] = 1;
      }
    }
  return out;
}

}  // namespace hcsl::recon
