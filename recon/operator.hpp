// The measurement operator A: voxels -> measurements, y = A x. Solvers that work on the whole
// volume (recon/volume_solvers.hpp) see only this interface, as ASTRA/ODL solvers see only a
// projector; the geometry that produced A stays behind it.
//
// Layout (the same for every operator): x holds nx * R voxel values, column-major nx x R, i.e.
// x[i + nx r] is voxel (i, j, k) with r = k ny + j (recon/problem.hpp); y holds M * R
// measurements, y[m + M r] is pattern m at superpixel r. Measurements come in `groups` of
// `group_size()` consecutive entries (one superpixel's M patterns) that share one data-fit ball
// of eq. 11 (||y_g - (A x)_g|| <= epsilon). Units: scattering depth on both sides.
//
// Implementations:
//   AlignedOperator  I_R (x) Phi: every superpixel row sees one voxel row through the same dense
//                    M x nx Phi (the aligned v1 geometry). Apply and adjoint are one GEMM each;
//                    the per-row solvers (recon/nonneg_l1.hpp ...) use phi() directly, keeping
//                    their certificates and batching.
//   ColumnScaledOperator  A D (Jacobi scaling of the unknowns).
//   SparseOperator   any A as an Eigen sparse matrix with float weights (CSR; built, e.g., from
//                    a v2 capture geometry by ray marching): a pixel's ray crosses voxels of many
//                    rows. Apply and adjoint run in parallel over fixed row blocks of A and of
//                    A^T (both stored), so results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Sparse>

#include "recon/problem.hpp"

namespace hcsl::recon {

class MeasurementOperator {
 public:
  virtual ~MeasurementOperator() = default;
  virtual Eigen::Index measurements() const = 0;               // M R
  virtual Eigen::Index voxels() const = 0;                     // nx R
  virtual Eigen::Index group_size() const = 0;                 // measurements per data-fit ball (M)
  virtual void apply(const Vector& x, Vector& y) const = 0;    // y = A x
  virtual void adjoint(const Vector& y, Vector& x) const = 0;  // x = A^T y
  // ||A||_2: exact where cheap (aligned), else 30 power iterations on A^T A from a fixed start
  // vector, scaled up by 1 % (an upper estimate is what step sizes need).
  virtual double norm_estimate() const;
  virtual Vector gram_diagonal() const = 0;  // diag(A^T A), nx R
  // Bytes held by the operator (the report names it).
  virtual std::size_t memory_bytes() const = 0;
  // True when every entry of A is >= 0: then |A| = A, and A 1, A^T 1 are the row and column
  // sums of |A| that diagonally preconditioned primal-dual steps use (recon/volume_tv.hpp).
  virtual bool nonnegative() const { return false; }
  // A restricted to the voxels `columns` (increasing; column k of the result is voxel
  // columns[k]): the working sets of recon/volume_l1.hpp. The default gathers and scatters
  // through this operator (holds a reference: *this must outlive it; no cheaper products);
  // operators that can restrict their storage (LightTransportOperator) override it.
  virtual std::unique_ptr<MeasurementOperator> restricted(
      const std::vector<std::uint32_t>& columns) const;
};

class AlignedOperator final : public MeasurementOperator {
 public:
  AlignedOperator(Matrix phi, Eigen::Index rows);
  Eigen::Index measurements() const override { return m_phi.rows() * m_rows; }
  Eigen::Index voxels() const override { return m_phi.cols() * m_rows; }
  Eigen::Index group_size() const override { return m_phi.rows(); }
  void apply(const Vector& x, Vector& y) const override;
  void adjoint(const Vector& y, Vector& x) const override;
  double norm_estimate() const override;  // sigma_max(Phi), exact
  Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;
  bool nonnegative() const override { return m_nonnegative; }
  const Matrix& phi() const { return m_phi; }
  Eigen::Index rows() const { return m_rows; }

