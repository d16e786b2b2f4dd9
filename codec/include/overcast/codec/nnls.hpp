// Non-negative least squares (Lawson-Hanson active set): min |A x - b| subject to x >= 0.
#pragma once

#include <cstddef>
#include <span>

namespace overcast::codec {

inline constexpr std::size_t kNnlsMaxUnknowns = 16;

struct NnlsResult {
  bool converged = false;
  int iterations = 0;
  double residual_norm = 0.0;
};

/// A is rows x cols, row-major, cols <= kNnlsMaxUnknowns; x has cols entries. No allocation.
NnlsResult nnls_solve(std::span<const double> a, std::size_t rows, std::size_t cols,
                      std::span<const double> b, std::span<double> x);

}  // namespace overcast::codec
