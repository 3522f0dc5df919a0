#pragma once
// Assembly of the global Hessian (docs/design.md §8.4): a symmetric matrix of 6x6 sphere
// blocks, stored full (both triangles) in compressed columns, its pattern (every diagonal block
// plus blocks (a, b) and (b, a) of each coupled pair) fixed before any value is added. Each
// thread adds only to the block columns it owns, visiting every stencil in the same order, so
// the sums are the same whatever the thread count.
#include <Eigen/Sparse>
#include <algorithm>
#include <utility>
#include <vector>

#include "models/dofs.hpp"
#include "src/core/errors.hpp"
#include "src/core/types.hpp"

namespace tangle {

class BlockAssembler {
 public:
  /// Lays the pattern out in `out` (reusing its storage) with zero values.
  BlockAssembler(int spheres, const std::vector<std::pair<int, int>>& couplings, Eigen::SparseMatrix<double>& out,
                 int threads);

  /// Block columns [lo, hi) owned by thread t of nt: each value is written by one thread only.
  struct Columns {
    int lo, hi;
    bool has(int b) const { return b >= lo && b < hi; }
  };
  Columns columns(int t, int nt) const {
    return {static_cast<int>(static_cast<long>(n_) * t / nt), static_cast<int>(static_cast<long>(n_) * (t + 1) / nt)};
  }

  /// Add blk (at most 6x6) to the top-left corner of block (a, b) if column b is owned.
  template <class Block>
  void add(Columns own, int a, int b, const Block& blk) {
    if (!own.has(b)) return;
    const auto it = std::lower_bound(rows_.begin() + start_[b], rows_.begin() + start_[b + 1], a);
    TANGLE_DEBUG_ASSERT(it != rows_.begin() + start_[b + 1] && *it == a);
    const int pos = static_cast<int>(it - (rows_.begin() + start_[b]));
    for (int c = 0; c < blk.cols(); ++c) {
      double* v = m_.valuePtr() + m_.outerIndexPtr()[kDofsPerSphere * b + c] + kDofsPerSphere * pos;
      for (int r = 0; r < blk.rows(); ++r) v[r] += blk(r, c);
    }
  }

  /// 2-sphere stencil matrix (12 x 12) onto spheres a, b.
  void add_stencil(Columns own, int a, int b, const Mat12& h) {
    add(own, a, a, h.block<6, 6>(0, 0));
    add(own, a, b, h.block<6, 6>(0, 6));
    add(own, b, a, h.block<6, 6>(6, 0));
    add(own, b, b, h.block<6, 6>(6, 6));
  }

  /// Central contact: +k on the translation blocks (a,a), (b,b), -k on (a,b), (b,a).
  void add_translation_pair(Columns own, int a, int b, const Mat3& k) {
    add(own, a, a, k);
    add(own, b, b, k);
    add(own, a, b, (-k).eval());
    add(own, b, a, (-k).eval());
  }

 private:
  int n_;
  Eigen::SparseMatrix<double>& m_;
  std::vector<int> start_, rows_;  // block pattern: rows of block column b in [start_[b], start_[b+1])
};

}  // namespace tangle
