// cmaplan-bench dmp: time of one obstacle-aware Cartesian DMP rollout on a synthetic pouring-like
// demonstration, with random boxes and cylinders placed around its path. Options beyond the usual:
// --substeps N, --cutoff C|none (ObstaclePotentialSettings.cutoff_isopotential), --max-distance M (how far
// from the path obstacles may be placed, default 0.25 m).

#include <algorithm>
#include <cmath>
#include <ctime>
#include <random>

#include "bench.hpp"
#include "cmaplan/dmp/cartesian_dmp.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;

Pose makePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose pose = Pose::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = p;
  return pose;
}

// Minimum-jerk transfer with a 12 cm lift; the cup tilts by 100 degrees along a slerp.
void pouringDemo(long samples, double duration, std::vector<double>& t, std::vector<Pose>& poses) {
  const Eigen::Vector3d p0(0.4, -0.2, 0.25), p1(0.6, 0.2, 0.35);
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(100.0 * kPi / 180.0, Eigen::Vector3d::UnitX()));
  for (long j = 0; j < samples; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(samples - 1);
    const double sigma = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    t.push_back(u * duration);
    poses.push_back(
        makePose(p0 + sigma * (p1 - p0) + Eigen::Vector3d(0, 0, 0.12 * std::sin(kPi * sigma)), q0.slerp(sigma, q1)));
  }
}

// CPU time of this thread [ms]: unlike wall time it does not count the time other processes hold the core.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

struct CpuTiming {
  double median_ms = 0, min_ms = 0;
};

struct Timings {
  Timing wall;
  CpuTiming cpu;
};

CpuTiming cpuSummary(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front()};
}

// Hand, cup centre, then points around a 4 cm rim 10 cm above the hand.
std::vector<Eigen::Vector3d> controlPoints(long count) {
  std::vector<Eigen::Vector3d> points;
  for (long i = 0; i < count; ++i) {
    if (i == 0) {
      points.emplace_back(0, 0, 0);
    } else if (i == 1) {
      points.emplace_back(0, 0, 0.06);
    } else {
      const double a = 2 * kPi * static_cast<double>(i - 2) / static_cast<double>(std::max(1L, count - 2));
      points.emplace_back(0.04 * std::cos(a), 0.04 * std::sin(a), 0.1);
    }
  }
  return points;
}

// Random boxes and cylinders 8 cm to `max_distance` beside random points of the demonstrated path,
// none touching the control points at the start or the goal.
ObstaclePotential randomObstacles(long count, double max_distance, const std::vector<Pose>& path, const Pose& start,
                                  const Pose& goal, const std::vector<Eigen::Vector3d>& points,
                                  const ObstaclePotentialSettings& settings, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ObstaclePotential potential(settings);
  while (static_cast<long>(potential.size()) < count) {
    const Pose& along = path[static_cast<size_t>((0.2 + 0.6 * unit(rng)) * static_cast<double>(path.size() - 1))];
    const double heading = 2 * kPi * unit(rng), radius = 0.08 + (max_distance - 0.08) * unit(rng);
    const Eigen::Vector3d centre =
        along.translation() +
        Eigen::Vector3d(radius * std::cos(heading), radius * std::sin(heading), 0.2 * unit(rng) - 0.1);
    CollisionShape shape;
    if (potential.size() % 2 == 0) {
      shape.type = CollisionShape::Type::Box;
      shape.size = Eigen::Vector3d(0.03 + 0.07 * unit(rng), 0.03 + 0.07 * unit(rng), 0.03 + 0.07 * unit(rng));
    } else {
      shape.type = CollisionShape::Type::Cylinder;
      shape.size = Eigen::Vector3d(0.02 + 0.03 * unit(rng), 0.05 + 0.15 * unit(rng), 0);
    }
    const Pose pose =
        makePose(centre, Eigen::Quaterniond(Eigen::AngleAxisd(2 * kPi * unit(rng), Eigen::Vector3d::UnitZ())));
    const Superquadric sq = Superquadric::fit(shape, pose, settings);
    bool clear = true;
    for (const Pose* end : {&start, &goal}) {
      for (const auto& p : points) clear = clear && sq.value(*end * p) > 1.0;
    }
    if (clear) potential.add(sq);
  }
  return potential;
}

