// Internal to sphere_model.cpp, which includes it after sphere_kernel.hpp once per vector instruction
// set (AVX2, AVX-512; no include guard), inside the namespace that defines `Lanes`. The batched check
// of batch_model.hpp: lane l of every vector holds configuration l of the batch. Buffers are plain
// floats, kWidth per vector, sized by the caller (BatchBuffers), so that no container code is compiled
// for this target.

// A frame of the chain on every lane: rotation (row-major) and translation.
struct LaneFrame {
  Lanes::F r[9], t[3];
};

inline void storeFrame(const LaneFrame& f, float* out) {
  for (int k = 0; k < 9; ++k) Lanes::store(out + k * Lanes::kWidth, f.r[k]);
  for (int k = 0; k < 3; ++k) Lanes::store(out + (9 + k) * Lanes::kWidth, f.t[k]);
}

inline LaneFrame loadFrame(const float* in) {
  LaneFrame f;
  for (int k = 0; k < 9; ++k) f.r[k] = Lanes::load(in + k * Lanes::kWidth);
  for (int k = 0; k < 3; ++k) f.t[k] = Lanes::load(in + (9 + k) * Lanes::kWidth);
  return f;
}

// Every chain frame (12 vectors each) into `frames`; `cs` holds per joint its cosines then sines (a
// prismatic joint: its positions, then nothing).
inline void batchForward(const BatchModel& m, const float* cs, float* frames) {
  using F = Lanes::F;
  constexpr int W = Lanes::kWidth;
  LaneFrame p;
  for (int k = 0; k < 9; ++k) p.r[k] = Lanes::splat(m.base[k]);
  for (int k = 0; k < 3; ++k) p.t[k] = Lanes::splat(m.base[9 + k]);
  storeFrame(p, frames);
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const BatchJoint& joint = m.joints[j];
    const float* o = joint.origin;
    F r[9];
    LaneFrame next;
    for (int a = 0; a < 3; ++a) {
      const F p0 = p.r[3 * a], p1 = p.r[3 * a + 1], p2 = p.r[3 * a + 2];
      for (int b = 0; b < 3; ++b) {
        r[3 * a + b] = p0 * Lanes::splat(o[b]) + p1 * Lanes::splat(o[3 + b]) + p2 * Lanes::splat(o[6 + b]);
      }
      next.t[a] = p0 * Lanes::splat(o[9]) + p1 * Lanes::splat(o[10]) + p2 * Lanes::splat(o[11]) + p.t[a];
    }
    const F c = Lanes::load(cs + 2 * j * W), s = Lanes::load(cs + (2 * j + 1) * W);
    switch (joint.kind) {
      case BatchJoint::Kind::RevoluteZ:
        for (int a = 0; a < 3; ++a) {
          next.r[3 * a] = c * r[3 * a] + s * r[3 * a + 1];
          next.r[3 * a + 1] = c * r[3 * a + 1] - s * r[3 * a];
          next.r[3 * a + 2] = r[3 * a + 2];
        }
        break;
      case BatchJoint::Kind::Revolute: {
        F rot[9];
        for (int k = 0; k < 9; ++k) {
          rot[k] = Lanes::splat(joint.a[k]) + c * Lanes::splat(joint.b[k]) + s * Lanes::splat(joint.c[k]);
        }
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) {
            next.r[3 * a + b] = r[3 * a] * rot[b] + r[3 * a + 1] * rot[3 + b] + r[3 * a + 2] * rot[6 + b];
          }
        }
        break;
      }
      default:  // prismatic
        for (int k = 0; k < 9; ++k) next.r[k] = r[k];
        for (int a = 0; a < 3; ++a) {
          const F along = r[3 * a] * Lanes::splat(joint.axis[0]) + r[3 * a + 1] * Lanes::splat(joint.axis[1]) +
                          r[3 * a + 2] * Lanes::splat(joint.axis[2]);
          next.t[a] = next.t[a] + along * c;
        }
        break;
    }
    storeFrame(next, frames + (j + 1) * 12 * W);
    p = next;
  }
}

