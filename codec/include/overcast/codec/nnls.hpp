// Non-negative least squares (Lawson-Hanson active set): min |A x - b| subject to x >= 0.
#pragma once

#include <cstddef>
#include <span>

namespace overcast::codec {

inline constexpr std::size_t kNnlsMaxUnknowns = 16;

struct NnlsResult {
  bool converged = false;  ///< true when the KKT conditions hold to tolerance at exit
  int iterations = 0;      ///< outer iterations (variables freed)
  double residual_norm = 0.0;  ///< |A x - b|, recomputed from A and b
};

/// A is rows x cols, row-major, cols <= kNnlsMaxUnknowns; x has cols entries. No allocation.
/// Works on the cols x cols normal equations (Cholesky on the free set), so the cost is
/// O(rows cols^2) once plus O(cols^3) per iteration, and rows is unbounded. A variable whose
/// column is (numerically) a combination of the free ones is never freed, so rank-deficient
/// problems return one of the minimisers. Bad arguments (cols == 0 or > 16, spans too short,
/// non-finite entries) return converged = false with x = 0 where x is large enough.
NnlsResult nnls_solve(std::span<const double> a, std::size_t rows, std::size_t cols,
                      std::span<const double> b, std::span<double> x);

/// The same problem given by its normal equations: ata = A^T A (cols x cols, row-major,
/// symmetric), atb = A^T b, btb = b.b. Lets callers with many rows (the occlusion fit) accumulate
/// without storing A. residual_norm is sqrt(max(0, btb - 2 x.atb + x.ata x)).
NnlsResult nnls_solve_normal(std::span<const double> ata, std::span<const double> atb,
                             double btb, std::size_t cols, std::span<double> x);

}  // namespace overcast::codec
