#pragma once
// Private: one collision primitive as FCL geometry plus the bounds that cull pairs before FCL.

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan::detail {

static_assert(std::is_same_v<fcl::Transform3d, Pose>, "FCL transforms and cmaplan poses share one type");

/// An immutable primitive, shared by every thread (FCL only reads it during a query).
struct ShapeGeometry {
  std::shared_ptr<const fcl::CollisionGeometryd> fcl;
  CollisionShape::Type type = CollisionShape::Type::Sphere;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< as in CollisionShape
  double outer_radius = 0;                         ///< bounding sphere about the shape frame's origin
  double inner_radius = 0;                         ///< inscribed sphere about the same point
  /// Centres (shape frame) of spheres of radius inner_radius inscribed along the shape's long axes,
  /// the first at the origin: any of them touching another shape proves a contact.
  std::vector<Eigen::Vector3d> inner_centres;
};

/// Checks a primitive (type, finite positive sizes, a rigid origin) and builds its geometry.
/// `owner` names what carries it (e.g. "link 'panda_hand'") for the error messages; `mesh_hint`
/// is appended when the shape is a mesh.
ShapeGeometry makeShapeGeometry(const CollisionShape& shape, const std::string& owner, const std::string& mesh_hint);

/// Throws unless `pose` is finite with an orthonormal, right-handed rotation block.
void checkRigidPose(const Pose& pose, const std::string& what);

/// A shape in the world for one query: its rotation, position and axis-aligned bounds. Kept
/// apart rather than as a 4x4 Pose so that placing a shape is two small fixed-size products.
struct WorldShape {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();

  Pose pose() const {
    Pose p;
    p.linear() = rotation;
    p.translation() = position;
    return p;
  }
};

/// Half extents of the world AABB of `g` rotated by `r` (tight for boxes, cylinders, spheres).
inline Eigen::Vector3d halfExtents(const ShapeGeometry& g, const Eigen::Matrix3d& r) {
  switch (g.type) {
    case CollisionShape::Type::Box:
      return r.cwiseAbs() * (0.5 * g.size);
    case CollisionShape::Type::Cylinder: {
      // The cylinder's axis is the frame's z; a disc of radius r spans r*sqrt(1 - a_i^2) along axis i.
      const Eigen::Vector3d a = r.col(2);
      const double radius = g.size[0], half = 0.5 * g.size[1];
      Eigen::Vector3d e;
      for (int i = 0; i < 3; ++i) e[i] = std::abs(a[i]) * half + radius * std::sqrt(std::max(0.0, 1.0 - a[i] * a[i]));
      return e;
    }
    default:
      return Eigen::Vector3d::Constant(g.size[0]);
  }
}

/// Places `g` at frame (r_frame, t_frame) times its local (r_local, t_local) and bounds it.
inline void placeShape(const ShapeGeometry& g, const Eigen::Matrix3d& r_frame, const Eigen::Vector3d& t_frame,
                       const Eigen::Matrix3d& r_local, const Eigen::Vector3d& t_local, WorldShape& out) {
  out.rotation.noalias() = r_frame * r_local;
  out.position.noalias() = r_frame * t_local;
  out.position += t_frame;
  const Eigen::Vector3d e = halfExtents(g, out.rotation);
  out.lo = out.position - e;
  out.hi = out.position + e;
}

inline void placeShape(const ShapeGeometry& g, const Pose& pose, WorldShape& out) {
  placeShape(g, pose.linear(), pose.translation(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), out);
}

inline bool boxesOverlap(const WorldShape& a, const WorldShape& b) {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

/// A lower bound on the signed distance (negative: penetration depth) of anything inside two
/// axis-aligned boxes: moving one so that the boxes separate also separates their contents.
inline double boxDistanceLowerBound(const Eigen::Vector3d& lo_a, const Eigen::Vector3d& hi_a,
                                    const Eigen::Vector3d& lo_b, const Eigen::Vector3d& hi_b) {
  const Eigen::Vector3d overlap = hi_a.cwiseMin(hi_b) - lo_a.cwiseMax(lo_b);  // < 0: a gap on that axis
  return overlap.minCoeff() < 0 ? (-overlap).cwiseMax(0.0).norm() : -overlap.minCoeff();
}

/// A lower bound on the signed distance of two shapes from their AABBs and bounding spheres.
inline double distanceLowerBound(const WorldShape& a, const ShapeGeometry& ga, const WorldShape& b,
                                 const ShapeGeometry& gb) {
  const double spheres = (a.position - b.position).norm() - ga.outer_radius - gb.outer_radius;
  return std::max(boxDistanceLowerBound(a.lo, a.hi, b.lo, b.hi), spheres);
}

}  // namespace cmaplan::detail
