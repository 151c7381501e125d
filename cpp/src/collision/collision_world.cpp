// CollisionWorld's scene, allowed-collision matrix and compiled check lists.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "cmaplan/errors.hpp"
#include "collision/world_impl.hpp"

namespace cmaplan {

using detail::BodyCheck;
using detail::canonical;
using detail::NamePair;
using detail::ShapeGeometry;

namespace {

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Eigen::VectorXd defaultConfiguration(const RobotModel& robot, const CollisionSettings& settings) {
  if (settings.default_configuration.empty()) return 0.5 * (robot.lowerLimits() + robot.upperLimits());
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(
      settings.default_configuration.data(), static_cast<Eigen::Index>(settings.default_configuration.size()));
  robot.checkConfiguration(q, "CollisionSettings.default_configuration");
  return q;
}

}  // namespace

// --- compiled state ----------------------------------------------------------------------------

CollisionWorld::Impl::Impl(const Impl& o)
    : robot(o.robot),
      settings(o.settings),
      link_geometry(o.link_geometry),
      obstacles(o.obstacles),
      obstacle_geometry(o.obstacle_geometry),
      attached(o.attached),
      attached_geometry(o.attached_geometry),
      allowed(o.allowed),
      body_names(o.body_names),
      body_kind(o.body_kind),
      body_index(o.body_index) {}  // compiled on its first query; the counters start from zero

int CollisionWorld::Impl::bodyOf(const std::string& name, const char* what) const {
  const auto it = body_index.find(name);
  if (it == body_index.end()) {
    throw std::invalid_argument(
        std::string(what) + ": unknown name '" + name +
        "'; expected a robot link, attached object or obstacle, one of: " + joinNames(body_names));
  }
  return it->second;
}

void CollisionWorld::Impl::requireNewName(const std::string& name, const char* what) const {
  require(!name.empty(), std::string(what) + ": expected a non-empty name");
  const auto it = body_index.find(name);
  if (it == body_index.end()) return;
  static const char* kinds[] = {"a robot link", "an attached object", "an obstacle"};
  throw std::invalid_argument(std::string(what) + ": the name '" + name + "' is already taken by " +
                              kinds[static_cast<int>(body_kind[it->second])] + "; names must be unique");
}

void CollisionWorld::Impl::forgetAllowed(const std::string& name) {
  for (auto it = allowed.begin(); it != allowed.end();) {
    it = (it->first == name || it->second == name) ? allowed.erase(it) : std::next(it);
  }
}

void CollisionWorld::Impl::addBody(const std::string& name, Kind kind) {
  body_index[name] = static_cast<int>(body_names.size());
  body_names.push_back(name);
  body_kind.push_back(kind);
}

void CollisionWorld::Impl::registerBodies() {
  body_names.clear();
  body_kind.clear();
  body_index.clear();
  for (const auto& link : robot.links()) addBody(link.name, Kind::Link);
  for (const auto& object : attached) addBody(object.name, Kind::Attached);
  for (const auto& obstacle : obstacles) addBody(obstacle.name, Kind::Obstacle);
}

void CollisionWorld::Impl::compileShapes() {
  moving.clear();
  moving_bodies.clear();
  auto addMovingBody = [&](int body, int frame, const Pose& frame_offset, const std::vector<CollisionShape>& shapes,
                           const std::vector<ShapeGeometry>& geometry) {
    if (shapes.empty()) return;
    detail::MovingBody mb;
    mb.body = body;
    mb.begin = static_cast<int>(moving.size());
    mb.frame = frame;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (size_t k = 0; k < shapes.size(); ++k) {
      const Pose local = frame_offset * shapes[k].origin;
      moving.push_back({frame, local.linear(), local.translation(), geometry[k]});
      detail::WorldShape in_frame;
      detail::placeShape(geometry[k], local, in_frame);
      lo = lo.cwiseMin(in_frame.lo);
      hi = hi.cwiseMax(in_frame.hi);
    }
    mb.end = static_cast<int>(moving.size());
    mb.centre = 0.5 * (lo + hi);
    mb.half = 0.5 * (hi - lo);
    moving_bodies.push_back(mb);
  };
  const auto& links = robot.links();
  for (int i = 0; i < linkCount(); ++i) {
    addMovingBody(i, links[i].chain_index, links[i].offset, links[i].shapes, link_geometry[i]);
  }
  const Pose tool = robot.tipOffset() * robot.options().tool;
  for (size_t a = 0; a < attached.size(); ++a) {
    addMovingBody(linkCount() + static_cast<int>(a), robot.dof(), tool, attached[a].shapes, attached_geometry[a]);
  }
  fixed.clear();
  const int first_obstacle = linkCount() + static_cast<int>(attached.size());
  for (size_t o = 0; o < obstacles.size(); ++o) {
    detail::FixedShape f;
    f.geometry = obstacle_geometry[o];
    f.body = first_obstacle + static_cast<int>(o);
    detail::placeShape(f.geometry, obstacles[o].pose * obstacles[o].shape.origin, f.world);
    fixed.push_back(f);
  }
}

void CollisionWorld::Impl::compileChecks() {
  // Allowed pairs with a moving body (a link or an attached object; those bodies come first), as a
  // table of every body against the moving ones: linear in the obstacles, where a full body-pair
  // table would be quadratic. Pairs of two obstacles are never tested.
  const size_t movers = static_cast<size_t>(linkCount()) + attached.size();
  std::vector<char> allowed_with(body_names.size() * movers, 0);
  for (const auto& [a, b] : allowed) {
    const size_t ia = static_cast<size_t>(body_index.at(a)), ib = static_cast<size_t>(body_index.at(b));
    if (ia < movers) allowed_with[ib * movers + ia] = 1;
    if (ib < movers) allowed_with[ia * movers + ib] = 1;
  }
  const auto disallowed = [&](int mover, int body) {
    return allowed_with[static_cast<size_t>(body) * movers + static_cast<size_t>(mover)] == 0;
  };
  fixed_checks.clear();
  fixed_groups.clear();
  moving_checks.clear();
  const int n = static_cast<int>(moving_bodies.size());
  for (int f = 0; f < static_cast<int>(fixed.size()); ++f) {
    detail::FixedGroup group{f, static_cast<int>(fixed_checks.size()), 0};
    for (int a = 0; a < n; ++a) {
      if (disallowed(moving_bodies[a].body, fixed[f].body)) fixed_checks.push_back({a, f});
    }
    group.end = static_cast<int>(fixed_checks.size());
    if (group.end > group.begin) fixed_groups.push_back(group);
  }
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (disallowed(moving_bodies[a].body, moving_bodies[b].body)) moving_checks.push_back({a, b});
    }
  }
  // Two bodies on one chain frame never move relative to each other (a held object and the link that
  // holds it): a pair of them apart at one configuration is apart at every one, so it is tested once,
  // here, and only clearance() looks at it again. A pair in contact stays, and every query reports it.
  rigid_checks.clear();
  if (!moving_checks.empty()) {
    detail::Scratch& s = detail::threadScratch();
    placeMoving(0.5 * (robot.lowerLimits() + robot.upperLimits()), s);
    detail::Counters unused;
    std::vector<detail::BodyCheck> varying;
    for (const detail::BodyCheck& c : moving_checks) {
      const bool rigid = moving_bodies[c.a].frame == moving_bodies[c.b].frame;
      (rigid && !movingCheckTouches(c, s, unused) ? rigid_checks : varying).push_back(c);
    }
    moving_checks = std::move(varying);
  }
  batch_fixed.clear();
  batch_moving.clear();
  for (const detail::BodyCheck& c : fixed_checks) batch_fixed.insert(batch_fixed.end(), {c.a, c.b});
  for (const detail::BodyCheck& c : moving_checks) batch_moving.insert(batch_moving.end(), {c.a, c.b});
}

