// A minimal check harness for the C++ tests (GTSAM's CppUnitLite is not shipped by Debian).
#pragma once

#include <gtsam/base/Matrix.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>
#include <string>

namespace clamp_test {

inline int& failures() {
  static int count = 0;
  return count;
}

inline void check(bool ok, const std::string& what, const char* file, int line) {
  if (!ok) {
    std::cerr << file << ":" << line << ": check failed: " << what << std::endl;
    ++failures();
  }
}

inline bool near(const gtsam::Matrix& a, const gtsam::Matrix& b, double tol) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a - b).cwiseAbs().maxCoeff() <= tol;
}

/// Runs `body` and reports whether it threw std::exception whose message contains `needle`.
inline bool throwsWith(const std::function<void()>& body, const std::string& needle) {
  try {
    body();
  } catch (const std::exception& e) {
    return std::string(e.what()).find(needle) != std::string::npos;
  }
  return false;
}

/// Central-difference Jacobian of f at x.
inline gtsam::Matrix centralDifference(const std::function<gtsam::Vector(const gtsam::Vector&)>& f,
                                       const gtsam::Vector& x, double h = 1e-6) {
  const gtsam::Vector f0 = f(x);
  gtsam::Matrix J(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    gtsam::Vector plus = x, minus = x;
    plus(j) += h;
    minus(j) -= h;
    J.col(j) = (f(plus) - f(minus)) / (2 * h);
  }
  return J;
}

inline int finish(const char* name) {
  if (failures() == 0) {
    std::cout << name << ": all checks passed" << std::endl;
    return EXIT_SUCCESS;
  }
  std::cerr << name << ": " << failures() << " check(s) failed" << std::endl;
  return EXIT_FAILURE;
}

}  // namespace clamp_test

#define CHECK(cond) ::clamp_test::check((cond), #cond, __FILE__, __LINE__)
#define CHECK_NEAR(a, b, tol) \
  ::clamp_test::check(::clamp_test::near((a), (b), (tol)), #a " ~ " #b, __FILE__, __LINE__)
