// The joint (unmixing) measurement operator of K materials seen through J pattern sets:
//   y_j = A_j ( sum_k R_jk x_k ),   j = 1..J,
// one block operator U: [x_1; ...; x_K] -> [y_1; ...; y_J]. A_j is set j's measurement operator
// (recon/operator.hpp: AlignedOperator for aligned captures, any MeasurementOperator otherwise),
// x_k the density of material k over the volume (A_j's voxel layout, A_j.voxels() values each)
// and R_jk the scattering depth per voxel at unit density of material k in set j
// (R = response_matrix scattering_per_mm * voxel size h, recon/response_matrix.hpp). Units: x is
// density (dimensionless), y scattering depth.
// Adjoint: x_k = sum_j R_jk A_j^T y_j. diag(U^T U) for voxel v of material k is
// sum_j R_jk^2 diag(A_j^T A_j)_v (exact: the cross terms of A_j^T A_j are off the diagonal).
// group_size() is the sets' common pattern count M, or 1 when the sets differ (then every
// measurement is its own data-fit group).
// When every A_j is an AlignedOperator over the same rows, U is, up to the order of x and y, the
// aligned operator of the joint per-row matrix
//   Phi_joint = [R_jk Phi_j]  (sum_j M_j) x (K nx),   block (j, k) = R_jk Phi_j,
// with x_r = [x_1,r; ...; x_K,r] and y_r = [y_1,r; ...; y_J,r]: joint_phi() returns it, so the
// per-row solvers (recon/nonneg_l1.hpp) serve the unmixing of aligned captures.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "recon/operator.hpp"

namespace hcsl::recon {

class UnmixingOperator final : public MeasurementOperator {
 public:
  // r: J x K (J = sets.size()); every A_j has the same voxels(). Throws ValueError otherwise,
  // and for J < K or a negative or non-finite entry of r.
  UnmixingOperator(std::vector<std::shared_ptr<const MeasurementOperator>> sets, Matrix r);
  Eigen::Index measurements() const override { return m_measurements; }
  Eigen::Index voxels() const override { return m_volume * m_r.cols(); }
  Eigen::Index group_size() const override { return m_group; }
  void apply(const Vector& x, Vector& y) const override;
  void adjoint(const Vector& y, Vector& x) const override;
  Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;

  Eigen::Index materials() const { return m_r.cols(); }
  Eigen::Index volume_voxels() const { return m_volume; }  // per material
  const Matrix& response() const { return m_r; }
  // Offset of set j's measurements in y.
  Eigen::Index measurement_offset(std::size_t j) const { return m_offset[j]; }
  // Phi_joint when every block is an AlignedOperator over the same rows, else nullopt.
  std::optional<Matrix> joint_phi() const;

 private:
  std::vector<std::shared_ptr<const MeasurementOperator>> m_sets;
  Matrix m_r;
  Eigen::Index m_volume = 0, m_measurements = 0, m_group = 1;
  std::vector<Eigen::Index> m_offset;
};

}  // namespace hcsl::recon
