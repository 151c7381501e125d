// cmaplan-bench collision: validity checks, motion checks and clearance queries per second on a
// seeded random household scene with a cup held in the hand, beside the same validity checks without
// the sphere model and done as MoveIt's FCL plugin does them.

#include <fcl/fcl.h>

#include <cmath>
#include <ctime>
#include <memory>
#include <random>

#include "bench.hpp"
#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan::bench {
namespace {

/// Uniform doubles from 53 random bits: the same scene on every platform.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : rng_(seed) {}
  double operator()(double lo, double hi) { return lo + static_cast<double>(rng_() >> 11) * 0x1.0p-53 * (hi - lo); }

 private:
  std::mt19937_64 rng_;
};

Pose uprightAt(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.translation() << x, y, z;
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

/// Boxes and cylinders of household size standing 0.3-0.9 m from the base, all around it.
std::vector<Obstacle> randomScene(int count, Uniform& u) {
  std::vector<Obstacle> scene;
  for (int i = 0; i < count; ++i) {
    Obstacle o;
    o.name = "obstacle_" + std::to_string(i);
    const double r = u(0.3, 0.9), angle = u(-M_PI, M_PI);
    if (i % 2 == 0) {
      o.shape.type = CollisionShape::Type::Box;
      o.shape.size << u(0.05, 0.3), u(0.05, 0.3), u(0.05, 0.3);
    } else {
      o.shape.type = CollisionShape::Type::Cylinder;
      o.shape.size << u(0.03, 0.1), u(0.1, 0.35), 0.0;
    }
    o.pose = uprightAt(r * std::cos(angle), r * std::sin(angle), u(0.0, 0.9), u(-M_PI, M_PI));
    scene.push_back(o);
  }
  return scene;
}

/// A cup 8 cm across and 10 cm tall held 0.1 m along the hand's z, its axis along the hand's x:
/// a base disc and four thin walls.
AttachedObject heldCup() {
  AttachedObject cup;
  cup.name = "cup";
  cup.touch_links = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};
  const Pose centre = uprightAt(0, 0, 0.1, 0) * Pose(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  CollisionShape bottom;
  bottom.type = CollisionShape::Type::Cylinder;
  bottom.size << 0.04, 0.006, 0.0;
  bottom.origin = centre * Pose(Eigen::Translation3d(0, 0, -0.047));
  cup.shapes.push_back(bottom);
  for (int k = 0; k < 4; ++k) {
    CollisionShape wall;
    wall.type = CollisionShape::Type::Box;
    wall.size << 0.006, 0.07, 0.1;
    wall.origin = centre * Pose(Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ())) *
                  Pose(Eigen::Translation3d(0.037, 0, 0));
    cup.shapes.push_back(wall);
  }
  return cup;
}

Eigen::VectorXd randomConfiguration(const RobotModel& robot, Uniform& u) {
  Eigen::VectorXd q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) q[i] = u(robot.joints()[i].lower, robot.joints()[i].upper);
  return q;
}

/// A configuration within `spread` [rad] of q in every joint, clamped into the limits.
Eigen::VectorXd nearby(const RobotModel& robot, const Eigen::VectorXd& q, double spread, Uniform& u) {
  Eigen::VectorXd out = q;
  for (int i = 0; i < robot.dof(); ++i) {
    out[i] = std::clamp(q[i] + u(-spread, spread), robot.joints()[i].lower, robot.joints()[i].upper);
  }
  return out;
}

