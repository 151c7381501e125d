// Superquadric isopotentials and the static and dynamic obstacle potentials (Ginesi et al. 2019, 2021).

#include "cmaplan/dmp/obstacle_potential.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#endif
#include <iterator>
#include <limits>
#include <string>

#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan {
namespace {

std::string str(double v) { return std::to_string(v); }

// t^k for a small non-negative integer k: repeated multiplication (std::pow is slow here).
inline double ipow(double t, int k) {
  double r = 1.0;
  for (; k > 0; --k) r *= t;
  return r;
}

// x^beta for the beta >= 1 of the dynamic potential; integers by multiplication.
inline double powBeta(double x, double beta) {
  if (beta == 1.0) return x;
  if (beta == 2.0) return x * x;
  if (beta == 3.0) return x * x * x;
  if (beta == 4.0) return (x * x) * (x * x);
  return std::pow(x, beta);
}

// C^eta of the dynamic potential.
inline double powEta(double c, double eta) {
  if (eta == 0.5) return std::sqrt(c);
  if (eta == 1.0) return c;
  return std::pow(c, eta);
}

void requireExponent(int e, const char* what) {
  require(e >= 2 && e % 2 == 0, std::string(what) + ": expected an even power >= 2, got " + std::to_string(e));
}

void checkSettings(const ObstaclePotentialSettings& s) {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(s.static_gain) && s.static_gain >= 0,
          "ObstaclePotentialSettings.static_gain: expected >= 0, got " + str(s.static_gain));
  require(finite(s.static_eta) && s.static_eta >= 0,
          "ObstaclePotentialSettings.static_eta: expected >= 0, got " + str(s.static_eta));
  require(finite(s.dynamic_gain) && s.dynamic_gain >= 0,
          "ObstaclePotentialSettings.dynamic_gain: expected >= 0, got " + str(s.dynamic_gain));
  require(finite(s.dynamic_beta) && s.dynamic_beta >= 1,
          "ObstaclePotentialSettings.dynamic_beta: expected >= 1, got " + str(s.dynamic_beta));
  require(finite(s.dynamic_eta) && s.dynamic_eta > 0,
          "ObstaclePotentialSettings.dynamic_eta: expected > 0, got " + str(s.dynamic_eta));
  require(finite(s.margin) && s.margin >= 0, "ObstaclePotentialSettings.margin: expected >= 0 m, got " + str(s.margin));
  for (int i = 0; i < 3; ++i) requireExponent(s.box_exponents[i], "ObstaclePotentialSettings.box_exponents");
  requireExponent(s.cylinder_axial_exponent, "ObstaclePotentialSettings.cylinder_axial_exponent");
  require(finite(s.min_isopotential) && s.min_isopotential > 0,
          "ObstaclePotentialSettings.min_isopotential: expected > 0, got " + str(s.min_isopotential));
  require(finite(s.max_force) && s.max_force > 0,
          "ObstaclePotentialSettings.max_force: expected > 0, got " + str(s.max_force));
  require(s.cutoff_isopotential > 0,
          "ObstaclePotentialSettings.cutoff_isopotential: expected > 0, got " + str(s.cutoff_isopotential));
}

bool isRigid(const Pose& pose) {
  const Eigen::Matrix3d r = pose.linear();
  return pose.matrix().allFinite() && (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         r.determinant() > 0;
}

// Fields of bodyForce()'s float32 pair lanes (ObstaclePotential::pair_lanes_), in kPairWindow floats.
enum PairField : size_t {
  kRotation = 0,        // rows of R^T (9)
  kCentreHigh = 9,      // float(c)
  kCentreLow = 12,      // float(c - float(c)): x - c keeps double accuracy where x and c are close
  kInverseAxes = 15,    // 1 / a_i
  kBound = 18,          // cutoff bounds, rounded up
  kHalfPower = 21,      // n_i
  kGradientScale = 24,  // e_i / a_i
  kHessian = 27,        // e_i (e_i - 1) / a_i^2
  kPairFields = 30,
};
constexpr size_t kPairWindow = 16;  // pairs per float32 instruction, at most (AVX-512); pairs per block
constexpr size_t kBodyPoints = 8;   // points per pair kernel call
static_assert(kBodyPoints == RigidBodyPoints::kMaxPoints, "a RigidBodyPoints is one pair kernel call");

// Up to kBodyPoints points of one body for the pair kernel: x = high + low (floats), velocities, arms
// and 1 / |v|, one table of 8 floats each (the kernel picks the entry of each lane's point). Vectors, so
// that a kernel that fills them itself keeps them in registers.
typedef float BodyTable __attribute__((vector_size(32)));
struct BodyLanes {
  BodyTable x_high[3];
  BodyTable x_low[3];
  BodyTable v[3];
  BodyTable arm[3];
  BodyTable inverse_speed;
};

struct BodyConstants {
  float static_gain, static_eta, dynamic_gain, dynamic_eta;
  float min_isopotential, isopotential_limit, max_force;
  bool eta_half;  // dynamic_eta = 0.5, else 1 (dynamic_beta = 2)
  bool cutoff;    // a finite cutoff_isopotential: the per-axis bounds apply
};

// A rigid body for the pair kernel: doubles, column-major rotation, offsets as in RigidBodyPoints.
struct RigidBodyInput {
  const double* origin;
  const double* rotation;
  const double* velocity;
  const double* omega;
  const double (*offsets)[kBodyPoints];
  int count;
};

// The float32 kernel applies: dynamic_beta = 2 and dynamic_eta = 0.5 or 1 (or no dynamic term), powers
// up to 6.
bool bodyKernelApplies(const ObstaclePotentialSettings& s, int max_half_power) {
  const bool fast_dynamic =
      s.dynamic_gain == 0 || (s.dynamic_beta == 2.0 && (s.dynamic_eta == 0.5 || s.dynamic_eta == 1.0));
  return fast_dynamic && max_half_power <= 3;
}

BodyConstants bodyConstants(const ObstaclePotentialSettings& s) {
  return {static_cast<float>(s.static_gain),      static_cast<float>(s.static_eta),
          static_cast<float>(s.dynamic_gain),     static_cast<float>(s.dynamic_eta),
          static_cast<float>(s.min_isopotential), static_cast<float>(std::min(s.cutoff_isopotential, 1e18)),
          static_cast<float>(s.max_force),        s.dynamic_eta == 0.5,
          std::isfinite(s.cutoff_isopotential)};
}

constexpr unsigned kFlushSubnormals = 0x8040;  // MXCSR FTZ | DAZ

// Inflation a_i / h_i of the least-volume superquadric through a box corner: sum_i (h_i / a_i)^e_i = 1
// with (h_i / a_i)^e_i proportional to 1 / e_i (Lagrange on sum_i log(a_i)); `inverse_sum` = sum 1/e_i
// over the corner's terms.
double enclosingScale(double e, double inverse_sum) { return std::pow((1.0 / e) / inverse_sum, -1.0 / e); }

}  // namespace

