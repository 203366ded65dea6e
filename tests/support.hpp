#pragma once
/// \file support.hpp
/// The one tolerance helper of the test suite: |a - e| <= max(rel |e|, abs_floor).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace cgdem::test {

[[nodiscard]] inline ::testing::AssertionResult near(double actual, double expected, double rel,
                                                     double abs_floor = 0.0) {
  const double tol = std::max(rel * std::abs(expected), abs_floor);
  if (std::abs(actual - expected) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << actual << " vs expected " << expected << " (|diff| "
         << std::abs(actual - expected) << " > tol " << tol << ")";
}

}  // namespace cgdem::test
