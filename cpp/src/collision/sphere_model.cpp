// The collision world's sphere model: covers of the primitives, and the vectorised sphere tests on the
// instruction set in use (instruction_set.hpp).

#include "collision/sphere_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cmaplan/instruction_set.hpp"
#include "collision/batch_model.hpp"
#include "robot/sin_cos.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define CMAPLAN_HAVE_SPHERE_KERNELS 1
#endif

namespace cmaplan::detail {
namespace {

/// A padding sphere's radius: negative, so that every reach it is part of (its radius plus another,
/// compared signed-squared) is negative and touches nothing.
constexpr float kPaddingRadius = -1e6f;

/// The split of a box of half extents `e` into at most `budget` cells whose circumscribed sphere is
/// smallest (ties: fewer cells): the cells' half extents and their counts per axis.
void boxSplit(const Eigen::Vector3d& e, int budget, Eigen::Vector3i& cells, Eigen::Vector3d& half) {
  double best = std::numeric_limits<double>::infinity();
  for (int nx = 1; nx <= budget; ++nx) {
    for (int ny = 1; nx * ny <= budget; ++ny) {
      for (int nz = 1; nx * ny * nz <= budget; ++nz) {
        const Eigen::Vector3d h(e[0] / nx, e[1] / ny, e[2] / nz);
        if (h.norm() < best * (1 - 1e-9)) {
          best = h.norm();
          cells << nx, ny, nz;
          half = h;
        }
      }
    }
  }
}

std::vector<Sphere> coverBox(const Eigen::Vector3d& e, int budget) {
  Eigen::Vector3i n = Eigen::Vector3i::Ones();
  Eigen::Vector3d h = e;
  boxSplit(e, budget, n, h);
  std::vector<Sphere> out;
  for (int i = 0; i < n[0]; ++i) {
    for (int j = 0; j < n[1]; ++j) {
      for (int k = 0; k < n[2]; ++k) {
        const Eigen::Vector3d c(-e[0] + (2 * i + 1) * h[0], -e[1] + (2 * j + 1) * h[1], -e[2] + (2 * k + 1) * h[2]);
        out.push_back({c, h.norm()});
      }
    }
  }
  return out;
}

/// A cylinder (axis z) of radius `radius` and half length `half`: `slabs` slabs along the axis, each
/// either one sphere on the axis (k = 1) or the k x k grid's cells that meet the disc; of these, the
/// split whose spheres reach least beyond the cylinder (across its axis or past its ends).
std::vector<Sphere> coverCylinder(double radius, double half, int budget, bool capped) {
  if (capped) {
    // Spheres on the axis only: what they reach past an end lies inside the sphere that caps it.
    int slabs = 1;
    while (slabs < budget && std::hypot(radius, half / slabs) - radius > std::max(1e-3, 0.02 * radius)) ++slabs;
    std::vector<Sphere> out;
    const double t = half / slabs, r = std::hypot(radius, t);
    for (int s = 0; s < slabs; ++s) out.push_back({Eigen::Vector3d(0, 0, -half + (2 * s + 1) * t), r});
    return out;
  }
  std::vector<Sphere> best;
  double best_excess = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 3; ++k) {
    std::vector<Eigen::Vector2d> cells;  // cell centres of the cross-section
    const double side = 2 * radius / k;  // a cell's side
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const Eigen::Vector2d c(-radius + (i + 0.5) * side, -radius + (j + 0.5) * side);
        // The cell's nearest point to the axis: does the cell meet the disc?
        const Eigen::Vector2d nearest = c.cwiseAbs() - Eigen::Vector2d::Constant(side / 2);
        if (k == 1 || nearest.cwiseMax(0.0).norm() < radius) cells.push_back(c);
      }
    }
    const double cross = k == 1 ? radius : side / std::sqrt(2.0);  // the cell's reach across the axis
    // The farthest cell centre from the axis.
    double offset = 0;
    for (const Eigen::Vector2d& c : cells) offset = std::max(offset, c.norm());
    for (int slabs = 1; slabs * static_cast<int>(cells.size()) <= budget; ++slabs) {
      const double t = half / slabs, r = std::hypot(cross, t);
      const double excess = std::max(offset + r - radius, r - t);
      if (excess >= best_excess * (1 - 1e-9)) continue;
      best_excess = excess;
      best.clear();
      for (int s = 0; s < slabs; ++s) {
        for (const Eigen::Vector2d& c : cells) best.push_back({Eigen::Vector3d(c[0], c[1], -half + (2 * s + 1) * t), r});
      }
    }
  }
  return best;
}

}  // namespace

