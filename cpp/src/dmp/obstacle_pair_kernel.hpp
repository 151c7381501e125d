// Internal to obstacle_potential.cpp (the dispatch between the sets: instruction_set.hpp), which includes it once per instruction set (no include guard),
// inside a namespace that defines `Lanes` (the vector types and the few intrinsics the kernel needs):
// the float32 (point, obstacle) pair kernel of ObstaclePotential::bodyForce() and rigidBodyForce(). Also
// needs PairField, BodyLanes, BodyConstants and RigidBodyInput, and the GCC vector extensions.

alignas(64) constexpr int kLaneIndex[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

template <class V>
inline __attribute__((always_inline)) typename V::F splat(float x) {
  return typename V::F{} + x;
}

// 1 / x and 1 / sqrt(x): the hardware estimate and one Newton step (relative error below 3e-7).
template <class V>
inline __attribute__((always_inline)) typename V::F reciprocal(typename V::F x) {
  const typename V::F r = V::rcp(x);
  return r * (2.0f - x * r);
}
template <class V>
inline __attribute__((always_inline)) typename V::F reciprocalSqrt(typename V::F x) {
  const typename V::F r = V::rsqrt(x);
  return (0.5f * r) * (3.0f - (x * r) * r);
}

// exp(x) for x in [-87, 0]: x = k ln 2 + r with |r| <= ln 2 / 2 (Cody-Waite: k ln2_hi is exact), the
// degree-7 Taylor polynomial of exp(r) (truncation below 5e-9 relative) by Estrin's scheme, and 2^k from
// its exponent bits.
template <class V>
inline __attribute__((always_inline)) typename V::F exponential(typename V::F x) {
  using F = typename V::F;
  using I = typename V::I;
  x = V::max(x, splat<V>(-87.0f));
  const F shifter = splat<V>(12582912.0f);  // 1.5 * 2^23: adding it rounds to an integer
  const F k = (x * 1.44269504f + shifter) - shifter;
  const F r = (x - k * 0.693359375f) - k * -2.12194440e-4f;
  const F r2 = r * r, r4 = r2 * r2;
  const F p01 = 1.0f + r, p23 = (1.0f / 2) + (1.0f / 6) * r;
  const F p45 = (1.0f / 24) + (1.0f / 120) * r, p67 = (1.0f / 720) + (1.0f / 5040) * r;
  const F p = (p01 + r2 * p23) + r4 * (p45 + r2 * p67);
  const I bits = (__builtin_convertvector(k, I) + 127) << 23;
  return p * F(bits);
}

// The summed force (and with kTorque the torque) of `obstacles` obstacles on `count` <= kBodyPoints
// points, (point, obstacle) pairs V::kWidth to an instruction: pair j is point j / obstacles against
// obstacle j % obstacles. Exponents up to 2 kMaxHalf. Each lane sums its count x obstacles / V::kWidth
// pairs in float32 (a rounding error of that many times 6e-8 of their magnitudes: 2 for 3 points and
// 10 obstacles), the lanes are summed in double. Adds to force[3] and torque[3].
template <class V, bool kTorque, int kMaxHalf>
inline __attribute__((always_inline)) void pairForcesInline(const float* lanes, size_t obstacles,
                                                            const BodyConstants& k, const BodyLanes& body, int count,
                                                            double* force, double* torque) {
  using F = typename V::F;
  using I = typename V::I;
  constexpr int kWidth = V::kWidth;
  // Lane l of the vector at pair p0 is pair p0 + l: point (p0 + l) / obstacles, by a float32 product
  // (exact below 2^20 pairs: the quotient's error stays under half of 1 / obstacles).
  static_assert(sizeof(I) <= sizeof(kLaneIndex), "a vector of lane indices");
  I lane;
  __builtin_memcpy(&lane, kLaneIndex, sizeof(I));  // a constant load (lane by lane: a chain of inserts)
  const F inverse_obstacles = splat<V>(1.0f / static_cast<float>(obstacles));
  const F zero = splat<V>(0.0f), one = splat<V>(1.0f);
  const F static_gain = splat<V>(k.static_gain), static_eta = splat<V>(k.static_eta);
  const F dynamic_gain = splat<V>(k.dynamic_gain), dynamic_eta = splat<V>(k.dynamic_eta);
  const F min_c = splat<V>(k.min_isopotential), limit = splat<V>(k.isopotential_limit);
  const F max_force = splat<V>(k.max_force), max_force2 = max_force * max_force;
  F f_sum[3] = {zero, zero, zero}, t_sum[3] = {zero, zero, zero};  // per lane, over this call's vectors
  const size_t total = static_cast<size_t>(count) * obstacles;
  static_assert(kPairWindow % kWidth == 0, "a vector of pairs lies in one block");
  for (size_t pair = 0; pair < total; pair += kWidth) {
    const F index = __builtin_convertvector(lane + static_cast<int>(pair), F) + 0.5f;
    const I point = __builtin_convertvector(index * inverse_obstacles, I);  // truncation: the floor here
    const float* base = lanes + pair / kPairWindow * kPairFields * kPairWindow + pair % kPairWindow;
    auto field = [base](size_t f) { return V::load(base + f * kPairWindow); };
    F d[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      d[i] = (V::table(body.x_high[i], point) - field(kCentreHigh + i)) +
             (V::table(body.x_low[i], point) - field(kCentreLow + i));
    }
    F y[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      y[i] = field(kRotation + 3 * i) * d[0] + field(kRotation + 3 * i + 1) * d[1] + field(kRotation + 3 * i + 2) * d[2];
    }
    const I magnitude = I{} + 0x7fffffff;
    I active = point < count;
    if (k.cutoff) {
      active &= (F(I(y[0]) & magnitude) < field(kBound)) & (F(I(y[1]) & magnitude) < field(kBound + 1)) &
                (F(I(y[2]) & magnitude) < field(kBound + 2));
      if (!V::any(active)) continue;
    }

    // Sums as trees, not chains: the whole pair loop is on the path from one DMP step to the next.
    F pt[3], g[3], p[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      const F q = y[i] * field(kInverseAxes + i), t = q * q;
      // (y/a)^(e-2) = t^(n-1) by multiplication.
      p[i] = one;
      if (kMaxHalf >= 2) {
        const F half = field(kHalfPower + i);
        p[i] = half > 1.5f ? t : one;
        if (kMaxHalf >= 3) p[i] = half > 2.5f ? p[i] * t : p[i];
      }
      pt[i] = p[i] * t;
      g[i] = field(kGradientScale + i) * q * p[i];
    }
    F c = (pt[0] + pt[1]) + (pt[2] - one);
    F g2 = (g[0] * g[0] + g[1] * g[1]) + g[2] * g[2];
    // Past the cutoff, and where float32 would overflow (C > 1e18: the forces are negligible there).
    active &= (c < limit) & (g2 < 1e37f);
    if (!V::any(active)) continue;
    c = V::max(c, min_c);
    g2 = V::max(g2, splat<V>(1e-30f));
    const F inverse_c = reciprocal<V>(c), inverse_g2 = reciprocal<V>(g2);

    // exp(-eta C) below exp(-60) is dropped, and computed at -60 first: the products stay clear of
    // subnormal numbers. Both terms are computed whatever their gains (a zero gain gives zero): a branch
    // per term would keep the force in memory across it.
    const F exponent = -static_eta * c;
    const F ks = exponent > -60.0f ? exponential<V>(V::max(exponent, splat<V>(-60.0f))) *
                                         (static_gain * (static_eta + inverse_c) * inverse_c)
                                   : zero;
    const F vx = V::table(body.v[0], point), vy = V::table(body.v[1], point), vz = V::table(body.v[2], point);
    F vl[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      vl[i] = field(kRotation + 3 * i) * vx + field(kRotation + 3 * i + 1) * vy + field(kRotation + 3 * i + 2) * vz;
    }
    const F toward = -((g[0] * vl[0] + g[1] * vl[1]) + g[2] * vl[2]);
    const I approaching = active & (toward > 0.0f);
    F f[3];
    if (V::any(approaching)) {
      const F inverse_c_eta = k.eta_half ? reciprocalSqrt<V>(c) : inverse_c;  // C^-eta
      // u = lambda (-cos theta)^2 |v| / C^eta with cos theta = -toward / (|g| |v|); kv = 2 u / toward.
      // f = (ks + kc) g + H p (kv v + kg g), the dynamic coefficients zero where not approaching.
      const F w = approaching ? dynamic_gain * V::table(body.inverse_speed, point) * inverse_g2 * inverse_c_eta : zero;
      const F kv = (w + w) * toward, u = w * toward * toward;
      const F kg = (u + u) * inverse_g2, kc = ks + dynamic_eta * u * inverse_c;
#pragma GCC unroll 3
      for (int i = 0; i < 3; ++i) f[i] = kc * g[i] + (field(kHessian + i) * p[i]) * (kv * vl[i] + kg * g[i]);
    } else {
      for (int i = 0; i < 3; ++i) f[i] = ks * g[i];
    }
    const F n2 = (f[0] * f[0] + f[1] * f[1]) + f[2] * f[2];
    const I over = n2 > max_force2;
    if (V::any(over)) {
      const F scale = over ? max_force * reciprocalSqrt<V>(n2) : one;
      for (auto& fi : f) fi *= scale;
    }
    for (auto& fi : f) fi = active ? fi : zero;
    // Back to the world: R = (R^T)^T.
    F world[3];
#pragma GCC unroll 3
    for (int j = 0; j < 3; ++j) {
      world[j] = field(kRotation + j) * f[0] + field(kRotation + 3 + j) * f[1] + field(kRotation + 6 + j) * f[2];
      f_sum[j] += world[j];
    }
    if (kTorque) {
      const F ax = V::table(body.arm[0], point), ay = V::table(body.arm[1], point), az = V::table(body.arm[2], point);
      t_sum[0] += ay * world[2] - az * world[1];
      t_sum[1] += az * world[0] - ax * world[2];
      t_sum[2] += ax * world[1] - ay * world[0];
    }
  }
  // The lanes in double.
  for (int j = 0; j < 3; ++j) {
    typename V::D sum = V::zero();
    V::accumulate(f_sum[j], sum);
    force[j] += V::sum(sum);
    if (kTorque) {
      sum = V::zero();
      V::accumulate(t_sum[j], sum);
      torque[j] += V::sum(sum);
    }
  }
}

// The same, out of line: bodyForce()'s kernel (rigidBodyPairForces inlines it after its own fill).
template <class V, bool kTorque, int kMaxHalf>
void pairForces(const float* lanes, size_t obstacles, const BodyConstants& k, const BodyLanes& body, int count,
                double* force, double* torque) {
  pairForcesInline<V, kTorque, kMaxHalf>(lanes, obstacles, k, body, count, force, torque);
}

using PairKernel = void (*)(const float*, size_t, const BodyConstants&, const BodyLanes&, int, double*, double*);
// pairForces for this torque flag and the largest half power n (1 to 3).
inline PairKernel pairKernel(bool torque, int max_half_power) {
  static constexpr PairKernel kernels[2][3] = {
      {pairForces<Lanes, false, 1>, pairForces<Lanes, false, 2>, pairForces<Lanes, false, 3>},
      {pairForces<Lanes, true, 1>, pairForces<Lanes, true, 2>, pairForces<Lanes, true, 3>},
  };
  return kernels[torque ? 1 : 0][max_half_power - 1];
}

// A rigid body's lanes for pairForces: arms R r, positions x + R r and point velocities v + omega x R r
// of up to kBodyPoints points in double, four at a time (one AVX2 instruction; GCC lowers eight-wide
// double vectors on AVX2 through memory, a store-forwarding stall per broadcast), then the float32
// tables, each one vector (in registers once inlined into the pair loop; element by element through
// memory, the loads of whole tables would wait for the stores to retire).
inline __attribute__((always_inline)) void fillRigidBody(const RigidBodyInput& in, BodyLanes& body) {
  typedef double D4 __attribute__((vector_size(32)));
  typedef long long M4 __attribute__((vector_size(32)));
  typedef float F4 __attribute__((vector_size(16)));
  static_assert(kBodyPoints == 8, "the rigid body lanes are two halves of four doubles");
  const double* r = in.rotation;  // column-major: R(i, j) = r[i + 3 j]
  const double* w = in.omega;
  D4 rotation[9], omega[3], velocity0[3], origin[3];
  for (int i = 0; i < 9; ++i) rotation[i] = D4{} + r[i];
  for (int i = 0; i < 3; ++i) {
    omega[i] = D4{} + w[i];
    velocity0[i] = D4{} + in.velocity[i];
    origin[i] = D4{} + in.origin[i];
  }
  // x = high + low with high x truncated to float32's 24 significant bits (its exponent, sign and 23
  // leading mantissa bits, so exactly a float): one logical operation on the chain to the kernel's
  // x - c, where rounding to float32 and back would take two conversions.
  const M4 float_bits = M4{} + static_cast<long long>(0xffffffffe0000000ull);
  const D4 zero = D4{} + 0.0;
  F4 x_high[2][3], x_low[2][3], v[2][3], arm[2][3], inverse_speed[2];
#pragma GCC unroll 2
  for (int h = 0; h < 2; ++h) {
    if (h == 1 && in.count <= 4) {  // absent points: never active, but set (no indeterminate values)
      const F4 none = F4{} + 0.0f;
      for (int i = 0; i < 3; ++i) x_high[h][i] = x_low[h][i] = v[h][i] = arm[h][i] = none;
      inverse_speed[h] = none;
      break;
    }
    D4 offset[3], a[3];
    for (int i = 0; i < 3; ++i) __builtin_memcpy(&offset[i], in.offsets[i] + 4 * h, sizeof(D4));
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i)
      a[i] = rotation[i] * offset[0] + rotation[i + 3] * offset[1] + rotation[i + 6] * offset[2];
    const D4 velocity[3] = {velocity0[0] + (omega[1] * a[2] - omega[2] * a[1]),
                            velocity0[1] + (omega[2] * a[0] - omega[0] * a[2]),
                            velocity0[2] + (omega[0] * a[1] - omega[1] * a[0])};
    const D4 speed2 = velocity[0] * velocity[0] + velocity[1] * velocity[1] + velocity[2] * velocity[2];
    // Below 1e-18 m/s the dynamic force (proportional to |v|) is dropped: |v|^2 stays a normal float.
    const M4 moving = speed2 > 1e-36;
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      const D4 x = origin[i] + a[i];
      const D4 high = D4(M4(x) & float_bits);
      x_high[h][i] = __builtin_convertvector(high, F4);
      x_low[h][i] = __builtin_convertvector(x - high, F4);
      v[h][i] = __builtin_convertvector(moving ? velocity[i] : zero, F4);
      arm[h][i] = __builtin_convertvector(a[i], F4);
    }
    // 1 / |v| in double (its float32 rounding), 0 where not moving.
    const D4 speed = D4(_mm256_sqrt_pd(__m256d(moving ? speed2 : zero + 1.0)));
    inverse_speed[h] = __builtin_convertvector(moving ? 1.0 / speed : zero, F4);
  }
