#pragma once
// The obstacle-aware Cartesian dynamic movement primitive of cmaplan (paper section IV-A).
//
// Position, per axis (Park, Hoffmann, Pastor, Schaal, Humanoids 2008; Hoffmann, Pastor, Park,
// Schaal, ICRA 2009):
//
//     tau dv/dt = K (g - x) - D v - K (g - x0) s + K S f(s) + phi(x, v)
//     tau dx/dt = v,       tau ds/dt = -alpha_s s
//     f(s) = s sum_i w_i psi_i(s) / sum_i psi_i(s),   psi_i(s) = exp(-h_i (s - c_i)^2)
//
// with c_i = exp(-alpha_s i / N), h_i = 1 / (c_{i+1} - c_i)^2, weights by ridge regression on the
// demonstration's target forcing term, S the rotation-dilatation of DMP++ (Ginesi, Sansonetto,
// Fiorini, "Overcoming some drawbacks of Dynamic Movement Primitives", RAS 2021) and phi the
// volumetric obstacle forces of ObstaclePotential.
//
// Orientation, a unit quaternion q with scaled angular velocity eta = tau omega (Ude, Nemec, Petric,
// Morimoto, "Orientation in Cartesian space dynamic movement primitives", ICRA 2014), in the same
// Hoffmann form:
//
//     tau deta/dt = K 2 log(g * conj(q)) - D eta - K 2 log(g * conj(q0)) s + K R f_o(s) [+ torque]
//     q <- exp(dt omega / 2) * q
//
// Integration: semi-implicit Euler at dt with optional sub-steps; the phase and the forcing terms at
// every sub-step are tabulated once in imitate(), so a rollout evaluates no basis function.

#include <Eigen/Geometry>
#include <vector>

#include "cmaplan/dmp/obstacle_potential.hpp"
#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// How the learned forcing term follows a new start and goal.
enum class Generalisation {
  /// S = s R: R the minimal rotation taking the demonstrated g - x0 onto the new one, s the ratio of
  /// their lengths (DMP++). Parallel vectors give R = I; antiparallel ones a half turn about the axis
  /// perpendicular to them that is nearest world z (so two horizontal vectors turn about z).
  RotationDilatation,
  /// S = R_z diag(s_h, s_h, s_v): R_z the rotation about world z between the horizontal parts of the
  /// two vectors, s_h the ratio of their horizontal lengths, s_v the ratio of their rises (s_h when
  /// the learned rise is below min_extent), so S maps the learned vector onto the new one. Keeps "up"
  /// up (a new cup and bowl placement on a table) and the demonstrated lift free of a stretched rise.
  ZRotationDilatation,
  /// S = R_z diag(s_h, s_h, 1): as ZRotationDilatation, the vertical part replayed as learned. For
  /// actions whose heights matter above the target itself (a scoop's dip to a plate), not relative to
  /// the start's height.
  ZRotationHorizontalDilatation,
  /// S = I: the forcing term is replayed as learned.
  None,
};

/// Most integration sub-steps of one rollout, (tau + settle_time) / dt * substeps: the rollout and
/// the forcing table imitate() builds hold a few hundred bytes per sub-step. At the default dt of
/// 10 ms this is a motion of 10,000 s (2.8 hours); imitate() refuses demonstrations beyond it.
constexpr double kMaxDmpSubsteps = 1e6;

/// Closest two demonstration samples may be [s] (rates up to 1 MHz): finite differences over shorter
/// steps overflow into a forcing term whose rollout is not finite.
constexpr double kMinDmpSampleStep = 1e-6;

