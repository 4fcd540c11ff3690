#include "recon/unmixing_operator.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace hcsl::recon {

UnmixingOperator::UnmixingOperator(std::vector<std::shared_ptr<const MeasurementOperator>> sets,
                                   Matrix r)
    : m_sets(std::move(sets)), m_r(std::move(r)) {
  if (m_sets.empty() || m_r.rows() != static_cast<Eigen::Index>(m_sets.size()) || m_r.cols() < 1)
    throw ValueError("unmixing operator: the response matrix is " + std::to_string(m_r.rows()) +
                     " x " + std::to_string(m_r.cols()) + ", expected one row per pattern set (" +
                     std::to_string(m_sets.size()) + ") and at least one material");
  if (m_r.rows() < m_r.cols())
    throw ValueError("unmixing operator: " + std::to_string(m_r.rows()) +
                     " pattern sets cannot separate " + std::to_string(m_r.cols()) +
                     " materials (unmixing needs J >= K)");
  for (Eigen::Index i = 0; i < m_r.size(); ++i)
    if (!(std::isfinite(m_r.data()[i]) && m_r.data()[i] >= 0.0))
      throw ValueError("unmixing operator: responses must be finite and >= 0");
  m_volume = m_sets[0]->voxels();
  m_group = m_sets[0]->group_size();
  for (const auto& a : m_sets) {
    if (!a || a->voxels() != m_volume)
      throw ValueError("unmixing operator: every pattern set's operator must cover the same " +
                       std::to_string(m_volume) + " voxels");
    if (a->group_size() != m_group) m_group = 1;
    m_offset.push_back(m_measurements);
    m_measurements += a->measurements();
  }
}

void UnmixingOperator::apply(const Vector& x, Vector& y) const {
  if (x.size() != voxels()) throw ValueError("UnmixingOperator::apply: x has the wrong size");
  y.resize(m_measurements);
  Vector mixed(m_volume), y_j;
  for (std::size_t j = 0; j < m_sets.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    mixed.setZero();
    for (Eigen::Index k = 0; k < m_r.cols(); ++k)
      if (m_r(jj, k) != 0.0) mixed += m_r(jj, k) * x.segment(k * m_volume, m_volume);
    m_sets[j]->apply(mixed, y_j);
    y.segment(m_offset[j], y_j.size()) = y_j;
  }
}

void UnmixingOperator::adjoint(const Vector& y, Vector& x) const {
  if (y.size() != m_measurements)
    throw ValueError("UnmixingOperator::adjoint: y has the wrong size");
  x = Vector::Zero(voxels());
  Vector back;
  for (std::size_t j = 0; j < m_sets.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    m_sets[j]->adjoint(Vector(y.segment(m_offset[j], m_sets[j]->measurements())), back);
    for (Eigen::Index k = 0; k < m_r.cols(); ++k)
      if (m_r(jj, k) != 0.0) x.segment(k * m_volume, m_volume) += m_r(jj, k) * back;
  }
}

Vector UnmixingOperator::gram_diagonal() const {
  Vector d = Vector::Zero(voxels());
  for (std::size_t j = 0; j < m_sets.size(); ++j) {
    const Vector g = m_sets[j]->gram_diagonal();
    const auto jj = static_cast<Eigen::Index>(j);
    for (Eigen::Index k = 0; k < m_r.cols(); ++k)
      d.segment(k * m_volume, m_volume) += (m_r(jj, k) * m_r(jj, k)) * g;
  }
  return d;
}

std::size_t UnmixingOperator::memory_bytes() const {
  std::size_t bytes = sizeof(double) * static_cast<std::size_t>(m_r.size());
  for (const auto& a : m_sets) bytes += a->memory_bytes();
  return bytes;
}

std::optional<Matrix> UnmixingOperator::joint_phi() const {
  std::vector<const AlignedOperator*> aligned;
  for (const auto& a : m_sets) {
    const auto* p = dynamic_cast<const AlignedOperator*>(a.get());
    if (!p || p->rows() != dynamic_cast<const AlignedOperator*>(m_sets[0].get())->rows())
      return std::nullopt;
    aligned.push_back(p);
  }
  const Eigen::Index nx = aligned[0]->phi().cols();
  Eigen::Index m_total = 0;
  for (const auto* p : aligned) m_total += p->phi().rows();
  Matrix phi = Matrix::Zero(m_total, nx * m_r.cols());
  Eigen::Index row = 0;
  for (std::size_t j = 0; j < aligned.size(); ++j) {
    const Matrix& phi_j = aligned[j]->phi();
    for (Eigen::Index k = 0; k < m_r.cols(); ++k)
      phi.block(row, k * nx, phi_j.rows(), nx) = m_r(static_cast<Eigen::Index>(j), k) * phi_j;
    row += phi_j.rows();
  }
  return phi;
}

}  // namespace hcsl::recon
