#include "solvers/sparse_cholesky.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "solvers/solver_keys.hpp"
#include "src/core/errors.hpp"

namespace tangle {

void CholeskyOptions::validate() const {
  std::vector<OptionProblem> p;
  check_internal_option("cholesky", "initial_shift", initial_shift, schema::open(0), std::nullopt, p);
  check_internal_option("cholesky", "shift_growth", shift_growth, schema::open(1), std::nullopt, p);
  check_internal_option("cholesky", "max_shift", max_shift, schema::closed(initial_shift), std::nullopt, p);
  throw_option_problems(p);
}

struct SparseCholesky::Impl {
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> llt;  // LL^T, mode set below
  SparseMatrix A;                      // lower triangle of H with every diagonal entry stored first
  Eigen::VectorXd diagonal;            // H_jj
  Eigen::VectorXd metric;              // M_jj
  std::vector<int> analysed_outer;     // pattern of the last analysis
  std::vector<int> analysed_inner;
  bool analysed = false;
  // Pattern of the last H given and, for each entry of A, the entry of H it holds (-1: a
  // diagonal H does not store); valid when A was built from it without sorting and analysed.
  std::vector<int> input_outer, input_inner, source;
  bool sources_valid = false;

  explicit Impl(const CholeskyOptions& o) {
    cholmod_common& c = llt.cholmod();
    c.print = 0;  // silent: failures ("not positive definite") are reported by return values
    // Supernodal pays off on large fronts; chains of spheres with sparse contacts factorise
    // faster simplicially, where supernodal spends its time in BLAS calls on small blocks.
    // Both compute LL^T, so a non-positive pivot fails either way.
    using Kind = CholeskyOptions::Kind;
    c.supernodal = o.kind == Kind::Auto ? CHOLMOD_AUTO : o.kind == Kind::Supernodal ? CHOLMOD_SUPERNODAL
                                                                                     : CHOLMOD_SIMPLICIAL;
    c.final_asis = 0;
    c.final_ll = 1;
    using Ordering = CholeskyOptions::Ordering;
    if (o.ordering != Ordering::Auto) {
      c.nmethods = 1;
      c.method[0].ordering = o.ordering == Ordering::Amd     ? CHOLMOD_AMD
                             : o.ordering == Ordering::Metis ? CHOLMOD_METIS
                             : o.ordering == Ordering::Nesdis ? CHOLMOD_NESDIS
                                                              : CHOLMOD_NATURAL;
      c.postorder = o.ordering != Ordering::Natural;
    }
  }
};

SparseCholesky::SparseCholesky(const CholeskyOptions& options)
    : options_((options.validate(), options)), impl_(std::make_unique<Impl>(options)) {}

CholeskyAnalysis SparseCholesky::analysis() const {
  CholeskyAnalysis a;
  if (!impl_->analysed) return a;
  cholmod_common& c = impl_->llt.cholmod();
  a.factor_nonzeros = c.lnz;
  a.flops = c.fl;
  const int method = c.method[c.selected].ordering;
  a.ordering = method == CHOLMOD_AMD     ? "amd"
               : method == CHOLMOD_METIS ? "metis"
               : method == CHOLMOD_NESDIS ? "nesdis"
               : method == CHOLMOD_NATURAL ? "natural"
                                           : "other";
  // CHOLMOD_AUTO chooses supernodal when flops per nonzero of L reach supernodal_switch.
  a.supernodal = c.supernodal == CHOLMOD_SUPERNODAL ||
                 (c.supernodal == CHOLMOD_AUTO && a.factor_nonzeros > 0 && a.flops / a.factor_nonzeros >= c.supernodal_switch);
  return a;
}

SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::prepare(const SparseMatrix& H, const Eigen::VectorXd* metric) {
  TANGLE_CHECK(H.rows() == H.cols(), "SparseCholesky: matrix is not square");
  const Eigen::Index n = H.rows();
  Impl& im = *impl_;
  factor_ok_ = false;

  if (metric) {
    TANGLE_CHECK(metric->size() == n, "SparseCholesky: metric has the wrong size");
    TANGLE_CHECK((metric->array() > 0.0).all(), "SparseCholesky: metric entries must be > 0");
    im.metric = *metric;
  } else {
    im.metric.setOnes(n);
  }
  SparseMatrix compressed;  // only for a matrix given uncompressed
  if (!H.isCompressed()) {
    compressed = H;
    compressed.makeCompressed();
  }
  const SparseMatrix& Hc = H.isCompressed() ? H : compressed;
  const Eigen::Index h_nnz = Hc.nonZeros();
  const int* Ho = Hc.outerIndexPtr();
  const int* Hi = Hc.innerIndexPtr();
  const double* Hx = Hc.valuePtr();
  if (im.sources_valid && im.input_outer.size() == static_cast<size_t>(n) + 1 &&
      im.input_inner.size() == static_cast<size_t>(h_nnz) && std::equal(Ho, Ho + n + 1, im.input_outer.begin()) &&
      std::equal(Hi, Hi + h_nnz, im.input_inner.begin())) {
    // The pattern of the last call: only the values move, the analysis stands.
    double* Ax = im.A.valuePtr();
    const int* Ao = im.A.outerIndexPtr();
    const bool finite = std::all_of(Hx, Hx + h_nnz, [](double v) { return std::isfinite(v); });
    const int* src = im.source.data();
    for (Eigen::Index p = 0, e = im.A.nonZeros(); p < e; ++p) Ax[p] = src[p] >= 0 ? Hx[src[p]] : 0.0;
    for (Eigen::Index j = 0; j < n; ++j) im.diagonal[j] = Ax[Ao[j]];
    mean_diagonal_ = n > 0 ? (im.diagonal.array().abs() / im.metric.array()).mean() : 1.0;
    if (!(mean_diagonal_ > 0.0) || !std::isfinite(mean_diagonal_)) mean_diagonal_ = 1.0;
    if (!finite) last_error_ = "matrix has non-finite entries";
    return finite;
  }
  im.sources_valid = false;

  // Lower triangle plus the full diagonal, diagonal first in each column.
  std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
  for (Eigen::Index j = 0; j < n; ++j) {
    int count = 1;
    for (int q = Ho[j]; q < Ho[j + 1]; ++q) count += Hi[q] > j;
    outer[static_cast<size_t>(j) + 1] = outer[static_cast<size_t>(j)] + count;
  }
  const int nnz = outer.back();
  im.A.resize(n, n);
  im.A.resizeNonZeros(nnz);
  im.diagonal.setZero(n);
  int* Ao = im.A.outerIndexPtr();
  int* Ai = im.A.innerIndexPtr();
  double* Ax = im.A.valuePtr();
  im.source.assign(static_cast<size_t>(nnz), -1);
  bool finite = true;
  for (Eigen::Index j = 0; j < n; ++j) {
    int p = outer[static_cast<size_t>(j)];
    Ao[j] = p;
    const int pd = p++;
    Ai[pd] = static_cast<int>(j);
    Ax[pd] = 0.0;
    for (int q = Ho[j]; q < Ho[j + 1]; ++q) {
      if (!std::isfinite(Hx[q])) finite = false;
      if (Hi[q] == j) {
        Ax[pd] += Hx[q];
        im.source[static_cast<size_t>(pd)] = q;
      } else if (Hi[q] > j) {
        Ai[p] = Hi[q];
        im.source[static_cast<size_t>(p)] = q;
        Ax[p++] = Hx[q];
      }
    }
    im.diagonal[j] = Ax[pd];
  }
  Ao[n] = nnz;
  // Row indices within a column must be sorted for CHOLMOD's packed format.
  bool all_sorted = true;
  for (Eigen::Index j = 0; j < n; ++j) {
    const int b = Ao[j] + 1, e = Ao[j + 1];
    bool sorted = true;
    for (int p = b + 1; p < e; ++p)
      if (Ai[p - 1] > Ai[p]) sorted = false;
    if (!sorted) {
      all_sorted = false;
      std::vector<std::pair<int, double>> col;
      for (int p = b; p < e; ++p) col.emplace_back(Ai[p], Ax[p]);
      std::sort(col.begin(), col.end());
      for (int p = b; p < e; ++p) {
        Ai[p] = col[static_cast<size_t>(p - b)].first;
        Ax[p] = col[static_cast<size_t>(p - b)].second;
      }
    }
  }

  mean_diagonal_ = n > 0 ? (im.diagonal.array().abs() / im.metric.array()).mean() : 1.0;
  if (!(mean_diagonal_ > 0.0) || !std::isfinite(mean_diagonal_)) mean_diagonal_ = 1.0;

  if (!finite) {
    last_error_ = "matrix has non-finite entries";
    return false;
  }

  const bool same = im.analysed && im.analysed_outer.size() == static_cast<size_t>(n) + 1 &&
                    im.analysed_inner.size() == static_cast<size_t>(nnz) &&
                    std::equal(Ao, Ao + n + 1, im.analysed_outer.begin()) &&
                    std::equal(Ai, Ai + nnz, im.analysed_inner.begin());
  if (!same) {
    im.llt.analyzePattern(im.A);
    ++stats_.analyses;
    im.analysed_outer.assign(Ao, Ao + n + 1);
    im.analysed_inner.assign(Ai, Ai + nnz);
    im.analysed = im.llt.info() == Eigen::Success;
    if (!im.analysed) {
      last_error_ = "CHOLMOD symbolic analysis failed";
      return false;
    }
  }
  im.input_outer.assign(Ho, Ho + n + 1);
  im.input_inner.assign(Hi, Hi + h_nnz);
  im.sources_valid = all_sorted;
  return true;
}

bool SparseCholesky::attempt(double shift) {
  Impl& im = *impl_;
  const Eigen::Index n = im.A.rows();
  double* Ax = im.A.valuePtr();
  const int* Ao = im.A.outerIndexPtr();
  for (Eigen::Index j = 0; j < n; ++j) Ax[Ao[j]] = im.diagonal[j] + shift * im.metric[j];
  ++stats_.factorizations;
  im.llt.factorize(im.A);
  return im.llt.info() == Eigen::Success;
}

bool SparseCholesky::factorize(const SparseMatrix& H, const Eigen::VectorXd* metric, double reg) {
  TANGLE_CHECK(reg >= 0.0 && std::isfinite(reg), "SparseCholesky: regularisation must be finite and >= 0");
  last_shift_count_ = 0;
  last_error_.clear();
  if (!prepare(H, metric)) {
    ++stats_.failures;
    return false;
  }
  if (attempt(reg)) {
    stats_.last_shift = 0.0;
    last_total_shift_ = reg;
    factor_ok_ = true;
    return true;
  }
  const double cap = options_.max_shift * mean_diagonal_;
  for (double tau = options_.initial_shift * mean_diagonal_; tau <= cap * (1.0 + 1e-12);
       tau *= options_.shift_growth) {
    ++last_shift_count_;
    ++stats_.shifts;
    if (attempt(reg + tau)) {
      stats_.last_shift = tau;
      last_total_shift_ = reg + tau;
      ++stats_.shifted_solves;
      factor_ok_ = true;
      return true;
    }
  }
  ++stats_.failures;
  std::ostringstream os;
  os << "not positive definite even with a diagonal shift of " << cap << " (" << options_.max_shift
     << " x the mean diagonal " << mean_diagonal_ << ") after " << last_shift_count_ << " shifts";
  last_error_ = os.str();
  return false;
}

bool SparseCholesky::try_factorize(const SparseMatrix& H, const Eigen::VectorXd* metric, double reg) {
  TANGLE_CHECK(reg >= 0.0 && std::isfinite(reg), "SparseCholesky: regularisation must be finite and >= 0");
  last_shift_count_ = 0;
  last_error_.clear();
  if (!prepare(H, metric)) return false;
  factor_ok_ = attempt(reg);
  if (factor_ok_) {
    stats_.last_shift = 0.0;
    last_total_shift_ = reg;
  } else {
    last_error_ = "not positive definite";
  }
  return factor_ok_;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  TANGLE_CHECK(factor_ok_, "SparseCholesky::solve without a successful factorisation");
  TANGLE_CHECK(b.size() == impl_->A.rows(), "SparseCholesky::solve: right-hand side has the wrong size");
  Eigen::VectorXd x = impl_->llt.solve(b);
  return x;
}

bool SparseCholesky::is_positive_definite(const SparseMatrix& H, double shift,
                                          const Eigen::VectorXd* metric) {
  last_error_.clear();
  if (!prepare(H, metric)) return false;
  const bool ok = attempt(shift * mean_diagonal_);
  factor_ok_ = false;  // the factor is of H + shift M, not for solve()
  return ok;
}

}  // namespace tangle
