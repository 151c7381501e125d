// The collision world's sphere model: covers of the primitives, and the vectorised sphere tests on the
// instruction set in use (instruction_set.hpp).

#include "collision/sphere_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cmaplan/instruction_set.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define CMAPLAN_HAVE_SPHERE_KERNELS 1
#endif

namespace cmaplan::detail {
namespace {

/// A padding sphere's radius: negative, so that every reach it is part of (its radius plus another,
/// compared signed-squared) is negative and touches nothing.
constexpr float kPaddingRadius = -1e6f;

/// The split of a box of half extents `e` into at most kSphereBudget cells whose circumscribed
/// sphere is smallest (ties: fewer cells): the cells' half extents and their counts per axis.
void boxSplit(const Eigen::Vector3d& e, Eigen::Vector3i& cells, Eigen::Vector3d& half) {
  double best = std::numeric_limits<double>::infinity();
  for (int nx = 1; nx <= kSphereBudget; ++nx) {
    for (int ny = 1; nx * ny <= kSphereBudget; ++ny) {
      for (int nz = 1; nx * ny * nz <= kSphereBudget; ++nz) {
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

std::vector<Sphere> coverBox(const Eigen::Vector3d& e) {
  Eigen::Vector3i n = Eigen::Vector3i::Ones();
  Eigen::Vector3d h = e;
  boxSplit(e, n, h);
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
/// either one sphere on the axis (k = 1) or the k x k grid's cells that meet the disc.
std::vector<Sphere> coverCylinder(double radius, double half) {
  std::vector<Sphere> best;
  double best_radius = std::numeric_limits<double>::infinity();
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
    for (int slabs = 1; slabs * static_cast<int>(cells.size()) <= kSphereBudget; ++slabs) {
      const double t = half / slabs, r = std::hypot(cross, t);
      if (r >= best_radius * (1 - 1e-9)) continue;
      best_radius = r;
      best.clear();
      for (int s = 0; s < slabs; ++s) {
        for (const Eigen::Vector2d& c : cells) best.push_back({Eigen::Vector3d(c[0], c[1], -half + (2 * s + 1) * t), r});
      }
    }
  }
  return best;
}

}  // namespace

std::vector<Sphere> coverShape(const ShapeGeometry& g, const Pose& local) {
  std::vector<Sphere> spheres;
  switch (g.type) {
    case CollisionShape::Type::Box:
      spheres = coverBox(0.5 * g.size);
      break;
    case CollisionShape::Type::Cylinder:
      spheres = coverCylinder(g.size[0], 0.5 * g.size[1]);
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
  for (size_t i = 0; i < spheres.size(); ++i) {
    x.push_back(static_cast<float>(spheres[i].centre.x()));
    y.push_back(static_cast<float>(spheres[i].centre.y()));
    z.push_back(static_cast<float>(spheres[i].centre.z()));
    // Rounded up, so that the float32 sphere still contains the double one.
    r.push_back(std::nextafter(static_cast<float>(spheres[i].radius), std::numeric_limits<float>::infinity()));
  }
  while ((size() - begin) % kSphereBlock != 0) {
    x.push_back(0.0f);
    y.push_back(0.0f);
    z.push_back(0.0f);
    r.push_back(kPaddingRadius);
  }
  return begin;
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
  return p;
}

namespace {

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

}  // namespace cmaplan::detail