#define CMAPLAN_JOIN(low, high) __builtin_shufflevector(low, high, 0, 1, 2, 3, 4, 5, 6, 7)
  for (int i = 0; i < 3; ++i) {
    body.x_high[i] = CMAPLAN_JOIN(x_high[0][i], x_high[1][i]);
    body.x_low[i] = CMAPLAN_JOIN(x_low[0][i], x_low[1][i]);
    body.v[i] = CMAPLAN_JOIN(v[0][i], v[1][i]);
    body.arm[i] = CMAPLAN_JOIN(arm[0][i], arm[1][i]);
  }
  body.inverse_speed = CMAPLAN_JOIN(inverse_speed[0], inverse_speed[1]);
#undef CMAPLAN_JOIN
}

// The force (and torque) of all obstacles on a rigid body's points (see fillRigidBody), the fill and
// the pair loop in one function: the tables stay in registers.
template <bool kTorque, int kMaxHalf>
void rigidBodyPairForces(const float* lanes, size_t obstacles, const BodyConstants& k, const RigidBodyInput& in,
                         double* force, double* torque) {
  BodyLanes body;
  fillRigidBody(in, body);
  pairForcesInline<Lanes, kTorque, kMaxHalf>(lanes, obstacles, k, body, in.count, force, torque);
}

using RigidBodyKernel = void (*)(const float*, size_t, const BodyConstants&, const RigidBodyInput&, double*, double*);
// rigidBodyPairForces for this torque flag and the largest half power n (1 to 3).
inline RigidBodyKernel rigidBodyKernel(bool torque, int max_half_power) {
  static constexpr RigidBodyKernel kernels[2][3] = {
      {rigidBodyPairForces<false, 1>, rigidBodyPairForces<false, 2>, rigidBodyPairForces<false, 3>},
      {rigidBodyPairForces<true, 1>, rigidBodyPairForces<true, 2>, rigidBodyPairForces<true, 3>},
  };
  return kernels[torque ? 1 : 0][max_half_power - 1];
}