/// Parameters of a CartesianDmp. Times in seconds, lengths in metres.
struct DmpSettings {
  double stiffness = 1050.0;     ///< K
  double damping = -1.0;         ///< D; < 0 means critical damping 2 sqrt(K)
  double alpha_s = 4.0;          ///< decay of the canonical system; s(tau) = exp(-alpha_s)
  int n_basis = 50;              ///< Gaussian basis functions per dimension (>= 2)
  double regularisation = 1e-8;  ///< ridge coefficient added to the normal equations
  /// Centred moving-average window (samples, odd) applied to the demonstration's finite-difference
  /// velocities and accelerations; <= 1 disables smoothing.
  int smoothing_window = 1;
  double tau = 0.0;  ///< execution time; <= 0: the demonstration's duration
  /// Rollout step; <= 0: the demonstration's mean sampling step.
  double dt = 0.01;
  int substeps = 1;  ///< integration sub-steps per rollout step (stiff obstacle fields)
  /// Extra integration time after tau, during which the phase keeps decaying, so the system settles
  /// onto the goal. Counted in the rollout's duration. At tau the Hoffmann term still holds the
  /// system K s(tau) |S (g - x0)_learned - (g - x0)| / K away from the goal, s(tau) = exp(-alpha_s):
  /// zero for the position under RotationDilatation, about 2 % of the mismatch otherwise (None, the
  /// vertical part under ZRotationDilatation, the orientation when R does not match the new goal
  /// orientation); obstacles add a lag of their own.
  double settle_time = 0.0;
  Generalisation generalisation = Generalisation::RotationDilatation;
  /// Also rotate the orientation forcing term by R (not scaled): a rigidly rotated task then
  /// reproduces the rotated demonstration exactly.
  bool rotate_orientation_forcing = true;
  /// Start-goal vectors shorter than this count as zero [m]: a zero demonstrated vector makes S = I;
  /// a zero new vector is an error when the demonstrated one is not zero and S needs a direction.
  double min_extent = 1e-3;
  /// Gain on the torque of the control points' obstacle forces about the tool origin, added to the
  /// orientation's acceleration. 0 (default): obstacles perturb the position only, as in the paper.
  double torque_gain = 0.0;
};

/// One rollout: times and poses at every step, with velocities and the quaternions behind the poses.
struct DmpRollout {
  std::vector<double> times;                        ///< (m,) from 0 [s]
  std::vector<Pose> poses;                          ///< (m,) tool poses
  std::vector<Eigen::Quaterniond> orientations;     ///< (m,) unit and sign-continuous
  std::vector<Eigen::Vector3d> linear_velocities;   ///< (m,) dx/dt [m/s]
  std::vector<Eigen::Vector3d> angular_velocities;  ///< (m,) omega in the world [rad/s]
  size_t size() const { return times.size(); }
};

/// An obstacle-aware Cartesian DMP learned from one demonstration (see the file comment for the
/// equations and the papers). Usage: imitate(), configure(), rollout().
class CartesianDmp {
 public:
  /// Throws std::invalid_argument for invalid settings.
  explicit CartesianDmp(const DmpSettings& settings = {});

  /// Learns the forcing terms from a demonstration: `times` (n,) strictly increasing, `poses` (n,)
  /// tool poses, n >= 3. Sets the boundary poses to the demonstration's own start and end. Throws
  /// std::invalid_argument when the rollout would need more than kMaxDmpSubsteps sub-steps or two
  /// samples are closer than kMinDmpSampleStep.
  void imitate(const std::vector<double>& times, const std::vector<Pose>& poses);

  /// New boundary poses for later rollouts. Throws std::invalid_argument when the generalisation
  /// needs a direction that a zero start-goal vector does not have, or for non-rigid poses.
  void configure(const Pose& start, const Pose& goal);