Superquadric::Superquadric(const Pose& pose, const Eigen::Vector3d& semi_axes, const Eigen::Vector3i& exponents)
    : pose_(pose), semi_axes_(semi_axes), exponents_(exponents) {
  require(isRigid(pose), "Superquadric: expected a rigid pose (finite, rotation block R R^T = I, det R = +1)");
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(semi_axes[i]) && semi_axes[i] > 0,
            "Superquadric: expected semi-axes > 0, got " + str(semi_axes[i]) + " on axis " + std::to_string(i));
    requireExponent(exponents[i], "Superquadric exponents");
  }
  rotation_ = pose.linear();
  rotation_t_ = rotation_.transpose();
  inverse_axes_ = semi_axes.cwiseInverse();
}

Superquadric Superquadric::fit(const CollisionShape& shape, const Pose& world_from_parent,
                               const ObstaclePotentialSettings& settings) {
  checkSettings(settings);
  const Pose pose = world_from_parent * shape.origin;
  const double m = settings.margin;
  const Eigen::Vector3d& size = shape.size;
  require(size.allFinite(), "Superquadric::fit: expected a finite shape size");
  switch (shape.type) {
    case CollisionShape::Type::Box: {
      require((size.array() > 0).all(), "Superquadric::fit: expected box extents > 0, got (" + str(size[0]) + ", " +
                                            str(size[1]) + ", " + str(size[2]) + ")");
      const Eigen::Vector3i e = settings.box_exponents;
      Eigen::Vector3d a = size / 2 + Eigen::Vector3d::Constant(m);
      if (settings.enclose) {
        const double inverse_sum = 1.0 / e[0] + 1.0 / e[1] + 1.0 / e[2];
        for (int i = 0; i < 3; ++i) a[i] *= enclosingScale(e[i], inverse_sum);
      }
      return Superquadric(pose, a, e);
    }
    case CollisionShape::Type::Cylinder: {
      require(size[0] > 0 && size[1] > 0, "Superquadric::fit: expected cylinder radius and length > 0, got (" +
                                              str(size[0]) + ", " + str(size[1]) + ")");
      const int ez = settings.cylinder_axial_exponent;
      double radial = size[0] + m, axial = size[1] / 2 + m;
      if (settings.enclose) {
        // The cross-section (x/a)^2 + (y/a)^2 is one term of power 2 at the rim.
        const double inverse_sum = 0.5 + 1.0 / ez;
        radial *= enclosingScale(2, inverse_sum);
        axial *= enclosingScale(ez, inverse_sum);
      }
      return Superquadric(pose, Eigen::Vector3d(radial, radial, axial), Eigen::Vector3i(2, 2, ez));
    }
    case CollisionShape::Type::Sphere: {
      require(size[0] > 0, "Superquadric::fit: expected a sphere radius > 0, got " + str(size[0]));
      return Superquadric(pose, Eigen::Vector3d::Constant(size[0] + m), Eigen::Vector3i(2, 2, 2));
    }
    case CollisionShape::Type::Mesh:
      break;
  }
  throw std::invalid_argument("Superquadric::fit: expected a box, cylinder or sphere, got a mesh ('" + shape.mesh +
                              "'); fit a primitive to it first");
}

