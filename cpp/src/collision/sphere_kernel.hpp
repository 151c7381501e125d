// Internal to sphere_model.cpp, which includes it once per instruction set (no include guard) inside
// a namespace that defines `Lanes`: kWidth float32 lanes F, load/store, splat, max, sqrt, and
// le(a, b), the bit mask of the lanes where a <= b. Runs are padded to a multiple of kSphereBlock,
// itself a multiple of every kWidth, with spheres of a negative radius: a distance is compared with a
// reach squared with its sign (r |r|), which no padding sphere's reach passes.

static_assert(kSphereBlock % Lanes::kWidth == 0, "a run of spheres is whole vectors");

inline void placeKernel(const float* m, const float* lx, const float* ly, const float* lz, int n, float* wx,
                        float* wy, float* wz) {
  using F = Lanes::F;
  const F r00 = Lanes::splat(m[0]), r01 = Lanes::splat(m[1]), r02 = Lanes::splat(m[2]);
  const F r10 = Lanes::splat(m[3]), r11 = Lanes::splat(m[4]), r12 = Lanes::splat(m[5]);
  const F r20 = Lanes::splat(m[6]), r21 = Lanes::splat(m[7]), r22 = Lanes::splat(m[8]);
  const F tx = Lanes::splat(m[9]), ty = Lanes::splat(m[10]), tz = Lanes::splat(m[11]);
  for (int i = 0; i < n; i += Lanes::kWidth) {
    const F x = Lanes::load(lx + i), y = Lanes::load(ly + i), z = Lanes::load(lz + i);
    Lanes::store(wx + i, r00 * x + r01 * y + r02 * z + tx);
    Lanes::store(wy + i, r10 * x + r11 * y + r12 * z + ty);
    Lanes::store(wz + i, r20 * x + r21 * y + r22 * z + tz);
  }
}

// The squared distance from each of a vector of points (in the primitive's frame) to the primitive.
template <CollisionShape::Type kType>
inline Lanes::F squaredDistance(Lanes::F dx, Lanes::F dy, Lanes::F dz, const SpherePrimitive& p) {
  using F = Lanes::F;
  const F zero = Lanes::splat(0.0f);
  if constexpr (kType == CollisionShape::Type::Box) {
    const F ex = Lanes::max(Lanes::max(dx, zero - dx) - Lanes::splat(p.dims[0]), zero);
    const F ey = Lanes::max(Lanes::max(dy, zero - dy) - Lanes::splat(p.dims[1]), zero);
    const F ez = Lanes::max(Lanes::max(dz, zero - dz) - Lanes::splat(p.dims[2]), zero);
    return ex * ex + ey * ey + ez * ez;
  } else if constexpr (kType == CollisionShape::Type::Cylinder) {
    const F radial = Lanes::max(Lanes::sqrt(dx * dx + dy * dy) - Lanes::splat(p.dims[0]), zero);
    const F axial = Lanes::max(Lanes::max(dz, zero - dz) - Lanes::splat(p.dims[1]), zero);
    return radial * radial + axial * axial;
  } else {
    const F d = Lanes::max(Lanes::sqrt(dx * dx + dy * dy + dz * dz) - Lanes::splat(p.dims[0]), zero);
    return d * d;
  }
}

template <CollisionShape::Type kType>
inline bool touchKernel(const float* wx, const float* wy, const float* wz, const float* r, int n,
                        const SpherePrimitive& p) {
  using F = Lanes::F;
  const F px = Lanes::splat(p.p[0]), py = Lanes::splat(p.p[1]), pz = Lanes::splat(p.p[2]);
  const F a00 = Lanes::splat(p.rt[0]), a01 = Lanes::splat(p.rt[1]), a02 = Lanes::splat(p.rt[2]);
  const F a10 = Lanes::splat(p.rt[3]), a11 = Lanes::splat(p.rt[4]), a12 = Lanes::splat(p.rt[5]);
  const F a20 = Lanes::splat(p.rt[6]), a21 = Lanes::splat(p.rt[7]), a22 = Lanes::splat(p.rt[8]);
  for (int i = 0; i < n; i += Lanes::kWidth) {
    const F x = Lanes::load(wx + i) - px, y = Lanes::load(wy + i) - py, z = Lanes::load(wz + i) - pz;
    const F dx = a00 * x + a01 * y + a02 * z;
    const F dy = a10 * x + a11 * y + a12 * z;
    const F dz = a20 * x + a21 * y + a22 * z;
    const F radius = Lanes::load(r + i);
    if (Lanes::le(squaredDistance<kType>(dx, dy, dz, p), radius * Lanes::max(radius, Lanes::splat(0.0f) - radius))) {
      return true;
    }
  }
  return false;
}

inline bool touchPrimitiveKernel(const float* wx, const float* wy, const float* wz, const float* r, int n,
                                 const SpherePrimitive& p) {
  switch (p.type) {
    case CollisionShape::Type::Box:
      return touchKernel<CollisionShape::Type::Box>(wx, wy, wz, r, n, p);
    case CollisionShape::Type::Cylinder:
      return touchKernel<CollisionShape::Type::Cylinder>(wx, wy, wz, r, n, p);
    default:
      return touchKernel<CollisionShape::Type::Sphere>(wx, wy, wz, r, n, p);
  }
}

inline bool touchSpheresKernel(const float* ax, const float* ay, const float* az, const float* ar, int n_a,
                               const float* bx, const float* by, const float* bz, const float* br, int n_b) {
  using F = Lanes::F;
  for (int i = 0; i < n_a; ++i) {
    if (ar[i] < 0) continue;  // padding
    const F x = Lanes::splat(ax[i]), y = Lanes::splat(ay[i]), z = Lanes::splat(az[i]), ra = Lanes::splat(ar[i]);
    for (int j = 0; j < n_b; j += Lanes::kWidth) {
      const F dx = Lanes::load(bx + j) - x, dy = Lanes::load(by + j) - y, dz = Lanes::load(bz + j) - z;
      const F reach = Lanes::load(br + j) + ra;
      if (Lanes::le(dx * dx + dy * dy + dz * dz, reach * Lanes::max(reach, Lanes::splat(0.0f) - reach))) return true;
    }
  }
  return false;
}

// The kernels of this instruction set, as one type for sphere_model.cpp's dispatch.
struct Kernels {
  static constexpr auto place = placeKernel;
  static constexpr auto touchPrimitive = touchPrimitiveKernel;
  static constexpr auto touchSpheres = touchSpheresKernel;
};
