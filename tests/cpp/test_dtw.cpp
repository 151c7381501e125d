#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "cmaplan/dmp/dtw.hpp"
#include "cmaplan/dmp/similarity.hpp"

namespace cmaplan {
namespace {

// The textbook O(n m) recurrence over the whole matrix; cells outside |i - j| <= band are infinite.
double bruteForceDtw(const Series& x, const Series& y, long band = -1) {
  const long n = x.rows(), m = y.rows();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd acc = Eigen::MatrixXd::Constant(n + 1, m + 1, inf);
  acc(0, 0) = 0;
  for (long i = 1; i <= n; ++i) {
    for (long j = 1; j <= m; ++j) {
      if (band >= 0 && std::labs(i - j) > band) continue;
      const double cost = (x.row(i - 1) - y.row(j - 1)).norm();
      acc(i, j) = cost + std::min({acc(i - 1, j - 1), acc(i - 1, j), acc(i, j - 1)});
    }
  }
  return acc(n, m);
}

Series randomSeries(long n, long d, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Series s(n, d);
  for (long i = 0; i < n; ++i) {
    for (long k = 0; k < d; ++k) s(i, k) = g(rng);
  }
  return s;
}

// Smooth series: a few sinusoids sampled at a warped time.
Series smoothSeries(long n, long d, double warp, double phase) {
  Series s(n, d);
  for (long i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n - 1);
    const double tw = u + warp * std::sin(M_PI * u) * u * (1 - u);
    for (long k = 0; k < d; ++k) s(i, k) = std::sin(2 * M_PI * (tw + 0.1 * k) + phase) + 0.3 * k * tw;
  }
  return s;
}

void expectValidPath(const WarpingPath& path, long n, long m) {
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), std::make_pair(0, 0));
  EXPECT_EQ(path.back(), std::make_pair(static_cast<int>(n - 1), static_cast<int>(m - 1)));
  for (size_t k = 1; k < path.size(); ++k) {
    const int di = path[k].first - path[k - 1].first, dj = path[k].second - path[k - 1].second;
    EXPECT_TRUE(di >= 0 && di <= 1 && dj >= 0 && dj <= 1 && di + dj > 0) << "step " << k;
  }
}

TEST(Dtw, MatchesBruteForceOnRandomShapes) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<long> len(1, 40), dim(1, 7);
  for (int trial = 0; trial < 200; ++trial) {
    const long n = len(rng), m = len(rng), d = dim(rng);
    const Series x = randomSeries(n, d, rng), y = randomSeries(m, d, rng);
    const double ref = bruteForceDtw(x, y);
    EXPECT_NEAR(dtwDistance(x, y), ref, 1e-9 * (1 + ref)) << n << "x" << m << "x" << d;
    DtwSettings with_path;
    with_path.return_path = true;
    EXPECT_NEAR(dtw(x, y, with_path).distance, ref, 1e-9 * (1 + ref));
    EXPECT_NEAR(dtwDistance(y, x), ref, 1e-9 * (1 + ref));
  }
}

TEST(Dtw, BandedMatchesBruteForceBandAndWidensForUnequalLengths) {
  std::mt19937_64 rng(12);
  std::uniform_int_distribution<long> len(2, 50), dim(1, 5), win(0, 12);
  for (int trial = 0; trial < 200; ++trial) {
    const long n = len(rng), m = len(rng), d = dim(rng), w = win(rng);
    const Series x = randomSeries(n, d, rng), y = randomSeries(m, d, rng);
    const long effective = std::max(w, std::labs(n - m));
    const double ref = bruteForceDtw(x, y, effective);
    ASSERT_TRUE(std::isfinite(ref));
    EXPECT_NEAR(dtwDistance(x, y, w), ref, 1e-9 * (1 + ref)) << n << "x" << m << " w=" << w;
    DtwSettings s;
    s.window = w;
    s.return_path = true;
    const DtwResult r = dtw(x, y, s);
    EXPECT_NEAR(r.distance, ref, 1e-9 * (1 + ref));
    for (const auto& [i, j] : r.path) EXPECT_LE(std::abs(i - j), effective);
  }
}

