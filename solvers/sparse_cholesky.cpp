#include "solvers/sparse_cholesky.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>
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

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// The lower triangle of H with every diagonal entry stored first and sorted rows after it, and
/// for each of its entries the entry of H it holds (-1: a diagonal entry H does not store).
struct LowerTriangle {
  SparseMatrix A;
  std::vector<int> source;
  Eigen::VectorXd diagonal;
  bool finite = true;
  bool was_sorted = true;  ///< H's rows came sorted, so `source` holds (sorting does not carry it)
};

LowerTriangle lower_triangle(const SparseMatrix& H) {
  const Eigen::Index n = H.rows();
  const int* Ho = H.outerIndexPtr();
  const int* Hi = H.innerIndexPtr();
  const double* Hx = H.valuePtr();
  LowerTriangle t;
  std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
  for (Eigen::Index j = 0; j < n; ++j) {
    int count = 1;
    for (int q = Ho[j]; q < Ho[j + 1]; ++q) count += Hi[q] > j;
    outer[static_cast<size_t>(j) + 1] = outer[static_cast<size_t>(j)] + count;
  }
  const int nnz = outer.back();
  t.A.resize(n, n);
  t.A.resizeNonZeros(nnz);
  t.diagonal.setZero(n);
  int* Ao = t.A.outerIndexPtr();
  int* Ai = t.A.innerIndexPtr();
  double* Ax = t.A.valuePtr();
  t.source.assign(static_cast<size_t>(nnz), -1);
  for (Eigen::Index j = 0; j < n; ++j) {
    int p = outer[static_cast<size_t>(j)];
    Ao[j] = p;
    const int pd = p++;
    Ai[pd] = static_cast<int>(j);
    Ax[pd] = 0.0;
    for (int q = Ho[j]; q < Ho[j + 1]; ++q) {
      if (!std::isfinite(Hx[q])) t.finite = false;
      if (Hi[q] == j) {
        Ax[pd] += Hx[q];
        t.source[static_cast<size_t>(pd)] = q;
      } else if (Hi[q] > j) {
        Ai[p] = Hi[q];
        t.source[static_cast<size_t>(p)] = q;
        Ax[p++] = Hx[q];
      }
    }
    t.diagonal[j] = Ax[pd];
  }
  Ao[n] = nnz;
  for (Eigen::Index j = 0; j < n; ++j) {
    const int b = Ao[j] + 1, e = Ao[j + 1];
    if (std::is_sorted(Ai + b, Ai + e)) continue;
    t.was_sorted = false;
    std::vector<std::pair<int, double>> col;
    for (int p = b; p < e; ++p) col.emplace_back(Ai[p], Ax[p]);
    std::sort(col.begin(), col.end());
    for (int p = b; p < e; ++p) {
      Ai[p] = col[static_cast<size_t>(p - b)].first;
      Ax[p] = col[static_cast<size_t>(p - b)].second;
    }
  }
  return t;
}

}  // namespace

struct SparseCholesky::Impl {
  mutable cholmod_common common;  // the solves use its workspace
  // Options of the fill-reducing analysis (the chosen ordering, postordered) and of the factor.
  int ordering_methods = 0, ordering = CHOLMOD_AMD, postorder = 1, supernodal = CHOLMOD_SIMPLICIAL;
  Eigen::Index n = 0;                  // size of the matrix of the last successful prepare()
  Eigen::VectorXd diagonal;            // H_jj
  Eigen::VectorXd metric;              // M_jj
  // The analysed pattern P of the lower triangle A (diagonal first, then sorted rows): A's at
  // the last analysis. A pattern within it reuses the analysis, its missing entries zeros.
  std::vector<int> analysed_outer;
  std::vector<int> analysed_inner;
  bool analysed = false;
  CholeskyAnalysis record;             // what the fill-reducing analysis found
  // Pattern of the last H given; the entries of C hold entries of it (c_source) when valid.
  std::vector<int> input_outer, input_inner;
  bool sources_valid = false;
  // C = Q A Q^T, factorised in its natural order: C(k, l) = A(perm[k], perm[l]), stored in the
  // triangle CHOLMOD's factorisation reads as it is (upper for the simplicial factor, lower for
  // the supernodal one), so no factorisation permutes or transposes a copy of the matrix.
  std::vector<int> perm;
  std::vector<int> c_outer, c_inner;
  std::vector<double> c_values;
  std::vector<int> c_of_p;             // entry of C each entry of P is
  std::vector<int> c_source;           // entry of H each entry of C holds (-1: none)
  std::vector<int> c_diagonal;         // entry of C holding A_jj, for each dof j
  int c_stype = 1;
  cholmod_factor* factor = nullptr;    // symbolic and numerical factor of C
  // Workspace of the solves.
  mutable Eigen::VectorXd permuted;
  mutable cholmod_dense *x = nullptr, *y = nullptr, *e = nullptr;

