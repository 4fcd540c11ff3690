// The projector as a whole (thesis ch. 3): a DMD frame -> the projected stripe radiance
// L(s, lambda), stripe s x wavelength, in physical units.
//
// Path of one wavelength (docs/optics.md has the derivation):
//   source power through the slit  Phi(l) = L_lamp(l) * A_slit * pi NA^2           [W/nm]
//   first order lands on the DMD at u_m(l) = f tan(beta_m(l) - beta_c)  (4f layout)
//   its image there is the slit image (width w f/f1 cos(alpha)/cos(beta)), blurred by the
//   achromat's defocus disc and seen through each diamond mirror's profile: q_l(x - u_m(l))
//   ON mirrors send it back through achromat and grating (double pass) to lens 2, the Dove prism
//   and the cylindrical lens:
//   L(s, l) = Phi(l) T_m(l) / h_img * sum_{mirrors k of stripe s} frame_k q_l(x_k - u_m(l))
// summed over the first order m = 1 and the second order m = 2 (which lands where the first
// order of 2 l does), then blurred across neighbouring stripes by the return pass' defocus.
#pragma once

#include <vector>

#include "optics/projector_design.hpp"

namespace hcsl::optics {

// A DMD frame: rows x columns mirror states in [0, 1] (1 = ON; fractions = 8-bit duty cycle).
struct DmdFrame {
  int rows = 0;
  int columns = 0;
  std::vector<float> value;  // row-major
  float at(int r, int c) const { return value[static_cast<std::size_t>(r) * columns + c]; }
};

// L(s, lambda): spectral power per stripe on the grid, W / nm.
struct StripeRadiance {
  WavelengthGrid grid;
  int stripes = 0;
  std::vector<double> w_per_nm;  // [stripe * grid.count + wavelength index]
  double at(int stripe, int k) const {
    return w_per_nm[static_cast<std::size_t>(stripe) * grid.count + k];
  }
  double stripe_power_w(int stripe) const;  // integral over wavelength
  double total_power_w() const;
};

// Converts W/nm to photons / (s nm) at each wavelength.
std::vector<double> to_photons_per_s_nm(const WavelengthGrid& grid,
                                        const std::vector<double>& w_per_nm);

class ProjectorModel {
 public:
  // `stripes` equal stripes across the lit part of the DMD's slit axis. Without
  // frames = false the per-wavelength mirror-line weights are not built: the per-wavelength
  // tables (power, throughput, positions, blur) are all a design study needs, and project()
  // then refuses to run.
  enum class Tables { frames, per_wavelength_only };
  ProjectorModel(const ProjectorDesign& design, int stripes, Tables tables = Tables::frames);

  const ProjectorDesign& design() const { return m_design; }
  const WavelengthGrid& grid() const { return m_design.grid; }
  int stripes() const { return m_stripes; }
  int lines_per_stripe() const { return m_lines_per_stripe; }
  int first_stripe_line() const { return m_first_line; }

  // Per wavelength: power through the slit (W/nm), throughput of order 1 and 2 excluding the
  // DMD fill factor (which the mirror profile carries), DMD position of each order (mm from
  // the centre; NaN-free: evanescent orders get position HUGE_VAL and throughput 0).
  const std::vector<double>& slit_power_w_per_nm() const { return m_slit_power; }
  const std::vector<double>& throughput(int order) const {
    return order == 2 ? m_throughput2 : m_throughput1;
  }
  double position_mm(int order, int k) const {
    return (order == 2 ? m_position2 : m_position1)[static_cast<std::size_t>(k)];
  }
  double center_angle_rad() const { return m_center_angle; }
  // Defocus blur diameter on the DMD for the first order (chromatic focal shift, plus the array
  // tilt's x sin(tilt) where the light lands), um.
  double blur_diameter_um(int k) const { return m_blur_um[static_cast<std::size_t>(k)]; }

  // Stripe of a mirror (-1 when the mirror is outside every stripe or not under the slit image).
  int stripe_of(int row, int column) const;
  // First-order wavelength whose slit image is centred on the mirror, nm (0 if none).
  double mirror_wavelength_nm(int row, int column) const;
  // First-order wavelength at a position along the dispersion axis (mm from the DMD centre).
  double wavelength_at_position_nm(double position_mm) const;

  // The projected stripe radiance of a frame (rows x columns of the DMD).
  StripeRadiance project(const DmdFrame& frame) const;
  // The all-ON frame.
  DmdFrame white_frame() const;

 private:
  struct LineWeight {
    int line;
    double weight;  // q_l(x_line - u(l)) / h_img, 1 / um * um = dimensionless per line
  };
  void build_wavelength_tables();
  double defocus_blur_um(double wavelength_nm, double position_mm) const;
  std::vector<LineWeight> line_weights(double position_um, double slit_image_width_um,
                                       double blur_um) const;

  ProjectorDesign m_design;
  int m_stripes = 0;
  bool m_frames = true;
  int m_lines_per_stripe = 0;
  int m_first_line = 0;
  double m_center_angle = 0.0;
  double m_slit_image_height_um = 0.0;
  std::vector<double> m_slit_power, m_throughput1, m_throughput2, m_position1, m_position2,
      m_blur_um;
  std::vector<std::vector<LineWeight>> m_weights1, m_weights2;  // per wavelength
  std::vector<int> m_line_lit;  // per slit line: 1 if under the slit image
};

// The DMD spectral response of one mirror line, q(x) (1/um... see projector.cpp): the slit image
// (a rect of width w) * the defocus disc (diameter b) * the diamond's profile (triangle of base
// 2 h, peak height 2 h). Exposed for tests.
double mirror_line_response(double offset_um, double slit_image_width_um, double blur_diameter_um,
                            double diamond_half_diagonal_um);

}  // namespace hcsl::optics