TEST(Dtw, WideBandEqualsFull) {
  std::mt19937_64 rng(13);
  const Series x = randomSeries(60, 3, rng), y = randomSeries(45, 3, rng);
  const double full = dtwDistance(x, y);
  EXPECT_DOUBLE_EQ(dtwDistance(x, y, 60), full);
  EXPECT_DOUBLE_EQ(dtwDistance(x, y, 1000), full);
  EXPECT_GE(dtwDistance(x, y, 15), full);  // a tighter band can only cost more
}

TEST(Dtw, PathIsMonotoneAndItsCostIsTheDistance) {
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    const long n = 5 + trial, m = 60 - trial;
    const Series x = randomSeries(n, 4, rng), y = randomSeries(m, 4, rng);
    DtwSettings s;
    s.return_path = true;
    s.window = trial % 2 ? 8 : -1;
    const DtwResult r = dtw(x, y, s);
    expectValidPath(r.path, n, m);
    EXPECT_NEAR(warpingPathCost(x, y, r.path), r.distance, 1e-9 * (1 + r.distance));
    EXPECT_NEAR(dtwDistance(x, y, s.window), r.distance, 1e-9 * (1 + r.distance));
  }
}

TEST(Dtw, IdenticalSeriesHaveZeroDistanceAndDiagonalPath) {
  const Series x = smoothSeries(30, 3, 0.0, 0.0);
  DtwSettings s;
  s.return_path = true;
  const DtwResult r = dtw(x, x, s);
  EXPECT_EQ(r.distance, 0.0);
  ASSERT_EQ(r.path.size(), 30u);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(r.path[k], std::make_pair(k, k));
}

TEST(Dtw, AcceptsColumnMajorMatrices) {
  std::mt19937_64 rng(15);
  const Series x = randomSeries(20, 3, rng), y = randomSeries(25, 3, rng);
  const Eigen::MatrixXd xc = x, yc = y;
  EXPECT_DOUBLE_EQ(dtwDistance(xc, yc), dtwDistance(x, y));
}

TEST(Dtw, RejectsBadInput) {
  const Series x = Series::Ones(5, 3), y = Series::Ones(6, 3);
  EXPECT_THROW(dtwDistance(Series(0, 3), y), std::invalid_argument);
  EXPECT_THROW(dtwDistance(x, Series(0, 3)), std::invalid_argument);
  EXPECT_THROW(dtwDistance(x, Series::Ones(6, 2)), std::invalid_argument);
  EXPECT_THROW(dtwDistance(Series(5, 0), Series(6, 0)), std::invalid_argument);
  Series bad = y;
  bad(4, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    dtwDistance(x, bad);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 4 of the second series"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fastDtw(x, bad), std::invalid_argument);
  EXPECT_THROW(fastDtw(x, y, -1), std::invalid_argument);
  EXPECT_THROW(warpingPathCost(x, y, {{0, 0}, {2, 2}, {4, 5}}), std::invalid_argument);
}

TEST(FastDtw, NeverBelowExactAndExactWithHugeRadius) {
  std::mt19937_64 rng(16);
  std::uniform_int_distribution<long> len(1, 120), dim(1, 4);
  for (int trial = 0; trial < 100; ++trial) {
    const long n = len(rng), m = len(rng), d = dim(rng);
    const Series x = randomSeries(n, d, rng), y = randomSeries(m, d, rng);
    const double exact = dtwDistance(x, y);
    const DtwResult fast = fastDtw(x, y, 1, true);
    EXPECT_GE(fast.distance, exact - 1e-9 * (1 + exact));
    expectValidPath(fast.path, n, m);
    EXPECT_NEAR(warpingPathCost(x, y, fast.path), fast.distance, 1e-9 * (1 + fast.distance));
    EXPECT_NEAR(fastDtw(x, y, 200).distance, exact, 1e-9 * (1 + exact));
  }
}

TEST(FastDtw, CloseToExactOnSmoothSeries) {
  // Smooth series are where the coarse solution predicts the fine one well (Salvador & Chan
  // report errors of a few percent at radius 1 on such data). Bound loosely: within 10 %.
  for (int trial = 0; trial < 20; ++trial) {
    const long n = 150 + 10 * trial, m = 200 - 3 * trial;
    const Series x = smoothSeries(n, 3, 0.0, 0.0), y = smoothSeries(m, 3, 0.8 + 0.05 * trial, 0.2);
    const double exact = dtwDistance(x, y);
    const double r1 = fastDtw(x, y, 1).distance, r10 = fastDtw(x, y, 10).distance;
    EXPECT_LE(r1, 1.10 * exact + 1e-9) << "trial " << trial;
    EXPECT_LE(r10, 1.10 * exact + 1e-9);
    EXPECT_GE(r10, exact - 1e-9 * (1 + exact));
  }
}

// --- Similarity features and cost ----------------------------------------------------------------

Pose poseAt(const Eigen::Vector3d& p, double tilt) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = p;
  return pose;
}

