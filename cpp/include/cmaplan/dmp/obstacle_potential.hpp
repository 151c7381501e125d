#pragma once
// Volumetric obstacle avoidance for movement primitives: superquadric isopotentials fitted to a scene's
// boxes, cylinders and spheres, with the static and dynamic potentials of Ginesi, Meli, Calanca,
// Dall'Alba, Sansonetto, Fiorini, "Dynamic Movement Primitives: Volumetric Obstacle Avoidance"
// (ICAR 2019) and "... Using Dynamic Potential Functions" (J. Intell. Robot. Syst., 2021).
//
// Each obstacle is a superquadric in its OWN frame (rotated boxes and cylinders are exact, not the
// axis-aligned approximation of the published code):
//
//     C(x) = sum_i (y_i / a_i)^(e_i) - 1,   y = R^T (x - c),   e_i = 2 n_i even
//
// C = 0 on the surface, C < 0 inside, C > 0 outside. The forces enter the DMP acceleration unscaled.

#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// Gains, fitting rules and numerical guards of the obstacle potentials. Defaults are the published
/// ones (static A = 10, eta = 1; dynamic lambda = 10, beta = 2, eta = 0.5); lengths in metres.
struct ObstaclePotentialSettings {
  double static_gain = 10.0;   ///< A of U_S = A exp(-eta C) / C; 0 disables the static term
  double static_eta = 1.0;     ///< eta of the static term
  double dynamic_gain = 10.0;  ///< lambda of U_D = lambda (-cos theta)^beta |v| / C^eta; 0 disables it
  double dynamic_beta = 2.0;   ///< beta >= 1 (2 takes the fastest path, 1, 3, 4 a fast one)
  double dynamic_eta = 0.5;    ///< eta of the dynamic term (0.5 and 1 take a fast path)

  double margin = 0.02;  ///< added to every half extent (and radius) before fitting [m]
  /// Powers e_i = 2 n_i of a box's superquadric along its own x, y, z (even, >= 2). Higher is boxier:
  /// a tighter fit, a thinner and stiffer field.
  Eigen::Vector3i box_exponents{4, 4, 4};
  /// Power of a cylinder's superquadric along its axis (local z, even >= 2); the cross-section
  /// always uses power 2 on x and y, so it is an exact circle.
  int cylinder_axial_exponent = 4;
  /// Inflate the semi-axes so that the superquadric contains the whole (margin-grown) box or
  /// cylinder, corners and rims included. The inflation with the least volume is used:
  /// (h_i / a_i)^(e_i) = u_i with u_i proportional to 1 / e_i. Off: semi-axes = half extents + margin,
  /// which leaves the corners outside the isosurface.
  bool enclose = true;

  /// C is clamped to at least this before it divides anything: inside or on the surface the force
  /// stays finite and keeps pushing outward along grad C.
  double min_isopotential = 1e-3;
  /// Cap on |phi| of one control point against one obstacle (static + dynamic), in the units of the
  /// DMP's tau dv/dt (K (g - x) for comparison: 1050 per metre). Keeps one step of semi-implicit Euler
  /// from jumping across a thin field.
  double max_force = 5000.0;
  /// Obstacles are skipped where C >= cutoff (a per-axis bound on the local coordinates first, then
  /// C itself), four at a time. Off by default: the static force is negligible beyond C ~ 40, but the
  /// dynamic one decays only as C^-eta, and a cutoff of 100 moved a rollout by 5-9 mm (of a 5 cm
  /// detour) in cmaplan-bench dmp's scenes while saving little time there; it pays in large scenes
  /// whose obstacles are mostly far from the path.
  double cutoff_isopotential = std::numeric_limits<double>::infinity();
};

/// One obstacle's superquadric isopotential, in the obstacle's own frame.
class Superquadric {
 public:
  Superquadric() = default;
  /// `pose`: the superquadric's frame in the world (centre and axes); `semi_axes` > 0 [m];
  /// `exponents` even >= 2. Throws std::invalid_argument otherwise.
  Superquadric(const Pose& pose, const Eigen::Vector3d& semi_axes, const Eigen::Vector3i& exponents);

  /// Fits a box, cylinder or sphere placed at `world_from_parent * shape.origin` (the CollisionShape
  /// convention: box size = full extents, cylinder size = (radius, length) along local z, sphere
  /// size = (radius)). Throws std::invalid_argument for meshes and non-positive sizes.
  static Superquadric fit(const CollisionShape& shape, const Pose& world_from_parent,
                          const ObstaclePotentialSettings& settings = {});