/// Validity checks as MoveIt's FCL plugin (collision_detection_fcl) makes them: one FCL object per
/// collision shape, the obstacles in a dynamic AABB tree manager, and per check every robot and
/// attached shape placed at its forward kinematics pose, registered in a fresh manager, collided with
/// the obstacles' manager and with itself, the allowed-collision matrix consulted in the callback.
/// No culling of its own. The allowed pairs are CollisionWorld's, so both answer the same question.
class MoveItStyleFcl {
 public:
  explicit MoveItStyleFcl(const CollisionWorld& world) : robot_(world.robot()) {
    const auto& links = robot_.links();
    for (size_t l = 0; l < links.size(); ++l) {
      for (const CollisionShape& shape : links[l].shapes) addShape(links[l].name, static_cast<int>(l), shape);
    }
    for (const AttachedObject& object : world.attachedObjects()) {
      for (const CollisionShape& shape : object.shapes) addShape(object.name, -1, shape);
    }
    for (const Obstacle& obstacle : world.obstacles()) {
      auto object = std::make_unique<fcl::CollisionObjectd>(geometry(obstacle.shape));
      object->setTransform(obstacle.pose * obstacle.shape.origin);
      object->computeAABB();
      object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(body(obstacle.name))));
      world_objects_.push_back(std::move(object));
    }
    for (auto& object : world_objects_) world_manager_.registerObject(object.get());
    world_manager_.setup();
    const size_t n = names_.size();
    allowed_.assign(n * n, false);
    for (size_t a = 0; a < n; ++a) {
      for (size_t b = 0; b < n; ++b) allowed_[a * n + b] = a == b || world.isCollisionAllowed(names_[a], names_[b]);
    }
  }

  bool isValid(const Eigen::VectorXd& q) {
    if (!robot_.withinLimits(q)) return false;
    robot_.linkPoses(q, link_poses_);
    const Pose tool = robot_.toolPose(q);
    std::vector<fcl::CollisionObjectd*> placed;
    for (Shape& shape : shapes_) {
      const Pose& frame = shape.link >= 0 ? link_poses_[shape.link] : tool;
      shape.object->setTransform(frame * shape.origin);
      shape.object->computeAABB();
      placed.push_back(shape.object.get());
    }
    fcl::DynamicAABBTreeCollisionManagerd manager;  // MoveIt builds the robot's manager per query
    manager.registerObjects(placed);
    manager.setup();
    Query query{this};
    world_manager_.collide(&manager, &query, &MoveItStyleFcl::callback);
    if (!query.collided) manager.collide(&query, &MoveItStyleFcl::callback);
    return !query.collided;
  }

 private:
  struct Shape {
    std::unique_ptr<fcl::CollisionObjectd> object;
    Pose origin;
    int link;  ///< index in links(); -1: attached to the tool frame
  };
  struct Query {
    MoveItStyleFcl* self;
    bool collided = false;
  };

  static std::shared_ptr<fcl::CollisionGeometryd> geometry(const CollisionShape& shape) {
    switch (shape.type) {
      case CollisionShape::Type::Box:
        return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
      case CollisionShape::Type::Cylinder:
        return std::make_shared<fcl::Cylinderd>(shape.size.x(), shape.size.y());
      case CollisionShape::Type::Sphere:
        return std::make_shared<fcl::Sphered>(shape.size.x());
      default:
        throw std::invalid_argument("the MoveIt-style peer takes primitives only, got a mesh");
    }
  }

  int body(const std::string& name) {
    for (size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return static_cast<int>(i);
    }
    names_.push_back(name);
    return static_cast<int>(names_.size()) - 1;
  }

  void addShape(const std::string& name, int link, const CollisionShape& shape) {
    auto object = std::make_unique<fcl::CollisionObjectd>(geometry(shape));
    object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(body(name))));
    shapes_.push_back({std::move(object), shape.origin, link});
  }

  static int bodyOf(const fcl::CollisionObjectd* o) {
    return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
  }

  static bool callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
    auto& query = *static_cast<Query*>(data);
    if (query.collided) return true;
    const size_t n = query.self->names_.size();
    if (query.self->allowed_[static_cast<size_t>(bodyOf(o1)) * n + static_cast<size_t>(bodyOf(o2))]) return false;
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(o1, o2, request, result);
    query.collided = result.isCollision();
    return query.collided;
  }

  RobotModel robot_;
  std::vector<std::string> names_;
  std::vector<bool> allowed_;
  std::vector<Shape> shapes_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> world_objects_;
  fcl::DynamicAABBTreeCollisionManagerd world_manager_;
  std::vector<Pose> link_poses_;
};

/// Calls per second of wall-clock time and of this process's CPU time; on a shared machine the
/// second is the per-core figure.
struct Rate {
  double wall = 0, cpu = 0;
};

template <typename Fn>
Rate perSecond(long count, Fn&& fn) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  fn();
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return {static_cast<double>(count) / (elapsedMs(start) * 1e-3), static_cast<double>(count) / cpu_s};
}

int benchCollision(const Args& args) {
  const RobotModel robot = loadRobot(args);
  const long samples = args.getInt("samples", 100000);
  const auto seed = static_cast<std::uint64_t>(args.getInt("seed", 1));
  const long obstacle_count = args.getInt("obstacles", 20);
  const bool json = args.flag("json");
  args.rejectUnused();
  require(samples > 0, "--samples: expected > 0, got " + std::to_string(samples));
  require(obstacle_count >= 0, "--obstacles: expected >= 0, got " + std::to_string(obstacle_count));

  Uniform u(seed);
  CollisionWorld world(robot);
  CollisionSettings without_spheres_settings;
  without_spheres_settings.sphere_model = false;
  CollisionWorld without_spheres(robot, without_spheres_settings);
  for (const Obstacle& o : randomScene(static_cast<int>(obstacle_count), u)) {
    world.addObstacle(o);
    without_spheres.addObstacle(o);
  }
  const bool cup = robot.name() == "panda";
  if (cup) {
    world.attach(heldCup());
    without_spheres.attach(heldCup());
  }

  std::vector<Eigen::VectorXd> qs;
  for (long i = 0; i < samples; ++i) qs.push_back(randomConfiguration(robot, u));
  const long motions = std::max(1L, samples / 10);
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> edges;
  for (long i = 0; i < motions; ++i) edges.emplace_back(qs[i], nearby(robot, qs[i], 0.3, u));
  const long clearances = std::max(1L, samples / 10);

  long valid = 0;
  world.resetStats();
  const Rate checks = perSecond(samples, [&] {
    for (const auto& q : qs) valid += world.isValid(q) ? 1 : 0;
  });
  const CheckStats check_stats = world.stats();
  // The same configurations checked in batches (one per vector lane), then the same answers counted.
  Eigen::MatrixXd columns(robot.dof(), samples);
  for (long i = 0; i < samples; ++i) columns.col(i) = qs[i];
  Eigen::Matrix<bool, Eigen::Dynamic, 1> batched;
  world.resetStats();
  const Rate batch_checks = perSecond(samples, [&] { batched = world.areValid(columns); });
  const CheckStats batch_stats = world.stats();
  long batch_same = 0;
  for (long i = 0; i < samples; ++i) batch_same += batched[i] == world.isValid(qs[i]) ? 1 : 0;
  // The same world without its sphere model: every pair the bounds leave open goes to FCL.
  long valid_without = 0;
  const Rate checks_without = perSecond(samples, [&] {
    for (const auto& q : qs) valid_without += without_spheres.isValid(q) ? 1 : 0;
  });
  const CheckStats without_stats = without_spheres.stats();
  long same = 0;
  for (const auto& q : qs) same += world.isValid(q) == without_spheres.isValid(q) ? 1 : 0;
  // The same checks as MoveIt makes them, on fewer samples (it is the slower).
  MoveItStyleFcl peer(world);
  const long peer_samples = std::max(1L, samples / 4);
  long peer_valid = 0, agree = 0;
  const Rate peer_checks = perSecond(peer_samples, [&] {
    for (long i = 0; i < peer_samples; ++i) peer_valid += peer.isValid(qs[i]) ? 1 : 0;
  });
  for (long i = 0; i < peer_samples; ++i) agree += peer.isValid(qs[i]) == world.isValid(qs[i]) ? 1 : 0;
  long valid_motions = 0;
  world.resetStats();
  const Rate motion = perSecond(motions, [&] {
    for (const auto& [a, b] : edges) valid_motions += world.isMotionValid(a, b, 0.05) ? 1 : 0;
  });
  const CheckStats motion_stats = world.stats();
  double sink = 0;
  const Rate clearance = perSecond(clearances, [&] {
    for (long i = 0; i < clearances; ++i) sink += std::max(-1.0, std::min(1.0, world.clearance(qs[i])));
  });

  Report report;
  report.add("command", std::string("collision"));
  report.add("robot", robot.name());
  report.add("samples", samples);
  report.add("seed", static_cast<long>(seed));
  report.add("obstacles", obstacle_count);
  report.add("instruction_set", std::string(toString(activeInstructionSet())));
  report.add("attached_shapes", static_cast<long>(cup ? heldCup().shapes.size() : 0));
  report.add("checks_per_s", checks.wall);
  report.add("checks_per_cpu_s", checks.cpu);
  report.add("mean_us", 1e6 / checks.wall);
  report.add("valid_fraction", static_cast<double>(valid) / static_cast<double>(samples));
  report.add("moveit_fcl_checks_per_s", peer_checks.wall);
  report.add("moveit_fcl_checks_per_cpu_s", peer_checks.cpu);
  report.add("speedup_over_moveit_fcl", checks.cpu / peer_checks.cpu);
  report.add("moveit_fcl_valid_fraction", static_cast<double>(peer_valid) / static_cast<double>(peer_samples));
  report.add("moveit_fcl_agreement", static_cast<double>(agree) / static_cast<double>(peer_samples));
  report.add("batched_checks_per_s", batch_checks.wall);
  report.add("batched_checks_per_cpu_s", batch_checks.cpu);
  report.add("batched_speedup_over_moveit_fcl", batch_checks.cpu / peer_checks.cpu);
  report.add("batched_decided_by_spheres",
             static_cast<double>(batch_stats.batch_decided) / static_cast<double>(samples));
  report.add("batched_agreement", static_cast<double>(batch_same) / static_cast<double>(samples));
  report.add("narrow_phase_per_check", static_cast<double>(check_stats.narrow_phase) / static_cast<double>(samples));
  report.add("sphere_culled_per_check", static_cast<double>(check_stats.sphere_culled) / static_cast<double>(samples));
  report.add("without_sphere_model_checks_per_cpu_s", checks_without.cpu);
  report.add("without_sphere_model_narrow_phase_per_check",
             static_cast<double>(without_stats.narrow_phase) / static_cast<double>(samples));
  report.add("sphere_model_speedup", checks.cpu / checks_without.cpu);
  report.add("sphere_model_agreement", static_cast<double>(same) / static_cast<double>(samples));
  report.add("motions", motions);
  report.add("motion_checks_per_s", motion.wall);
  report.add("motion_checks_per_cpu_s", motion.cpu);
  report.add("motion_valid_fraction", static_cast<double>(valid_motions) / static_cast<double>(motions));
  report.add("states_per_motion", static_cast<double>(motion_stats.states) / static_cast<double>(motions));
  report.add("motion_states_per_cpu_s",
             motion.cpu * static_cast<double>(motion_stats.states) / static_cast<double>(motions));
  report.add("motion_states_decided_by_spheres",
             static_cast<double>(motion_stats.batch_decided) /
                 static_cast<double>(std::max<std::uint64_t>(1, motion_stats.states)));
  report.add("clearance_per_s", clearance.wall);
  report.add("clearance_per_cpu_s", clearance.cpu);
  report.add("checksum", sink);
  report.print(json);
  return 0;
}

}  // namespace

CMAPLAN_BENCH_COMMAND("collision", "validity, motion and clearance checks per second in a random scene with a held cup",
                      benchCollision);

}  // namespace cmaplan::bench