double Superquadric::localValue(const Eigen::Vector3d& y, Eigen::Vector3d& gradient,
                                Eigen::Vector3d& hessian_diagonal) const {
  double c = -1.0;
  for (int i = 0; i < 3; ++i) {
    const double q = y[i] * inverse_axes_[i];
    const double t = q * q;
    const int e = exponents_[i];
    const double p = ipow(t, e / 2 - 1);  // (y/a)^(e-2)
    c += p * t;
    gradient[i] = e * q * p * inverse_axes_[i];
    hessian_diagonal[i] = e * (e - 1) * p * inverse_axes_[i] * inverse_axes_[i];
  }
  return c;
}

double Superquadric::value(const Eigen::Vector3d& x) const {
  Eigen::Vector3d g, h;
  return localValue(toLocal(x), g, h);
}

double Superquadric::value(const Eigen::Vector3d& x, Eigen::Vector3d& gradient) const {
  Eigen::Vector3d g, h;
  const double c = localValue(toLocal(x), g, h);
  gradient = pose_.linear() * g;
  return c;
}

Eigen::Vector3d Superquadric::cutoffBound(double cutoff) const {
  Eigen::Vector3d bound;
  for (int i = 0; i < 3; ++i) {
    bound[i] = std::isfinite(cutoff) ? semi_axes_[i] * std::pow(cutoff + 1.0, 1.0 / exponents_[i])
                                     : std::numeric_limits<double>::infinity();
  }
  return bound;
}

ObstaclePotential::ObstaclePotential(const ObstaclePotentialSettings& settings) : settings_(settings) {
  checkSettings(settings);
}

void ObstaclePotential::add(const CollisionShape& shape, const Pose& world_from_parent) {
  add(Superquadric::fit(shape, world_from_parent, settings_));
}

void ObstaclePotential::add(const Superquadric& superquadric) {
  append(superquadric);
  layOutPairLanes();
}

void ObstaclePotential::add(const std::vector<Superquadric>& superquadrics) {
  for (const Superquadric& superquadric : superquadrics) append(superquadric);
  layOutPairLanes();
}

void ObstaclePotential::append(const Superquadric& superquadric) {
  const size_t lane = obstacles_.size() % 4;
  obstacles_.push_back(superquadric);
  if (lane == 0) {
    Block padding{};
    // Bounds of -1 fail |y| < bound: padding lanes are never active.
    for (auto& b : padding.bound) std::fill(std::begin(b.v), std::end(b.v), -1.0);
    for (int i = 0; i < 3; ++i) {
      std::fill(std::begin(padding.half_power[i].v), std::end(padding.half_power[i].v), 1.0);
      std::fill(std::begin(padding.power[i].v), std::end(padding.power[i].v), 2.0);
      std::fill(std::begin(padding.gradient_scale[i].v), std::end(padding.gradient_scale[i].v), 2.0);
      std::fill(std::begin(padding.inverse_axes[i].v), std::end(padding.inverse_axes[i].v), 1.0);
    }
    blocks_.push_back(padding);
  }
  Block& b = blocks_.back();
  const Eigen::Vector3d bound = superquadric.cutoffBound(settings_.cutoff_isopotential);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) b.r[3 * i + j].v[lane] = superquadric.rotation()(j, i);
    const double e = superquadric.exponents()[i], inverse = 1.0 / superquadric.semiAxes()[i];
    b.c[i].v[lane] = superquadric.pose().translation()[i];
    b.inverse_axes[i].v[lane] = inverse;
    b.bound[i].v[lane] = bound[i];
    b.half_power[i].v[lane] = e / 2;
    b.power[i].v[lane] = e;
    b.gradient_scale[i].v[lane] = e * inverse;
    b.hessian[i].v[lane] = e * (e - 1) * inverse * inverse;
    max_half_power_ = std::max(max_half_power_, superquadric.exponents()[i] / 2);
  }
  // The new obstacle's float32 fields.
  pair_fields_.resize(obstacles_.size() * kPairFields);
  writePairFields(obstacles_.size() - 1);
}

// The pair lanes, all rewritten from the obstacles' fields (every pair's obstacle changes with the
// count): copies only, 8 x 30 floats per obstacle.
void ObstaclePotential::layOutPairLanes() {
  const size_t count = obstacles_.size();
  if (count == 0) return;
  const size_t blocks = (kBodyPoints * count + kPairWindow - 1) / kPairWindow;
  pair_lanes_.resize(blocks * kPairFields * kPairWindow);
  size_t obstacle = 0;  // pair % count
  for (size_t block = 0; block < blocks; ++block) {
    float* lanes = pair_lanes_.data() + block * kPairFields * kPairWindow;
    for (size_t lane = 0; lane < kPairWindow; ++lane, obstacle = obstacle + 1 == count ? 0 : obstacle + 1) {
      const float* fields = pair_fields_.data() + obstacle * kPairFields;
      for (size_t f = 0; f < kPairFields; ++f) lanes[f * kPairWindow + lane] = fields[f];
    }
  }
}

