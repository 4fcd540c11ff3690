// The DMD as a diamond array (TI DLP4500: 912 columns x 1140 rows). Logical (row r, column c)
// sits at x = (c + (r mod 2) / 2) * sqrt(2) p, y = r * p / sqrt(2) (p = mirror pitch): rows are
// half-offset, so both axes carry mirror "lines" every p / sqrt(2) (5.4 um). Each mirror is a
// diamond (a square rotated 45 deg) of diagonal sqrt(fill) * sqrt(2) p.
#pragma once

#include <string>

namespace hcsl::optics {

// Which array axis carries wavelength: columns (along x, 912 columns, 9.85 mm) or rows (along
// y, 1140 rows, 6.16 mm). The other axis is the slit (stripe) axis.
enum class DispersionAxis { columns, rows };
std::string to_string(DispersionAxis axis);
DispersionAxis dispersion_axis_from_string(const std::string& name);  // ValueError

struct Dmd {
  int columns = 912;
  int rows = 1140;
  double pitch_um = 7.637;
  double fill_factor = 0.92;
  double window_transmission = 0.96;     // per pass through the window (420-700 nm)
  double mirror_reflectivity = 0.89;     // aluminium
  double diffraction_efficiency = 0.86;  // the array acts as a blazed grating
  DispersionAxis dispersion_axis = DispersionAxis::columns;
  // Tilt of the array out of the achromat's focal plane about the hinge (y) axis, deg: a mirror
  // at x (from the centre) sits x sin(tilt) out of focus. 0 = the array is the focal plane.
  double array_tilt_deg = 0.0;

  double line_spacing_um() const;  // p / sqrt 2
  double column_pitch_um() const;  // sqrt 2 p (one column to the next, same row)
  double width_um() const;         // x extent of the array
  double height_um() const;        // y extent
  // Number of mirror lines along each axis: 2 * columns along x, rows along y.
  int dispersion_lines() const;
  int slit_lines() const;
  // Line indices of a mirror: along x the line is 2c + (r mod 2), along y it is r.
  int dispersion_line(int row, int column) const;
  int slit_line(int row, int column) const;
  // Position of a line relative to the array centre along its axis, um.
  double dispersion_line_position_um(int line) const;
  double slit_line_position_um(int line) const;
};

struct MirrorPosition {
  double x_um = 0.0;
  double y_um = 0.0;
};
struct MirrorIndex {
  int row = -1;
  int column = -1;
  bool inside() const { return row >= 0 && column >= 0; }
};

// Centre of a logical mirror relative to mirror (0, 0).
MirrorPosition mirror_position(const Dmd& dmd, int row, int column);
// The mirror whose diamond contains the physical point (relative to mirror (0, 0)); {-1, -1}
// outside the array.
MirrorIndex mirror_at(const Dmd& dmd, double x_um, double y_um);

}  // namespace hcsl::optics