  const Pose& pose() const { return pose_; }
  const Eigen::Vector3d& semiAxes() const { return semi_axes_; }
  const Eigen::Vector3i& exponents() const { return exponents_; }

  /// C(x) for a world point.
  double value(const Eigen::Vector3d& x) const;
  /// C(x) and its gradient in world coordinates.
  double value(const Eigen::Vector3d& x, Eigen::Vector3d& gradient) const;

  /// Local coordinates y = R^T (x - c).
  Eigen::Vector3d toLocal(const Eigen::Vector3d& x) const { return rotation_t_ * (x - pose_.translation()); }
  /// Per-axis bounds in local coordinates: |y_i| >= bound_i implies C >= `cutoff` (no powers needed).
  Eigen::Vector3d cutoffBound(double cutoff) const;
  /// C, gradient and the diagonal Hessian, all in local coordinates.
  double localValue(const Eigen::Vector3d& y, Eigen::Vector3d& gradient, Eigen::Vector3d& hessian_diagonal) const;
  const Eigen::Matrix3d& rotation() const { return rotation_; }

 private:
  Pose pose_ = Pose::Identity();
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity(), rotation_t_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d semi_axes_ = Eigen::Vector3d::Ones();
  Eigen::Vector3d inverse_axes_ = Eigen::Vector3d::Ones();
  Eigen::Vector3i exponents_{2, 2, 2};
};

/// Up to kMaxPoints control points of a rigid body in its own frame, laid out for
/// ObstaclePotential::rigidBodyForce(): prepared once (a rollout's points) and read at every step.
class RigidBodyPoints {
 public:
  static constexpr size_t kMaxPoints = 8;
  RigidBodyPoints() = default;
  /// `count` <= kMaxPoints finite offsets in the body frame [m]; throws std::invalid_argument otherwise.
  RigidBodyPoints(const Eigen::Vector3d* offsets, size_t count);
  size_t size() const { return count_; }
  Eigen::Vector3d operator[](size_t i) const { return {offsets_[0][i], offsets_[1][i], offsets_[2][i]}; }

 private:
  friend class ObstaclePotential;
  alignas(64) double offsets_[3][kMaxPoints] = {};  // x, y, z of each point; absent points are 0
  size_t count_ = 0;
};

/// While it lives, this thread's SSE arithmetic flushes subnormal numbers to zero (the FTZ and DAZ
/// flags of MXCSR on x86-64; elsewhere it does nothing), the mode bodyForce()'s float32 kernel runs in:
/// bodyForce() and rigidBodyForce() then skip their own switch of the mode (two writes of MXCSR per
/// call). Restores the previous mode when destroyed. Scoped to a loop of calls (a DMP rollout); the
/// numbers it flushes are below 1e-38 in float32 and 1e-308 in double.
class SubnormalsFlushedToZero {
 public:
  SubnormalsFlushedToZero();
  ~SubnormalsFlushedToZero();
  SubnormalsFlushedToZero(const SubnormalsFlushedToZero&) = delete;
  SubnormalsFlushedToZero& operator=(const SubnormalsFlushedToZero&) = delete;

 private:
  unsigned saved_ = 0;
};

/// The potential field of a scene's obstacles: the sum of every obstacle's static and dynamic
/// potential (Ginesi et al. 2019, 2021). Built once per scene; const methods are thread-safe.
class ObstaclePotential {
 public:
  explicit ObstaclePotential(const ObstaclePotentialSettings& settings = {});

  /// Fits and adds a box, cylinder or sphere (see Superquadric::fit). Each addition lays out the
  /// kernel's pair lanes again, linear in size(): add many at once with the overload for a list.
  void add(const CollisionShape& shape, const Pose& world_from_parent = Pose::Identity());
  void add(const Superquadric& superquadric);
  void add(const std::vector<Superquadric>& superquadrics);

  const ObstaclePotentialSettings& settings() const { return settings_; }
  const std::vector<Superquadric>& superquadrics() const { return obstacles_; }
  bool empty() const { return obstacles_.empty(); }
  size_t size() const { return obstacles_.size(); }

  /// Smallest C over the obstacles at x (+infinity when there are none).
  double minIsopotential(const Eigen::Vector3d& x) const;

