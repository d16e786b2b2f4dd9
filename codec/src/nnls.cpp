#include <overcast/codec/nnls.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace overcast::codec {
namespace {

constexpr std::size_t kN = kNnlsMaxUnknowns;
using Mat = std::array<std::array<double, kN>, kN>;
using Vec = std::array<double, kN>;

// Cholesky solve of G[P,P] z = rhs[P] for the free set P (listed in idx[0..m)). Returns false
// when a pivot is tiny relative to its diagonal, i.e. the columns are dependent.
bool solve_free(const Mat& g, const Vec& rhs, const std::array<std::size_t, kN>& idx,
                std::size_t m, Vec& z) {
  Mat l{};
  for (std::size_t r = 0; r < m; ++r) {
    for (std::size_t c = 0; c <= r; ++c) {
      double s = g[idx[r]][idx[c]];
      for (std::size_t k = 0; k < c; ++k) s -= l[r][k] * l[c][k];
      if (r == c) {
        const double diag = g[idx[r]][idx[r]];
        if (!(s > 1e-13 * diag) || !(diag > 0.0)) return false;
        l[r][r] = std::sqrt(s);
      } else {
        l[r][c] = s / l[c][c];
      }
    }
  }
  Vec y{};
  for (std::size_t r = 0; r < m; ++r) {
    double s = rhs[idx[r]];
    for (std::size_t k = 0; k < r; ++k) s -= l[r][k] * y[k];
    y[r] = s / l[r][r];
  }
  z.fill(0.0);
  for (std::size_t r = m; r-- > 0;) {
    double s = y[r];
    for (std::size_t k = r + 1; k < m; ++k) s -= l[k][r] * z[idx[k]];
    z[idx[r]] = s / l[r][r];
  }
  return true;
}

}  // namespace

NnlsResult nnls_solve(std::span<const double> a, std::size_t rows, std::size_t cols,
                      std::span<const double> b, std::span<double> x) {
  for (double& v : x) v = 0.0;
  if (cols == 0 || cols > kN || x.size() < cols || b.size() < rows || rows == 0 ||
      a.size() / cols < rows) {
    return {};
  }
  for (std::size_t i = 0; i < rows * cols; ++i)
    if (!std::isfinite(a[i])) return {};
  for (std::size_t i = 0; i < rows; ++i)
    if (!std::isfinite(b[i])) return {};

  std::array<double, kN * kN> g{};
  std::array<double, kN> atb{};
  double bb = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double* ar = a.data() + r * cols;
    for (std::size_t i = 0; i < cols; ++i) {
      atb[i] += ar[i] * b[r];
      for (std::size_t j = 0; j <= i; ++j) g[i * cols + j] += ar[i] * ar[j];
    }
    bb += b[r] * b[r];
  }
  for (std::size_t i = 0; i < cols; ++i)
    for (std::size_t j = 0; j < i; ++j) g[j * cols + i] = g[i * cols + j];
  NnlsResult result = nnls_solve_normal(std::span<const double>(g.data(), cols * cols),
                                        std::span<const double>(atb.data(), cols), bb, cols, x);
  // Recompute the residual from A and b: the normal-equation form loses digits near zero.
  double rr = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    double sum = -b[r];
    for (std::size_t i = 0; i < cols; ++i) sum += a[r * cols + i] * x[i];
    rr += sum * sum;
  }
  result.residual_norm = std::sqrt(rr);
  return result;
}

