#pragma once
// The collision world of a planning problem: one robot (its links' primitive collision geometry),
// objects attached to its tool frame, and static obstacles, with an allowed-collision matrix and
// const validity queries for a sampling-based planner.
//
// Thread safety: every const query (isValid, inCollision, contacts, clearance, isMotionValid,
// stats) may run on several threads at once; each thread keeps its own scratch (thread_local
// buffers for the link poses and the shapes' world bounds), and the FCL geometries are shared,
// immutable, and only ever paired with per-call transforms. The mutators (obstacles, attached
// objects, allowed collisions) must not run concurrently with anything else; they only record the
// change, and the first query after it compiles the check lists (once, under a lock).

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan {

/// Most obstacles a CollisionWorld takes; addObstacle refuses more. Every query tests each obstacle's
/// bounds against the robot's (there is no broad phase over obstacles), some 10-25 ns per obstacle:
/// at this bound one state check takes about 2.5 ms, and planning slows by as much.
constexpr int kMaxObstacles = 100000;

/// Most random configurations the default allowed-collision matrix samples (the MoveIt Setup
/// Assistant's highest sampling density); about 1.5 s of checks for the Panda.
constexpr int kMaxSelfCollisionSamples = 100000;

/// A static body of the scene: one primitive (Box, Cylinder or Sphere; meshes are rejected) placed
/// in the world by `pose` (the shape's own `origin` is applied after `pose`).
struct Obstacle {
  std::string name;
  CollisionShape shape;
  Pose pose = Pose::Identity();
};

/// A body carried by the robot, rigidly fixed to the tool frame (RobotModel::toolPose).
struct AttachedObject {
  std::string name;
  std::vector<CollisionShape> shapes;    ///< primitives, `origin` in the robot's tool frame
  std::vector<std::string> touch_links;  ///< robot links allowed to touch it (the hand, the fingers)
};

struct CollisionSettings {
  /// Random configurations sampled by the constructor to find link pairs that never (or always)
  /// collide, 0 to kMaxSelfCollisionSamples; 0 skips that step (adjacent, same-frame and
  /// default-configuration pairs stay allowed).
  int self_collision_samples = 2000;
  std::uint64_t seed = 0;  ///< seed of those samples, so the default matrix is deterministic
  /// Link pairs in contact at this configuration are allowed (the Setup Assistant's "Default"
  /// reason: primitives fitted around meshes overlap where the meshes only nearly touch). Empty:
  /// the middle of every joint's range.
  std::vector<double> default_configuration;
  /// Tests on a sphere model (every moving shape covered by a few spheres) before FCL: a body against
  /// an obstacle in vector registers before its shapes are placed, and each shape pair that the bounds
  /// leave open just before FCL, which then sees only pairs whose spheres touch. The answers are the
  /// same either way (the spheres contain their shapes); false sends every pair that the bounds leave
  /// open to FCL, for comparison.
  bool sphere_model = true;
};

/// Two bodies (robot links, attached objects, obstacles) in contact. `first` is the moving body
/// (a link or an attached object); `second` an obstacle, a link or another attached object.
struct Contact {
  std::string first;
  std::string second;
  bool operator==(const Contact& o) const { return first == o.first && second == o.second; }
};

/// Link pairs that computeNeverCollidingPairs allowed.
struct SelfCollisionReport {
  int samples = 0;
  std::vector<std::pair<std::string, std::string>> never_colliding;
  std::vector<std::pair<std::string, std::string>> always_colliding;
};

/// Counters over all queries since construction or resetStats() (summed over threads).
struct CheckStats {
  std::uint64_t states = 0;        ///< configurations collision-checked (each motion step counts; states
                                   ///< outside the joint limits are rejected before and not counted)
  std::uint64_t narrow_phase = 0;  ///< FCL collide/distance calls
  std::uint64_t bound_culled = 0;  ///< body or shape pairs decided by bounding boxes or spheres alone
  std::uint64_t sphere_culled = 0;  ///< body-obstacle and shape pairs the sphere model found apart
                                    ///< (not in bound_culled)
  std::uint64_t batch_decided = 0;  ///< states of batched checks that the spheres alone decided (in `states`)
};

/// Discrete collision checking of a serial robot against primitives with FCL (Pan, Chitta and
/// Manocha, "FCL: A general purpose library for collision and proximity queries", ICRA 2012).
/// FCL does not cull by itself, so each query bounds the whole robot, each body and each shape by
/// world AABBs and tests body pairs top-down. Each moving shape is also covered by at most 8 spheres
/// (the sphere model; VAMP checks robots so: Thomason, Kingston and Kavraki, ICRA 2024): a body whose
/// box meets an obstacle's is tested on its spheres, in vector registers, before its shapes are
/// placed. A shape pair is then decided by its AABBs and bounding spheres, by an exact test where one
/// of them is a sphere, or by spheres inscribed in one touching the other; what is left is tested on
/// the two shapes' covering spheres, and only pairs whose spheres touch reach FCL's narrow phase (on
/// the prebuilt, shared geometries with per-query transforms).
/// The default allowed-collision matrix follows the MoveIt Setup Assistant: adjacent links, links
/// on the same chain frame, link pairs in contact at a default configuration, and link pairs that
/// never or always collide over random samples.
class CollisionWorld {
 public:
  /// Builds the robot's collision geometry from every link's primitives. Throws
  /// std::invalid_argument when a link carries a mesh (primitives are needed) or a bad size.
  explicit CollisionWorld(const RobotModel& robot, const CollisionSettings& settings = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld& other);
  CollisionWorld& operator=(const CollisionWorld& other);
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  const RobotModel& robot() const;
  const CollisionSettings& settings() const;

  // --- scene -------------------------------------------------------------------------------
  /// Adds a static obstacle; its name must differ from every link, attached object and obstacle.
  /// Throws std::invalid_argument beyond kMaxObstacles. O(1): the check lists are compiled by
  /// the first query after a change, so a scene of n obstacles builds in O(n).
  void addObstacle(const Obstacle& obstacle);
  /// Removes an obstacle and its allowed-collision entries; throws when the name is unknown.
  void removeObstacle(const std::string& name);
  void clearObstacles();
  std::vector<Obstacle> obstacles() const;

  /// Fixes an object to the tool frame; it may touch its touch_links (which must be robot links).
  void attach(const AttachedObject& object);
  /// Releases an attached object and its allowed-collision entries; throws when unknown.
  void detach(const std::string& name);
  void detachAll();
  std::vector<AttachedObject> attachedObjects() const;

  // --- allowed-collision matrix ------------------------------------------------------------
  /// Allows contact between two named bodies (links, attached objects, obstacles).
  void allowCollision(const std::string& a, const std::string& b);
  /// Makes contact between two named bodies count again.
  void disallowCollision(const std::string& a, const std::string& b);
  bool isCollisionAllowed(const std::string& a, const std::string& b) const;
  /// Allows every link pair in contact at q (links only) and returns those pairs.
  std::vector<std::pair<std::string, std::string>> allowDefaultCollisions(const Eigen::VectorXd& q);
  /// Samples `samples` (0 to kMaxSelfCollisionSamples) configurations uniformly within the joint
  /// limits and allows the link pairs (among those still disallowed) that collided in none or in all
  /// of them, as the MoveIt Setup Assistant does. Obstacles and attached objects play no part.
  SelfCollisionReport computeNeverCollidingPairs(int samples, std::uint64_t seed);

  // --- queries (const, thread-safe) --------------------------------------------------------
  /// Within the joint limits and collision-free (robot and attached objects against obstacles,
  /// disallowed link pairs, attached objects against links outside their touch_links).
  bool isValid(const Eigen::VectorXd& q) const;
  /// Any disallowed pair in contact; joint limits are not looked at.
  bool inCollision(const Eigen::VectorXd& q) const;
  /// Every disallowed body pair in contact, each once: robot against obstacles, attached objects
  /// against obstacles, link pairs, attached objects against links and each other.
  std::vector<Contact> contacts(const Eigen::VectorXd& q) const;
  /// Smallest distance [m] over the disallowed pairs, +infinity when no pair is checked at all.
  /// When some pair is in contact the value is <= 0: minus a penetration depth that FCL's
  /// contact reports (exact for sphere-primitive and box-box pairs, an MPR estimate along some
  /// separating direction, not the minimal one, for pairs involving cylinders), 0 when touching.
  double clearance(const Eigen::VectorXd& q) const;
  /// Whether the attached objects, with the robot's tool frame at `tool_pose` (world), touch no
  /// obstacle; the arm is not looked at. A cheap necessary condition for isValid at any
  /// configuration that puts the tool there (a sampler's test before it solves IK).
  bool attachedClear(const Pose& tool_pose) const;
  /// attachedClear, and the links that ride on the chain's last frame with them (the hand and its
  /// fingers): the bodies whose poses the tool pose alone decides, whatever the arm's configuration.
  bool handClear(const Pose& tool_pose) const;
  /// The (body, obstacle) pairs in contact that handClear looks at, each once.
  std::vector<Contact> handContacts(const Pose& tool_pose) const;
  /// Checks the joint-space segment from q0 to q1 at steps of at most `resolution` [rad or m] in
  /// the max-norm, both ends included (ends first, then by bisection so that a blocked segment
  /// fails early), many steps at a time as areValid checks them. Throws unless resolution > 0.
  bool isMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution) const;
  /// isValid of every column of `qs`, the same answers, checked many configurations at a time: one
  /// per float32 lane (8 on AVX2, 16 on AVX-512), forward kinematics and the sphere model in vector
  /// registers, as VAMP checks them. Covering spheres that touch nothing prove a configuration free;
  /// spheres inscribed in a moving shape that reach into an obstacle, or into another moving
  /// shape's, prove it in collision; the exact check (bounds, then FCL) answers the rest. With the
  /// sphere model off (CollisionSettings.sphere_model) every column gets the exact check.
  Eigen::Matrix<bool, Eigen::Dynamic, 1> areValid(const Eigen::MatrixXd& qs) const;
  /// The first step in [first, last] (last < 0: the end) of the segment from q0 to q1 in `steps`
  /// steps (segmentPoint in segment.hpp) whose configuration is not valid, -1 when every one is;
  /// checked as areValid checks. Throws unless 0 <= first and steps >= 1.
  long firstInvalidStep(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, long steps, long first = 0,
                        long last = -1) const;

  CheckStats stats() const;
  void resetStats();

  /// Names of every body the matrix knows: links first, then attached objects, then obstacles.
  std::vector<std::string> bodyNames() const;

 private:
  // attachedClear, handClear and (with `met`) handContacts
  bool endClear(const Pose& tool_pose, bool with_links, std::vector<Contact>* met) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmaplan
