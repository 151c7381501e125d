#pragma once
// Private: the compiled state of a CollisionWorld, shared by its scene code (collision_world.cpp)
// and its queries (world_queries.cpp).
//
// Everything a query reads is flattened by compile() into arrays: moving bodies (links with
// geometry, attached objects) with their shapes, fixed obstacle shapes, and the disallowed body
// pairs to test. A query places the moving shapes, bounds each moving body by the union of its
// shapes' AABBs, and descends to shape pairs only where two body boxes overlap.
//
// The mutators only record the scene and keep the body names current; the arrays are compiled
// once, by the first query after a change (ready()). Building a scene of n obstacles is therefore
// O(n), not n rebuilds of O(n) each.

#include <atomic>
#include <mutex>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cmaplan/collision/collision_world.hpp"
#include "collision/batch_model.hpp"
#include "collision/shape_geometry.hpp"
#include "collision/sphere_model.hpp"

namespace cmaplan {
namespace detail {

using NamePair = std::pair<std::string, std::string>;
inline NamePair canonical(const std::string& a, const std::string& b) {
  return a < b ? NamePair{a, b} : NamePair{b, a};
}

/// A shape that moves with the robot: world pose = chain frame `frame` times (rotation, position).
struct MovingShape {
  int frame = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  ShapeGeometry geometry;
};

/// A link with geometry or an attached object: shapes [begin, end) of the moving shapes, all on
/// chain frame `frame`, and the box (centre, half extents, in that frame) around them, which
/// bounds the body in the world without placing its shapes.
struct MovingBody {
  int body = 0;  ///< index into the body names
  int begin = 0, end = 0;
  int frame = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
};

/// An obstacle's shape, placed once when the obstacle is added.
struct FixedShape {
  WorldShape world;
  ShapeGeometry geometry;
  int body = 0;
};

/// A disallowed pair to test: moving body `a` against fixed shape or moving body `b`.
struct BodyCheck {
  int a = 0, b = 0;
};

/// The disallowed checks [begin, end) of fixed_checks that share the fixed shape `fixed`.
struct FixedGroup {
  int fixed = 0;
  int begin = 0, end = 0;
};

struct Bounds {
  Eigen::Vector3d lo, hi;
};

inline bool boundsOverlap(const Bounds& a, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (a.lo.array() <= hi.array()).all() && (lo.array() <= a.hi.array()).all();
}

/// Per-query counters, added to the shared atomics once per query to keep contention low.
struct Counters {
  std::uint64_t states = 0, narrow = 0, culled = 0, spheres = 0, batched = 0;
};

/// Per-thread buffers. One query never needs two at once, so every world on a thread shares them.
struct Scratch {
  std::vector<Pose> frames;
  std::vector<WorldShape> shapes;  ///< per moving shape, valid once its body is placed
  std::vector<Bounds> bodies;      ///< per moving body
  std::vector<char> placed;        ///< per moving body: its shapes are in `shapes`
  std::vector<float> sx, sy, sz;   ///< per sphere of the sphere model: world centres, valid once placed
  std::vector<char> spheres_placed;  ///< per moving body: its spheres are in sx, sy, sz
  Bounds robot;                    ///< all moving bodies
  Eigen::VectorXd q;

  /// Nothing placed yet, for `bodies` moving bodies and `spheres` spheres.
  void forget(size_t bodies, size_t spheres) {
    placed.assign(bodies, 0);
    spheres_placed.assign(bodies, 0);
    if (sx.size() < spheres) {
      sx.resize(spheres);
      sy.resize(spheres);
      sz.resize(spheres);
    }
  }
};

Scratch& threadScratch();

enum class Decided { Apart, Touching, Open };
/// What two placed shapes' bounds tell without FCL: their AABBs and bounding spheres apart, their
/// inscribed spheres touching, or an exact test where one of them is a sphere.
Decided decideByBounds(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb,
                       Counters& c);
/// FCL's narrow phase on two placed shapes.
bool fclTouch(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb, Counters& c);
/// Exact contact test of two placed shapes: bounds first, FCL's narrow phase only when undecided.
inline bool shapesTouch(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb,
                        Counters& c) {
  const Decided d = decideByBounds(a, ga, b, gb, c);
  return d == Decided::Open ? fclTouch(a, ga, b, gb, c) : d == Decided::Touching;
}
/// Distance of two placed shapes, or minus FCL's penetration depth when they intersect.
double shapesDistance(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb,
                      Counters& c);

}  // namespace detail

struct CollisionWorld::Impl {
  enum class Kind { Link, Attached, Obstacle };

  explicit Impl(const RobotModel& r) : robot(r) {}
  Impl(const Impl& o);

  RobotModel robot;
  CollisionSettings settings;

  // What the caller gave.
  std::vector<std::vector<detail::ShapeGeometry>> link_geometry;  ///< per link, in links() order
  std::vector<Obstacle> obstacles;
  std::vector<detail::ShapeGeometry> obstacle_geometry;
  std::vector<AttachedObject> attached;
  std::vector<std::vector<detail::ShapeGeometry>> attached_geometry;
  std::set<detail::NamePair> allowed;  ///< canonical name pairs