void ObstaclePotential::writePairFields(size_t obstacle) {
  const Block& b = blocks_[obstacle / 4];
  const size_t l = obstacle % 4;
  float* fields = pair_fields_.data() + obstacle * kPairFields;
  auto at = [&](size_t field) -> float& { return fields[field]; };
  auto put = [&](size_t field, double value) { at(field) = static_cast<float>(value); };
  for (size_t i = 0; i < 9; ++i) put(kRotation + i, b.r[i].v[l]);
  for (size_t i = 0; i < 3; ++i) {
    const double c = b.c[i].v[l];
    const float high = static_cast<float>(c);
    put(kCentreHigh + i, high);
    put(kCentreLow + i, c - static_cast<double>(high));
    put(kInverseAxes + i, b.inverse_axes[i].v[l]);
    const float bound = static_cast<float>(b.bound[i].v[l]);
    at(kBound + i) = static_cast<double>(bound) < b.bound[i].v[l]
                         ? std::nextafter(bound, std::numeric_limits<float>::infinity())
                         : bound;
    put(kHalfPower + i, b.half_power[i].v[l]);
    put(kGradientScale + i, b.gradient_scale[i].v[l]);
    put(kHessian + i, b.hessian[i].v[l]);
  }
}

double ObstaclePotential::minIsopotential(const Eigen::Vector3d& x) const {
  double c = std::numeric_limits<double>::infinity();
  for (const auto& sq : obstacles_) c = std::min(c, sq.value(x));
  return c;
}

double ObstaclePotential::staticPotential(const Eigen::Vector3d& x) const {
  double u = 0;
  for (const auto& sq : obstacles_) {
    const double c = sq.value(x);
    u += settings_.static_gain * std::exp(-settings_.static_eta * c) / c;
  }
  return u;
}

Eigen::Vector3d ObstaclePotential::staticForce(const Eigen::Vector3d& x) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& sq : obstacles_) {
    Eigen::Vector3d g;
    const double c = sq.value(x, g);
    f += settings_.static_gain * std::exp(-settings_.static_eta * c) * (settings_.static_eta / c + 1.0 / (c * c)) * g;
  }
  return f;
}

double ObstaclePotential::dynamicPotential(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const {
  double u = 0;
  const double speed = v.norm();
  for (const auto& sq : obstacles_) {
    Eigen::Vector3d g;
    const double c = sq.value(x, g);
    const double cos_theta = g.dot(v) / (g.norm() * speed);
    if (!(cos_theta < 0)) continue;
    u += settings_.dynamic_gain * std::pow(-cos_theta, settings_.dynamic_beta) * speed /
         std::pow(c, settings_.dynamic_eta);
  }
  return u;
}

Eigen::Vector3d ObstaclePotential::dynamicForce(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  const double speed = v.norm();
  const double beta = settings_.dynamic_beta, eta = settings_.dynamic_eta;
  for (const auto& sq : obstacles_) {
    Eigen::Vector3d gl, hl;
    const Eigen::Vector3d vl = sq.rotation().transpose() * v;
    const double c = sq.localValue(sq.toLocal(x), gl, hl);
    const double p = -gl.dot(vl);
    if (!(p > 0)) continue;
    const double gn = gl.norm();
    const double u = settings_.dynamic_gain * std::pow(p / (gn * speed), beta) * speed / std::pow(c, eta);
    const Eigen::Vector3d local =
        u * ((beta / p) * hl.cwiseProduct(vl) + (beta / (gn * gn)) * hl.cwiseProduct(gl) + (eta / c) * gl);
    f += sq.rotation() * local;
  }
  return f;
}

// GCC's target pragma compiles the kernel for AVX2 without raising the whole build's baseline.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define CMAPLAN_HAVE_AVX2_KERNEL 1
#endif

#ifdef CMAPLAN_HAVE_AVX2_KERNEL
// The four-lane kernel: compiled for AVX2 + FMA only and called only when the CPU has both (without
// them the scalar path is faster than emulated lanes).
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace {

typedef double V4 __attribute__((vector_size(32)));
typedef long long M4 __attribute__((vector_size(32)));
#define CMAPLAN_INLINE inline __attribute__((always_inline))

CMAPLAN_INLINE V4 load(const ObstaclePotential::Lanes& l) { return _mm256_load_pd(l.v); }
CMAPLAN_INLINE V4 splat(double x) { return _mm256_set1_pd(x); }
CMAPLAN_INLINE V4 vabs(V4 x) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x); }
CMAPLAN_INLINE V4 vmax(V4 a, V4 b) { return _mm256_max_pd(a, b); }
CMAPLAN_INLINE bool any(M4 m) { return _mm256_movemask_pd(_mm256_castsi256_pd(__m256i(m))) != 0; }
CMAPLAN_INLINE V4 select(M4 m, V4 a, V4 b) { return m ? a : b; }