std::vector<Sphere> coverShape(const ShapeGeometry& g, const Pose& local, int budget, bool capped) {
  std::vector<Sphere> spheres;
  switch (g.type) {
    case CollisionShape::Type::Box:
      spheres = coverBox(0.5 * g.size, budget);
      break;
    case CollisionShape::Type::Cylinder:
      spheres = coverCylinder(g.size[0], 0.5 * g.size[1], budget, capped);
      break;
    default:
      spheres = {{Eigen::Vector3d::Zero(), g.size[0]}};
  }
  for (Sphere& s : spheres) {
    s.centre = local * s.centre;
    s.radius += kSphereMargin;
  }
  return spheres;
}

int SphereArrays::addRun(const std::vector<Sphere>& spheres) {
  const int begin = size();
  for (const Sphere& s : spheres) add(s.centre, s.radius, std::numeric_limits<float>::infinity());
  while ((size() - begin) % kSphereBlock != 0) {
    x.push_back(0.0f);
    y.push_back(0.0f);
    z.push_back(0.0f);
    r.push_back(kPaddingRadius);
  }
  return begin;
}

void SphereArrays::add(const Eigen::Vector3d& centre, double radius, float rounding) {
  x.push_back(static_cast<float>(centre.x()));
  y.push_back(static_cast<float>(centre.y()));
  z.push_back(static_cast<float>(centre.z()));
  r.push_back(std::nextafter(static_cast<float>(radius), rounding));
}

SpherePrimitive spherePrimitive(const ShapeGeometry& g, const WorldShape& placed) {
  SpherePrimitive p;
  p.type = g.type;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.rt[3 * i + j] = static_cast<float>(placed.rotation(j, i));
    p.p[i] = static_cast<float>(placed.position[i]);
  }
  switch (g.type) {
    case CollisionShape::Type::Box:
      for (int i = 0; i < 3; ++i) p.dims[i] = static_cast<float>(0.5 * g.size[i]);
      break;
    case CollisionShape::Type::Cylinder:
      p.dims[0] = static_cast<float>(g.size[0]);
      p.dims[1] = static_cast<float>(0.5 * g.size[1]);
      break;
    default:
      p.dims[0] = static_cast<float>(g.size[0]);
  }
  // Rounded up, so that the float32 sphere still holds the primitive.
  p.outer =
      std::nextafter(static_cast<float>(g.outer_radius * (1 + 1e-6) + 1e-6), std::numeric_limits<float>::infinity());
  return p;
}

namespace {

/// The buffers of one batch, as the kernels take them (batch_kernel.hpp has their layout).
struct BatchBuffersView {
  float *cs, *frames, *centres, *bounds, *cover, *inner;
  char* placed;
  int* open_pairs;  // the pairs a batch leaves open, and their lanes
  unsigned* open_lanes;
  int* near_pairs;  // the pairs whose bounding spheres meet, and their lanes
  unsigned* near_lanes;
};

namespace scalar {
struct Lanes {
  static constexpr int kWidth = 1;
  using F = float;
  static F load(const float* p) { return *p; }
  static void store(float* p, F x) { *p = x; }
  static F splat(float x) { return x; }
  static F max(F a, F b) { return a > b ? a : b; }
  static F sqrt(F x) { return std::sqrt(x); }
  static unsigned le(F a, F b) { return a <= b ? 1u : 0u; }
};
#include "collision/sphere_kernel.hpp"
}  // namespace scalar

}  // namespace

#ifdef CMAPLAN_HAVE_SPHERE_KERNELS
#define CMAPLAN_INLINE inline __attribute__((always_inline))
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace {
namespace avx2 {
struct Lanes {
  static constexpr int kWidth = 8;
  using F = __m256;
  static CMAPLAN_INLINE F load(const float* p) { return _mm256_loadu_ps(p); }
  static CMAPLAN_INLINE void store(float* p, F x) { _mm256_storeu_ps(p, x); }
  static CMAPLAN_INLINE F splat(float x) { return _mm256_set1_ps(x); }
  static CMAPLAN_INLINE F max(F a, F b) { return _mm256_max_ps(a, b); }
  static CMAPLAN_INLINE F sqrt(F x) { return _mm256_sqrt_ps(x); }
  static CMAPLAN_INLINE unsigned le(F a, F b) {
    return static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(a, b, _CMP_LE_OQ)));
  }
};
#include "collision/sphere_kernel.hpp"
// After the sphere kernels, whose distances it uses.
#include "collision/batch_kernel.hpp"
}  // namespace avx2
}  // namespace
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx2,fma")
// GCC 12's AVX-512 headers leave the unused source of a masked max undefined on purpose.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace {
namespace avx512 {
struct Lanes {
  static constexpr int kWidth = 16;
  using F = __m512;
  static CMAPLAN_INLINE F load(const float* p) { return _mm512_loadu_ps(p); }
  static CMAPLAN_INLINE void store(float* p, F x) { _mm512_storeu_ps(p, x); }
  static CMAPLAN_INLINE F splat(float x) { return _mm512_set1_ps(x); }
  static CMAPLAN_INLINE F max(F a, F b) { return _mm512_max_ps(a, b); }
  static CMAPLAN_INLINE F sqrt(F x) { return _mm512_sqrt_ps(x); }
  static CMAPLAN_INLINE unsigned le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
};
#include "collision/sphere_kernel.hpp"
// After the sphere kernels, whose distances it uses.
#include "collision/batch_kernel.hpp"
}  // namespace avx512
}  // namespace
#pragma GCC diagnostic pop
#pragma GCC pop_options
#undef CMAPLAN_INLINE
#endif