  explicit Impl(const CholeskyOptions& o) {
    cholmod_start(&common);
    common.print = 0;  // silent: failures ("not positive definite") are reported by return values
    // Supernodal pays off on large fronts; chains of spheres with sparse contacts factorise
    // faster simplicially, where supernodal spends its time in BLAS calls on small blocks.
    // Both compute LL^T, so a non-positive pivot fails either way.
    using Kind = CholeskyOptions::Kind;
    supernodal = o.kind == Kind::Auto ? CHOLMOD_AUTO : o.kind == Kind::Supernodal ? CHOLMOD_SUPERNODAL
                                                                                 : CHOLMOD_SIMPLICIAL;
    common.final_asis = 0;
    common.final_ll = 1;
    using Ordering = CholeskyOptions::Ordering;
    if (o.ordering != Ordering::Auto) {
      ordering_methods = 1;
      ordering = o.ordering == Ordering::Amd      ? CHOLMOD_AMD
                 : o.ordering == Ordering::Metis  ? CHOLMOD_METIS
                 : o.ordering == Ordering::Nesdis ? CHOLMOD_NESDIS
                                                  : CHOLMOD_NATURAL;
      postorder = o.ordering != Ordering::Natural;
    }
  }
  ~Impl() {
    cholmod_free_factor(&factor, &common);
    cholmod_free_dense(&x, &common);
    cholmod_free_dense(&y, &common);
    cholmod_free_dense(&e, &common);
    cholmod_finish(&common);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  /// A view of a packed n x n matrix's arrays as CHOLMOD's; sorted rows unless it is C in the
  /// upper triangle.
  static cholmod_sparse view(Eigen::Index size, int* outer, int* inner, double* values, int stype) {
    cholmod_sparse m{};
    m.nrow = m.ncol = static_cast<size_t>(size);
    m.nzmax = static_cast<size_t>(outer[size]);
    m.p = outer;
    m.i = inner;
    m.x = values;
    m.stype = stype;
    m.itype = CHOLMOD_INT;
    m.xtype = values ? CHOLMOD_REAL : CHOLMOD_PATTERN;
    m.dtype = CHOLMOD_DOUBLE;
    m.sorted = stype < 0;
    m.packed = 1;
    return m;
  }

  /// For each entry of A, the entry of P it is; false if A has an entry P lacks.
  bool locate(const SparseMatrix& A, std::vector<int>& a_in_p) const {
    const Eigen::Index size = A.rows();
    if (!analysed || analysed_outer.size() != static_cast<size_t>(size) + 1) return false;
    const int* Ao = A.outerIndexPtr();
    const int* Ai = A.innerIndexPtr();
    a_in_p.resize(static_cast<size_t>(Ao[size]));
    for (Eigen::Index j = 0; j < size; ++j) {
      // Both columns hold the diagonal first, then sorted rows.
      int q = analysed_outer[static_cast<size_t>(j)];
      const int end = analysed_outer[static_cast<size_t>(j) + 1];
      a_in_p[static_cast<size_t>(Ao[j])] = q++;
      for (int p = Ao[j] + 1; p < Ao[j + 1]; ++p) {
        while (q < end && analysed_inner[static_cast<size_t>(q)] < Ai[p]) ++q;
        if (q == end || analysed_inner[static_cast<size_t>(q)] != Ai[p]) return false;
        a_in_p[static_cast<size_t>(p)] = q++;
      }
    }
    return true;
  }

  /// Analysis of the pattern P: the fill-reducing permutation Q and its figures, and C's
  /// pattern. The symbolic factor of P's analysis is the one of C in its natural order (C is
  /// P's matrix permuted by Q), so it becomes C's with Q replaced by the identity. False if
  /// CHOLMOD fails.
  bool analyse() {
    const Eigen::Index size = static_cast<Eigen::Index>(analysed_outer.size()) - 1;
    cholmod_sparse a = view(size, analysed_outer.data(), analysed_inner.data(), nullptr, -1);
    common.nmethods = ordering_methods;
    common.method[0].ordering = ordering;
    common.postorder = postorder;
    common.supernodal = supernodal;
    cholmod_free_factor(&factor, &common);
    factor = cholmod_analyze(&a, &common);
    analysed = factor != nullptr;
    if (!analysed) return false;
    record.factor_nonzeros = common.lnz;
    record.flops = common.fl;
    const int method = common.method[common.selected].ordering;
    record.ordering = method == CHOLMOD_AMD      ? "amd"
                      : method == CHOLMOD_METIS  ? "metis"
                      : method == CHOLMOD_NESDIS ? "nesdis"
                      : method == CHOLMOD_NATURAL ? "natural"
                                                  : "other";
    record.supernodal = factor->is_super != 0;
    int* q = static_cast<int*>(factor->Perm);
    perm.assign(q, q + size);
    for (Eigen::Index k = 0; k < size; ++k) q[k] = static_cast<int>(k);
    factor->ordering = CHOLMOD_NATURAL;
    build_permuted_pattern();
    return true;
  }

  /// C's pattern from P's and perm, with c_of_p and c_diagonal. The entries of each column
  /// are in the order CHOLMOD's own permuted transpose (cholmod_ptranspose) would give them:
  /// C's columns visited in order, each one's entries of P as stored. The simplicial
  /// factorisation sums in that order, so the factor is the one CHOLMOD computes from the
  /// matrix stored with pattern P. The supernodal one reads a sorted lower triangle, as
  /// CHOLMOD's second transpose gives.
  void build_permuted_pattern() {
    const Eigen::Index size = static_cast<Eigen::Index>(perm.size());
    const int* Po = analysed_outer.data();
    const int* Pi = analysed_inner.data();
    std::vector<int> inverse(static_cast<size_t>(size));
    for (Eigen::Index k = 0; k < size; ++k) inverse[static_cast<size_t>(perm[static_cast<size_t>(k)])] = static_cast<int>(k);
    c_stype = record.supernodal ? -1 : 1;
    // Entry (r, c) of P's lower triangle is entry (k, l) = (inverse[r], inverse[c]) of C: in
    // the upper triangle at row min(k, l) of column max(k, l), in the lower one the reverse.
    auto place = [&](int k, int l) {
      return c_stype > 0 ? std::make_pair(std::min(k, l), std::max(k, l)) : std::make_pair(std::max(k, l), std::min(k, l));
    };
    c_outer.assign(static_cast<size_t>(size) + 1, 0);
    for (Eigen::Index j = 0; j < size; ++j)
      for (int q = Po[j]; q < Po[j + 1]; ++q)
        ++c_outer[static_cast<size_t>(place(inverse[static_cast<size_t>(Pi[q])], inverse[static_cast<size_t>(j)]).second) + 1];
    for (Eigen::Index k = 0; k < size; ++k) c_outer[static_cast<size_t>(k) + 1] += c_outer[static_cast<size_t>(k)];
    const int nnz = Po[size];
    c_inner.resize(static_cast<size_t>(nnz));
    c_values.assign(static_cast<size_t>(nnz), 0.0);
    c_of_p.resize(static_cast<size_t>(nnz));
    std::vector<int> fill(c_outer.begin(), c_outer.end() - 1);
    for (Eigen::Index l = 0; l < size; ++l) {
      const int j = perm[static_cast<size_t>(l)];
      for (int q = Po[j]; q < Po[j + 1]; ++q) {
        const auto [row, column] = place(inverse[static_cast<size_t>(Pi[q])], static_cast<int>(l));
        const int at = fill[static_cast<size_t>(column)]++;
        c_inner[static_cast<size_t>(at)] = row;
        c_of_p[static_cast<size_t>(q)] = at;
      }
    }
    if (c_stype < 0) {
      std::vector<int> p_at(static_cast<size_t>(nnz));  // entry of P at each entry of C
      for (int q = 0; q < nnz; ++q) p_at[static_cast<size_t>(c_of_p[static_cast<size_t>(q)])] = q;
      std::vector<std::pair<int, int>> column;
      for (Eigen::Index k = 0; k < size; ++k) {
        const int b = c_outer[static_cast<size_t>(k)], e = c_outer[static_cast<size_t>(k) + 1];
        column.clear();
        for (int at = b; at < e; ++at) column.emplace_back(c_inner[static_cast<size_t>(at)], p_at[static_cast<size_t>(at)]);
        std::sort(column.begin(), column.end());
        for (int at = b; at < e; ++at) {
          c_inner[static_cast<size_t>(at)] = column[static_cast<size_t>(at - b)].first;
          c_of_p[static_cast<size_t>(column[static_cast<size_t>(at - b)].second)] = at;
        }
      }
    }
    c_diagonal.resize(static_cast<size_t>(size));
    for (Eigen::Index j = 0; j < size; ++j) c_diagonal[static_cast<size_t>(j)] = c_of_p[static_cast<size_t>(Po[j])];
  }

  /// C's values from A's (zero where P has entries A lacks) and c_source from A's map to H.
  void gather(const LowerTriangle& t, const std::vector<int>& a_in_p) {
    const double* Ax = t.A.valuePtr();
    std::fill(c_values.begin(), c_values.end(), 0.0);
    c_source.assign(c_values.size(), -1);
    for (size_t q = 0; q < a_in_p.size(); ++q) {
      const size_t at = static_cast<size_t>(c_of_p[static_cast<size_t>(a_in_p[q])]);
      c_values[at] = Ax[q];
      c_source[at] = t.source[q];
    }
  }

  /// C's values from H's, for H with the pattern of the last call.
  void gather(const SparseMatrix& H) {
    const double* Hx = H.valuePtr();
    const int* src = c_source.data();
    double* Cx = c_values.data();
    for (size_t p = 0, end = c_values.size(); p < end; ++p) Cx[p] = src[p] >= 0 ? Hx[src[p]] : 0.0;
    for (Eigen::Index j = 0; j < n; ++j) diagonal[j] = Cx[c_diagonal[static_cast<size_t>(j)]];
  }

  /// Factorise C with its diagonal entries set to diagonal + shift metric; true iff positive definite.
  bool factorize(double shift) {
    for (Eigen::Index j = 0; j < n; ++j)
      c_values[static_cast<size_t>(c_diagonal[static_cast<size_t>(j)])] = diagonal[j] + shift * metric[j];
    if (n == 0) return true;
    cholmod_sparse c = view(n, c_outer.data(), c_inner.data(), c_values.data(), c_stype);
    cholmod_factorize(&c, factor, &common);
    return common.status >= CHOLMOD_OK && factor->minor == factor->n;
  }

  /// x = A^-1 b with the factor of C = Q A Q^T: C y = b(perm), x(perm) = y.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const {
    Eigen::VectorXd out(n);
    if (n == 0) return out;
    permuted.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) permuted[k] = b[perm[static_cast<size_t>(k)]];
    cholmod_dense rhs{};
    rhs.nrow = rhs.d = static_cast<size_t>(n);
    rhs.ncol = 1;
    rhs.nzmax = static_cast<size_t>(n);
    rhs.x = permuted.data();
    rhs.xtype = CHOLMOD_REAL;
    rhs.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(CHOLMOD_A, factor, &rhs, nullptr, &x, nullptr, &y, &e, &common)) {
      out.setConstant(std::numeric_limits<double>::quiet_NaN());
      return out;
    }
    const double* xv = static_cast<const double*>(x->x);
    for (Eigen::Index k = 0; k < n; ++k) out[perm[static_cast<size_t>(k)]] = xv[k];
    return out;
  }
};