// Points of a chain frame (x, y, z) placed in the world on every lane: 3 vectors per point into `out`.
inline void placePoints(const float* frame, const float* x, const float* y, const float* z, int n, float* out) {
  constexpr int W = Lanes::kWidth;
  const LaneFrame f = loadFrame(frame);
  for (int i = 0; i < n; ++i) {
    const Lanes::F px = Lanes::splat(x[i]), py = Lanes::splat(y[i]), pz = Lanes::splat(z[i]);
    for (int a = 0; a < 3; ++a) {
      Lanes::store(out + (3 * i + a) * W, f.r[3 * a] * px + f.r[3 * a + 1] * py + f.r[3 * a + 2] * pz + f.t[a]);
    }
  }
}

// An obstacle's primitive with its constants in vector registers, for the tests of many spheres
// against it.
struct LanePrimitive {
  const SpherePrimitive& p;
  Lanes::F px, py, pz, rt[9];

  explicit LanePrimitive(const SpherePrimitive& prim) : p(prim) {
    px = Lanes::splat(prim.p[0]);
    py = Lanes::splat(prim.p[1]);
    pz = Lanes::splat(prim.p[2]);
    for (int k = 0; k < 9; ++k) rt[k] = Lanes::splat(prim.rt[k]);
  }

  // The lanes where the sphere of `radius` about the point at `w` (3 vectors) touches the primitive.
  unsigned near(const float* w, float radius) const {
    using F = Lanes::F;
    constexpr int W = Lanes::kWidth;
    const F x = Lanes::load(w) - px, y = Lanes::load(w + W) - py, z = Lanes::load(w + 2 * W) - pz;
    const F dx = rt[0] * x + rt[1] * y + rt[2] * z;
    const F dy = rt[3] * x + rt[4] * y + rt[5] * z;
    const F dz = rt[6] * x + rt[7] * y + rt[8] * z;
    const F reach = Lanes::splat(radius * radius);
    switch (p.type) {
      case CollisionShape::Type::Box:
        return Lanes::le(squaredDistance<CollisionShape::Type::Box>(dx, dy, dz, p), reach);
      case CollisionShape::Type::Cylinder:
        return Lanes::le(squaredDistance<CollisionShape::Type::Cylinder>(dx, dy, dz, p), reach);
      default:
        return Lanes::le(squaredDistance<CollisionShape::Type::Sphere>(dx, dy, dz, p), reach);
    }
  }
};

// The lanes where the point at `w` (3 vectors) lies within `reach` of the fixed point `p`: a sphere
// against an obstacle's bounding sphere, the cheap test that rules most pairs out.
inline unsigned spheresNearPoint(const float* w, const float* p, float reach) {
  using F = Lanes::F;
  constexpr int W = Lanes::kWidth;
  const F x = Lanes::load(w) - Lanes::splat(p[0]), y = Lanes::load(w + W) - Lanes::splat(p[1]);
  const F z = Lanes::load(w + 2 * W) - Lanes::splat(p[2]);
  return Lanes::le(x * x + y * y + z * z, Lanes::splat(reach * reach));
}

// The lanes where spheres about the points at `a` and `b` (3 vectors each) with radii summing to
// `reach` touch.
inline unsigned spheresNear(const float* a, const float* b, float reach) {
  using F = Lanes::F;
  constexpr int W = Lanes::kWidth;
  const F dx = Lanes::load(a) - Lanes::load(b);
  const F dy = Lanes::load(a + W) - Lanes::load(b + W);
  const F dz = Lanes::load(a + 2 * W) - Lanes::load(b + 2 * W);
  return Lanes::le(dx * dx + dy * dy + dz * dz, Lanes::splat(reach * reach));
}

struct BatchState {
  const BatchModel& m;
  const SphereArrays& sm;  // the world's covering spheres, which the shapes' cover ranges index
  float* frames;
  float* centres;   // per body
  float* bounds;    // per shape
  float* cover;     // per covering sphere
  float* inner;     // per inscribed sphere
  char* placed;     // per body (its bounds), then per shape (its cover), then per shape (its inscribed spheres)
  int* open_pairs;  // the pairs left open, and their lanes
  unsigned* open_lanes;
  int open_count = 0;
  unsigned colliding = 0, undecided = 0;

