// Records the largest single operator-new allocation between start() and stop(). The replaced
// global operator new lives in alloc_tracker.cpp (its own translation unit, linked only into
// format_robustness_test).
#pragma once

#include <cstddef>

namespace testing_alloc {
void start();
std::size_t stop();  ///< largest allocation in bytes since start()
}  // namespace testing_alloc
