#include "collision/shape_geometry.hpp"

#include <cmath>
#include <sstream>

#include "cmaplan/errors.hpp"

namespace cmaplan::detail {
namespace {

std::string formatSize(const Eigen::Vector3d& v, int n) {
  std::ostringstream os;
  os << "(";
  for (int i = 0; i < n; ++i) os << (i ? ", " : "") << v[i];
  os << ")";
  return os.str();
}

void requirePositive(const Eigen::Vector3d& size, int n, const std::string& owner, const char* kind,
                     const char* fields) {
  bool ok = true;
  for (int i = 0; i < n; ++i) ok = ok && std::isfinite(size[i]) && size[i] > 0;
  require(ok, owner + ": expected a " + kind + " with finite positive " + fields + ", got " + formatSize(size, n));
}

}  // namespace

void checkRigidPose(const Pose& pose, const std::string& what) {
  require(pose.matrix().allFinite(), what + ": expected a finite pose, got NaN or infinity");
  const Eigen::Matrix3d r = pose.linear();
  const double error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  require(error < 1e-6 && r.determinant() > 0,
          what + ": expected a rotation with R R^T = I and det R = +1, got an orthonormality error of " +
              std::to_string(error) + " and det " + std::to_string(r.determinant()));
}

ShapeGeometry makeShapeGeometry(const CollisionShape& shape, const std::string& owner, const std::string& mesh_hint) {
  ShapeGeometry g;
  g.type = shape.type;
  g.size = shape.size;
  checkRigidPose(shape.origin, owner + " shape origin");
  switch (shape.type) {
    case CollisionShape::Type::Box: {
      requirePositive(shape.size, 3, owner, "box", "full extents (x, y, z)");
      g.fcl = std::make_shared<fcl::Boxd>(shape.size[0], shape.size[1], shape.size[2]);
      g.outer_radius = 0.5 * shape.size.norm();
      g.inner_radius = 0.5 * shape.size.minCoeff();
      break;
    }
    case CollisionShape::Type::Cylinder: {
      requirePositive(shape.size, 2, owner, "cylinder", "(radius, length)");
      const double radius = shape.size[0], half = 0.5 * shape.size[1];
      g.fcl = std::make_shared<fcl::Cylinderd>(radius, shape.size[1]);
      g.outer_radius = std::hypot(radius, half);
      g.inner_radius = std::min(radius, half);
      break;
    }
    case CollisionShape::Type::Sphere: {
      requirePositive(shape.size, 1, owner, "sphere", "radius");
      g.fcl = std::make_shared<fcl::Sphered>(shape.size[0]);
      g.outer_radius = g.inner_radius = shape.size[0];
      break;
    }
    case CollisionShape::Type::Mesh:
      throw std::invalid_argument(owner + ": has mesh collision geometry ('" + shape.mesh +
                                  "'); expected a box, cylinder or sphere primitive" + mesh_hint);
  }
  return g;
}

}  // namespace cmaplan::detail