// A pour-like motion: approach the goal along x while rising, tilt at the end. `timing` warps
// time (u -> u^timing), `bump` adds a spatial detour of that height in the middle.
std::vector<Pose> pourLike(int n, double timing, double bump) {
  std::vector<Pose> poses;
  for (int i = 0; i < n; ++i) {
    const double u = std::pow(static_cast<double>(i) / (n - 1), timing);
    const double s = u * u * (3 - 2 * u);
    const Eigen::Vector3d p(-0.4 + 0.4 * s, 0.02 * std::sin(M_PI * s), 0.1 + 0.2 * s + bump * std::sin(M_PI * u));
    poses.push_back(poseAt(p, 2.2 * std::max(0.0, (s - 0.6) / 0.4)));
  }
  return poses;
}

TEST(Similarity, FeaturesAreNormalisedAndShaped) {
  const auto poses = pourLike(161, 1.0, 0.0);
  const Pose goal = poses.back();
  const Series f2 = similarityFeatures(poses, goal, FeatureSet::Translation2d);
  EXPECT_EQ(f2.rows(), 161);
  EXPECT_EQ(f2.cols(), 2);
  const Series f6 = similarityFeatures(poses, goal, FeatureSet::OrientationAware);
  EXPECT_EQ(f6.rows(), 21);  // 0, 8, ..., 160
  EXPECT_EQ(f6.cols(), 6);
  for (const Series* f : {&f2, &f6}) {
    EXPECT_GE(f->minCoeff(), 0.0);
    EXPECT_LE(f->maxCoeff(), 1.0);
  }
  // Rotation about y only: qx and qz are constant (0) and map to 0; qy and qw span [0, 1].
  EXPECT_EQ(f6.col(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(f6.col(4).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(f6.col(3).maxCoeff(), 1.0);
  EXPECT_DOUBLE_EQ(f6.col(1).minCoeff(), 0.0);
  EXPECT_EQ(similarityFeatures(pourLike(20, 1.0, 0.0), goal, FeatureSet::OrientationAware).rows(), 4);  // 0 8 16 19
}

TEST(Similarity, Translation2dIsInvariantToRotationAboutTheGoalsVertical) {
  const auto poses = pourLike(80, 1.0, 0.0);
  const Pose goal = poses.back();
  Pose turn = Pose::Identity();
  turn.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turn = Eigen::Translation3d(goal.translation()) * turn * Eigen::Translation3d(-goal.translation());
  std::vector<Pose> turned;
  for (const Pose& p : poses) turned.push_back(turn * p);
  const Series a = similarityFeatures(poses, goal, FeatureSet::Translation2d);
  const Series b = similarityFeatures(turned, turn * goal, FeatureSet::Translation2d);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Similarity, SelfCostIsZeroAndTimeWarpCostsLessThanSpatialDistortion) {
  const auto reference = pourLike(200, 1.0, 0.0);
  const auto stretched = pourLike(260, 1.3, 0.0);  // slower start, longer
  const auto distorted = pourLike(200, 1.0, 0.08);
  for (FeatureSet fs : {FeatureSet::Translation2d, FeatureSet::OrientationAware, FeatureSet::Shape}) {
    for (DtwMethod method : {DtwMethod::Exact, DtwMethod::FastDtw}) {
      SimilaritySettings s;
      s.features = fs;
      s.method = method;
      const Pose g = reference.back();
      EXPECT_EQ(similarityCost(reference, g, reference, g, s), 0.0);
      const double warp = similarityCost(stretched, stretched.back(), reference, g, s);
      const double bent = similarityCost(distorted, distorted.back(), reference, g, s);
      EXPECT_GT(warp, 0.0);
      EXPECT_LT(warp, bent) << "feature set " << static_cast<int>(fs) << " method " << static_cast<int>(method);
    }
  }
}

// The same motion with every pose turned about its own z axis (a cup grasped from another side).
std::vector<Pose> spun(const std::vector<Pose>& poses, double angle) {
  std::vector<Pose> out;
  for (Pose p : poses) {
    p.linear() = p.linear() * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(p);
  }
  return out;
}

TEST(Similarity, ShapeKeepsOrientationsAndScalesPositionsByTheExtent) {
  const auto poses = pourLike(161, 1.0, 0.0);
  const Series f = similarityFeatures(poses, poses.back(), FeatureSet::Shape);
  EXPECT_EQ(f.rows(), 21);
  EXPECT_EQ(f.cols(), 6);
  // Positions over the motion's largest distance from its final point: the start is at distance 1.
  EXPECT_NEAR(std::hypot(f(0, 0), f(0, 1)), 1.0, 1e-12);
  EXPECT_LT(f.row(20).head<2>().norm(), 1e-12);
  // The quaternion as it is (a rotation about y: qx = qz = 0, qw from 1 down), not stretched to [0, 1].
  EXPECT_DOUBLE_EQ(f(0, 5), 1.0);
  EXPECT_LT(f.col(5).minCoeff(), 0.5);
  EXPECT_LT(f.col(2).cwiseAbs().maxCoeff(), 1e-12);
  SimilaritySettings axis;
  axis.symmetry_axis = Eigen::Vector3d::UnitZ();
  const Series g = similarityFeatures(poses, poses.back(), axis);
  EXPECT_EQ(g.cols(), 5);
  for (Eigen::Index r = 0; r < g.rows(); ++r) EXPECT_NEAR(g.row(r).tail<3>().norm(), 1.0, 1e-12);
}

TEST(Similarity, ShapeIgnoresSizeAndTheSpinAboutASymmetryAxis) {
  const auto reference = pourLike(200, 1.0, 0.0);
  std::vector<Pose> larger;
  for (Pose p : reference) {
    p.translation() *= 1.7;
    larger.push_back(p);
  }
  SimilaritySettings shape;
  const Pose g = reference.back();
  EXPECT_LT(similarityCost(larger, larger.back(), reference, g, shape), 1e-12);
  const auto turned = spun(reference, 1.3);
  EXPECT_GT(similarityCost(turned, turned.back(), reference, g, shape), 0.05);  // the spin counts
  shape.symmetry_axis = Eigen::Vector3d::UnitZ();
  EXPECT_LT(similarityCost(turned, turned.back(), reference, g, shape), 1e-12);  // unless the tool is symmetric
  const auto distorted = pourLike(200, 1.0, 0.08);
  EXPECT_GT(similarityCost(distorted, distorted.back(), reference, g, shape), 0.01);
  shape.symmetry_axis = Eigen::Vector3d(0.0, std::numeric_limits<double>::quiet_NaN(), 1.0);
  EXPECT_THROW(similarityCost(turned, turned.back(), reference, g, shape), std::invalid_argument);
}

TEST(Similarity, RejectsBadInput) {
  const auto poses = pourLike(30, 1.0, 0.0);
  EXPECT_THROW(similarityFeatures({}, Pose::Identity(), FeatureSet::Translation2d), std::invalid_argument);
  EXPECT_THROW(similarityFeatures(poses, Pose::Identity(), FeatureSet::Translation2d, -2), std::invalid_argument);
  auto bad = poses;
  bad[3].translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(similarityFeatures(bad, Pose::Identity(), FeatureSet::OrientationAware), std::invalid_argument);
}

}  // namespace
}  // namespace cmaplan