SparseCholesky::SparseCholesky(const CholeskyOptions& options)
    : options_((options.validate(), options)), impl_(std::make_unique<Impl>(options)) {}

CholeskyAnalysis SparseCholesky::analysis() const {
  return impl_->analysed ? impl_->record : CholeskyAnalysis{};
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
  auto set_mean_diagonal = [&] {
    mean_diagonal_ = n > 0 ? (im.diagonal.array().abs() / im.metric.array()).mean() : 1.0;
    if (!(mean_diagonal_ > 0.0) || !std::isfinite(mean_diagonal_)) mean_diagonal_ = 1.0;
  };
  if (im.sources_valid && im.n == n && im.input_outer.size() == static_cast<size_t>(n) + 1 &&
      im.input_inner.size() == static_cast<size_t>(h_nnz) && std::equal(Ho, Ho + n + 1, im.input_outer.begin()) &&
      std::equal(Hi, Hi + h_nnz, im.input_inner.begin())) {
    // The pattern of the last call: only the values move, the analysis stands.
    const bool finite = std::all_of(Hx, Hx + h_nnz, [](double v) { return std::isfinite(v); });
    im.gather(Hc);
    set_mean_diagonal();
    if (!finite) last_error_ = "matrix has non-finite entries";
    return finite;
  }
  im.sources_valid = false;

  LowerTriangle t = lower_triangle(Hc);
  im.diagonal = std::move(t.diagonal);
  set_mean_diagonal();
  if (!t.finite) {
    last_error_ = "matrix has non-finite entries";
    return false;
  }
  std::vector<int> a_in_p;
  if (!im.locate(t.A, a_in_p)) {
    ++stats_.analyses;
    im.analysed_outer.assign(t.A.outerIndexPtr(), t.A.outerIndexPtr() + n + 1);
    im.analysed_inner.assign(t.A.innerIndexPtr(), t.A.innerIndexPtr() + t.A.nonZeros());
    if (!im.analyse()) {
      last_error_ = "CHOLMOD symbolic analysis failed";
      return false;
    }
    im.locate(t.A, a_in_p);
  }
  im.n = n;
  im.gather(t, a_in_p);
  im.input_outer.assign(Ho, Ho + n + 1);
  im.input_inner.assign(Hi, Hi + h_nnz);
  im.sources_valid = t.was_sorted;
  return true;
}

bool SparseCholesky::attempt(double shift) {
  ++stats_.factorizations;
  return impl_->factorize(shift);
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
  TANGLE_CHECK(b.size() == impl_->n, "SparseCholesky::solve: right-hand side has the wrong size");
  return impl_->solve(b);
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