NnlsResult nnls_solve_normal(std::span<const double> ata, std::span<const double> atb_in,
                             double btb, std::size_t cols, std::span<double> x) {
  NnlsResult result;
  for (double& v : x) v = 0.0;
  if (cols == 0 || cols > kN || x.size() < cols || ata.size() < cols * cols ||
      atb_in.size() < cols || !std::isfinite(btb)) {
    return result;
  }
  for (std::size_t i = 0; i < cols * cols; ++i)
    if (!std::isfinite(ata[i])) return result;
  for (std::size_t i = 0; i < cols; ++i)
    if (!std::isfinite(atb_in[i])) return result;

  Mat g{};
  Vec atb{};
  double max_diag = 0.0;
  for (std::size_t i = 0; i < cols; ++i) {
    atb[i] = atb_in[i];
    for (std::size_t j = 0; j < cols; ++j) g[i][j] = ata[i * cols + j];
    max_diag = std::max(max_diag, g[i][i]);
  }
  const double bb = std::max(0.0, btb);
  // Gradient tolerance: w = A^T (b - A x) is measured in units of |A| |b|.
  const double tol = 1e-11 * std::sqrt(max_diag) * std::sqrt(bb) + std::numeric_limits<double>::min();

  Vec xv{}, z{}, w{};
  std::array<bool, kN> free{};
  std::array<std::size_t, kN> idx{};
  std::size_t nfree = 0;
  const auto gradient = [&] {
    for (std::size_t i = 0; i < cols; ++i) {
      double s = atb[i];
      for (std::size_t j = 0; j < cols; ++j) s -= g[i][j] * xv[j];
      w[i] = s;
    }
  };
  const auto list_free = [&] {
    nfree = 0;
    for (std::size_t i = 0; i < cols; ++i)
      if (free[i]) idx[nfree++] = i;
  };

  const int max_iterations = 3 * static_cast<int>(cols) + 10;
  gradient();
  for (;;) {
    // Candidates to free, best gradient first; one whose column is dependent on the free set
    // cannot lower the residual and is skipped.
    std::array<bool, kN> tried{};
    std::size_t t = kN;
    for (;;) {
      double best = tol;
      std::size_t cand = kN;
      for (std::size_t i = 0; i < cols; ++i)
        if (!free[i] && !tried[i] && w[i] > best) best = w[i], cand = i;
      if (cand == kN) break;
      tried[cand] = true;
      free[cand] = true;
      list_free();
      if (solve_free(g, atb, idx, nfree, z) && z[cand] > 0.0) {
        t = cand;
        break;
      }
      free[cand] = false;
    }
    if (t == kN) {
      result.converged = true;
      break;
    }
    if (result.iterations >= max_iterations) break;
    ++result.iterations;
    list_free();

    // Inner loop: step back toward feasibility until the free-set solution is positive.
    for (std::size_t inner = 0; inner <= cols; ++inner) {
      if (!solve_free(g, atb, idx, nfree, z)) break;
      double alpha = 2.0;
      std::size_t blocking = kN;
      for (std::size_t k = 0; k < nfree; ++k) {
        const std::size_t i = idx[k];
        if (z[i] <= 0.0) {
          const double ai = xv[i] / (xv[i] - z[i]);
          if (ai < alpha) alpha = ai, blocking = i;
        }
      }
      if (alpha > 1.0) {
        for (std::size_t k = 0; k < nfree; ++k) xv[idx[k]] = z[idx[k]];
        break;
      }
      for (std::size_t k = 0; k < nfree; ++k) {
        const std::size_t i = idx[k];
        xv[i] += alpha * (z[i] - xv[i]);
        // The blocking variable lands on its bound exactly, whatever the rounding said.
        if (i == blocking || xv[i] <= 1e-14 * std::abs(z[i])) {
          xv[i] = 0.0;
          free[i] = false;
        }
      }
      list_free();
      if (nfree == 0) break;
    }
    gradient();
  }

  for (std::size_t i = 0; i < cols; ++i) x[i] = std::max(0.0, xv[i]);
  // |Ax - b|^2 = b.b - 2 x.A^T b + x.G x
  double rr = bb;
  for (std::size_t i = 0; i < cols; ++i) {
    double gx = 0.0;
    for (std::size_t j = 0; j < cols; ++j) gx += g[i][j] * x[j];
    rr += x[i] * (gx - 2.0 * atb[i]);
  }
  result.residual_norm = std::sqrt(std::max(0.0, rr));
  return result;
}

}  // namespace overcast::codec