  /// Rolls out from the configured start to the configured goal, pushed away from `potential`'s
  /// obstacles at every control point (offsets in the tool frame; none: the tool origin). Each point
  /// feels phi(p, dp/dt) at its world position p = x + R r with its world velocity
  /// dx/dt + omega x (R r); the sum over the points acts on the tool position, and, scaled by
  /// torque_gain, their torque (R r) x phi on the orientation.
  DmpRollout rollout(const ObstaclePotential* potential = nullptr,
                     const std::vector<Eigen::Vector3d>& control_points = {}) const;
  /// Same, into `out` (reused: no allocation once its vectors have grown).
  void rollout(const ObstaclePotential* potential, const std::vector<Eigen::Vector3d>& control_points,
               DmpRollout& out) const;
  /// The template motion used for scoring: the demonstration's own boundary poses, no obstacles.
  DmpRollout templateRollout() const;

  bool trained() const { return trained_; }
  const DmpSettings& settings() const { return settings_; }
  double tau() const;    ///< execution time [s]
  double dt() const;     ///< rollout step [s]
  size_t steps() const;  ///< rollout steps (the rollout has steps() + 1 points)
  const Pose& start() const { return start_; }
  const Pose& goal() const { return goal_; }
  const Pose& demonstrationStart() const { return demo_start_; }
  const Pose& demonstrationGoal() const { return demo_goal_; }
  /// The forcing-term map S applied to the position (and R to the orientation) for the current
  /// start and goal.
  const Eigen::Matrix3d& forcingMap() const { return position_map_; }
  /// Learned weights, (n_basis, 6): position x, y, z then orientation x, y, z.
  const Eigen::MatrixXd& weights() const { return weights_; }
  /// Forcing term f(s) (6,) for a phase value, evaluated from the basis (not the table).
  Eigen::Matrix<double, 6, 1> forcing(double s) const;

 private:
  struct Boundary {
    Eigen::Vector3d x0, g;
    Eigen::Quaterniond q0, qg;
    Eigen::Matrix3d position_map, orientation_map;
  };
  struct PhaseSample {
    double s;
    Eigen::Vector3d f_position, f_orientation;
  };

  Eigen::VectorXd activations(double s) const;  // s psi_i(s) / sum psi(s), (n_basis,)
  void requireTrained(const char* what) const;
  Boundary boundaryFor(const Pose& start, const Pose& goal, const char* what) const;
  void tabulate();
  void integrate(const Boundary& b, const ObstaclePotential* potential,
                 const std::vector<Eigen::Vector3d>& control_points, DmpRollout& out) const;

  DmpSettings settings_;
  double damping_ = 0;
  Eigen::VectorXd centres_, widths_;
  Eigen::MatrixXd weights_;
  bool trained_ = false;
  double demo_duration_ = 0, demo_step_ = 0;
  Pose demo_start_ = Pose::Identity(), demo_goal_ = Pose::Identity();
  Pose start_ = Pose::Identity(), goal_ = Pose::Identity();
  Eigen::Matrix3d position_map_ = Eigen::Matrix3d::Identity();
  Boundary boundary_{};
  std::vector<PhaseSample> table_;  // one entry per sub-step
};

/// The rotation-dilatation S mapping `learned` (g - x0 of the demonstration) onto `target` under
/// `mode`; `rotation` receives R (S = s R). Returns false when `target` is shorter than `min_extent`
/// while `learned` is not and the mode needs a direction (S is then left as identity).
bool forcingMap(const Eigen::Vector3d& learned, const Eigen::Vector3d& target, Generalisation mode, double min_extent,
                Eigen::Matrix3d& map, Eigen::Matrix3d& rotation);

/// The rotation vector 2 log(q) of a unit quaternion, for the shorter of q and -q [rad].
Eigen::Vector3d quaternionLog2(const Eigen::Quaterniond& q);
/// quaternionLog2() for a quaternion that is unit to rounding, as the rollout evaluates it: a degree-20
/// polynomial in |w| (relative error below 1e-15; off the unit sphere by a relative d, off by about d).
Eigen::Vector3d unitQuaternionLog2(const Eigen::Quaterniond& q);
/// The unit quaternion exp(r / 2) of a rotation vector r.
Eigen::Quaterniond quaternionExp2(const Eigen::Vector3d& r);

}  // namespace cmaplan
