// CollisionWorld's const queries: validity, contacts, clearance, motion checks.

#include <algorithm>
#include <cmath>
#include <limits>

#include "cmaplan/collision/segment.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"
#include "collision/world_impl.hpp"

namespace cmaplan {
namespace detail {
namespace {

const fcl::CollisionRequestd& collisionRequest() {
  static const fcl::CollisionRequestd request;  // one contact, no contact points: a yes/no query
  return request;
}

const fcl::CollisionRequestd& penetrationRequest() {
  static const fcl::CollisionRequestd request(1, true);  // one contact with its penetration depth
  return request;
}

const fcl::DistanceRequestd& distanceRequest() {
  static const fcl::DistanceRequestd request = [] {
    fcl::DistanceRequestd r;
    r.distance_tolerance = 1e-8;  // GJK on curved shapes stops ~2e-5 m short at the default 1e-6
    return r;
  }();
  return request;
}

}  // namespace

Scratch& threadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

namespace {

/// Whether a sphere primitive touches another primitive: the exact distance from its centre (as
/// FCL's own sphere tests compute it), without FCL's dispatch.
bool sphereTouches(const WorldShape& sphere, double radius, const WorldShape& other, const ShapeGeometry& g) {
  const Eigen::Vector3d d = other.rotation.transpose() * (sphere.position - other.position);
  double gap = 0;  // the distance from the sphere's centre to the other shape
  switch (g.type) {
    case CollisionShape::Type::Box:
      gap = (d.cwiseAbs() - 0.5 * g.size).cwiseMax(0.0).norm();
      break;
    case CollisionShape::Type::Cylinder: {
      // std::hypot is exact to the last bit and several times slower than the square root.
      const double radial = std::max(std::sqrt(d.x() * d.x() + d.y() * d.y()) - g.size[0], 0.0);
      const double axial = std::max(std::abs(d.z()) - 0.5 * g.size[1], 0.0);
      gap = std::sqrt(radial * radial + axial * axial);
      break;
    }
    default:
      gap = std::max(d.norm() - g.size[0], 0.0);
  }
  return gap <= radius;
}

/// Whether one of the spheres inscribed in `a` (ShapeGeometry::inner_centres) touches `b`: a
/// contact proved without FCL.
bool innerSpheresTouch(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb) {
  WorldShape sphere;
  for (const Eigen::Vector3d& centre : ga.inner_centres) {
    sphere.position.noalias() = a.rotation * centre;
    sphere.position += a.position;
    if (sphereTouches(sphere, ga.inner_radius, b, gb)) return true;
  }
  return false;
}

}  // namespace

Decided decideByBounds(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb,
                       Counters& c) {
  if (!boxesOverlap(a, b)) {
    ++c.culled;
    return Decided::Apart;
  }
  if (ga.type == CollisionShape::Type::Sphere || gb.type == CollisionShape::Type::Sphere) {
    ++c.culled;  // decided without FCL
    const bool touch = ga.type == CollisionShape::Type::Sphere ? sphereTouches(a, ga.size[0], b, gb)
                                                               : sphereTouches(b, gb.size[0], a, ga);
    return touch ? Decided::Touching : Decided::Apart;
  }
  // Bounding spheres apart: no contact. Inscribed spheres overlapping: contact, FCL not needed.
  const double d2 = (a.position - b.position).squaredNorm();
  const double outer = ga.outer_radius + gb.outer_radius, inner = ga.inner_radius + gb.inner_radius;
  if (d2 > outer * outer || d2 < inner * inner) {
    ++c.culled;
    return d2 < inner * inner ? Decided::Touching : Decided::Apart;
  }
  if (innerSpheresTouch(a, ga, b, gb) || innerSpheresTouch(b, gb, a, ga)) {
    ++c.culled;
    return Decided::Touching;
  }
  return Decided::Open;
}

bool fclTouch(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb, Counters& c) {
  ++c.narrow;
  fcl::CollisionResultd result;
  fcl::collide(ga.fcl.get(), a.pose(), gb.fcl.get(), b.pose(), collisionRequest(), result);
  return result.isCollision();
}

// FCL's own signed distance (libccd EPA) is not used: on cylinders it can take milliseconds.
double shapesDistance(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b, const ShapeGeometry& gb,
                      Counters& c) {
  ++c.narrow;
  fcl::DistanceResultd distance;
  fcl::distance(ga.fcl.get(), a.pose(), gb.fcl.get(), b.pose(), distanceRequest(), distance);
  if (distance.min_distance > 1e-6) return distance.min_distance;
  // Intersecting (FCL reports -1) or within a micron: the collision test decides the sign.
  ++c.narrow;
  fcl::CollisionResultd contact;
  fcl::collide(ga.fcl.get(), a.pose(), gb.fcl.get(), b.pose(), penetrationRequest(), contact);
  if (!contact.isCollision()) return std::max(distance.min_distance, 0.0);
  return std::min(-contact.getContact(0).penetration_depth, 0.0);
}

}  // namespace detail

using detail::BodyCheck;
using detail::Counters;
using detail::Scratch;

void CollisionWorld::Impl::placeMoving(const Eigen::VectorXd& q, Scratch& s) const {
  robot.chainFrames(q, s.frames);
  s.shapes.resize(moving.size());
  s.bodies.resize(moving_bodies.size());
  s.forget(moving_bodies.size(), static_cast<size_t>(spheres.size()));
  s.robot.lo.setConstant(std::numeric_limits<double>::infinity());
  s.robot.hi.setConstant(-std::numeric_limits<double>::infinity());
  for (size_t b = 0; b < moving_bodies.size(); ++b) {
    const detail::MovingBody& body = moving_bodies[b];
    const Pose& frame = s.frames[body.frame];
    const Eigen::Vector3d centre = frame.linear() * body.centre + frame.translation();
    const Eigen::Vector3d half = frame.linear().cwiseAbs() * body.half;
    s.bodies[b] = {centre - half, centre + half};
    s.robot.lo = s.robot.lo.cwiseMin(s.bodies[b].lo);
    s.robot.hi = s.robot.hi.cwiseMax(s.bodies[b].hi);
  }
}

const detail::WorldShape* CollisionWorld::Impl::shapesOf(int b, Scratch& s) const {
  const detail::MovingBody& body = moving_bodies[b];
  if (!s.placed[b]) {
    const Pose& frame = s.frames[body.frame];
    for (int i = body.begin; i < body.end; ++i) {
      detail::placeShape(moving[i].geometry, frame.linear(), frame.translation(), moving[i].rotation,
                         moving[i].position, s.shapes[i]);
    }
    s.placed[b] = 1;
  }
  return s.shapes.data() + body.begin;
}

bool CollisionWorld::Impl::placeSpheresOf(int b, Scratch& s) const {
  const detail::SphereRun& run = sphere_runs[b];
  if (!run.usable) return false;
  if (!s.spheres_placed[b]) {
    detail::placeSpheres(s.frames[moving_bodies[b].frame], spheres, run.begin, run.padded, s.sx.data() + run.begin,
                         s.sy.data() + run.begin, s.sz.data() + run.begin);
    s.spheres_placed[b] = 1;
  }
  return true;
}

bool CollisionWorld::Impl::spheresApart(int b, int i, int f, Scratch& s, Counters& c) const {
  if (!placeSpheresOf(b, s)) return false;
  const detail::SphereRun& run = shape_runs[i];
  const bool apart = !detail::spheresTouchPrimitive(s.sx.data() + run.begin, s.sy.data() + run.begin,
                                                    s.sz.data() + run.begin, spheres.r.data() + run.begin, run.count,
                                                    fixed_primitives[f], /*exact_count=*/true);
  if (apart) ++c.spheres;
  return apart;
}

bool CollisionWorld::Impl::bodySpheresApart(int b, int f, Scratch& s, Counters& c) const {
  // One sphere at a time, a body's spheres cost more than the shape tests they would spare.
  if (activeInstructionSet() == InstructionSet::Scalar || !placeSpheresOf(b, s)) return false;
  const detail::SphereRun& run = sphere_runs[b];
  const bool apart =
      !detail::spheresTouchPrimitive(s.sx.data() + run.begin, s.sy.data() + run.begin, s.sz.data() + run.begin,
                                     spheres.r.data() + run.begin, run.padded, fixed_primitives[f]);
  if (apart) ++c.spheres;
  return apart;
}

bool CollisionWorld::Impl::spheresApart(int a, int i, int b, int j, Scratch& s, Counters& c) const {
  if (!placeSpheresOf(a, s) || !placeSpheresOf(b, s)) return false;
  const detail::SphereRun &ri = shape_runs[i], &rj = shape_runs[j];
  const bool apart = !detail::spheresTouchSpheres(
      s.sx.data() + ri.begin, s.sy.data() + ri.begin, s.sz.data() + ri.begin, spheres.r.data() + ri.begin, ri.count,
      s.sx.data() + rj.begin, s.sy.data() + rj.begin, s.sz.data() + rj.begin, spheres.r.data() + rj.begin, rj.count,
      /*exact_count=*/true);
  if (apart) ++c.spheres;
  return apart;
}

bool CollisionWorld::Impl::fixedGroupReaches(const detail::FixedGroup& group, const Scratch& s, Counters& c) const {
  const detail::FixedShape& f = fixed[group.fixed];
  if (detail::boundsOverlap(s.robot, f.world.lo, f.world.hi)) return true;
  ++c.culled;
  return false;
}

bool CollisionWorld::Impl::fixedCheckTouches(const BodyCheck& check, Scratch& s, Counters& c) const {
  const detail::FixedShape& f = fixed[check.b];
  if (!detail::boundsOverlap(s.bodies[check.a], f.world.lo, f.world.hi)) {
    ++c.culled;
    return false;
  }
  if (bodySpheresApart(check.a, check.b, s, c)) return false;
  const detail::MovingBody& body = moving_bodies[check.a];
  const detail::WorldShape* shapes = shapesOf(check.a, s);
  for (int i = body.begin; i < body.end; ++i) {
    const detail::WorldShape& shape = shapes[i - body.begin];
    const detail::Decided d = detail::decideByBounds(shape, moving[i].geometry, f.world, f.geometry, c);
    if (d == detail::Decided::Touching) return true;
    if (d == detail::Decided::Apart || spheresApart(check.a, i, check.b, s, c)) continue;
    if (detail::fclTouch(shape, moving[i].geometry, f.world, f.geometry, c)) return true;
  }
  return false;
}

bool CollisionWorld::Impl::movingCheckTouches(const BodyCheck& check, Scratch& s, Counters& c) const {
  const detail::Bounds& bounds_b = s.bodies[check.b];
  if (!detail::boundsOverlap(s.bodies[check.a], bounds_b.lo, bounds_b.hi)) {
    ++c.culled;
    return false;
  }
  const detail::MovingBody &a = moving_bodies[check.a], &b = moving_bodies[check.b];
  const detail::WorldShape* shapes_a = shapesOf(check.a, s);
  const detail::WorldShape* shapes_b = shapesOf(check.b, s);
  for (int i = a.begin; i < a.end; ++i) {
    for (int j = b.begin; j < b.end; ++j) {
      const detail::WorldShape &si = shapes_a[i - a.begin], &sj = shapes_b[j - b.begin];
      const detail::Decided d = detail::decideByBounds(si, moving[i].geometry, sj, moving[j].geometry, c);
      if (d == detail::Decided::Touching) return true;
      if (d == detail::Decided::Apart || spheresApart(check.a, i, check.b, j, s, c)) continue;
      if (detail::fclTouch(si, moving[i].geometry, sj, moving[j].geometry, c)) return true;
    }
  }
  return false;
}

// Obstacles first: in clutter they are the likelier contacts, and the first contact ends the query.
bool CollisionWorld::Impl::collides(const Eigen::VectorXd& q, Counters& c) const {
  Scratch& s = detail::threadScratch();
  ++c.states;
  placeMoving(q, s);
  for (const detail::FixedGroup& group : fixed_groups) {
    if (!fixedGroupReaches(group, s, c)) continue;
    for (int k = group.begin; k < group.end; ++k) {
      if (fixedCheckTouches(fixed_checks[k], s, c)) return true;
    }
  }
  for (const BodyCheck& check : moving_checks) {
    if (movingCheckTouches(check, s, c)) return true;
  }
  return false;
}

unsigned CollisionWorld::Impl::validMask(const Eigen::VectorXd* const* qs, int n, Counters& c) const {
  const double* within[detail::kMaxBatch];  // the configurations within the joint limits
  int index[detail::kMaxBatch];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (!robot.withinLimits(*qs[i])) continue;
    within[m] = qs[i]->data();
    index[m++] = i;
  }
  unsigned valid = 0;
  if (!batch.usable || m == 0 || detail::batchWidth() == 1) {
    for (int k = 0; k < m; ++k) valid |= collides(*qs[index[k]], c) ? 0u : 1u << index[k];
    return valid;
  }
  const detail::BatchWorld world{batch_fixed.data(),      static_cast<int>(fixed_checks.size()),
                                 batch_moving.data(),     static_cast<int>(moving_checks.size()),
                                 fixed_primitives.data(), &spheres};
  const detail::BatchVerdict v = detail::checkBatch(batch, world, within, m);
  const int fixed_count = static_cast<int>(fixed_checks.size());
  for (int k = 0; k < m; ++k) {
    const unsigned bit = 1u << k;
    ++c.states;
    if (v.colliding & bit) {
      ++c.batched;
      continue;
    }
    if (!(v.undecided & bit)) {
      ++c.batched;
      valid |= 1u << index[k];
      continue;
    }
    // Every other pair's spheres showed it apart: the exact test of the pairs left open decides.
    Scratch& s = detail::threadScratch();
    placeMoving(*qs[index[k]], s);
    bool hit = false;
    for (int e = 0; !hit && e < v.count; ++e) {
      if (!(v.lanes[e] & bit)) continue;
      const int pair = v.pairs[e];
      hit = pair < fixed_count ? fixedCheckTouches(fixed_checks[pair], s, c)
                               : movingCheckTouches(moving_checks[pair - fixed_count], s, c);
    }
    if (!hit) valid |= 1u << index[k];
  }
  return valid;
}