  void leaveOpen(int pair, unsigned lanes) {
    if (!lanes) return;
    undecided |= lanes;
    if (open_count > 0 && open_pairs[open_count - 1] == pair) {
      open_lanes[open_count - 1] |= lanes;
      return;
    }
    open_pairs[open_count] = pair;
    open_lanes[open_count++] = lanes;
  }

  // The bounding spheres of body b's shapes, on first use in this batch.
  void placeBody(int b) {
    const BatchBody& body = m.bodies[b];
    placeOnce(placed[b], b, m.bounds, m.shapes[body.shape_begin].bound, m.shapes[body.shape_end - 1].bound + 1, bounds);
  }

  // Spheres [begin, end) of `spheres`, in body b's frame, placed in the world into `out` unless `done`.
  void placeOnce(char& done, int b, const SphereArrays& spheres, int begin, int end, float* out) {
    if (done) return;
    done = 1;
    placePoints(frames + m.bodies[b].frame * 12 * Lanes::kWidth, spheres.x.data() + begin, spheres.y.data() + begin,
                spheres.z.data() + begin, end - begin, out + 3 * begin * Lanes::kWidth);
  }

  // The covering spheres of shape i (of body b), on first use in this batch.
  void placeCover(int b, int i) {
    const BatchShape& shape = m.shapes[i];
    placeOnce(placed[m.bodies.size() + i], b, sm, shape.cover_begin, shape.cover_end, cover);
  }

  // The inscribed spheres of shape i (of body b), on first use in this batch.
  void placeInner(int b, int i) {
    const BatchShape& shape = m.shapes[i];
    placeOnce(placed[m.bodies.size() + m.shapes.size() + i], b, m.inner, shape.inner_begin, shape.inner_end, inner);
  }

  // The lanes of `lanes` where one of spheres [begin, end) (world centres at `at`, radii `r`) touches
  // the primitive; stops once all of them have.
  static unsigned touching(const LanePrimitive& p, const float* at, const float* r, int begin, int end,
                           unsigned lanes) {
    unsigned hit = 0;
    for (int k = begin; k < end && (hit & lanes) != lanes; ++k) hit |= p.near(at + 3 * k * Lanes::kWidth, r[k]);
    return hit & lanes;
  }

  // Moving body b against a fixed primitive; `pair` names the pair.
  // `near_body`: the lanes where the body's bounding sphere meets the primitive.
  void againstFixed(int pair, int b, const LanePrimitive& p, unsigned near_body) {
    constexpr int W = Lanes::kWidth;
    placeBody(b);
    const BatchBody& body = m.bodies[b];
    unsigned left = 0;
    for (int i = body.shape_begin; i < body.shape_end; ++i) {
      const BatchShape& shape = m.shapes[i];
      const unsigned near = p.near(bounds + 3 * shape.bound * W, m.bounds.r[shape.bound]) & near_body;
      if (!near) continue;
      placeCover(b, i);
      const unsigned touch = touching(p, cover, sm.r.data(), shape.cover_begin, shape.cover_end, near);
      if (!touch) continue;
      placeInner(b, i);
      const unsigned proved = touching(p, inner, m.inner.r.data(), shape.inner_begin, shape.inner_end, touch);
      colliding |= proved;
      left |= touch & ~proved;
    }
    leaveOpen(pair, left & ~colliding);
  }

