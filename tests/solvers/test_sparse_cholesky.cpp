// SparseCholesky: symbolic-analysis reuse, shift-and-retry, positive-definiteness query.
#include <cholmod.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "solvers/sparse_cholesky.hpp"
#include "src/core/errors.hpp"
#include "tests/solvers/analytic_problems.hpp"

namespace tangle {
namespace {

using test::SpMat;

/// Tridiagonal n x n matrix: diag d, off-diagonal o (both triangles stored).
SpMat tridiagonal(int n, double d, double o) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, d);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, o);
      t.emplace_back(i + 1, i, o);
    }
  }
  SpMat A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

TEST(SparseCholesky, ReusesAnalysisWhilePatternUnchangedAndRedoesItOnChange) {
  SparseCholesky chol;
  const int n = 30;
  SpMat A = tridiagonal(n, 4.0, -1.0);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);

  ASSERT_TRUE(chol.factorize(A));
  EXPECT_NEAR((A * chol.solve(b) - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(chol.stats().analyses, 1);
  EXPECT_EQ(chol.stats().factorizations, 1);

  // Same pattern, new values: numerical factorisation only.
  SpMat A2 = tridiagonal(n, 7.0, 2.0);
  ASSERT_TRUE(chol.factorize(A2));
  EXPECT_NEAR((A2 * chol.solve(b) - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(chol.stats().analyses, 1);
  EXPECT_EQ(chol.stats().factorizations, 2);

  // An upper-triangle-only change of a symmetric matrix is not a lower-pattern change,
  // but a new coupling (0, 5) in both triangles is.
  SpMat A3 = A;
  A3.coeffRef(5, 0) = 0.5;
  A3.coeffRef(0, 5) = 0.5;
  ASSERT_TRUE(chol.factorize(A3));
  EXPECT_NEAR((A3 * chol.solve(b) - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(chol.stats().analyses, 2);
  EXPECT_EQ(chol.stats().factorizations, 3);

  // Back to the same pattern as A3: no analysis. An uncompressed copy is handled too.
  SpMat A4 = A3 * 2.0;
  A4.uncompress();
  ASSERT_TRUE(chol.factorize(A4));
  EXPECT_EQ(chol.stats().analyses, 2);
  EXPECT_EQ(chol.stats().shifts, 0);
  EXPECT_EQ(chol.stats().last_shift, 0.0);

  // A different size is a different pattern.
  ASSERT_TRUE(chol.factorize(tridiagonal(n + 1, 4.0, -1.0)));
  EXPECT_EQ(chol.stats().analyses, 3);
}

/// A symmetric coupling (i, j) = (j, i) = v added to a copy of A.
SpMat coupled(SpMat A, int i, int j, double v) {
  A.coeffRef(i, j) = v;
  A.coeffRef(j, i) = v;
  A.makeCompressed();
  return A;
}

TEST(SparseCholesky, APatternWithinTheAnalysedOneReusesItsAnalysis) {
  SparseCholesky chol;
  const int n = 30;
  const SpMat base = tridiagonal(n, 4.0, -1.0);
  const SpMat X = coupled(base, 5, 0, 0.5), Y = coupled(base, 9, 3, -0.7);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  auto expect_solves = [&](const SpMat& A) {
    ASSERT_TRUE(chol.factorize(A));
    const Eigen::VectorXd dense = Eigen::MatrixXd(A).llt().solve(b);
    EXPECT_LT((chol.solve(b) - dense).cwiseAbs().maxCoeff(), 1e-13);
  };
  expect_solves(X);
  EXPECT_EQ(chol.stats().analyses, 1);
  expect_solves(base);  // X without its coupling: within X's pattern, the coupling a zero
  expect_solves(X);
  EXPECT_EQ(chol.stats().analyses, 1);
  expect_solves(Y);  // outside X's pattern: analysed alone, so X is outside it in turn
  EXPECT_EQ(chol.stats().analyses, 2);
  expect_solves(X);
  EXPECT_EQ(chol.stats().analyses, 3);
}

/// x = H^-1 b by CHOLMOD alone, from H's lower triangle with CHOLMOD's own ordering and its
/// own permuted copy of the matrix (simplicial LL^T, as SparseCholesky's default).
Eigen::VectorXd cholmod_solution(const SpMat& H, const Eigen::VectorXd& b) {
  SpMat lower = H.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  cholmod_common c;
  cholmod_start(&c);
  c.supernodal = CHOLMOD_SIMPLICIAL;
  c.final_asis = 0;
  c.final_ll = 1;
  cholmod_sparse a{};
  a.nrow = a.ncol = static_cast<size_t>(lower.rows());
  a.nzmax = static_cast<size_t>(lower.nonZeros());
  a.p = lower.outerIndexPtr();
  a.i = lower.innerIndexPtr();
  a.x = lower.valuePtr();
  a.stype = -1;
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_REAL;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  cholmod_factor* L = cholmod_analyze(&a, &c);
  cholmod_factorize(&a, L, &c);
  Eigen::VectorXd rhs = b;
  cholmod_dense d{};
  d.nrow = d.d = d.nzmax = static_cast<size_t>(b.size());
  d.ncol = 1;
  d.x = rhs.data();
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, &d, &c);
  const Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(x->x), b.size());
  cholmod_free_dense(&x, &c);
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  return out;
}

TEST(SparseCholesky, SolutionIsBitForBitCholmodsOwn) {
  // A sparse matrix whose fill-reducing ordering is far from the natural one: random couplings.
  const int n = 400;
  std::vector<Eigen::Triplet<double>> t;
  unsigned state = 12345u;
  auto next = [&] { return (state = state * 1664525u + 1013904223u) >> 8; };
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 8.0 + double(next() % 1000) / 1000);
    for (int k = 0; k < 3; ++k) {
      const int j = int(next() % unsigned(n));
      if (j == i) continue;
      const double v = double(next() % 2000) / 1000 - 1;
      t.emplace_back(i, j, v);
      t.emplace_back(j, i, v);
    }
  }
  SpMat H(n, n);
  H.setFromTriplets(t.begin(), t.end());
  H.makeCompressed();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  SparseCholesky chol;
  ASSERT_TRUE(chol.factorize(H));
  EXPECT_EQ(chol.solve(b), cholmod_solution(H, b));
  ASSERT_TRUE(chol.factorize(H * 2.0));  // the numerical factorisation alone, on new values
  EXPECT_EQ(chol.solve(b), cholmod_solution(H * 2.0, b));
}

TEST(SparseCholesky, MissingDiagonalEntriesAreAddedToThePattern) {
  SparseCholesky chol;
  SpMat A(3, 3);  // diagonal of entry (1,1) absent: singular, needs a shift
  A.coeffRef(0, 0) = 2.0;
  A.coeffRef(2, 2) = 2.0;
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_GT(chol.last_shift(), 0.0);
  EXPECT_EQ(chol.stats().analyses, 1);
}

TEST(SparseCholesky, ShiftAndRetryOnIndefiniteMatrixIsRecorded) {
  CholeskyOptions opt;
  opt.initial_shift = 1e-3;
  SparseCholesky chol(opt);
  const int n = 10;
  SpMat A = tridiagonal(n, 1.0, -1.0);  // eigenvalues 1 - 2 cos(k pi / 11): some negative
  EXPECT_FALSE(chol.is_positive_definite(A));
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_GT(chol.last_shift_count(), 0);
  EXPECT_GT(chol.last_shift(), 0.0);
  EXPECT_EQ(chol.stats().shifted_solves, 1);
  EXPECT_EQ(chol.stats().shifts, chol.last_shift_count());
  // The shift sequence: tau_k = 1e-3 * mean|diag| * 10^(k-1); mean|diag| = 1.
  EXPECT_NEAR(chol.last_shift(), 1e-3 * std::pow(10.0, chol.last_shift_count() - 1), 1e-15);
  // The smallest eigenvalue is 1 - 2 cos(pi/11) = -0.919: the first working shift is 1.
  EXPECT_DOUBLE_EQ(chol.last_shift(), 1.0);
  // The solve is of the shifted matrix.
  Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  SpMat I(n, n);
  I.setIdentity();
  const SpMat As = A + chol.last_shift() * I;
  EXPECT_NEAR((As * chol.solve(b) - b).norm(), 0.0, 1e-10);

  // After a failed attempt the same analysis still factorises a definite matrix correctly.
  SpMat P = tridiagonal(n, 3.0, -1.0);
  ASSERT_TRUE(chol.factorize(P));
  EXPECT_EQ(chol.last_shift_count(), 0);
  EXPECT_NEAR((P * chol.solve(b) - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(chol.stats().analyses, 1);
}

TEST(SparseCholesky, ShiftsAreInUnitsOfTheMetric) {
  SparseCholesky chol;
  SpMat A(2, 2);
  A.coeffRef(0, 0) = -1.0;  // needs tau m_0 > 1
  A.coeffRef(1, 1) = 1e6;
  Eigen::VectorXd m(2);
  m << 1.0, 1e6;
  ASSERT_TRUE(chol.factorize(A, &m));
  EXPECT_NEAR(chol.mean_diagonal(), 1.0, 1e-15);  // mean(|A_jj| / m_j)
  EXPECT_GT(chol.last_shift(), 1.0);
  EXPECT_LT(chol.last_shift(), 10.0 + 1e-9);
}

TEST(SparseCholesky, FailsCleanlyBeyondTheCapAndOnNonFiniteEntries) {
  CholeskyOptions opt;
  opt.max_shift = 1e-2;
  SparseCholesky chol(opt);
  SpMat A = tridiagonal(4, -1.0, 0.0);
  EXPECT_FALSE(chol.factorize(A));
  EXPECT_NE(chol.last_error().find("not positive definite"), std::string::npos);
  EXPECT_EQ(chol.stats().failures, 1);
  EXPECT_THROW(chol.solve(Eigen::VectorXd::Ones(4)), InvariantError);

  SpMat B = tridiagonal(4, 2.0, 0.0);
  B.coeffRef(1, 1) = std::nan("");
  EXPECT_FALSE(chol.factorize(B));
  EXPECT_NE(chol.last_error().find("non-finite"), std::string::npos);
}

TEST(SparseCholesky, PositiveDefinitenessQueryWithTolerance) {
  SparseCholesky chol;
  // Free-free chain (graph Laplacian / 2): positive semidefinite with a zero mode. Without a
  // tolerance the verdict on an exactly singular matrix depends on rounding; with one it
  // is accepted.
  SpMat S = tridiagonal(5, 1.0, -0.5);
  S.coeffRef(0, 0) = 0.5;
  S.coeffRef(4, 4) = 0.5;
  EXPECT_TRUE(chol.is_positive_definite(S, 1e-10));
  SpMat N = S;
  N.coeffRef(2, 2) = 0.4;  // now indefinite by a finite amount
  EXPECT_FALSE(chol.is_positive_definite(N, 1e-10));
  EXPECT_TRUE(chol.is_positive_definite(tridiagonal(5, 2.0, -0.5)));
}

TEST(SparseCholesky, OptionValidationNamesTheOption) {
  auto expect_bad = [](CholeskyOptions o, const char* name) {
    try {
      SparseCholesky chol(o);
      ADD_FAILURE() << "no exception for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  CholeskyOptions o;
  o.initial_shift = 0.0;
  expect_bad(o, "initial_shift");
  o = {};
  o.shift_growth = 1.0;
  expect_bad(o, "shift_growth");
  o = {};
  o.max_shift = 1e-9;
  expect_bad(o, "max_shift");
}

}  // namespace
}  // namespace tangle