namespace {

/// Whether moving shape `i` is a cylinder whose two end discs lie within sphere shapes of its body,
/// shapes [begin, end): a capsule as URDFs write one (a cylinder and a sphere at each end, as the
/// Panda's links are). It only makes a cover tighter: every cover contains its shape.
bool cappedCylinder(const std::vector<detail::MovingShape>& shapes, int begin, int end, int i) {
  const detail::MovingShape& c = shapes[i];
  if (c.geometry.type != CollisionShape::Type::Cylinder) return false;
  const double radius = c.geometry.size[0], half = 0.5 * c.geometry.size[1];
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector3d cap = c.position + c.rotation.col(2) * (side * half);
    bool inside = false;
    for (int j = begin; j < end && !inside; ++j) {
      const detail::MovingShape& s = shapes[j];
      inside = s.geometry.type == CollisionShape::Type::Sphere &&
               (s.position - cap).norm() + radius <= s.geometry.size[0] + 0.05 * radius;
    }
    if (!inside) return false;
  }
  return true;
}

}  // namespace

void CollisionWorld::Impl::compileSpheres() {
  spheres = {};
  sphere_runs.clear();
  shape_runs.assign(moving.size(), {});
  for (const detail::MovingBody& body : moving_bodies) {
    detail::SphereRun run;
    run.usable = settings.sphere_model;
    std::vector<detail::Sphere> cover;  // the body's shapes' spheres, one shape after the other
    for (int i = body.begin; run.usable && i < body.end; ++i) {
      const detail::MovingShape& m = moving[i];
      Pose local = Pose::Identity();
      local.linear() = m.rotation;
      local.translation() = m.position;
      const std::vector<detail::Sphere> shape =
          detail::coverShape(m.geometry, local, detail::kSphereBudget, cappedCylinder(moving, body.begin, body.end, i));
      shape_runs[i] = {static_cast<int>(cover.size()), static_cast<int>(shape.size()), static_cast<int>(shape.size()),
                       true};
      cover.insert(cover.end(), shape.begin(), shape.end());
    }
    if (run.usable) {
      run.begin = spheres.addRun(cover);
      run.count = static_cast<int>(cover.size());
      run.padded = spheres.size() - run.begin;
      for (int i = body.begin; i < body.end; ++i) shape_runs[i].begin += run.begin;
    }
    sphere_runs.push_back(run);
  }
  fixed_primitives.clear();
  for (const detail::FixedShape& f : fixed) fixed_primitives.push_back(detail::spherePrimitive(f.geometry, f.world));
  compileBatch();
}

