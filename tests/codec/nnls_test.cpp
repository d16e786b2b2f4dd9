// NNLS against spec/records/occlusion.md (Fit), brute force over active sets, and the KKT conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include <overcast/codec/nnls.hpp>

namespace oc = overcast::codec;

namespace {

// Independent oracle: unconstrained least squares on a column subset by Householder QR (not the
// normal equations the solver uses). Returns false when the subset is rank deficient.
bool lstsq_subset(const std::vector<double>& a, std::size_t rows, std::size_t cols, unsigned mask,
                  const std::vector<double>& b, std::vector<double>& x) {
  std::vector<std::size_t> sel;
  for (std::size_t j = 0; j < cols; ++j)
    if (mask & (1u << j)) sel.push_back(j);
  const std::size_t m = sel.size();
  x.assign(cols, 0.0);
  if (m == 0) return true;
  if (m > rows) return false;
  std::vector<double> q(rows * m), rhs(b.begin(), b.begin() + rows);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t k = 0; k < m; ++k) q[r * m + k] = a[r * cols + sel[k]];
  double scale = 0.0;
  for (double v : q) scale = std::max(scale, std::abs(v));
  for (std::size_t k = 0; k < m; ++k) {
    double norm = 0.0;
    for (std::size_t r = k; r < rows; ++r) norm += q[r * m + k] * q[r * m + k];
    norm = std::sqrt(norm);
    if (norm <= 1e-9 * scale) return false;
    const double alpha = q[k * m + k] > 0 ? -norm : norm;
    std::vector<double> v(rows, 0.0);
    for (std::size_t r = k; r < rows; ++r) v[r] = q[r * m + k];
    v[k] -= alpha;
    double vv = 0.0;
    for (std::size_t r = k; r < rows; ++r) vv += v[r] * v[r];
    for (std::size_t c = k; c < m; ++c) {
      double s = 0.0;
      for (std::size_t r = k; r < rows; ++r) s += v[r] * q[r * m + c];
      for (std::size_t r = k; r < rows; ++r) q[r * m + c] -= 2.0 * s / vv * v[r];
    }
    double s = 0.0;
    for (std::size_t r = k; r < rows; ++r) s += v[r] * rhs[r];
    for (std::size_t r = k; r < rows; ++r) rhs[r] -= 2.0 * s / vv * v[r];
  }
  std::vector<double> y(m);
  for (std::size_t k = m; k-- > 0;) {
    double s = rhs[k];
    for (std::size_t c = k + 1; c < m; ++c) s -= q[k * m + c] * y[c];
    y[k] = s / q[k * m + k];
  }
  for (std::size_t k = 0; k < m; ++k) x[sel[k]] = y[k];
  return true;
}

double residual(const std::vector<double>& a, std::size_t rows, std::size_t cols,
                const std::vector<double>& b, const double* x) {
  double rr = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    double s = -b[r];
    for (std::size_t j = 0; j < cols; ++j) s += a[r * cols + j] * x[j];
    rr += s * s;
  }
  return std::sqrt(rr);
}

// The NNLS optimum: the best feasible unconstrained solution over all 2^n supports.
double brute_force(const std::vector<double>& a, std::size_t rows, std::size_t cols,
                   const std::vector<double>& b, std::vector<double>& best_x) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> x;
  for (unsigned mask = 0; mask < (1u << cols); ++mask) {
    if (!lstsq_subset(a, rows, cols, mask, b, x)) continue;
    bool feasible = true;
    for (double v : x) feasible = feasible && v >= 0.0;
    if (!feasible) continue;
    const double r = residual(a, rows, cols, b, x.data());
    if (r < best) best = r, best_x = x;
  }
  return best;
}

void expect_kkt(const std::vector<double>& a, std::size_t rows, std::size_t cols,
                const std::vector<double>& b, const double* x, double tol) {
  for (std::size_t j = 0; j < cols; ++j) {
    EXPECT_GE(x[j], 0.0);
    double w = 0.0;  // gradient of -0.5 |Ax - b|^2
    for (std::size_t r = 0; r < rows; ++r) {
      double s = b[r];
      for (std::size_t k = 0; k < cols; ++k) s -= a[r * cols + k] * x[k];
      w += a[r * cols + j] * s;
    }
    if (x[j] > 0.0) {
      EXPECT_NEAR(w, 0.0, tol) << "free variable " << j;
    } else {
      EXPECT_LE(w, tol) << "bound variable " << j;
    }
  }
}

}  // namespace

TEST(Nnls, MatchesFactsVectors) {
  const std::vector<double> a = {1, 0, 1, 0, 0, 1};
  double x[2];
  oc::NnlsResult r = oc::nnls_solve(a, 3, 2, std::vector<double>{2, 1, 1}, x);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(x[0], 1.5, 1e-12);
  EXPECT_NEAR(x[1], 1.0, 1e-12);
  EXPECT_NEAR(r.residual_norm, 0.70710678, 1e-8);
  r = oc::nnls_solve(a, 3, 2, std::vector<double>{-1, -1, -1}, x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[1], 0.0);
  EXPECT_NEAR(r.residual_norm, 1.7320508, 1e-7);
}