int benchDmp(const Args& args) {
  const long steps = args.getInt("steps", 1000);
  const long obstacles = args.getInt("obstacles", 10);
  const long points_count = args.getInt("control-points", 3);
  const long samples = args.getInt("samples", 200);
  const long substeps = args.getInt("substeps", 1);
  const auto seed = static_cast<std::uint64_t>(args.getInt("seed", 1));
  ObstaclePotentialSettings field_settings;
  if (args.get("cutoff", "none") != "none") field_settings.cutoff_isopotential = args.getDouble("cutoff", 0.0);
  const double max_distance = args.getDouble("max-distance", 0.25);
  const bool json = args.flag("json");
  args.rejectUnused();
  require(steps >= 2, "--steps: expected >= 2");
  require(obstacles >= 0, "--obstacles: expected >= 0");
  require(points_count >= 1, "--control-points: expected >= 1");
  require(samples > 0, "--samples: expected > 0");
  require(substeps >= 1, "--substeps: expected >= 1");
  require(max_distance > 0.08, "--max-distance: expected > 0.08 m");

  const double duration = 2.0;
  std::vector<double> t;
  std::vector<Pose> demo;
  pouringDemo(steps + 1, duration, t, demo);
  DmpSettings settings;
  settings.dt = duration / static_cast<double>(steps);
  settings.substeps = static_cast<int>(substeps);
  CartesianDmp dmp(settings);
  std::vector<double> imitate_ms;
  for (int i = 0; i < 5; ++i) {
    const auto start = std::chrono::steady_clock::now();
    dmp.imitate(t, demo);
    imitate_ms.push_back(elapsedMs(start));
  }
  // A generalised query: the goal turned by 30 degrees about z around the start.
  Pose turn = Pose::Identity();
  turn.translate(demo.front().translation());
  turn.rotate(Eigen::AngleAxisd(kPi / 6, Eigen::Vector3d::UnitZ()));
  turn.translate(-demo.front().translation());
  const Pose start = demo.front(), goal = turn * demo.back();
  dmp.configure(start, goal);

  std::mt19937_64 rng(seed);
  const std::vector<Eigen::Vector3d> points = controlPoints(points_count);
  const DmpRollout free = dmp.rollout();
  const ObstaclePotential potential =
      randomObstacles(obstacles, max_distance, free.poses, start, goal, points, field_settings, rng);
  // The same scene without the cutoff, to report what skipping far obstacles changes.
  ObstaclePotentialSettings uncut_settings = field_settings;
  uncut_settings.cutoff_isopotential = std::numeric_limits<double>::infinity();
  ObstaclePotential uncut(uncut_settings);
  for (const Superquadric& sq : potential.superquadrics()) uncut.add(sq);

  auto time = [&](const ObstaclePotential* field) {
    DmpRollout out;
    for (int i = 0; i < 5; ++i) dmp.rollout(field, points, out);  // warm up, grow the buffers
    std::vector<double> ms, cpu_ms;
    for (long i = 0; i < samples; ++i) {
      const auto begin = std::chrono::steady_clock::now();
      const double cpu_begin = threadCpuMs();
      dmp.rollout(field, points, out);
      cpu_ms.push_back(threadCpuMs() - cpu_begin);
      ms.push_back(elapsedMs(begin));
    }
    return std::make_pair(Timings{summarize(ms), cpuSummary(cpu_ms)}, out);
  };
  const auto [timing, rollout] = time(&potential);
  const auto [free_timing, unused] = time(nullptr);
  (void)unused;
  // The same rollout on every kernel path this CPU has, in this one run.
  const InstructionSet asked = activeInstructionSet();
  std::vector<std::pair<InstructionSet, Timings>> paths;
  for (InstructionSet set : {InstructionSet::Scalar, InstructionSet::Avx2, InstructionSet::Avx512}) {
    if (setInstructionSet(set) != set) continue;
    paths.emplace_back(set, time(&potential).first);
  }
  setInstructionSet(asked);

  // How much work the cutoff left: (step, control point, obstacle) triples inside C < cutoff.
  long active = 0, total = 0;
  double min_c = std::numeric_limits<double>::infinity();
  for (const Pose& pose : rollout.poses) {
    for (const auto& p : points) {
      for (const Superquadric& sq : potential.superquadrics()) {
        const double c = sq.value(pose * p);
        active += c < potential.settings().cutoff_isopotential ? 1 : 0;
        ++total;
        min_c = std::min(min_c, c);
      }
    }
  }

  Report report;
  report.add("command", std::string("dmp"));
  report.add("steps", steps);
  report.add("substeps", substeps);
  report.add("obstacles", obstacles);
  report.add("max_distance_m", max_distance);
  report.add("control_points", points_count);
  report.add("samples", samples);
  report.add("seed", static_cast<long>(seed));
  report.add("mean_ms", timing.wall.mean_ms);
  report.add("median_ms", timing.wall.median_ms);
  report.add("p90_ms", timing.wall.p90_ms);
  report.add("cpu_median_ms", timing.cpu.median_ms);
  report.add("cpu_min_ms", timing.cpu.min_ms);
  report.add("free_mean_ms", free_timing.wall.mean_ms);
  report.add("free_median_ms", free_timing.wall.median_ms);
  report.add("free_cpu_median_ms", free_timing.cpu.median_ms);
  report.add("free_cpu_min_ms", free_timing.cpu.min_ms);
  report.add("simd", std::string(toString(activeInstructionSet())));
  report.add("vectorised_forces", std::string(ObstaclePotential::vectorised() ? "avx2" : "scalar"));
  for (const auto& [set, t] : paths) {
    report.add(std::string("median_ms_") + toString(set), t.wall.median_ms);
    report.add(std::string("cpu_min_ms_") + toString(set), t.cpu.min_ms);
  }
  report.add("imitate_ms", summarize(imitate_ms).median_ms);
  report.add("active_pair_fraction", total ? static_cast<double>(active) / static_cast<double>(total) : 0.0);
  report.add("min_isopotential", min_c);
  const DmpRollout reference = dmp.rollout(&uncut, points);
  double cutoff_error = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    cutoff_error = std::max(cutoff_error, (reference.poses[i].translation() - rollout.poses[i].translation()).norm());
  }
  if (std::isfinite(field_settings.cutoff_isopotential)) {
    report.add("cutoff_isopotential", field_settings.cutoff_isopotential);
  } else {
    report.add("cutoff_isopotential", std::string("none"));
  }
  report.add("cutoff_error_m", cutoff_error);
  report.add("deviation_m", [&] {
    double d = 0;
    for (size_t i = 0; i < free.size(); ++i)
      d = std::max(d, (free.poses[i].translation() - rollout.poses[i].translation()).norm());
    return d;
  }());
  report.add("goal_error_m", (rollout.poses.back().translation() - goal.translation()).norm());
  report.print(json);
  return 0;
}

}  // namespace

CMAPLAN_BENCH_COMMAND("dmp", "one obstacle-aware Cartesian DMP rollout (--steps, --obstacles, --control-points)",
                      benchDmp);

}  // namespace cmaplan::bench
