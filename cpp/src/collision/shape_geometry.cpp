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

/// Spheres of radius g.inner_radius inside the shape, spaced at most that radius apart along each
/// axis on which the shape is longer (at most 5 per axis: a long shape's middle and ends).
std::vector<Eigen::Vector3d> innerCentres(const ShapeGeometry& g) {
  if (g.type == CollisionShape::Type::Sphere || !(g.inner_radius > 0)) return {Eigen::Vector3d::Zero()};
  Eigen::Vector3d reach = Eigen::Vector3d::Zero();  // how far a centre may go along each axis
  if (g.type == CollisionShape::Type::Box) {
    reach = 0.5 * g.size - Eigen::Vector3d::Constant(g.inner_radius);
  } else {
    reach << g.size[0] - g.inner_radius, 0.0, 0.5 * g.size[1] - g.inner_radius;
    if (reach[0] > 1e-12) reach[1] = reach[0];  // a disc: across it both ways
  }
  int steps[3];
  for (int i = 0; i < 3; ++i) {
    reach[i] = std::max(reach[i], 0.0);
    steps[i] = static_cast<int>(std::min(2.0, std::ceil(reach[i] / g.inner_radius)));
  }
  std::vector<Eigen::Vector3d> out{Eigen::Vector3d::Zero()};
  for (int x = -steps[0]; x <= steps[0]; ++x) {
    for (int y = -steps[1]; y <= steps[1]; ++y) {
      for (int z = -steps[2]; z <= steps[2]; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const Eigen::Vector3d c(steps[0] ? reach[0] * x / steps[0] : 0.0, steps[1] ? reach[1] * y / steps[1] : 0.0,
                                steps[2] ? reach[2] * z / steps[2] : 0.0);
        // In a cylinder, a centre off the axis must keep the whole sphere inside the radius.
        if (g.type == CollisionShape::Type::Cylinder && c.head<2>().norm() > reach[0] + 1e-12) continue;
        out.push_back(c);
      }
    }
  }
  return out;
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
  g.inner_centres = innerCentres(g);
  return g;
}

}  // namespace cmaplan::detail