// nnls_solve of the problem (solution in x) and the brute-force optimum over every active set.
struct SolvedAndBest {
  oc::NnlsResult r;
  double best = 0.0;       // the optimum's residual norm
  std::vector<double> bx;  // and its solution
};
SolvedAndBest solve_and_brute_force(const std::vector<double>& a, std::size_t rows,
                                    std::size_t cols, const std::vector<double>& b,
                                    std::span<double> x) {
  SolvedAndBest s;
  s.r = oc::nnls_solve(a, rows, cols, b, x);
  s.best = brute_force(a, rows, cols, b, s.bx);
  return s;
}

TEST(Nnls, AgreesWithBruteForceOnSmallRandomProblems) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  int active_bound = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const std::size_t cols = 1 + trial % 6;
    const std::size_t rows = cols + trial % 5;  // full column rank with probability 1
    std::vector<double> a(rows * cols), b(rows);
    for (double& v : a) v = g(rng);
    for (double& v : b) v = g(rng) * (trial % 3 == 0 ? 10.0 : 1.0);
    double x[6];
    const SolvedAndBest s = solve_and_brute_force(a, rows, cols, b, x);
    ASSERT_TRUE(s.r.converged) << trial;
    EXPECT_NEAR(s.r.residual_norm, s.best, 1e-9 * (1.0 + s.best)) << trial;
    EXPECT_NEAR(s.r.residual_norm, residual(a, rows, cols, b, x), 1e-12 * (1.0 + s.best));
    for (std::size_t j = 0; j < cols; ++j) {
      EXPECT_NEAR(x[j], s.bx[j], 1e-7) << trial << " x" << j;
      active_bound += x[j] == 0.0;
    }
    expect_kkt(a, rows, cols, b, x, 1e-9);
  }
  EXPECT_GT(active_bound, 1000);  // the test exercised the constraint, not just plain LS
}

TEST(Nnls, UnderdeterminedAndDependentColumnsStillMinimise) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t cols = 2 + trial % 5;
    const std::size_t rows = 1 + trial % cols;  // fewer rows than unknowns
    std::vector<double> a(rows * cols), b(rows);
    for (double& v : a) v = g(rng);
    if (trial % 2) {  // duplicate a column exactly
      for (std::size_t r = 0; r < rows; ++r) a[r * cols + cols - 1] = a[r * cols];
    }
    for (double& v : b) v = g(rng);
    double x[6];
    const SolvedAndBest s = solve_and_brute_force(a, rows, cols, b, x);
    EXPECT_TRUE(s.r.converged) << trial;
    EXPECT_NEAR(s.r.residual_norm, s.best, 1e-8 * (1.0 + s.best)) << trial;
    expect_kkt(a, rows, cols, b, x, 1e-8);
  }
}

TEST(Nnls, SixteenUnknownsTallProblemSatisfiesKkt) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t rows = 256, cols = 16;
    std::vector<double> a(rows * cols), b(rows);
    for (double& v : a) v = u(rng);
    for (double& v : b) v = u(rng) * 4.0 - 1.0;
    double x[16];
    const oc::NnlsResult r = oc::nnls_solve(a, rows, cols, b, x);
    EXPECT_TRUE(r.converged);
    expect_kkt(a, rows, cols, b, x, 1e-8);
  }
}

TEST(Nnls, BadArgumentsAreErrorsNotCrashes) {
  const std::vector<double> a = {1, 0, 1, 0, 0, 1};
  double x[17] = {5, 5};
  EXPECT_FALSE(oc::nnls_solve(a, 3, 0, std::vector<double>{1, 1, 1}, x).converged);
  EXPECT_FALSE(oc::nnls_solve(a, 3, 17, std::vector<double>{1, 1, 1}, x).converged);
  EXPECT_FALSE(oc::nnls_solve(a, 4, 2, std::vector<double>{1, 1, 1, 1}, x).converged);  // A short
  EXPECT_FALSE(oc::nnls_solve(a, 3, 2, std::vector<double>{1, 1}, x).converged);        // b short
  EXPECT_FALSE(oc::nnls_solve(a, 3, 2, std::vector<double>{1, NAN, 1}, x).converged);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[1], 0.0);
  const std::vector<double> zero(6, 0.0);  // all-zero A: x = 0 is optimal
  const oc::NnlsResult r = oc::nnls_solve(zero, 3, 2, std::vector<double>{1, 1, 1}, x);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.residual_norm, std::sqrt(3.0), 1e-12);
}

// The normal-equation entry point is the same optimisation problem.
TEST(Nnls, NormalEquationFormAgreesWithBruteForce) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t cols = 1 + trial % 6, rows = cols + 3;
    std::vector<double> a(rows * cols), b(rows), ata(cols * cols, 0.0), atb(cols, 0.0);
    for (double& v : a) v = g(rng);
    for (double& v : b) v = g(rng);
    double btb = 0.0;
    for (std::size_t r = 0; r < rows; ++r) {
      btb += b[r] * b[r];
      for (std::size_t i = 0; i < cols; ++i) {
        atb[i] += a[r * cols + i] * b[r];
        for (std::size_t j = 0; j < cols; ++j) ata[i * cols + j] += a[r * cols + i] * a[r * cols + j];
      }
    }
    double x[6];
    const oc::NnlsResult r = oc::nnls_solve_normal(ata, atb, btb, cols, x);
    EXPECT_TRUE(r.converged);
    std::vector<double> bx;
    const double best = brute_force(a, rows, cols, b, bx);
    EXPECT_NEAR(r.residual_norm, best, 1e-6 * (1.0 + best)) << trial;
    for (std::size_t j = 0; j < cols; ++j) EXPECT_NEAR(x[j], bx[j], 1e-7) << trial;
  }
}
