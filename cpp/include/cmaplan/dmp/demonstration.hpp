#pragma once
// A demonstration: a time-stamped sequence of tool poses, what a movement primitive imitates.
//
// File format (CSV): a header line `t,x,y,z,qx,qy,qz,qw` (spaces around names allowed), then one
// row per sample: time [s], position [m], orientation as a unit quaternion in x, y, z, w order.
// Blank lines are skipped. The loader is strict; every rejection is a std::invalid_argument that
// names the source and line and says what was expected and what was found:
//  - time strictly increasing, every value finite, exactly 8 numeric fields per row;
//  - quaternions of unit norm: renormalised when | |q| - 1 | < 1e-3, rejected otherwise;
//  - at least kMinDemonstrationSamples samples.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// Fewest samples a demonstration may have (a DMP fit needs velocities and accelerations).
constexpr int kMinDemonstrationSamples = 10;
/// Largest | |q| - 1 | that is renormalised rather than rejected.
constexpr double kQuaternionNormTolerance = 1e-3;

struct Demonstration {
  Eigen::VectorXd t;        ///< sample times [s], strictly increasing, shape (n)
  std::vector<Pose> poses;  ///< tool poses in the demonstration frame, n of them

  int size() const { return static_cast<int>(poses.size()); }
  double duration() const { return t.size() ? t[t.size() - 1] - t[0] : 0.0; }
  /// Positions, one row per sample (n, 3).
  Eigen::MatrixXd positions() const;
  /// Orientations as quaternions (n, 4) in x, y, z, w order, signs chosen so that consecutive
  /// quaternions lie in the same hemisphere (q_i . q_{i-1} >= 0) and the first has w >= 0.
  Eigen::MatrixXd quaternions() const;
};

/// Builds a demonstration from arrays with the loader's checks: t (n), positions (n, 3),
/// quaternions (n, 4) in x, y, z, w order. Messages name `source` and the sample index.
Demonstration makeDemonstration(const Eigen::VectorXd& t, const Eigen::MatrixXd& positions,
                                const Eigen::MatrixXd& quaternions, const std::string& source = "demonstration");
/// Builds a demonstration from times and poses (checks sizes, time order and finiteness).
Demonstration makeDemonstration(const Eigen::VectorXd& t, const std::vector<Pose>& poses,
                                const std::string& source = "demonstration");

/// Parses CSV text; `source_name` prefixes error messages ("pour_demo.csv:12: ...").
Demonstration parseDemonstrationCsv(const std::string& text, const std::string& source_name = "<string>");
/// Reads and parses a CSV file. Throws FileNotFound when the file cannot be opened.
Demonstration loadDemonstrationCsv(const std::string& path);
/// The CSV text of a demonstration (full double precision, round-trips through the parser).
std::string formatDemonstrationCsv(const Demonstration& demo);
/// Writes formatDemonstrationCsv(demo) to `path`; throws std::runtime_error when it cannot.
void saveDemonstrationCsv(const Demonstration& demo, const std::string& path);

/// Sign-continuous quaternions (x, y, z, w) for a sequence of rotations: each q_i is negated when
/// q_i . q_{i-1} < 0, the first is taken with w >= 0.
Eigen::MatrixXd continuousQuaternions(const std::vector<Pose>& poses);

}  // namespace cmaplan
