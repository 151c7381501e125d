#pragma once
// Private: the collision world's batched check. Many configurations are checked at once, one per
// float32 vector lane, the way VAMP checks a motion (Thomason, Kingston and Kavraki, "Motions in
// Microseconds via Vectorized Sampling-Based Planning", ICRA 2024): forward kinematics of the whole
// chain in vector registers, then every disallowed pair on the sphere model alone.
//
// Each lane ends in one of three states. A lane whose covering spheres touch nothing is collision-free
// (the covers contain their shapes). A lane where spheres inscribed in a moving shape reach into an
// obstacle's primitive, or overlap another moving shape's inscribed spheres, is in collision (those
// spheres lie inside their shapes). Every other lane is undecided, and the exact check (bounds, then
// FCL) answers it. The batch therefore answers exactly as the one-at-a-time check does.

#include <cstdint>
#include <vector>

#include "collision/sphere_model.hpp"

namespace cmaplan::detail {

/// Most configurations in one batch: the lanes of the widest vector (16 float32 lanes of AVX-512).
constexpr int kMaxBatch = 16;

/// A chain joint as the batched forward kinematics takes it: frame_{k+1} = frame_k * origin * motion.
struct BatchJoint {
  enum class Kind { RevoluteZ, Revolute, Prismatic };
  Kind kind = Kind::RevoluteZ;
  float origin[12] = {};  ///< rotation (row-major), then translation
  float axis[3] = {};
  /// A revolute joint's rotation about `axis` by q is A + cos(q) B + sin(q) C (Rodrigues), row-major.
  float a[9] = {}, b[9] = {}, c[9] = {};
};

/// A moving shape: a sphere around its covering spheres (`bound` in BatchModel::bounds), its covering
/// spheres [cover_begin, cover_end) in the world's sphere model (BatchWorld::cover) and its inscribed
/// ones [inner_begin, inner_end) (none when too thin to prove anything).
struct BatchShape {
  int bound = 0;
  int cover_begin = 0, cover_end = 0;
  int inner_begin = 0, inner_end = 0;
};

/// A moving body (in the order of the world's moving bodies): its chain frame, a sphere around all
/// of its covering spheres, and its shapes [shape_begin, shape_end) (the world's moving shapes).
struct BatchBody {
  int frame = 0;
  float centre[3] = {};
  float radius = 0;
  int shape_begin = 0, shape_end = 0;
};

struct BatchModel {
  bool usable = false;  ///< false: the sphere model is off, or the world has nothing to check it on
  float base[12] = {};
  std::vector<BatchJoint> joints;
  SphereArrays bounds, inner;  ///< one bound per shape; the shapes' inscribed spheres
  std::vector<BatchShape> shapes;
  std::vector<BatchBody> bodies;
};

/// The model of `robot`'s chain; bodies and shapes are filled by the world.
void setBatchChain(const RobotModel& robot, BatchModel& model);

/// What a batch reads of the world: the pairs it tests, (moving body, fixed shape) and (moving body,
/// moving body), as the world's check lists hold them; the obstacles' primitives; the moving shapes'
/// covering spheres (the sphere model the one-at-a-time checks use).
struct BatchWorld {
  const int* fixed_pairs;  ///< 2 per pair: body, fixed shape
  int fixed_count;
  const int* moving_pairs;  ///< 2 per pair: body, body
  int moving_count;
  const SpherePrimitive* primitives;  ///< per fixed shape
  const SphereArrays* cover;
};

/// What a batch found, one bit per lane.
struct BatchVerdict {
  unsigned colliding = 0;  ///< proved in collision
  unsigned undecided = 0;  ///< not proved in collision, and some pair's covering spheres touch
  /// The pairs whose covering spheres touch on some lane with nothing proved: pair k (fixed pairs
  /// first, then moving pairs) on the lanes lanes[i] for k = pairs[i], i < count. The arrays belong
  /// to the calling thread and hold until its next batch.
  const int* pairs = nullptr;
  const unsigned* lanes = nullptr;
  int count = 0;
};

/// Checks configurations `qs[0..n)` (each model.joints.size() long, 1 <= n <= kMaxBatch) on the
/// instruction set in use, in batches of its width; needs batchWidth() > 1.
BatchVerdict checkBatch(const BatchModel& model, const BatchWorld& world, const double* const* qs, int n);

/// The lanes of a batch on the instruction set in use: 8 on AVX2, 16 on AVX-512, and 1 on the scalar
/// path, which has no batched check (one lane at a time, it is slower than the exact check's culling).
int batchWidth();

}  // namespace cmaplan::detail