namespace {

/// `run(Kernels{})` with the kernels of the instruction set in use.
template <class Run>
decltype(auto) onActiveLanes(Run&& run) {
#ifdef CMAPLAN_HAVE_SPHERE_KERNELS
  switch (activeInstructionSet()) {
    case InstructionSet::Avx512:
      return run(avx512::Kernels{});
    case InstructionSet::Avx2:
      return run(avx2::Kernels{});
    default:
      break;
  }
#endif
  return run(scalar::Kernels{});
}

}  // namespace

void placeSpheres(const Pose& frame, const SphereArrays& a, int begin, int padded, float* wx, float* wy, float* wz) {
  float m[12];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[3 * i + j] = static_cast<float>(frame.linear()(i, j));
    m[9 + i] = static_cast<float>(frame.translation()[i]);
  }
  const float *lx = a.x.data() + begin, *ly = a.y.data() + begin, *lz = a.z.data() + begin;
  onActiveLanes([&](auto kernels) { kernels.place(m, lx, ly, lz, padded, wx, wy, wz); });
}

bool spheresTouchPrimitive(const float* wx, const float* wy, const float* wz, const float* r, int n,
                           const SpherePrimitive& p, bool exact_count) {
  if (exact_count) return scalar::Kernels::touchPrimitive(wx, wy, wz, r, n, p);
  return onActiveLanes([&](auto kernels) { return kernels.touchPrimitive(wx, wy, wz, r, n, p); });
}

bool spheresTouchSpheres(const float* ax, const float* ay, const float* az, const float* ar, int n_a,
                         const float* bx, const float* by, const float* bz, const float* br, int n_b,
                         bool exact_count) {
  if (exact_count) return scalar::Kernels::touchSpheres(ax, ay, az, ar, n_a, bx, by, bz, br, n_b);
  return onActiveLanes([&](auto kernels) { return kernels.touchSpheres(ax, ay, az, ar, n_a, bx, by, bz, br, n_b); });
}

// --- batched checks --------------------------------------------------------------------------------

void setBatchChain(const RobotModel& robot, BatchModel& model) {
  auto put = [](const Pose& pose, float* out) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out[3 * i + j] = static_cast<float>(pose.linear()(i, j));
      out[9 + i] = static_cast<float>(pose.translation()[i]);
    }
  };
  put(robot.options().base_pose, model.base);
  model.joints.clear();
  for (const ChainJoint& joint : robot.joints()) {
    BatchJoint b;
    put(joint.origin, b.origin);
    const Eigen::Vector3d a = joint.axis.normalized();
    for (int i = 0; i < 3; ++i) b.axis[i] = static_cast<float>(a[i]);
    if (joint.type == JointType::Prismatic) {
      b.kind = BatchJoint::Kind::Prismatic;
    } else if (joint.axis == Eigen::Vector3d::UnitZ()) {
      b.kind = BatchJoint::Kind::RevoluteZ;
    } else {
      // Rodrigues: R(q) = a a^T + cos q (I - a a^T) + sin q [a]x.
      b.kind = BatchJoint::Kind::Revolute;
      const Eigen::Matrix3d outer = a * a.transpose();
      const Eigen::Matrix3d rest = Eigen::Matrix3d::Identity() - outer;
      Eigen::Matrix3d cross;
      cross << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          b.a[3 * i + j] = static_cast<float>(outer(i, j));
          b.b[3 * i + j] = static_cast<float>(rest(i, j));
          b.c[3 * i + j] = static_cast<float>(cross(i, j));
        }
      }
    }
    model.joints.push_back(b);
  }
}

