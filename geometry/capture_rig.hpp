// Capture geometry (core/capture.hpp, plain data) <-> the rig (geometry types). A version 1
// capture's aligned-orthographic layout becomes the aligned rig; a version 2 capture's
// calibrated geometry is read field by field (docs/capture-format.md states the conventions,
// which are the rig's).
#pragma once

#include "core/capture.hpp"
#include "geometry/rig.hpp"

namespace hcsl::geometry {

// The rig a capture describes. `stripes`: the pattern sets' N; `collection_solid_angle_sr`:
// what an aligned-orthographic (v1) capture does not record (it only sets the absolute
// radiometry, which a capture carries in dn_per_unit_scattering_depth).
Rig rig_from_capture(const CaptureGeometry& geometry, int stripes,
                     double collection_solid_angle_sr = 1e-3);

// The calibrated (version 2) geometry of a rig.
CaptureGeometry capture_geometry_from_rig(const Rig& rig);

}  // namespace hcsl::geometry
