#include "recon/operator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <cmath>

#include <Eigen/SVD>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {

// y = B x for a row-major float CSR B, rows in fixed blocks (each row summed in order).
void csr_times(const SparseMatrixF& b, const Vector& x, Vector& y) {
  y.resize(b.rows());
  constexpr Eigen::Index kBlock = 1024;
  const Eigen::Index blocks = (b.rows() + kBlock - 1) / kBlock;
  tbb::parallel_for(
      tbb::blocked_range<Eigen::Index>(0, blocks, 1),
      [&](const tbb::blocked_range<Eigen::Index>& range) {
        for (Eigen::Index blk = range.begin(); blk != range.end(); ++blk)
          for (Eigen::Index r = blk * kBlock; r < std::min(b.rows(), (blk + 1) * kBlock); ++r) {
            double sum = 0.0;
            for (SparseMatrixF::InnerIterator it(b, r); it; ++it)
              sum += static_cast<double>(it.value()) * x[it.col()];
            y[r] = sum;
          }
      },
      tbb::simple_partitioner());
}

}  // namespace

double MeasurementOperator::norm_estimate() const {
  Vector x = Vector::Ones(voxels()), y;
  double lambda = 0.0;
  for (int it = 0; it < 30; ++it) {
    const double n = x.norm();
    if (n == 0.0) return 0.0;
    x /= n;
    apply(x, y);
    adjoint(y, x);
    lambda = x.norm();  // ||A^T A x|| for ||x|| = 1 -> sigma_max^2
  }
  return 1.01 * std::sqrt(lambda);
}

namespace {

// A P with P the 0/1 matrix that places column k at voxel columns[k].
class GatheredColumns final : public MeasurementOperator {
 public:
  GatheredColumns(const MeasurementOperator& a, std::vector<std::uint32_t> columns)
      : m_a(a), m_columns(std::move(columns)) {}
  Eigen::Index measurements() const override { return m_a.measurements(); }
  Eigen::Index voxels() const override { return static_cast<Eigen::Index>(m_columns.size()); }
  Eigen::Index group_size() const override { return m_a.group_size(); }
  void apply(const Vector& x, Vector& y) const override {
    Vector full = Vector::Zero(m_a.voxels());
    for (std::size_t k = 0; k < m_columns.size(); ++k)
      full[m_columns[k]] = x[static_cast<Eigen::Index>(k)];
    m_a.apply(full, y);
  }
  void adjoint(const Vector& y, Vector& x) const override {
    Vector full;
    m_a.adjoint(y, full);
    x.resize(voxels());
    for (std::size_t k = 0; k < m_columns.size(); ++k)
      x[static_cast<Eigen::Index>(k)] = full[m_columns[k]];
  }
  Vector gram_diagonal() const override {
    const Vector full = m_a.gram_diagonal();
    Vector d(voxels());
    for (std::size_t k = 0; k < m_columns.size(); ++k)
      d[static_cast<Eigen::Index>(k)] = full[m_columns[k]];
    return d;
  }
  std::size_t memory_bytes() const override { return m_columns.size() * sizeof(std::uint32_t); }
  bool nonnegative() const override { return m_a.nonnegative(); }

 private:
  const MeasurementOperator& m_a;
  std::vector<std::uint32_t> m_columns;
};

}  // namespace

std::unique_ptr<MeasurementOperator> MeasurementOperator::restricted(
    const std::vector<std::uint32_t>& columns) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] >= voxels() || (k > 0 && columns[k] <= columns[k - 1]))
      throw ValueError("restricted operator: columns must be increasing voxel indices");
  return std::make_unique<GatheredColumns>(*this, columns);
}

void MaskedOperator::mask(Vector& y) const {
  if (m_valid.empty()) return;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (!m_valid[static_cast<std::size_t>(i)]) y[i] = 0.0;
}

void MaskedOperator::apply(const Vector& x, Vector& y) const {
  m_a.apply(x, y);
  mask(y);
}

void MaskedOperator::adjoint(const Vector& y, Vector& x) const {
  Vector masked = y;
  mask(masked);
  m_a.adjoint(masked, x);
}

std::unique_ptr<MeasurementOperator> MaskedOperator::restricted(
    const std::vector<std::uint32_t>& columns) const {
  return std::make_unique<MaskedOperator>(m_a.restricted(columns), m_valid);
}

ColumnScaledOperator::ColumnScaledOperator(const MeasurementOperator& a, const Vector& d)
    : m_a(a), m_d(d) {
  if (d.size() != a.voxels())
    throw ValueError("ColumnScaledOperator: the scaling has " + std::to_string(d.size()) +
                     " entries, the operator " + std::to_string(a.voxels()) + " voxels");
}

void ColumnScaledOperator::apply(const Vector& z, Vector& y) const {
  m_a.apply(Vector(m_d.cwiseProduct(z)), y);
}

void ColumnScaledOperator::adjoint(const Vector& y, Vector& z) const {
  m_a.adjoint(y, z);
  z = z.cwiseProduct(m_d);
}