// exp(x) for x in [-700, 0]: x = k ln 2 + r with |r| <= ln 2 / 2, the degree-11 Taylor polynomial of
// exp(r) (truncation below 7e-15 relative) by Estrin's scheme, and 2^k assembled from its exponent bits.
CMAPLAN_INLINE V4 vexp(V4 x) {
  x = vmax(x, splat(-700.0));
  const V4 shifter = splat(6755399441055744.0);  // 1.5 * 2^52: adding it rounds to an integer
  const V4 k = (x * splat(1.4426950408889634) + shifter) - shifter;
  const V4 r = (x - k * splat(0.6931471805599453)) - k * splat(2.3190468138462996e-17);
  constexpr double f[12] = {1.0,       1.0,        1.0 / 2,     1.0 / 6,      1.0 / 24,      1.0 / 120,
                            1.0 / 720, 1.0 / 5040, 1.0 / 40320, 1.0 / 362880, 1.0 / 3628800, 1.0 / 39916800};  // 1/n!
  const V4 r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const V4 p01 = splat(f[0]) + r, p23 = splat(f[2]) + splat(f[3]) * r, p45 = splat(f[4]) + splat(f[5]) * r;
  const V4 p67 = splat(f[6]) + splat(f[7]) * r, p89 = splat(f[8]) + splat(f[9]) * r;
  const V4 p1011 = splat(f[10]) + splat(f[11]) * r;
  const V4 p03 = p01 + r2 * p23, p47 = p45 + r2 * p67, p811 = p89 + r2 * p1011;
  const V4 p = (p03 + r4 * p47) + r8 * p811;
  const M4 bits = (__builtin_convertvector(k, M4) + 1023) << 52;
  return p * V4(bits);
}

struct ForceConstants {
  double static_gain, static_eta, dynamic_gain, dynamic_beta, dynamic_eta;
  double min_isopotential, cutoff, max_force;
  int max_half_power;
};

// The summed force of all blocks on a point x with velocity v.
void blockForces(const ObstaclePotential::Block* blocks, size_t count, const ForceConstants& k, const double* x,
                 const double* v, double speed, double* out) {
  const bool use_static = k.static_gain > 0, use_dynamic = k.dynamic_gain > 0 && speed > 0;
  const double inverse_speed = use_dynamic ? 1.0 / speed : 0.0;
  const V4 zero = splat(0);
  V4 fx = zero, fy = zero, fz = zero;
  for (size_t n = 0; n < count; ++n) {
    const ObstaclePotential::Block& b = blocks[n];
    const V4 dx = splat(x[0]) - load(b.c[0]), dy = splat(x[1]) - load(b.c[1]), dz = splat(x[2]) - load(b.c[2]);
    V4 y[3];
    for (int i = 0; i < 3; ++i) y[i] = load(b.r[3 * i]) * dx + load(b.r[3 * i + 1]) * dy + load(b.r[3 * i + 2]) * dz;
    M4 active = (vabs(y[0]) < load(b.bound[0])) & (vabs(y[1]) < load(b.bound[1])) & (vabs(y[2]) < load(b.bound[2]));
    if (!any(active)) continue;

    V4 c = splat(-1.0), g[3], p[3];
    for (int i = 0; i < 3; ++i) {
      const V4 q = y[i] * load(b.inverse_axes[i]), t = q * q, half = load(b.half_power[i]);
      p[i] = splat(1.0);  // (y/a)^(e-2) by multiplication, lane powers up to the largest in the scene
      for (int j = 1; j < k.max_half_power; ++j) p[i] = select(half > j, p[i] * t, p[i]);
      c += p[i] * t;
      g[i] = load(b.gradient_scale[i]) * q * p[i];
    }
    active &= c < k.cutoff;
    c = vmax(c, splat(k.min_isopotential));
    const V4 g2 = vmax(g[0] * g[0] + g[1] * g[1] + g[2] * g[2], splat(1e-300));
    const V4 d = 1.0 / (c * g2);  // one division for 1 / C and 1 / |g|^2
    const V4 inverse_c = d * g2, inverse_g2 = d * c;

    V4 f[3] = {zero, zero, zero};
    if (use_static) {
      const V4 ks =
          splat(k.static_gain) * vexp(splat(-k.static_eta) * c) * (splat(k.static_eta) + inverse_c) * inverse_c;
      for (int i = 0; i < 3; ++i) f[i] = ks * g[i];
    }
    if (use_dynamic) {
      V4 vl[3];
      for (int i = 0; i < 3; ++i) {
        vl[i] = load(b.r[3 * i]) * v[0] + load(b.r[3 * i + 1]) * v[1] + load(b.r[3 * i + 2]) * v[2];
      }
      const V4 toward = -(g[0] * vl[0] + g[1] * vl[1] + g[2] * vl[2]);
      const M4 approaching = active & (toward > 0);
      {
        V4 inverse_c_eta;  // C^-eta
        if (k.dynamic_eta == 0.5) {
          inverse_c_eta = _mm256_sqrt_pd(c) * inverse_c;
        } else if (k.dynamic_eta == 1.0) {
          inverse_c_eta = inverse_c;
        } else {
          for (int l = 0; l < 4; ++l) inverse_c_eta[l] = std::pow(c[l], -k.dynamic_eta);
        }
        // u = lambda (-cos theta)^beta |v| / C^eta with cos theta = -toward / (|g| |v|); kv = beta u / toward.
        V4 u, kv;
        if (k.dynamic_beta == 2.0) {
          const V4 w = splat(k.dynamic_gain * inverse_speed) * inverse_g2 * inverse_c_eta;
          u = w * toward * toward;
          kv = splat(2.0) * w * toward;
        } else {
          for (int l = 0; l < 4; ++l) {
            const double ratio = approaching[l] ? toward[l] / (std::sqrt(g2[l]) * speed) : 0.0;
            u[l] = k.dynamic_gain * powBeta(ratio, k.dynamic_beta) * speed * inverse_c_eta[l];
            kv[l] = approaching[l] ? k.dynamic_beta * u[l] / toward[l] : 0.0;
          }
        }
        const V4 kg = splat(k.dynamic_beta) * u * inverse_g2, kc = splat(k.dynamic_eta) * u * inverse_c;
        for (int i = 0; i < 3; ++i) {
          f[i] += select(approaching, load(b.hessian[i]) * p[i] * (kv * vl[i] + kg * g[i]) + kc * g[i], zero);
        }
      }
    }
    const V4 n2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
    const M4 over = n2 > splat(k.max_force * k.max_force);
    if (any(over)) {
      const V4 scale = select(over, splat(k.max_force) / _mm256_sqrt_pd(n2), splat(1.0));
      for (auto& fi : f) fi *= scale;
    }
    for (auto& fi : f) fi = select(active, fi, zero);
    // Back to the world: R = (R^T)^T.
    fx += load(b.r[0]) * f[0] + load(b.r[3]) * f[1] + load(b.r[6]) * f[2];
    fy += load(b.r[1]) * f[0] + load(b.r[4]) * f[1] + load(b.r[7]) * f[2];
    fz += load(b.r[2]) * f[0] + load(b.r[5]) * f[1] + load(b.r[8]) * f[2];
  }
  out[0] = (fx[0] + fx[1]) + (fx[2] + fx[3]);
  out[1] = (fy[0] + fy[1]) + (fy[2] + fy[3]);
  out[2] = (fz[0] + fz[1]) + (fz[2] + fz[3]);
}

