// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/types.h"

#ifndef OMAV_SOURCE_DIR
#define OMAV_SOURCE_DIR "."
#endif

namespace omav_inspection::test {

inline std::string sourcePath(const std::string& relative) { return std::string(OMAV_SOURCE_DIR) + "/" + relative; }

// [fx fy fz tx ty tz] as a Wrench.
inline Wrench wrench(double fx, double fy, double fz, double tx, double ty, double tz) {
  Wrench w;
  w << fx, fy, fz, tx, ty, tz;
  return w;
}

// The message of the std::invalid_argument that f() throws, "" if it throws none.
inline std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Element-wise |a - b| <= tol, with the first offending index in the failure message.
template <typename A, typename B>
::testing::AssertionResult near(const Eigen::MatrixBase<A>& a_expr, const Eigen::MatrixBase<B>& b_expr, double tol) {
  const Eigen::MatrixXd a = a_expr.template cast<double>();
  const Eigen::MatrixXd b = b_expr.template cast<double>();
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "size mismatch";
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double d = std::abs(a.data()[i] - b.data()[i]);
    if (!(d <= tol))
      return ::testing::AssertionFailure() << "element " << i << ": " << a.data()[i] << " vs " << b.data()[i]
                                           << " (|diff| " << d << " > " << tol << ")";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace omav_inspection::test
