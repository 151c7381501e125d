#pragma once
// Panda configurations shared by the C++ tests.

#include <Eigen/Core>
#include <initializer_list>

namespace cmaplan::test_support {

/// The Panda's usual home posture.
inline const Eigen::VectorXd& home() {
  static const Eigen::VectorXd q = (Eigen::VectorXd(7) << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785).finished();
  return q;
}

/// home() plus `d` on the first joints.
inline Eigen::VectorXd offset(std::initializer_list<double> d) {
  Eigen::VectorXd q = home();
  int i = 0;
  for (double v : d) q[i++] += v;
  return q;
}

}  // namespace cmaplan::test_support