// The float32 pair kernel of bodyForce(), eight lanes.
namespace avx2 {
struct Lanes {
  static constexpr int kWidth = 8;
  typedef float F __attribute__((vector_size(32)));
  typedef int I __attribute__((vector_size(32)));
  typedef __m256d D;
  static CMAPLAN_INLINE F load(const float* p) { return _mm256_loadu_ps(p); }
  // values[index[l] % 8] in lane l.
  static CMAPLAN_INLINE F table(BodyTable values, I index) { return _mm256_permutevar8x32_ps(values, __m256i(index)); }
  static CMAPLAN_INLINE F max(F a, F b) { return _mm256_max_ps(a, b); }
  static CMAPLAN_INLINE bool any(I m) { return _mm256_movemask_ps(_mm256_castsi256_ps(__m256i(m))) != 0; }
  static CMAPLAN_INLINE F rcp(F x) { return _mm256_rcp_ps(x); }      // 12-bit estimate
  static CMAPLAN_INLINE F rsqrt(F x) { return _mm256_rsqrt_ps(x); }  // 12-bit estimate
  static CMAPLAN_INLINE D zero() { return _mm256_setzero_pd(); }
  // Adds the lanes of x to a double accumulator (lanes l and l + 4 in lane l).
  static CMAPLAN_INLINE void accumulate(F x, D& sum) {
    sum = _mm256_add_pd(sum, _mm256_add_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(x)),
                                           _mm256_cvtps_pd(_mm256_extractf128_ps(x, 1))));
  }
  static CMAPLAN_INLINE double sum(D s) {
    const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
    return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
  }
};
#include "dmp/obstacle_pair_kernel.hpp"
}  // namespace avx2

}  // namespace
#pragma GCC pop_options

// The same pair kernel sixteen lanes wide.
#pragma GCC push_options
#pragma GCC target("avx512f,avx2,fma")
// GCC 12's AVX-512 intrinsics leave their pass-through operand undefined on purpose, which
// -Wmaybe-uninitialized and -Wuninitialized report at -O3.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace {
namespace avx512 {
struct Lanes {
  static constexpr int kWidth = 16;
  typedef float F __attribute__((vector_size(64)));
  typedef int I __attribute__((vector_size(64)));
  typedef __m512d D;
  static CMAPLAN_INLINE F load(const float* p) { return _mm512_loadu_ps(p); }
  // values[index[l] % 8] in lane l.
  static CMAPLAN_INLINE F table(BodyTable values, I index) {
    return _mm512_permutexvar_ps(__m512i(index & 7), _mm512_castps256_ps512(values));
  }
  static CMAPLAN_INLINE F max(F a, F b) { return _mm512_max_ps(a, b); }
  static CMAPLAN_INLINE bool any(I m) { return _mm512_test_epi32_mask(__m512i(m), __m512i(m)) != 0; }
  static CMAPLAN_INLINE F rcp(F x) { return _mm512_rcp14_ps(x); }      // 14-bit estimate
  static CMAPLAN_INLINE F rsqrt(F x) { return _mm512_rsqrt14_ps(x); }  // 14-bit estimate
  static CMAPLAN_INLINE D zero() { return _mm512_setzero_pd(); }
  // Adds the lanes of x to a double accumulator (lanes l and l + 8 in lane l).
  static CMAPLAN_INLINE void accumulate(F x, D& sum) {
    const __m256 high = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x), 1));
    sum = _mm512_add_pd(sum, _mm512_add_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(x)), _mm512_cvtps_pd(high)));
  }
  static CMAPLAN_INLINE double sum(D s) { return _mm512_reduce_add_pd(s); }
};
#include "dmp/obstacle_pair_kernel.hpp"
}  // namespace avx512

}  // namespace
#pragma GCC diagnostic pop
#pragma GCC pop_options