Vector ColumnScaledOperator::gram_diagonal() const {
  return m_a.gram_diagonal().cwiseProduct(m_d.cwiseAbs2());
}

std::size_t ColumnScaledOperator::memory_bytes() const {
  return m_a.memory_bytes() + sizeof(double) * static_cast<std::size_t>(m_d.size());
}

bool ColumnScaledOperator::nonnegative() const {
  return m_a.nonnegative() && (m_d.size() == 0 || m_d.minCoeff() >= 0.0);
}

Vector unit_column_scaling(const MeasurementOperator& a) {
  const Vector gram = a.gram_diagonal();
  Vector d(gram.size());
  for (Eigen::Index v = 0; v < gram.size(); ++v)
    d[v] = gram[v] > 0.0 ? 1.0 / std::sqrt(gram[v]) : 0.0;
  return d;
}

AlignedOperator::AlignedOperator(Matrix phi, Eigen::Index rows)
    : m_phi(std::move(phi)), m_rows(rows) {
  if (rows < 0) throw ValueError("AlignedOperator: negative row count");
  m_nonnegative = m_phi.size() == 0 || m_phi.minCoeff() >= 0.0;
}

void AlignedOperator::apply(const Vector& x, Vector& y) const {
  if (x.size() != voxels()) throw ValueError("AlignedOperator::apply: x has the wrong size");
  y.resize(measurements());
  Eigen::Map<Matrix>(y.data(), m_phi.rows(), m_rows).noalias() =
      m_phi * Eigen::Map<const Matrix>(x.data(), m_phi.cols(), m_rows);
}

void AlignedOperator::adjoint(const Vector& y, Vector& x) const {
  if (y.size() != measurements())
    throw ValueError("AlignedOperator::adjoint: y has the wrong size");
  x.resize(voxels());
  Eigen::Map<Matrix>(x.data(), m_phi.cols(), m_rows).noalias() =
      m_phi.transpose() * Eigen::Map<const Matrix>(y.data(), m_phi.rows(), m_rows);
}

double AlignedOperator::norm_estimate() const {
  if (m_phi.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Matrix>(m_phi).singularValues()(0);
}

Vector AlignedOperator::gram_diagonal() const {
  const Vector col = m_phi.colwise().squaredNorm().transpose();
  return col.replicate(m_rows, 1);
}

std::size_t AlignedOperator::memory_bytes() const {
  return static_cast<std::size_t>(m_phi.size()) * sizeof(double);
}

SparseOperator::SparseOperator(SparseMatrixF a, Eigen::Index group_size)
    : m_a(std::move(a)), m_group(group_size) {
  if (group_size < 1 || m_a.rows() % group_size != 0)
    throw ValueError("SparseOperator: " + std::to_string(m_a.rows()) +
                     " measurements do not split into groups of " + std::to_string(group_size));
  m_a.makeCompressed();
  m_at = SparseMatrixF(m_a.transpose());
  m_at.makeCompressed();
  m_nonnegative = true;
  for (Eigen::Index k = 0; k < m_a.nonZeros(); ++k)
    if (!(m_a.valuePtr()[k] >= 0.0f)) m_nonnegative = false;
}

void SparseOperator::apply(const Vector& x, Vector& y) const {
  if (x.size() != voxels()) throw ValueError("SparseOperator::apply: x has the wrong size");
  csr_times(m_a, x, y);
}

void SparseOperator::adjoint(const Vector& y, Vector& x) const {
  if (y.size() != measurements()) throw ValueError("SparseOperator::adjoint: y has the wrong size");
  csr_times(m_at, y, x);
}

Vector SparseOperator::gram_diagonal() const {
  Vector d(voxels());
  for (Eigen::Index c = 0; c < m_at.rows(); ++c) {
    double s = 0.0;
    for (SparseMatrixF::InnerIterator it(m_at, c); it; ++it)
      s += static_cast<double>(it.value()) * it.value();
    d[c] = s;
  }
  return d;
}

std::size_t SparseOperator::memory_bytes() const {
  auto bytes = [](const SparseMatrixF& b) {
    return static_cast<std::size_t>(b.nonZeros()) * (sizeof(float) + sizeof(std::int64_t)) +
           static_cast<std::size_t>(b.outerSize() + 1) * sizeof(std::int64_t);
  };
  return bytes(m_a) + bytes(m_at);
}

SparseMatrixF aligned_as_sparse(const Matrix& phi, Eigen::Index rows) {
  std::vector<Eigen::Triplet<float, std::int64_t>> entries;
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index m = 0; m < phi.rows(); ++m)
      for (Eigen::Index i = 0; i < phi.cols(); ++i)
        if (phi(m, i) != 0.0)
          entries.emplace_back(m + phi.rows() * r, i + phi.cols() * r,
                               static_cast<float>(phi(m, i)));
  SparseMatrixF a(phi.rows() * rows, phi.cols() * rows);
  a.setFromTriplets(entries.begin(), entries.end());
  return a;
}

}  // namespace hcsl::recon