namespace {

/// Per-thread buffers of the batched check, sized for the widest vector.
struct BatchBuffers {
  std::vector<float> cs, frames, centres, bounds, cover, inner;
  std::vector<char> placed;
  std::vector<int> open_pairs, near_pairs, pairs;  // one batch's open and near pairs; all batches' open ones
  std::vector<unsigned> open_lanes, near_lanes, lanes;

  void fit(const BatchModel& m, const BatchWorld& world) {
    const int pair_count = world.fixed_count + world.moving_count;
    const size_t w = kMaxBatch, joints = m.joints.size();
    cs.resize(2 * joints * w);
    frames.resize((joints + 1) * 12 * w);
    centres.resize(3 * m.bodies.size() * w);
    bounds.resize(3 * static_cast<size_t>(m.bounds.size()) * w);
    cover.resize(3 * static_cast<size_t>(world.cover->size()) * w);
    inner.resize(3 * static_cast<size_t>(m.inner.size()) * w);
    placed.resize(m.bodies.size() + 2 * m.shapes.size());  // bodies' bounds, shapes' covers, inscribed spheres
    for (auto* v : {&open_pairs, &near_pairs}) v->resize(static_cast<size_t>(pair_count));
    for (auto* v : {&open_lanes, &near_lanes}) v->resize(static_cast<size_t>(pair_count));
    pairs.clear();
    lanes.clear();
  }
  BatchBuffersView view() {
    return {cs.data(),     frames.data(),     centres.data(),    bounds.data(),     cover.data(),     inner.data(),
            placed.data(), open_pairs.data(), open_lanes.data(), near_pairs.data(), near_lanes.data()};
  }
};

/// Checks `n` configurations in batches of the kernel's width `W`.
template <int W, class Kernel>
BatchVerdict checkInBatches(const BatchModel& m, const BatchWorld& world, const double* const* qs, int n,
                            Kernel kernel) {
  thread_local BatchBuffers buffers;
  buffers.fit(m, world);
  BatchVerdict out;
  const size_t joints = m.joints.size();
  for (int offset = 0; offset < n; offset += W) {
    const int lanes = std::min(W, n - offset);
    for (size_t j = 0; j < joints; ++j) {
      float* c = buffers.cs.data() + 2 * j * W;
      float* s = c + W;
      for (int l = 0; l < W; ++l) {
        const double q = qs[offset + std::min(l, lanes - 1)][j];  // spare lanes repeat the last
        if (m.joints[j].kind == BatchJoint::Kind::Prismatic) {
          c[l] = static_cast<float>(q);
          s[l] = 0.0f;
        } else {
          double sn = 0, cn = 0;
          sinCos(q, sn, cn);
          c[l] = static_cast<float>(cn);
          s[l] = static_cast<float>(sn);
        }
      }
    }
    std::fill(buffers.placed.begin(), buffers.placed.end(), 0);
    const BatchVerdict v = kernel(m, world, lanes, buffers.view());
    out.colliding |= v.colliding << offset;
    out.undecided |= v.undecided << offset;
    for (int k = 0; k < v.count; ++k) {
      buffers.pairs.push_back(buffers.open_pairs[k]);
      buffers.lanes.push_back(buffers.open_lanes[k] << offset);
    }
  }
  out.pairs = buffers.pairs.data();
  out.lanes = buffers.lanes.data();
  out.count = static_cast<int>(buffers.pairs.size());
  return out;
}

}  // namespace

int batchWidth() {
#ifdef CMAPLAN_HAVE_SPHERE_KERNELS
  switch (activeInstructionSet()) {
    case InstructionSet::Avx512:
      return avx512::Lanes::kWidth;
    case InstructionSet::Avx2:
      return avx2::Lanes::kWidth;
    default:
      break;
  }
#endif
  return 1;
}

BatchVerdict checkBatch(const BatchModel& model, const BatchWorld& world, const double* const* qs, int n) {
#ifdef CMAPLAN_HAVE_SPHERE_KERNELS
  switch (activeInstructionSet()) {
    case InstructionSet::Avx512:
      return checkInBatches<avx512::Lanes::kWidth>(model, world, qs, n, avx512::batchKernel);
    case InstructionSet::Avx2:
      return checkInBatches<avx2::Lanes::kWidth>(model, world, qs, n, avx2::batchKernel);
    default:
      break;
  }
#endif
  throw std::logic_error("checkBatch: needs vector lanes (batchWidth() > 1)");
}

}  // namespace cmaplan::detail