namespace {
bool cpuHasAvx2() { return activeInstructionSet() >= InstructionSet::Avx2; }
bool cpuHasAvx512() { return activeInstructionSet() == InstructionSet::Avx512; }
}  // namespace
#endif

bool ObstaclePotential::vectorised() {
#ifdef CMAPLAN_HAVE_AVX2_KERNEL
  return cpuHasAvx2();
#else
  return false;
#endif
}

int ObstaclePotential::bodyLanes() {
#ifdef CMAPLAN_HAVE_AVX2_KERNEL
  return cpuHasAvx512() ? 16 : cpuHasAvx2() ? 8 : 0;
#else
  return 0;
#endif
}

Eigen::Vector3d ObstaclePotential::force(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const {
#ifdef CMAPLAN_HAVE_AVX2_KERNEL
  if (cpuHasAvx2()) {
    const ForceConstants k{settings_.static_gain,         settings_.static_eta,  settings_.dynamic_gain,
                           settings_.dynamic_beta,        settings_.dynamic_eta, settings_.min_isopotential,
                           settings_.cutoff_isopotential, settings_.max_force,   max_half_power_};
    Eigen::Vector3d f;
    blockForces(blocks_.data(), blocks_.size(), k, x.data(), v.data(), v.norm(), f.data());
    return f;
  }
#endif
  return scalarForce(x, v);
}

void ObstaclePotential::bodyForce(const Eigen::Vector3d& origin, const Eigen::Vector3d* arms,
                                  const Eigen::Vector3d* velocities, size_t count, Eigen::Vector3d& force,
                                  Eigen::Vector3d* torque) const {
  force.setZero();
  if (torque != nullptr) torque->setZero();
  if (obstacles_.empty()) return;
#ifdef CMAPLAN_HAVE_AVX2_KERNEL
  if (cpuHasAvx2() && bodyKernelApplies(settings_, max_half_power_)) {
    const BodyConstants k = bodyConstants(settings_);
    // Subnormal float32 results (forces below 1e-38) flush to zero: each would cost a microcode assist.
    const unsigned csr = _mm_getcsr();
    const bool switch_mode = (csr & kFlushSubnormals) != kFlushSubnormals;
    if (switch_mode) _mm_setcsr(csr | kFlushSubnormals);
    const auto kernel = cpuHasAvx512() ? avx512::pairKernel(torque != nullptr, max_half_power_)
                                       : avx2::pairKernel(torque != nullptr, max_half_power_);
    for (size_t first = 0; first < count; first += kBodyPoints) {
      const size_t points = std::min(kBodyPoints, count - first);
      BodyLanes body;  // lanes of absent points are never active, but are set: no indeterminate values
      for (size_t l = points; l < kBodyPoints; ++l) {
        for (int i = 0; i < 3; ++i) body.x_high[i][l] = body.x_low[i][l] = body.v[i][l] = body.arm[i][l] = 0.0f;
        body.inverse_speed[l] = 0.0f;
      }
      for (size_t l = 0; l < points; ++l) {
        const Eigen::Vector3d x = origin + arms[first + l], &v = velocities[first + l];
        // Below 1e-30 m/s the dynamic force (proportional to |v|) is dropped: 1 / |v| fits a float.
        const double speed = v.norm();
        const bool moving = speed > 1e-30;
        for (int i = 0; i < 3; ++i) {
          body.x_high[i][l] = static_cast<float>(x[i]);
          body.x_low[i][l] = static_cast<float>(x[i] - static_cast<double>(body.x_high[i][l]));
          body.v[i][l] = moving ? static_cast<float>(v[i]) : 0.0f;
          body.arm[i][l] = static_cast<float>(arms[first + l][i]);
        }
        body.inverse_speed[l] = moving ? static_cast<float>(1.0 / speed) : 0.0f;
      }
      kernel(pair_lanes_.data(), obstacles_.size(), k, body, static_cast<int>(points), force.data(),
             torque != nullptr ? torque->data() : nullptr);
    }
    if (switch_mode) _mm_setcsr(csr);
    return;
  }
#endif
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d f = this->force(origin + arms[i], velocities[i]);
    force += f;
    if (torque != nullptr) *torque += arms[i].cross(f);
  }
}