 private:
  Matrix m_phi;
  Eigen::Index m_rows;
  bool m_nonnegative = false;
};

using SparseMatrixF = Eigen::SparseMatrix<float, Eigen::RowMajor, std::int64_t>;

class SparseOperator final : public MeasurementOperator {
 public:
  // a: (M R) x (nx R); group_size: measurements per data-fit ball.
  SparseOperator(SparseMatrixF a, Eigen::Index group_size);
  Eigen::Index measurements() const override { return m_a.rows(); }
  Eigen::Index voxels() const override { return m_a.cols(); }
  Eigen::Index group_size() const override { return m_group; }
  void apply(const Vector& x, Vector& y) const override;
  void adjoint(const Vector& y, Vector& x) const override;
  Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;
  bool nonnegative() const override { return m_nonnegative; }
  const SparseMatrixF& matrix() const { return m_a; }

 private:
  SparseMatrixF m_a, m_at;  // A and A^T, both row-major
  Eigen::Index m_group;
  bool m_nonnegative = false;
};

// D A with D zeroing the measurements that have no valid pixel (valid[i] = 0; an empty `valid`:
// every measurement valid). Holds references to `a` (unless it owns it) and `valid`.
class MaskedOperator final : public MeasurementOperator {
 public:
  MaskedOperator(const MeasurementOperator& a, const std::vector<std::uint8_t>& valid)
      : m_a(a), m_valid(valid) {}
  // Owns its operator (a restriction of the masked one).
  MaskedOperator(std::unique_ptr<MeasurementOperator> a, const std::vector<std::uint8_t>& valid)
      : m_owned(std::move(a)), m_a(*m_owned), m_valid(valid) {}
  Eigen::Index measurements() const override { return m_a.measurements(); }
  Eigen::Index voxels() const override { return m_a.voxels(); }
  Eigen::Index group_size() const override { return m_a.group_size(); }
  void apply(const Vector& x, Vector& y) const override;
  void adjoint(const Vector& y, Vector& x) const override;
  Vector gram_diagonal() const override { return m_a.gram_diagonal(); }  // an upper bound
  std::size_t memory_bytes() const override { return m_a.memory_bytes(); }
  bool nonnegative() const override { return m_a.nonnegative(); }
  std::unique_ptr<MeasurementOperator> restricted(
      const std::vector<std::uint32_t>& columns) const override;

 private:
  void mask(Vector& y) const;
  std::unique_ptr<MeasurementOperator> m_owned;
  const MeasurementOperator& m_a;
  const std::vector<std::uint8_t>& m_valid;
};

// A D with D = diag(d) >= 0: the column (Jacobi) scaling of a whole-volume solve, x = D z
// (z >= 0 iff x >= 0). Holds references: `a` and `d` must outlive it.
class ColumnScaledOperator final : public MeasurementOperator {
 public:
  ColumnScaledOperator(const MeasurementOperator& a, const Vector& d);
  Eigen::Index measurements() const override { return m_a.measurements(); }
  Eigen::Index voxels() const override { return m_a.voxels(); }
  Eigen::Index group_size() const override { return m_a.group_size(); }
  void apply(const Vector& z, Vector& y) const override;
  void adjoint(const Vector& y, Vector& z) const override;
  Vector gram_diagonal() const override;
  std::size_t memory_bytes() const override;
  bool nonnegative() const override;

 private:
  const MeasurementOperator& m_a;
  const Vector& m_d;
};

// d_v = 1 / sqrt(diag(A^T A)_v), 0 for voxels no measurement sees (they stay 0): the unit-column
// scaling the whole-volume solvers use.
Vector unit_column_scaling(const MeasurementOperator& a);

// The aligned problem as an explicit sparse matrix I_R (x) Phi (for tests and as a reference).
SparseMatrixF aligned_as_sparse(const Matrix& phi, Eigen::Index rows);

}  // namespace hcsl::recon