  // Moving bodies a and b against each other; `pair` names the pair, `near_bodies` the lanes where
  // their bounding spheres meet.
  void againstMoving(int pair, int a, int b, unsigned near_bodies) {
    constexpr int W = Lanes::kWidth;
    const BatchBody &ba = m.bodies[a], &bb = m.bodies[b];
    placeBody(a);
    placeBody(b);
    unsigned left = 0;
    for (int i = ba.shape_begin; i < ba.shape_end; ++i) {
      const BatchShape& si = m.shapes[i];
      for (int j = bb.shape_begin; j < bb.shape_end; ++j) {
        const BatchShape& sj = m.shapes[j];
        const unsigned near = spheresNear(bounds + 3 * si.bound * W, bounds + 3 * sj.bound * W,
                                          m.bounds.r[si.bound] + m.bounds.r[sj.bound]) &
                              near_bodies;
        if (!near) continue;
        placeCover(a, i);
        placeCover(b, j);
        unsigned touch = 0;
        for (int k = si.cover_begin; k < si.cover_end && (touch & near) != near; ++k) {
          // This sphere against the other shape's bounding sphere first, then against its cover.
          const unsigned reach =
              spheresNear(cover + 3 * k * W, bounds + 3 * sj.bound * W, sm.r[k] + m.bounds.r[sj.bound]) & near;
          for (int l = sj.cover_begin; reach && l < sj.cover_end && (touch & reach) != reach; ++l) {
            touch |= spheresNear(cover + 3 * k * W, cover + 3 * l * W, sm.r[k] + sm.r[l]);
          }
        }
        touch &= near;
        if (!touch) continue;
        placeInner(a, i);
        placeInner(b, j);
        unsigned proved = 0;
        for (int k = si.inner_begin; k < si.inner_end && (proved & touch) != touch; ++k) {
          for (int l = sj.inner_begin; l < sj.inner_end && (proved & touch) != touch; ++l) {
            proved |= spheresNear(inner + 3 * k * W, inner + 3 * l * W, m.inner.r[k] + m.inner.r[l]);
          }
        }
        proved &= touch;
        colliding |= proved;
        left |= touch & ~proved;
      }
    }
    leaveOpen(pair, left & ~colliding);
  }
};

// One batch of n <= kWidth configurations, whose cosines and sines are already in `cs`. The pairs it
// leaves open go to open_pairs and open_lanes (room for every pair), their count to `open_count`.
inline BatchVerdict batchKernel(const BatchModel& m, const BatchWorld& world, int n, const BatchBuffersView& v) {
  constexpr int W = Lanes::kWidth;
  batchForward(m, v.cs, v.frames);
  for (size_t b = 0; b < m.bodies.size(); ++b) {
    const BatchBody& body = m.bodies[b];
    placePoints(v.frames + body.frame * 12 * W, &body.centre[0], &body.centre[1], &body.centre[2], 1,
                v.centres + 3 * b * W);
  }
  BatchState s{m, *world.cover, v.frames, v.centres, v.bounds, v.cover, v.inner, v.placed, v.open_pairs, v.open_lanes};
  const unsigned all = n >= 32 ? ~0u : (1u << n) - 1u;
  // The pairs whose bounding spheres meet on some lane, listed without a branch per pair: in clutter
  // most pairs are apart, and which ones is as good as random.
  int near = 0;
  for (int k = 0; k < world.fixed_count; ++k) {
    const int b = world.fixed_pairs[2 * k];
    const SpherePrimitive& p = world.primitives[world.fixed_pairs[2 * k + 1]];
    const float* centre = v.centres + 3 * b * W;
    unsigned mask = spheresNearPoint(centre, p.p, m.bodies[b].radius + p.outer) & all;
    if (mask) mask &= LanePrimitive(p).near(centre, m.bodies[b].radius);
    v.near_pairs[near] = k;
    v.near_lanes[near] = mask & all;
    near += (mask & all) != 0;
  }
  for (int k = 0; k < world.moving_count; ++k) {
    const int a = world.moving_pairs[2 * k], b = world.moving_pairs[2 * k + 1];
    const unsigned mask =
        spheresNear(v.centres + 3 * a * W, v.centres + 3 * b * W, m.bodies[a].radius + m.bodies[b].radius);
    v.near_pairs[near] = world.fixed_count + k;
    v.near_lanes[near] = mask & all;
    near += (mask & all) != 0;
  }
  for (int i = 0; i < near; ++i) {
    const unsigned lanes = v.near_lanes[i] & ~s.colliding;
    if (!lanes) continue;
    const int k = v.near_pairs[i];
    if (k < world.fixed_count) {
      s.againstFixed(k, world.fixed_pairs[2 * k], LanePrimitive(world.primitives[world.fixed_pairs[2 * k + 1]]), lanes);
    } else {
      const int j = k - world.fixed_count;
      s.againstMoving(k, world.moving_pairs[2 * j], world.moving_pairs[2 * j + 1], lanes);
    }
    if (s.colliding == all) break;
  }
  BatchVerdict out;
  out.colliding = s.colliding & all;
  out.undecided = s.undecided & ~s.colliding & all;
  out.count = s.open_count;
  return out;
}