  // The unclamped potentials and their exact forces -grad U, summed over the obstacles: the reference
  // the fast path is checked against. No cutoff, no cap; C must be > 0 at x.
  double staticPotential(const Eigen::Vector3d& x) const;
  Eigen::Vector3d staticForce(const Eigen::Vector3d& x) const;
  /// `v`: the point's velocity [m/s]; zero unless it moves toward an obstacle (<grad C, v> < 0).
  double dynamicPotential(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;
  /// -grad_x U_D at fixed v: U_D [beta H v / p + beta H g / |g|^2 + eta g / C], with g = grad C,
  /// H = Hessian of C and p = -<g, v>.
  Eigen::Vector3d dynamicForce(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;

  /// What a DMP step applies: static + dynamic force with the cutoff, the clamp of C and the cap on
  /// |phi| per obstacle. Four obstacles per AVX2 instruction where the CPU has it (see vectorised()),
  /// else scalarForce(). No allocation.
  Eigen::Vector3d force(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;
  /// The same force one obstacle at a time (the portable path; equal to force() up to rounding).
  Eigen::Vector3d scalarForce(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;
  /// What a DMP rollout step applies to a rigid body: the sum of force() over `count` points
  /// origin + arms[i] with velocities velocities[i], and, when `torque` is not null, the sum of their
  /// torques arms[i] x phi_i. With AVX2 (see bodyLanes()), dynamic_beta = 2, dynamic_eta = 0.5 or 1 and
  /// exponents up to 6, the (point, obstacle) pairs run eight (AVX-512: sixteen) to a float32
  /// instruction, summed lane by lane in float32 (pairs / lanes of them) and across the lanes in double:
  /// a pair's force has a relative error of about 1e-6 / min(C, 1) (below 1e-5 wherever the default cap
  /// does not act), static forces below A exp(-60) are dropped, and so are pairs with C > 1e18.
  /// Otherwise force() point by point. No allocation.
  void bodyForce(const Eigen::Vector3d& origin, const Eigen::Vector3d* arms, const Eigen::Vector3d* velocities,
                 size_t count, Eigen::Vector3d& force, Eigen::Vector3d* torque = nullptr) const;
  /// bodyForce() for the points of a rigid body at `origin` with orientation `rotation`, moving at
  /// `velocity` [m/s] and turning at `omega` [rad/s]: point i at origin + arm_i, arm_i = rotation *
  /// points[i], with velocity + omega x arm_i; torques arm_i x phi_i. The arms, positions and point
  /// velocities are computed in the kernel's lanes (in double, then rounded to float32 as bodyForce()
  /// rounds its inputs), so a DMP step makes one call without tables of its own; 1 / |v| is a float32
  /// reciprocal square root, and the dynamic force of a point slower than 1e-18 m/s is dropped.
  /// Without the float32 kernel, bodyForce() on the computed arms. No allocation.
  void rigidBodyForce(const Eigen::Vector3d& origin, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& velocity,
                      const Eigen::Vector3d& omega, const RigidBodyPoints& points, Eigen::Vector3d& force,
                      Eigen::Vector3d* torque = nullptr) const;
  /// Whether force() runs the four-lane AVX2 kernel (and bodyForce() a float32 one): the active
  /// instruction set (instruction_set.hpp) is AVX2 or wider.
  static bool vectorised();
  /// Float32 lanes of bodyForce()'s pair kernel under the active instruction set: 16 with AVX-512F,
  /// 8 with AVX2, 0 scalar (force() point by point).
  static int bodyLanes();

  /// Four obstacles' hot-path data, one lane each (padding lanes can never be active).
  struct Lanes {
    alignas(32) double v[4];
  };
  struct Block {
    Lanes r[9];  // rows of R^T (world to local)
    Lanes c[3], inverse_axes[3], bound[3];
    Lanes half_power[3], power[3];  // n_i and e_i = 2 n_i, as doubles
    Lanes gradient_scale[3];        // e_i / a_i
    Lanes hessian[3];               // e_i (e_i - 1) / a_i^2
  };

 private:
  ObstaclePotentialSettings settings_;
  std::vector<Superquadric> obstacles_;
  std::vector<Block> blocks_;
  int max_half_power_ = 1;
  // bodyForce()'s float32 copy of the hot-path data for every (point, obstacle) pair of up to
  // RigidBodyPoints::kMaxPoints points: pair j (point j / size(), obstacle j mod size()) in blocks of
  // 16 pairs, each block field by field, so that a vector of consecutive pairs loads each field at a
  // fixed offset from its block.
  std::vector<float> pair_lanes_;
  std::vector<float> pair_fields_;  // the same fields obstacle by obstacle, which pair_lanes_ copies
  void append(const Superquadric& superquadric);
  void writePairFields(size_t obstacle);
  void layOutPairLanes();
};

}  // namespace cmaplan
