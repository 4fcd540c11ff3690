#include "optics/dmd.hpp"

#include <cmath>
#include <numbers>

#include "core/errors.hpp"

namespace hcsl::optics {

std::string to_string(DispersionAxis axis) {
  return axis == DispersionAxis::columns ? "columns" : "rows";
}

DispersionAxis dispersion_axis_from_string(const std::string& name) {
  if (name == "columns") return DispersionAxis::columns;
  if (name == "rows") return DispersionAxis::rows;
  throw ValueError("unknown dispersion axis '" + name + "' (expected columns or rows)");
}

double Dmd::line_spacing_um() const {
  return pitch_um / std::numbers::sqrt2;
}
double Dmd::column_pitch_um() const {
  return pitch_um * std::numbers::sqrt2;
}
double Dmd::width_um() const {
  return (columns + 0.5) * column_pitch_um();
}
double Dmd::height_um() const {
  return rows * line_spacing_um();
}

int Dmd::dispersion_lines() const {
  return dispersion_axis == DispersionAxis::columns ? 2 * columns : rows;
}
int Dmd::slit_lines() const {
  return dispersion_axis == DispersionAxis::columns ? rows : 2 * columns;
}

int Dmd::dispersion_line(int row, int column) const {
  return dispersion_axis == DispersionAxis::columns ? 2 * column + (row & 1) : row;
}
int Dmd::slit_line(int row, int column) const {
  return dispersion_axis == DispersionAxis::columns ? row : 2 * column + (row & 1);
}

double Dmd::dispersion_line_position_um(int line) const {
  return (line - 0.5 * (dispersion_lines() - 1)) * line_spacing_um();
}
double Dmd::slit_line_position_um(int line) const {
  return (line - 0.5 * (slit_lines() - 1)) * line_spacing_um();
}

MirrorPosition mirror_position(const Dmd& dmd, int row, int column) {
  return {(column + 0.5 * (row & 1)) * dmd.column_pitch_um(), row * dmd.line_spacing_um()};
}

MirrorIndex mirror_at(const Dmd& dmd, double x_um, double y_um) {
  // In units of the line spacing s, mirror centres are the lattice points (i, j) with i + j
  // even (i = 2c + (r mod 2), j = r). Rotating by 45 deg turns the diamonds into axis-aligned
  // squares: u = (i + j) / 2, v = (i - j) / 2 are integers at the centres.
  const double s = dmd.line_spacing_um();
  const double i = x_um / s, j = y_um / s;
  const double u = std::round(0.5 * (i + j)), v = std::round(0.5 * (i - j));
  const int row = static_cast<int>(u - v);
  const int line = static_cast<int>(u + v);
  if (row < 0 || row >= dmd.rows || ((line - row) & 1) != 0) return {};
  const int column = (line - (row & 1)) / 2;
  if (column < 0 || column >= dmd.columns) return {};
  return {row, column};
}

}  // namespace hcsl::optics