void ObstaclePotential::rigidBodyForce(const Eigen::Vector3d& origin, const Eigen::Matrix3d& rotation,
                                       const Eigen::Vector3d& velocity, const Eigen::Vector3d& omega,
                                       const RigidBodyPoints& points, Eigen::Vector3d& force,
                                       Eigen::Vector3d* torque) const {
  force.setZero();
  if (torque != nullptr) torque->setZero();
  if (obstacles_.empty() || points.size() == 0) return;
#ifdef CMAPLAN_HAVE_AVX2_KERNEL
  if (cpuHasAvx2() && bodyKernelApplies(settings_, max_half_power_)) {
    const BodyConstants k = bodyConstants(settings_);
    const RigidBodyInput in{origin.data(), rotation.data(),  velocity.data(),
                            omega.data(),  points.offsets_, static_cast<int>(points.size())};
    const unsigned csr = _mm_getcsr();
    const bool switch_mode = (csr & kFlushSubnormals) != kFlushSubnormals;
    if (switch_mode) _mm_setcsr(csr | kFlushSubnormals);
    double* t = torque != nullptr ? torque->data() : nullptr;
    const auto kernel = cpuHasAvx512() ? avx512::rigidBodyKernel(torque != nullptr, max_half_power_)
                                       : avx2::rigidBodyKernel(torque != nullptr, max_half_power_);
    kernel(pair_lanes_.data(), obstacles_.size(), k, in, force.data(), t);
    if (switch_mode) _mm_setcsr(csr);
    return;
  }
#endif
  Eigen::Vector3d arms[RigidBodyPoints::kMaxPoints], velocities[RigidBodyPoints::kMaxPoints];
  for (size_t i = 0; i < points.size(); ++i) {
    arms[i] = rotation * points[i];
    velocities[i] = velocity + omega.cross(arms[i]);
  }
  bodyForce(origin, arms, velocities, points.size(), force, torque);
}

RigidBodyPoints::RigidBodyPoints(const Eigen::Vector3d* offsets, size_t count) : count_(count) {
  require(count <= kMaxPoints, "RigidBodyPoints: expected at most " + std::to_string(kMaxPoints) +
                                   " points, got " + std::to_string(count));
  for (size_t i = 0; i < count; ++i) {
    require(offsets[i].allFinite(),
            "RigidBodyPoints: expected finite offsets, got NaN or infinity at point " + std::to_string(i));
    for (int j = 0; j < 3; ++j) offsets_[j][i] = offsets[i][j];
  }
}

#ifdef CMAPLAN_HAVE_AVX2_KERNEL
SubnormalsFlushedToZero::SubnormalsFlushedToZero() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushSubnormals); }
SubnormalsFlushedToZero::~SubnormalsFlushedToZero() { _mm_setcsr(saved_); }
#else
SubnormalsFlushedToZero::SubnormalsFlushedToZero() = default;
SubnormalsFlushedToZero::~SubnormalsFlushedToZero() = default;
#endif

Eigen::Vector3d ObstaclePotential::scalarForce(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const {
  const ObstaclePotentialSettings& s = settings_;
  const double speed = v.norm();
  const bool use_static = s.static_gain > 0, use_dynamic = s.dynamic_gain > 0 && speed > 0;
  const double cap2 = s.max_force * s.max_force;
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (size_t n = 0; n < obstacles_.size(); ++n) {
    const Block& b = blocks_[n / 4];
    const size_t l = n % 4;
    const Eigen::Vector3d d = x - Eigen::Vector3d(b.c[0].v[l], b.c[1].v[l], b.c[2].v[l]);
    double y[3], vl[3];
    for (int i = 0; i < 3; ++i) {
      y[i] = b.r[3 * i].v[l] * d[0] + b.r[3 * i + 1].v[l] * d[1] + b.r[3 * i + 2].v[l] * d[2];
      vl[i] = b.r[3 * i].v[l] * v[0] + b.r[3 * i + 1].v[l] * v[1] + b.r[3 * i + 2].v[l] * v[2];
    }
    if (std::abs(y[0]) >= b.bound[0].v[l] || std::abs(y[1]) >= b.bound[1].v[l] || std::abs(y[2]) >= b.bound[2].v[l]) {
      continue;
    }
    double c = -1.0, g[3], p[3];
    for (int i = 0; i < 3; ++i) {
      const double q = y[i] * b.inverse_axes[i].v[l], t = q * q;
      p[i] = ipow(t, static_cast<int>(b.half_power[i].v[l]) - 1);
      c += p[i] * t;
      g[i] = b.gradient_scale[i].v[l] * q * p[i];
    }
    if (c >= s.cutoff_isopotential) continue;
    c = std::max(c, s.min_isopotential);
    double f[3] = {0, 0, 0};
    if (use_static) {
      const double k = s.static_gain * std::exp(-s.static_eta * c) * (s.static_eta + 1.0 / c) / c;
      for (int i = 0; i < 3; ++i) f[i] = k * g[i];
    }
    const double toward = -(g[0] * vl[0] + g[1] * vl[1] + g[2] * vl[2]);
    if (use_dynamic && toward > 0) {
      const double g2 = std::max(g[0] * g[0] + g[1] * g[1] + g[2] * g[2], 1e-300);
      const double u =
          s.dynamic_gain * powBeta(toward / (std::sqrt(g2) * speed), s.dynamic_beta) * speed / powEta(c, s.dynamic_eta);
      const double kv = s.dynamic_beta * u / toward, kg = s.dynamic_beta * u / g2, kc = s.dynamic_eta * u / c;
      for (int i = 0; i < 3; ++i) f[i] += b.hessian[i].v[l] * p[i] * (kv * vl[i] + kg * g[i]) + kc * g[i];
    }
    const double n2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
    const double scale = n2 > cap2 ? s.max_force / std::sqrt(n2) : 1.0;
    for (int j = 0; j < 3; ++j) {
      total[j] += scale * (b.r[j].v[l] * f[0] + b.r[3 + j].v[l] * f[1] + b.r[6 + j].v[l] * f[2]);
    }
  }
  return total;
}

}  // namespace cmaplan