void CollisionWorld::Impl::compileBatch() {
  batch = {};
  batch.usable = settings.sphere_model && !moving_bodies.empty();
  if (!batch.usable) return;
  detail::setBatchChain(robot, batch);
  constexpr float kUp = std::numeric_limits<float>::infinity();
  for (const detail::MovingBody& body : moving_bodies) {
    detail::BatchBody b;
    b.frame = body.frame;
    b.shape_begin = static_cast<int>(batch.shapes.size());
    double radius = 0;
    for (int i = body.begin; i < body.end; ++i) {
      const detail::MovingShape& m = moving[i];
      // The shape's covering spheres are the sphere model's (compileSpheres): only a bound is added.
      const detail::SphereRun& run = shape_runs[i];
      detail::BatchShape shape;
      shape.cover_begin = run.begin;
      shape.cover_end = run.begin + run.count;
      double shape_radius = 0;
      for (int k = shape.cover_begin; k < shape.cover_end; ++k) {
        const Eigen::Vector3d centre(spheres.x[k], spheres.y[k], spheres.z[k]);
        radius = std::max(radius, (centre - body.centre).norm() + spheres.r[k]);
        shape_radius = std::max(shape_radius, (centre - m.position).norm() + spheres.r[k]);
      }
      shape.bound = batch.bounds.size();
      batch.bounds.add(m.position, shape_radius + detail::kSphereMargin, kUp);
      shape.inner_begin = batch.inner.size();
      // Inscribed spheres shrunk by the same margin, so that float32 rounding leaves them inside.
      const double inner = m.geometry.inner_radius - detail::kSphereMargin;
      Pose local = Pose::Identity();
      local.linear() = m.rotation;
      local.translation() = m.position;
      for (const Eigen::Vector3d& centre : m.geometry.inner_centres) {
        if (!(inner > 0)) break;
        batch.inner.add(local * centre, inner, 0.0f);
      }
      shape.inner_end = batch.inner.size();
      batch.shapes.push_back(shape);
    }
    b.shape_end = static_cast<int>(batch.shapes.size());
    for (int k = 0; k < 3; ++k) b.centre[k] = static_cast<float>(body.centre[k]);
    b.radius = std::nextafter(static_cast<float>(radius + detail::kSphereMargin), kUp);
    batch.bodies.push_back(b);
  }
}

