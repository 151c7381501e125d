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
/// Sphere sets are padded to a multiple of this (the widest vector: 16 float32 lanes of AVX-512)
/// with spheres of radius zero far from everything.
constexpr int kSphereBlock = 16;
/// A body's spheres name their shape in a 64-bit mask: a body of more shapes is checked exactly.
constexpr int kMaxSphereShapes = 64;

/// Spheres whose union contains the primitive `g` placed at `local` (centres in `local`'s parent
/// frame): the box's or cylinder's cells of the split (at most kSphereBudget cells) whose largest
/// sphere is smallest, each cell in its circumscribed sphere; radii grown by kSphereMargin.
std::vector<Sphere> coverShape(const ShapeGeometry& g, const Pose& local);

/// The spheres of every moving body, structure of arrays (float32), each body's run padded to a
/// multiple of kSphereBlock.
struct SphereArrays {
  std::vector<float> x, y, z, r;       ///< centres in the body's chain frame, radii
  std::vector<std::uint8_t> shape;     ///< the sphere's shape, counted from the body's first

  /// Appends a body's spheres (each with its shape index) and pads the run; returns its start.
  int addBody(const std::vector<Sphere>& spheres, const std::vector<std::uint8_t>& shapes);
  int size() const { return static_cast<int>(x.size()); }
};

/// A moving body's run of spheres: [begin, begin + padded), the first `count` real.
struct SphereRun {
  int begin = 0, count = 0, padded = 0;
  bool usable = false;  ///< false: more than kMaxSphereShapes shapes (checked exactly)
};

/// An obstacle's primitive as the sphere tests take it: the rows of its world-to-shape rotation, its
/// position, and box half extents, or cylinder (radius, half length), or sphere radius.
struct SpherePrimitive {
  CollisionShape::Type type = CollisionShape::Type::Sphere;
  float rt[9] = {};
  float p[3] = {};
  float dims[3] = {};
};
SpherePrimitive spherePrimitive(const ShapeGeometry& g, const WorldShape& placed);

/// World centres of spheres [begin, begin + padded) at chain frame `frame`.
void placeSpheres(const Pose& frame, const SphereArrays& a, int begin, int padded, float* wx, float* wy, float* wz);

/// The shapes (bit k: the body's shape k) with a sphere touching the primitive; `w*` are the run's
/// world centres, `r` and `shape` its radii and shape indices, `padded` its length.
std::uint64_t spheresTouchPrimitive(const float* wx, const float* wy, const float* wz, const float* r,
                                    const std::uint8_t* shape, int padded, const SpherePrimitive& p);

/// Whether any of the first `count_a` spheres of run a touches any sphere of run b; adds to
/// `pairs[k]` (one per shape of a's body, zeroed by the caller) the bits of b's shapes whose spheres
/// touch a sphere of a's shape k.
bool spheresTouchSpheres(const float* ax, const float* ay, const float* az, const float* ar, const std::uint8_t* shape_a,
                         int count_a, const float* bx, const float* by, const float* bz, const float* br,
                         const std::uint8_t* shape_b, int padded_b, std::uint64_t* pairs);

}  // namespace cmaplan::detail