void CollisionWorld::Impl::record(const Counters& c) const {
  if (c.batched) stats.batched.fetch_add(c.batched, std::memory_order_relaxed);
  if (c.states) stats.states.fetch_add(c.states, std::memory_order_relaxed);
  if (c.narrow) stats.narrow.fetch_add(c.narrow, std::memory_order_relaxed);
  if (c.culled) stats.culled.fetch_add(c.culled, std::memory_order_relaxed);
  if (c.spheres) stats.spheres.fetch_add(c.spheres, std::memory_order_relaxed);
}

bool CollisionWorld::isValid(const Eigen::VectorXd& q) const {
  impl_->robot.checkConfiguration(q, "isValid: q");
  const Impl& w = impl_->ready();
  Counters c;
  const bool ok = w.valid(q, c);
  w.record(c);
  return ok;
}

bool CollisionWorld::attachedClear(const Pose& tool_pose) const { return endClear(tool_pose, false, nullptr); }

bool CollisionWorld::handClear(const Pose& tool_pose) const { return endClear(tool_pose, true, nullptr); }

std::vector<Contact> CollisionWorld::handContacts(const Pose& tool_pose) const {
  std::vector<Contact> met;
  endClear(tool_pose, true, &met);
  return met;
}

bool CollisionWorld::endClear(const Pose& tool_pose, bool with_links, std::vector<Contact>* met) const {
  require(tool_pose.matrix().allFinite(), std::string(met != nullptr ? "handContacts"
                                                      : with_links   ? "handClear"
                                                                     : "attachedClear") +
                                              ": expected a finite tool pose");
  const Impl& w = impl_->ready();
  Scratch& s = detail::threadScratch();
  Counters c;
  ++c.states;
  // Attached objects ride on the last chain frame, the tool frame's place on the tip link before it.
  const int last = w.robot.dof();
  s.frames.resize(static_cast<size_t>(last) + 1);
  s.frames[last] = tool_pose * (w.robot.tipOffset() * w.robot.options().tool).inverse();
  s.shapes.resize(w.moving.size());
  s.bodies.resize(w.moving_bodies.size());
  s.forget(w.moving_bodies.size(), static_cast<size_t>(w.spheres.size()));
  bool clear = true;
  for (const BodyCheck& check : w.fixed_checks) {
    const detail::MovingBody& body = w.moving_bodies[check.a];
    if (body.body < w.linkCount() && (!with_links || body.frame != last)) continue;
    const Pose& frame = s.frames[last];
    const Eigen::Vector3d centre = frame.linear() * body.centre + frame.translation();
    const Eigen::Vector3d half = frame.linear().cwiseAbs() * body.half;
    s.bodies[check.a] = {centre - half, centre + half};
    if (w.fixedCheckTouches(check, s, c)) {
      clear = false;
      if (met == nullptr) break;
      const Contact pair{w.body_names[body.body], w.body_names[w.fixed[check.b].body]};
      if (std::find(met->begin(), met->end(), pair) == met->end())
        met->push_back(pair);  // an obstacle of several shapes
    }
  }
  w.record(c);
  return clear;
}