void CollisionWorld::Impl::compile() {
  compileShapes();
  compileSpheres();
  compileChecks();
}

const CollisionWorld::Impl& CollisionWorld::Impl::ready() const {
  if (!compiled.load(std::memory_order_acquire)) {
    std::lock_guard<std::mutex> lock(compile_mutex);
    if (!compiled.load(std::memory_order_relaxed)) {
      // The compiled arrays are a cache of the scene: filling them changes no observable state,
      // and every Impl is created non-const (owned through CollisionWorld::impl_).
      const_cast<Impl*>(this)->compile();
      compiled.store(true, std::memory_order_release);
    }
  }
  return *this;
}

// --- construction ------------------------------------------------------------------------------

CollisionWorld::CollisionWorld(const RobotModel& robot, const CollisionSettings& settings)
    : impl_(std::make_unique<Impl>(robot)) {
  require(settings.self_collision_samples >= 0 && settings.self_collision_samples <= kMaxSelfCollisionSamples,
          "CollisionSettings.self_collision_samples: expected 0 to " + std::to_string(kMaxSelfCollisionSamples) +
              ", got " + std::to_string(settings.self_collision_samples));
  impl_->settings = settings;
  const auto& links = robot.links();
  for (const auto& link : links) {
    std::vector<ShapeGeometry> shapes;
    for (const auto& shape : link.shapes) {
      shapes.push_back(detail::makeShapeGeometry(shape, "link '" + link.name + "' of robot '" + robot.name() + "'",
                                                 "; CollisionWorld needs primitive collision geometry in the URDF (fit "
                                                 "boxes, cylinders or spheres to the link)"));
    }
    impl_->link_geometry.push_back(std::move(shapes));
  }
  impl_->registerBodies();
  // Adjacent links touch at their joint, and links on one chain frame never move relative to each other.
  for (size_t i = 0; i < links.size(); ++i) {
    for (size_t j = i + 1; j < links.size(); ++j) {
      const bool adjacent = links[i].parent == links[j].name || links[j].parent == links[i].name;
      if (adjacent || links[i].chain_index == links[j].chain_index) {
        impl_->allowed.insert(canonical(links[i].name, links[j].name));
      }
    }
  }
  allowDefaultCollisions(defaultConfiguration(robot, settings));
  if (settings.self_collision_samples > 0) computeNeverCollidingPairs(settings.self_collision_samples, settings.seed);
  resetStats();  // the counters describe the caller's queries
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(const CollisionWorld& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
CollisionWorld& CollisionWorld::operator=(const CollisionWorld& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

const RobotModel& CollisionWorld::robot() const { return impl_->robot; }
const CollisionSettings& CollisionWorld::settings() const { return impl_->settings; }

// --- scene -------------------------------------------------------------------------------------

void CollisionWorld::addObstacle(const Obstacle& obstacle) {
  impl_->requireNewName(obstacle.name, "addObstacle");
  const std::string owner = "obstacle '" + obstacle.name + "'";
  require(impl_->obstacles.size() < static_cast<size_t>(kMaxObstacles),
          "addObstacle: " + owner + " would be obstacle " + std::to_string(impl_->obstacles.size() + 1) +
              "; expected at most " + std::to_string(kMaxObstacles) +
              " obstacles in a collision world (every query tests each one; merge small obstacles into larger "
              "boxes)");
  ShapeGeometry geometry = detail::makeShapeGeometry(obstacle.shape, owner, "");
  detail::checkRigidPose(obstacle.pose, owner + " pose");
  impl_->obstacles.push_back(obstacle);
  impl_->obstacle_geometry.push_back(std::move(geometry));
  impl_->addBody(obstacle.name, Impl::Kind::Obstacle);  // obstacles come last: no other body moves
  impl_->invalidate();
}

void CollisionWorld::removeObstacle(const std::string& name) {
  auto& obstacles = impl_->obstacles;
  const auto it = std::find_if(obstacles.begin(), obstacles.end(), [&](const Obstacle& o) { return o.name == name; });
  if (it == obstacles.end()) {
    std::vector<std::string> names;
    for (const auto& o : obstacles) names.push_back(o.name);
    throw std::invalid_argument("removeObstacle: unknown obstacle '" + name +
                                "'; obstacles are: " + (names.empty() ? std::string("(none)") : joinNames(names)));
  }
  impl_->obstacle_geometry.erase(impl_->obstacle_geometry.begin() + (it - obstacles.begin()));
  obstacles.erase(it);
  impl_->forgetAllowed(name);
  impl_->registerBodies();
  impl_->invalidate();
}

void CollisionWorld::clearObstacles() {
  for (const auto& o : impl_->obstacles) impl_->forgetAllowed(o.name);
  impl_->obstacles.clear();
  impl_->obstacle_geometry.clear();
  impl_->registerBodies();
  impl_->invalidate();
}

std::vector<Obstacle> CollisionWorld::obstacles() const { return impl_->obstacles; }

void CollisionWorld::attach(const AttachedObject& object) {
  impl_->requireNewName(object.name, "attach");
  const std::string owner = "attached object '" + object.name + "'";
  require(!object.shapes.empty(), owner + ": expected at least one shape, got none");
  std::vector<ShapeGeometry> geometry;
  for (size_t k = 0; k < object.shapes.size(); ++k) {
    geometry.push_back(detail::makeShapeGeometry(object.shapes[k], owner + " shape " + std::to_string(k), ""));
  }
  for (const auto& link : object.touch_links) {
    const auto it = impl_->body_index.find(link);
    if (it == impl_->body_index.end() || !impl_->isLink(it->second)) {
      std::vector<std::string> links;
      for (const auto& l : impl_->robot.links()) links.push_back(l.name);
      throw std::invalid_argument(owner + ": touch link '" + link + "' is not a link of robot '" + impl_->robot.name() +
                                  "'; links are: " + joinNames(links));
    }
  }
  impl_->attached.push_back(object);
  impl_->attached_geometry.push_back(std::move(geometry));
  for (const auto& link : object.touch_links) impl_->allowed.insert(canonical(object.name, link));
  impl_->registerBodies();
  impl_->invalidate();
}

void CollisionWorld::detach(const std::string& name) {
  auto& attached = impl_->attached;
  const auto it =
      std::find_if(attached.begin(), attached.end(), [&](const AttachedObject& a) { return a.name == name; });
  if (it == attached.end()) {
    std::vector<std::string> names;
    for (const auto& a : attached) names.push_back(a.name);
    throw std::invalid_argument("detach: unknown attached object '" + name + "'; attached objects are: " +
                                (names.empty() ? std::string("(none)") : joinNames(names)));
  }
  impl_->attached_geometry.erase(impl_->attached_geometry.begin() + (it - attached.begin()));
  attached.erase(it);
  impl_->forgetAllowed(name);
  impl_->registerBodies();
  impl_->invalidate();
}

void CollisionWorld::detachAll() {
  for (const auto& a : impl_->attached) impl_->forgetAllowed(a.name);
  impl_->attached.clear();
  impl_->attached_geometry.clear();
  impl_->registerBodies();
  impl_->invalidate();
}

std::vector<AttachedObject> CollisionWorld::attachedObjects() const { return impl_->attached; }

std::vector<std::string> CollisionWorld::bodyNames() const { return impl_->body_names; }

// --- allowed-collision matrix ------------------------------------------------------------------

void CollisionWorld::allowCollision(const std::string& a, const std::string& b) {
  impl_->bodyOf(a, "allowCollision");
  impl_->bodyOf(b, "allowCollision");
  require(a != b, "allowCollision: expected two different names, got '" + a + "' twice");
  impl_->allowed.insert(canonical(a, b));
  impl_->invalidate();
}

void CollisionWorld::disallowCollision(const std::string& a, const std::string& b) {
  impl_->bodyOf(a, "disallowCollision");
  impl_->bodyOf(b, "disallowCollision");
  require(a != b, "disallowCollision: expected two different names, got '" + a + "' twice");
  impl_->allowed.erase(canonical(a, b));
  impl_->invalidate();
}

bool CollisionWorld::isCollisionAllowed(const std::string& a, const std::string& b) const {
  impl_->bodyOf(a, "isCollisionAllowed");
  impl_->bodyOf(b, "isCollisionAllowed");
  require(a != b, "isCollisionAllowed: expected two different names, got '" + a + "' twice");
  return impl_->allowed.count(canonical(a, b)) != 0;
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::allowDefaultCollisions(const Eigen::VectorXd& q) {
  impl_->robot.checkConfiguration(q, "allowDefaultCollisions: q");
  std::vector<NamePair> pairs;
  for (const Contact& c : contacts(q)) {
    if (!impl_->isLink(impl_->body_index.at(c.first))) continue;
    if (!impl_->isLink(impl_->body_index.at(c.second))) continue;
    pairs.emplace_back(c.first, c.second);
    impl_->allowed.insert(canonical(c.first, c.second));
  }
  impl_->invalidate();
  return pairs;
}

SelfCollisionReport CollisionWorld::computeNeverCollidingPairs(int samples, std::uint64_t seed) {
  require(samples >= 0 && samples <= kMaxSelfCollisionSamples, "computeNeverCollidingPairs: expected samples 0 to " +
                                                                   std::to_string(kMaxSelfCollisionSamples) +
                                                                   ", got " + std::to_string(samples));
  Impl& w = *impl_;
  w.ready();
  SelfCollisionReport report;
  report.samples = samples;
  if (samples == 0) return report;

  // Candidate link pairs: the disallowed body checks between two links.
  std::vector<const BodyCheck*> candidates;
  for (const BodyCheck& check : w.moving_checks) {
    if (w.isLink(w.moving_bodies[check.a].body) && w.isLink(w.moving_bodies[check.b].body))
      candidates.push_back(&check);
  }
  std::vector<int> hits(candidates.size(), 0);
  std::mt19937_64 rng(seed);
  const Eigen::VectorXd lo = w.robot.lowerLimits(), hi = w.robot.upperLimits();
  Eigen::VectorXd q(w.robot.dof());
  detail::Scratch& s = detail::threadScratch();
  detail::Counters c;
  for (int k = 0; k < samples; ++k) {
    // 53 random bits per joint: the same samples on every platform (std distributions may differ).
    for (int i = 0; i < q.size(); ++i) q[i] = lo[i] + static_cast<double>(rng() >> 11) * 0x1.0p-53 * (hi[i] - lo[i]);
    w.placeMoving(q, s);
    for (size_t i = 0; i < candidates.size(); ++i) hits[i] += w.movingCheckTouches(*candidates[i], s, c) ? 1 : 0;
  }
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (hits[i] != 0 && hits[i] != samples) continue;
    const NamePair names{w.body_names[w.moving_bodies[candidates[i]->a].body],
                         w.body_names[w.moving_bodies[candidates[i]->b].body]};
    (hits[i] == 0 ? report.never_colliding : report.always_colliding).push_back(names);
    w.allowed.insert(canonical(names.first, names.second));
  }
  w.invalidate();
  return report;
}

}  // namespace cmaplan