  // The bodies' names, kept current by every mutator. Bodies are the links, then the attached
  // objects, then the obstacles.
  std::vector<std::string> body_names;
  std::vector<Kind> body_kind;
  std::unordered_map<std::string, int> body_index;

  // Compiled by compile(), on the first query after a change.
  std::vector<detail::MovingShape> moving;
  std::vector<detail::MovingBody> moving_bodies;  ///< links with shapes, then attached objects
  std::vector<detail::FixedShape> fixed;
  std::vector<detail::BodyCheck> fixed_checks;   ///< (moving body, fixed shape), disallowed, by fixed shape
  std::vector<detail::FixedGroup> fixed_groups;  ///< fixed_checks split by fixed shape
  std::vector<detail::BodyCheck> moving_checks;  ///< (moving body, moving body), disallowed
  std::vector<detail::BodyCheck> rigid_checks;   ///< disallowed pairs on one chain frame, found apart once
  detail::SphereArrays spheres;                  ///< the sphere model of the moving shapes
  std::vector<detail::SphereRun> sphere_runs;    ///< per moving body, its shapes' runs in `spheres`
  std::vector<detail::SphereRun> shape_runs;     ///< per moving shape, its run in `spheres`
  std::vector<detail::SpherePrimitive> fixed_primitives;  ///< per fixed shape, for the sphere tests
  detail::BatchModel batch;                               ///< the batched check's chain and spheres
  std::vector<int> batch_fixed, batch_moving;             ///< fixed_checks and moving_checks as (a, b) pairs
  mutable std::atomic<bool> compiled{false};
  mutable std::mutex compile_mutex;

  struct Stats {
    std::atomic<std::uint64_t> states{0}, narrow{0}, culled{0}, spheres{0}, batched{0};
  };
  mutable Stats stats;

  int linkCount() const { return static_cast<int>(robot.links().size()); }
  bool isLink(int body) const { return body_kind[body] == Kind::Link; }
  int bodyOf(const std::string& name, const char* what) const;
  void requireNewName(const std::string& name, const char* what) const;
  void forgetAllowed(const std::string& name);
  /// Appends a body (an obstacle: they come last) to the names.
  void addBody(const std::string& name, Kind kind);
  /// Renames the bodies after attached objects or obstacles were removed or inserted before others.
  void registerBodies();
  /// Marks the compiled arrays stale; every mutator calls it (mutators never run alongside queries).
  void invalidate() { compiled.store(false, std::memory_order_relaxed); }
  /// This world with its arrays compiled; the first query after a change compiles them, under a
  /// lock so that concurrent first queries compile once.
  const Impl& ready() const;

  // Queries; q is already checked.
  /// Chain frames and body bounds at q; shapes are placed later, only for bodies that need them.
  void placeMoving(const Eigen::VectorXd& q, detail::Scratch& s) const;
  /// The placed shapes of moving body `b` (placing them on first use in this query).
  const detail::WorldShape* shapesOf(int b, detail::Scratch& s) const;
  /// Places the spheres of moving body `b` on first use in this query; false when the settings turn
  /// the sphere model off.
  bool placeSpheresOf(int b, detail::Scratch& s) const;
  /// Whether the sphere model shows moving body `b` apart from fixed shape `f`, before its shapes are
  /// placed (on vector lanes only).
  bool bodySpheresApart(int b, int f, detail::Scratch& s, detail::Counters& c) const;
  /// Whether the sphere model shows moving shape `i` (of body `b`) apart from fixed shape `f`.
  bool spheresApart(int b, int i, int f, detail::Scratch& s, detail::Counters& c) const;
  /// Whether it shows moving shapes `i` (of body `a`) and `j` (of body `b`) apart.
  bool spheresApart(int a, int i, int b, int j, detail::Scratch& s, detail::Counters& c) const;
  /// Whether the fixed shape of the group lies within the robot's bounds at all.
  bool fixedGroupReaches(const detail::FixedGroup& group, const detail::Scratch& s, detail::Counters& c) const;
  bool fixedCheckTouches(const detail::BodyCheck& check, detail::Scratch& s, detail::Counters& c) const;
  bool movingCheckTouches(const detail::BodyCheck& check, detail::Scratch& s, detail::Counters& c) const;
  bool collides(const Eigen::VectorXd& q, detail::Counters& c) const;
  bool valid(const Eigen::VectorXd& q, detail::Counters& c) const { return robot.withinLimits(q) && !collides(q, c); }
  /// valid() of qs[0..n) (n <= detail::kMaxBatch) as a bit mask: the batched sphere test decides
  /// what it can, and the exact check answers the configurations it leaves undecided.
  unsigned validMask(const Eigen::VectorXd* const* qs, int n, detail::Counters& c) const;
  void record(const detail::Counters& c) const;

 private:
  void compile();
  void compileShapes();
  void compileSpheres();
  void compileBatch();
  void compileChecks();
};

}  // namespace cmaplan
