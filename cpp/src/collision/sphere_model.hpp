#pragma once
// Private: the collision world's sphere model. Every moving shape (a link's primitive, a held
// object's) is covered by a few spheres that contain it, checked against the obstacles' primitives
// and against each other many at a time in vector registers, the approach of VAMP (Thomason,
// Kingston and Kavraki, "Motions in Microseconds via Vectorized Sampling-Based Planning", ICRA 2024).
// A cover contains its shape, so spheres that touch nothing prove that the shape touches nothing;
// where a sphere touches, FCL decides exactly. The model only ever skips exact tests whose answer is
// "no contact": with it or without it, every query answers the same.

#include <cstdint>
#include <vector>

#include "collision/shape_geometry.hpp"

namespace cmaplan::detail {

struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

/// Added to every sphere's radius [m]: float32 rounding of world coordinates (about 1e-7 m a metre
/// from the origin) and FCL's contact tolerance, with room to spare.
constexpr double kSphereMargin = 1e-4;
/// Most spheres covering one box or cylinder (a sphere primitive is its own cover).
constexpr int kSphereBudget = 8;
/// Sphere runs are padded to a multiple of this (the widest vector: 16 float32 lanes of AVX-512)
/// with spheres of a negative radius, which touch nothing.
constexpr int kSphereBlock = 16;

/// Spheres whose union contains the primitive `g` placed at `local` (centres in `local`'s parent
/// frame), at most `budget`, radii grown by kSphereMargin. A box: the cells of the split whose
/// circumscribed sphere is smallest. A cylinder: slabs along its axis, each one sphere on the axis or
/// the cells of a grid across it, the split that reaches least beyond the cylinder; `capped` (a
/// capsule's cylinder, each end inside a sphere of the same body) takes spheres on the axis only,
/// as many as bring their reach across it within 1 mm (or 2 % of the radius).
std::vector<Sphere> coverShape(const ShapeGeometry& g, const Pose& local, int budget = kSphereBudget,
                               bool capped = false);

/// The spheres of every moving body, structure of arrays (float32): each body's run holds its shapes'
/// spheres one shape after the other, and is padded to a multiple of kSphereBlock.
struct SphereArrays {
  std::vector<float> x, y, z, r;  ///< centres in the body's chain frame, radii

  /// Appends a body's spheres and pads the run; returns its start.
  int addRun(const std::vector<Sphere>& spheres);
  /// Appends one sphere, its radius rounded towards `rounding` (+infinity for a sphere that must still
  /// contain the double one, 0 for one that must stay inside it).
  void add(const Eigen::Vector3d& centre, double radius, float rounding);
  int size() const { return static_cast<int>(x.size()); }
};

/// A run of spheres: [begin, begin + padded), the first `count` real; a body's run is padded, a shape's
/// (inside its body's) is not (padded = count).
struct SphereRun {
  int begin = 0, count = 0, padded = 0;
  bool usable = false;  ///< false: the world's settings turn the sphere model off
};

/// An obstacle's primitive as the sphere tests take it: the rows of its world-to-shape rotation, its
/// position, and box half extents, or cylinder (radius, half length), or sphere radius.
struct SpherePrimitive {
  CollisionShape::Type type = CollisionShape::Type::Sphere;
  float rt[9] = {};
  float p[3] = {};
  float dims[3] = {};
  float outer = 0;  ///< the radius of a sphere about `p` that holds the primitive
};
SpherePrimitive spherePrimitive(const ShapeGeometry& g, const WorldShape& placed);

/// World centres of spheres [begin, begin + padded) at chain frame `frame`.
void placeSpheres(const Pose& frame, const SphereArrays& a, int begin, int padded, float* wx, float* wy, float* wz);

/// Whether a sphere of a run touches the primitive; `w*` are the run's world centres, `r` its radii,
/// `n` its length: a multiple of kSphereBlock (vectorised), or any length with `exact_count` (one
/// sphere at a time, for a shape's few spheres).
bool spheresTouchPrimitive(const float* wx, const float* wy, const float* wz, const float* r, int n,
                           const SpherePrimitive& p, bool exact_count = false);

/// Whether any sphere of run a (`n_a` long) touches any sphere of run b (`n_b` long, a multiple of
/// kSphereBlock, or any length with `exact_count`).
bool spheresTouchSpheres(const float* ax, const float* ay, const float* az, const float* ar, int n_a,
                         const float* bx, const float* by, const float* bz, const float* br, int n_b,
                         bool exact_count = false);

}  // namespace cmaplan::detail
