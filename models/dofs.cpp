#include "models/dofs.hpp"

#include "models/rotation.hpp"
#include "src/core/errors.hpp"

namespace tangle {

DofMask::DofMask(std::size_t sphere_count) : free_index_(sphere_count * kDofsPerSphere, 0) { rebuild(); }

void DofMask::fix_sphere(int sphere) {
  TANGLE_CHECK(sphere >= 0 && (sphere + 1) * kDofsPerSphere <= dof_count(), "sphere index out of range");
  for (int k = 0; k < kDofsPerSphere; ++k) free_index_[sphere * kDofsPerSphere + k] = -1;
  rebuild();
}

void DofMask::fix_dof(int dof) {
  TANGLE_CHECK(dof >= 0 && dof < dof_count(), "dof index out of range");
  free_index_[dof] = -1;
  rebuild();
}

void DofMask::rebuild() {
  free_dofs_.clear();
  for (int d = 0; d < dof_count(); ++d) {
    if (free_index_[d] < 0) continue;
    free_index_[d] = static_cast<int>(free_dofs_.size());
    free_dofs_.push_back(d);
  }
}

Eigen::VectorXd DofMask::restrict(const Eigen::VectorXd& global) const {
  TANGLE_CHECK(global.size() == dof_count(), "vector size does not match the dof count");
  Eigen::VectorXd r(free_count());
  for (int k = 0; k < free_count(); ++k) r[k] = global[free_dofs_[k]];
  return r;
}

Eigen::VectorXd DofMask::expand(const Eigen::VectorXd& reduced) const {
  TANGLE_CHECK(reduced.size() == free_count(), "vector size does not match the free dof count");
  Eigen::VectorXd g = Eigen::VectorXd::Zero(dof_count());
  for (int k = 0; k < free_count(); ++k) g[free_dofs_[k]] = reduced[k];
  return g;
}

Eigen::SparseMatrix<double> DofMask::restrict(const Eigen::SparseMatrix<double>& global) const {
  Eigen::SparseMatrix<double> r;
  restrict(global, r);
  return r;
}

void DofMask::restrict(const Eigen::SparseMatrix<double>& global, Eigen::SparseMatrix<double>& out) const {
  TANGLE_CHECK(global.rows() == dof_count() && global.cols() == dof_count(), "matrix size does not match the dof count");
  TANGLE_CHECK(&global != &out, "restrict: the output must be another matrix");
  using Sparse = Eigen::SparseMatrix<double>;
  const int n = free_count();
  // Column c of the result is global column free_dofs_[c] without its prescribed rows; the
  // map is increasing, so sorted rows stay sorted. One pass, into room for every entry.
  out.resize(n, n);  // compressed, empty; keeps the allocated storage
  out.resizeNonZeros(global.nonZeros());
  int* outer = out.outerIndexPtr();
  int* inner = out.innerIndexPtr();
  double* values = out.valuePtr();
  int p = 0;
  outer[0] = 0;
  for (int c = 0; c < n; ++c) {
    for (Sparse::InnerIterator it(global, free_dofs_[c]); it; ++it) {
      const int rr = free_index_[it.row()];
      if (rr < 0) continue;
      inner[p] = rr;
      values[p++] = it.value();
    }
    outer[c + 1] = p;
  }
  out.resizeNonZeros(p);
}

void apply_increment(Spheres& s, const Eigen::VectorXd& dq) {
  TANGLE_CHECK(dq.size() == static_cast<Eigen::Index>(s.size() * kDofsPerSphere), "increment size does not match the dof count");
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += dq.segment<3>(kDofsPerSphere * i);
    s.q[i] = (exp_map(dq.segment<3>(kDofsPerSphere * i + 3)) * s.q[i]).normalized();
  }
}

}  // namespace tangle
