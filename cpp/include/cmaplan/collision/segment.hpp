#pragma once
// Straight joint-space segments checked at a resolution: one discretisation for
// CollisionWorld::isMotionValid, the planner's edges, the sampler's traces and the validator, so that
// what one of them accepts the others check at the same configurations.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace cmaplan {

/// The most steps a segment may need at its resolution; a longer one is refused as malformed.
constexpr double kMaxSegmentSteps = 1e7;

/// ceil(max_i |q1_i - q0_i| / resolution): the steps that keep every joint's move within the
/// resolution (max-norm); 0 when q0 == q1. Not clamped: compare with kMaxSegmentSteps first.
inline double segmentStepsNeeded(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution) {
  return std::ceil((q1 - q0).cwiseAbs().maxCoeff() / resolution);
}

/// The steps of the segment, at least one (the ends are step 0 and step `steps`).
inline long segmentSteps(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution) {
  return std::max(1L, static_cast<long>(segmentStepsNeeded(q0, q1, resolution)));
}

/// The configuration at step i of `steps` into `out`: q0 + (q1 - q0) i / steps, and q1 exactly at the end.
inline void segmentPoint(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, long i, long steps,
                         Eigen::VectorXd& out) {
  if (i >= steps) {
    out = q1;
  } else {
    out = q0 + (q1 - q0) * (static_cast<double>(i) / static_cast<double>(steps));
  }
}

/// The first step in [first, last] (in order; last < 0: the segment's end) whose configuration
/// satisfies `stop(q)`, or -1 when none does.
template <class Stop>
long firstSegmentStep(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, long steps, Stop&& stop, long first = 0,
                      long last = -1) {
  Eigen::VectorXd q(q0.size());
  for (long i = first, end = last < 0 ? steps : last; i <= end; ++i) {
    segmentPoint(q0, q1, i, steps, q);
    if (stop(static_cast<const Eigen::VectorXd&>(q))) return i;
  }
  return -1;
}

/// The first step in [first, steps] whose configuration `grown` (a CollisionWorld with its obstacles
/// grown) finds invalid and `excused(q)` does not excuse (a state near the start or a transition,
/// which need only clear the scene itself), -1 when none; `q` holds the configuration of the last
/// step looked at. `grown` checks its steps many at a time (firstInvalidStep).
template <class World, class Excused>
long firstUnexcusedStep(const World& grown, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, long steps,
                        long first, Excused&& excused, Eigen::VectorXd& q) {
  for (long i = first; (i = grown.firstInvalidStep(q0, q1, steps, i)) >= 0; ++i) {
    segmentPoint(q0, q1, i, steps, q);
    if (!excused(static_cast<const Eigen::VectorXd&>(q))) return i;
  }
  return -1;
}

}  // namespace cmaplan
