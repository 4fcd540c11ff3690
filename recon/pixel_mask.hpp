// Which camera pixels a reconstruction may trust, and binning that skips the others.
// A pixel of a frame is excluded from the data fit when it is
//   non-finite  (NaN or +-Inf): refused with an error naming the file and the first bad pixel
//               (row, column), unless PixelPolicy::mask_non_finite asks to exclude such pixels;
//   saturated   at or above the ADC ceiling 2^bits - 1 DN, or above the full well
//               (dark_offset_dn + K full_well_electrons DN, when the capture states it):
//               censored (its true value is unknown, only bounded below); applied to cameras with
//               `noise: true` (ideal float frames have no ceiling);
//   dead        marked in the capture's optional pixel mask (PixelPolicy::dead, frame-sized,
//               nonzero = dead).
// A superpixel (b x b pixels, binning) is the mean of its valid pixels; a superpixel without any
// valid pixel is a missing measurement: the solvers exclude it (recon/reconstruct.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "core/image.hpp"

namespace hcsl::recon {

struct PixelPolicy {
  bool mask_non_finite = false;
  bool censor_saturated = true;
  double saturation_dn = 0.0;                       // 0: no ceiling (ideal frames)
  const std::vector<std::uint8_t>* dead = nullptr;  // width x height, row-major, or null
};

// The saturation level of a capture's camera in DN (0 when its frames are ideal).
double saturation_level_dn(const CaptureCamera& camera);

struct MaskedFrame {
  Image binned;                     // superpixel means over valid pixels (0 where none)
  std::vector<std::uint8_t> valid;  // per superpixel: 1 = at least one valid pixel
  long non_finite = 0, saturated = 0, dead = 0;  // excluded pixels by reason
};

// Bins `frame` (read from `file`, named in errors) into binning x binning superpixels. Throws
// ValueError "FILE: pixel (row R, column C) is nan ..." for a non-finite pixel unless masked.
MaskedFrame bin_masked(const Image& frame, int binning, const PixelPolicy& policy,
                       const std::string& file);

}  // namespace hcsl::recon