bool CollisionWorld::inCollision(const Eigen::VectorXd& q) const {
  impl_->robot.checkConfiguration(q, "inCollision: q");
  const Impl& w = impl_->ready();
  Counters c;
  const bool hit = w.collides(q, c);
  w.record(c);
  return hit;
}

std::vector<Contact> CollisionWorld::contacts(const Eigen::VectorXd& q) const {
  impl_->robot.checkConfiguration(q, "contacts: q");
  const Impl& w = impl_->ready();
  Scratch& s = detail::threadScratch();
  Counters c;
  ++c.states;
  w.placeMoving(q, s);
  std::vector<Contact> out;
  for (const detail::FixedGroup& group : w.fixed_groups) {
    if (!w.fixedGroupReaches(group, s, c)) continue;
    for (int k = group.begin; k < group.end; ++k) {
      const BodyCheck& check = w.fixed_checks[k];
      if (w.fixedCheckTouches(check, s, c)) {
        out.push_back({w.body_names[w.moving_bodies[check.a].body], w.body_names[w.fixed[check.b].body]});
      }
    }
  }
  for (const BodyCheck& check : w.moving_checks) {
    if (w.movingCheckTouches(check, s, c)) {
      out.push_back({w.body_names[w.moving_bodies[check.a].body], w.body_names[w.moving_bodies[check.b].body]});
    }
  }
  w.record(c);
  return out;
}

