#include "models/assembly.hpp"

namespace tangle {

BlockAssembler::BlockAssembler(int spheres, const std::vector<std::pair<int, int>>& couplings,
                               Eigen::SparseMatrix<double>& out, int threads)
    : n_(spheres), m_(out) {
  std::vector<int> count(n_ + 1, 1);  // diagonal
  for (const auto& c : couplings) {
    ++count[c.first];
    ++count[c.second];
  }
  start_.assign(n_ + 1, 0);
  for (int b = 0; b < n_; ++b) start_[b + 1] = start_[b] + count[b];
  rows_.resize(start_[n_]);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int b = 0; b < n_; ++b) rows_[fill[b]++] = b;
  for (const auto& c : couplings) {
    rows_[fill[c.second]++] = c.first;
    rows_[fill[c.first]++] = c.second;
  }
  // sort and deduplicate each block column, then compact
  std::vector<int> compact;
  compact.reserve(rows_.size());
  std::vector<int> new_start(n_ + 1, 0);
  for (int b = 0; b < n_; ++b) {
    std::sort(rows_.begin() + start_[b], rows_.begin() + start_[b + 1]);
    const auto last = std::unique(rows_.begin() + start_[b], rows_.begin() + start_[b + 1]);
    compact.insert(compact.end(), rows_.begin() + start_[b], last);
    new_start[b + 1] = static_cast<int>(compact.size());
  }
  rows_ = std::move(compact);
  start_ = std::move(new_start);
  const int dofs = kDofsPerSphere * n_;
  m_.resize(dofs, dofs);  // compressed, empty
  m_.resizeNonZeros(kDofsPerSphere * kDofsPerSphere * static_cast<Eigen::Index>(rows_.size()));
  int* outer = m_.outerIndexPtr();
  outer[0] = 0;
  for (int b = 0; b < n_; ++b) {
    const int m = start_[b + 1] - start_[b];
    for (int c = 0; c < kDofsPerSphere; ++c)
      outer[kDofsPerSphere * b + c + 1] = outer[kDofsPerSphere * b + c] + kDofsPerSphere * m;
  }
  int* inner = m_.innerIndexPtr();
  double* values = m_.valuePtr();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int b = 0; b < n_; ++b)
    for (int c = 0; c < kDofsPerSphere; ++c) {
      const int first = outer[kDofsPerSphere * b + c];
      int* out = inner + first;
      for (int p = start_[b]; p < start_[b + 1]; ++p)
        for (int r = 0; r < kDofsPerSphere; ++r) *out++ = kDofsPerSphere * rows_[p] + r;
      std::fill(values + first, values + outer[kDofsPerSphere * b + c + 1], 0.0);
    }
}

}  // namespace tangle