double CollisionWorld::clearance(const Eigen::VectorXd& q) const {
  impl_->robot.checkConfiguration(q, "clearance: q");
  const Impl& w = impl_->ready();
  Scratch& s = detail::threadScratch();
  Counters c;
  ++c.states;
  w.placeMoving(q, s);
  // Branch and bound over body pairs, then shape pairs: visit by increasing lower bound and stop
  // once no bound can beat the best distance found.
  struct Candidate {
    double bound;
    bool fixed;
    const BodyCheck* check;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(w.fixed_checks.size() + w.moving_checks.size() + w.rigid_checks.size());
  for (const BodyCheck& check : w.fixed_checks) {
    const auto& a = s.bodies[check.a];
    const auto& f = w.fixed[check.b].world;
    candidates.push_back({detail::boxDistanceLowerBound(a.lo, a.hi, f.lo, f.hi), true, &check});
  }
  for (const auto* checks : {&w.moving_checks, &w.rigid_checks}) {
    for (const BodyCheck& check : *checks) {
      const auto &a = s.bodies[check.a], &b = s.bodies[check.b];
      candidates.push_back({detail::boxDistanceLowerBound(a.lo, a.hi, b.lo, b.hi), false, &check});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& x, const Candidate& y) { return x.bound < y.bound; });
  double best = std::numeric_limits<double>::infinity();
  auto visit = [&](const detail::WorldShape& a, const detail::ShapeGeometry& ga, const detail::WorldShape& b,
                   const detail::ShapeGeometry& gb) {
    if (detail::distanceLowerBound(a, ga, b, gb) >= best) {
      ++c.culled;
      return;
    }
    best = std::min(best, detail::shapesDistance(a, ga, b, gb, c));
  };
  for (const Candidate& cand : candidates) {
    if (cand.bound >= best) break;
    const detail::MovingBody& a = w.moving_bodies[cand.check->a];
    const detail::WorldShape* shapes_a = w.shapesOf(cand.check->a, s);
    if (cand.fixed) {
      const detail::FixedShape& f = w.fixed[cand.check->b];
      for (int i = a.begin; i < a.end; ++i) visit(shapes_a[i - a.begin], w.moving[i].geometry, f.world, f.geometry);
    } else {
      const detail::MovingBody& b = w.moving_bodies[cand.check->b];
      const detail::WorldShape* shapes_b = w.shapesOf(cand.check->b, s);
      for (int i = a.begin; i < a.end; ++i) {
        for (int j = b.begin; j < b.end; ++j) {
          visit(shapes_a[i - a.begin], w.moving[i].geometry, shapes_b[j - b.begin], w.moving[j].geometry);
        }
      }
    }
  }
  w.record(c);
  return best;
}

namespace {

/// Steps of bisection's order that a thread keeps room for between motion checks.
constexpr size_t kKeptSegmentSteps = 1 << 16;

/// Per-thread buffers of the segment checks: a batch of configurations, and bisection's order.
struct SegmentScratch {
  Eigen::VectorXd qs[detail::kMaxBatch];
  const Eigen::VectorXd* batch[detail::kMaxBatch];
  std::vector<long> order;
  std::vector<std::pair<long, long>> intervals;

  SegmentScratch() {
    for (int k = 0; k < detail::kMaxBatch; ++k) batch[k] = &qs[k];
  }
};

SegmentScratch& segmentScratch() {
  thread_local SegmentScratch scratch;
  return scratch;
}

}  // namespace

Eigen::Matrix<bool, Eigen::Dynamic, 1> CollisionWorld::areValid(const Eigen::MatrixXd& qs) const {
  const Impl& w = impl_->ready();
  require(qs.rows() == w.robot.dof(), "areValid: expected one configuration of " + std::to_string(w.robot.dof()) +
                                          " joint values per column, got " + std::to_string(qs.rows()) + " rows");
  require(qs.allFinite(), "areValid: expected finite joint values");
  Eigen::Matrix<bool, Eigen::Dynamic, 1> out(qs.cols());
  std::vector<Eigen::VectorXd> columns(static_cast<size_t>(std::min<Eigen::Index>(qs.cols(), detail::kMaxBatch)));
  const Eigen::VectorXd* batch[detail::kMaxBatch];
  Counters c;
  for (Eigen::Index begin = 0; begin < qs.cols(); begin += detail::kMaxBatch) {
    const int n = static_cast<int>(std::min<Eigen::Index>(detail::kMaxBatch, qs.cols() - begin));
    for (int k = 0; k < n; ++k) {
      columns[k] = qs.col(begin + k);
      batch[k] = &columns[k];
    }
    const unsigned valid = w.validMask(batch, n, c);
    for (int k = 0; k < n; ++k) out[begin + k] = (valid >> k) & 1u;
  }
  w.record(c);
  return out;
}

long CollisionWorld::firstInvalidStep(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, long steps, long first,
                                      long last) const {
  const Impl& w = impl_->ready();
  w.robot.checkConfiguration(q0, "firstInvalidStep: q0");
  w.robot.checkConfiguration(q1, "firstInvalidStep: q1");
  require(steps >= 1 && first >= 0, "firstInvalidStep: expected steps >= 1 and first >= 0, got steps " +
                                        std::to_string(steps) + " and first " + std::to_string(first));
  const long end = last < 0 ? steps : std::min(last, steps);
  const int width = detail::batchWidth();
  SegmentScratch& s = segmentScratch();
  Counters c;
  long found = -1;
  for (long i = first; found < 0 && i <= end; i += width) {
    const int n = static_cast<int>(std::min<long>(width, end - i + 1));
    for (int k = 0; k < n; ++k) segmentPoint(q0, q1, i + k, steps, s.qs[k]);
    const unsigned invalid = ~w.validMask(s.batch, n, c) & ((1u << n) - 1u);
    if (invalid) found = i + __builtin_ctz(invalid);
  }
  w.record(c);
  return found;
}

bool CollisionWorld::isMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution) const {
  const Impl& w = impl_->ready();
  w.robot.checkConfiguration(q0, "isMotionValid: q0");
  w.robot.checkConfiguration(q1, "isMotionValid: q1");
  require(std::isfinite(resolution) && resolution > 0,
          "isMotionValid: expected a finite resolution > 0 [rad], got " + std::to_string(resolution));
  require(segmentStepsNeeded(q0, q1, resolution) <= kMaxSegmentSteps,
          "isMotionValid: resolution " + std::to_string(resolution) +
              " needs more than 1e7 steps for this segment; expected a coarser resolution");
  const long steps = segmentSteps(q0, q1, resolution);
  // The steps in bisection order (both ends, then the midpoints of ever smaller intervals: a blocked
  // segment usually fails within its first few), checked a batch at a time.
  SegmentScratch& s = segmentScratch();
  std::vector<long>& order = s.order;
  std::vector<std::pair<long, long>>& intervals = s.intervals;
  order.assign({0, steps});
  intervals.assign({{0, steps}});
  for (size_t head = 0; head < intervals.size(); ++head) {
    const auto [lo, hi] = intervals[head];
    if (hi - lo < 2) continue;
    const long mid = lo + (hi - lo) / 2;
    order.push_back(mid);
    intervals.emplace_back(lo, mid);
    intervals.emplace_back(mid, hi);
  }
  const int width = detail::batchWidth();
  Counters c;
  bool ok = true;
  for (size_t i = 0; ok && i < order.size(); i += width) {
    const int n = static_cast<int>(std::min<size_t>(width, order.size() - i));
    for (int k = 0; k < n; ++k) segmentPoint(q0, q1, order[i + k], steps, s.qs[k]);
    ok = w.validMask(s.batch, n, c) == (1u << n) - 1u;
  }
  if (order.capacity() > kKeptSegmentSteps) {  // a long segment's lists are not kept for the next
    std::vector<long>().swap(order);
    std::vector<std::pair<long, long>>().swap(intervals);
  }
  w.record(c);
  return ok;
}

CheckStats CollisionWorld::stats() const {
  CheckStats out;
  out.states = impl_->stats.states.load(std::memory_order_relaxed);
  out.narrow_phase = impl_->stats.narrow.load(std::memory_order_relaxed);
  out.bound_culled = impl_->stats.culled.load(std::memory_order_relaxed);
  out.sphere_culled = impl_->stats.spheres.load(std::memory_order_relaxed);
  out.batch_decided = impl_->stats.batched.load(std::memory_order_relaxed);
  return out;
}

void CollisionWorld::resetStats() {
  impl_->stats.states = 0;
  impl_->stats.narrow = 0;
  impl_->stats.culled = 0;
  impl_->stats.spheres = 0;
  impl_->stats.batched = 0;
}

}  // namespace cmaplan
