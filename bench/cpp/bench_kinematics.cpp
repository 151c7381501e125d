// cmaplan-bench ik | fk: inverse and forward kinematics on random reachable poses, with KDL's
// solvers run on the same poses in the same process as the peers.

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <random>

#include "bench.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/robot/ik.hpp"
#include "robot/kdl_chain.hpp"

namespace cmaplan::bench {
namespace {

struct Problem {
  Pose target;
  Eigen::VectorXd seed;
};

std::vector<Problem> randomProblems(const RobotModel& robot, long samples, std::uint64_t seed) {
  IkSolver sampler(robot, IkSettings{.seed = seed});
  std::vector<Problem> problems;
  for (long i = 0; i < samples; ++i) {
    const Eigen::VectorXd q = sampler.randomConfiguration();
    problems.push_back({robot.toolPose(q), sampler.randomConfiguration()});
  }
  return problems;
}

bool withinTolerance(const Pose& target, const Pose& reached, double tolerance) {
  const auto e = poseError(target, reached);
  return e.head<3>().norm() < tolerance && e.tail<3>().norm() < tolerance;
}

/// Runs `solveOne(problem, deadline)` on every problem; returns solve rate and timing.
template <typename Solve>
void measure(Report& report, const std::string& prefix, const std::vector<Problem>& problems, Solve solveOne) {
  std::vector<double> ms;
  long solved = 0;
  for (const Problem& p : problems) {
    const auto start = std::chrono::steady_clock::now();
    const bool ok = solveOne(p);
    ms.push_back(elapsedMs(start));
    solved += ok ? 1 : 0;
  }
  const Timing t = summarize(ms);
  report.add(prefix + "solve_rate", static_cast<double>(solved) / static_cast<double>(problems.size()));
  report.add(prefix + "mean_ms", t.mean_ms);
  report.add(prefix + "median_ms", t.median_ms);
  report.add(prefix + "p90_ms", t.p90_ms);
}

/// KDL solvers restarted from random configurations until the budget ends, as TRAC-IK's paper
/// ran them ("KDL" column).
template <typename Solver>
bool kdlSolve(Solver& solver, const RobotModel& robot, const Problem& p, double timeout, std::mt19937_64& rng,
              double tolerance) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                               std::chrono::duration<double>(timeout));
  const int n = robot.dof();
  const KDL::Frame target = detail::toKdl(robot.options().base_pose.inverse() * p.target);
  KDL::JntArray q_init(n), q_out(n);
  for (int i = 0; i < n; ++i) q_init(i) = p.seed[i];
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = robot.lowerLimits(), hi = robot.upperLimits();
  do {
    if (solver.CartToJnt(q_init, target, q_out) >= 0) {
      Eigen::VectorXd q(n);
      for (int i = 0; i < n; ++i) q[i] = q_out(i);
      if (robot.withinLimits(q, 1e-9) && withinTolerance(p.target, robot.toolPose(q), tolerance)) return true;
    }
    for (int i = 0; i < n; ++i) q_init(i) = lo[i] + unit(rng) * (hi[i] - lo[i]);
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

int benchIk(const Args& args) {
  const RobotModel robot = loadRobot(args);
  const long samples = args.getInt("samples", 10000);
  const auto seed = static_cast<std::uint64_t>(args.getInt("seed", 1));
  const double timeout = args.getDouble("timeout", 0.005);
  const bool peers = !args.flag("no-peers");
  const bool json = args.flag("json");
  args.rejectUnused();
  require(samples > 0, "--samples: expected > 0");

  const auto problems = randomProblems(robot, samples, seed);
  IkSettings settings;
  settings.timeout = timeout;
  settings.seed = seed + 1;
  const double tolerance = settings.position_tolerance;
  IkSolver solver(robot, settings);

  Report report;
  report.add("command", std::string("ik"));
  report.add("robot", robot.name());
  report.add("dof", static_cast<long>(robot.dof()));
  report.add("samples", samples);
  report.add("seed", static_cast<long>(seed));
  report.add("timeout_ms", timeout * 1e3);
  measure(report, "", problems, [&](const Problem& p) {
    const IkResult r = solver.solve(p.target, p.seed);
    return r.success && robot.withinLimits(r.q) && withinTolerance(p.target, robot.toolPose(r.q), tolerance);
  });
  if (peers) {
    const KDL::Chain chain = detail::toKdlChain(robot);
    const int n = robot.dof();
    KDL::JntArray q_min(n), q_max(n);
    for (int i = 0; i < n; ++i) {
      q_min(i) = robot.joints()[i].lower;
      q_max(i) = robot.joints()[i].upper;
    }
    std::mt19937_64 rng(seed + 2);
    Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
    KDL::ChainIkSolverPos_LMA lma(chain, weights, tolerance, 500, 1e-15);
    measure(report, "kdl_lma_", problems, [&](const Problem& p) { return kdlSolve(lma, robot, p, timeout, rng, tolerance); });
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainIkSolverVel_pinv vel(chain);
    KDL::ChainIkSolverPos_NR_JL nrjl(chain, q_min, q_max, fk, vel, 100, tolerance);
    measure(report, "kdl_nr_jl_", problems, [&](const Problem& p) { return kdlSolve(nrjl, robot, p, timeout, rng, tolerance); });
  }
  report.print(json);
  return 0;
}

int benchFk(const Args& args) {
  const RobotModel robot = loadRobot(args);
  const long samples = args.getInt("samples", 100000);
  const auto seed = static_cast<std::uint64_t>(args.getInt("seed", 1));
  const bool json = args.flag("json");
  args.rejectUnused();
  require(samples > 0, "--samples: expected > 0");

  IkSolver sampler(robot, IkSettings{.seed = seed});
  std::vector<Eigen::VectorXd> qs;
  for (long i = 0; i < samples; ++i) qs.push_back(sampler.randomConfiguration());

  Report report;
  report.add("command", std::string("fk"));
  report.add("robot", robot.name());
  report.add("samples", samples);
  report.add("seed", static_cast<long>(seed));
  double sink = 0;
  auto rate = [&](const std::string& key, auto&& fn) {
    const auto start = std::chrono::steady_clock::now();
    for (const auto& q : qs) sink += fn(q);
    report.add(key, static_cast<double>(samples) / (elapsedMs(start) * 1e-3));
  };
  rate("calls_per_s", [&](const Eigen::VectorXd& q) { return robot.toolPose(q).translation().x(); });
  std::vector<Pose> poses;
  rate("link_poses_calls_per_s", [&](const Eigen::VectorXd& q) {
    robot.linkPoses(q, poses);
    return poses.back().translation().x();
  });
  rate("jacobian_calls_per_s", [&](const Eigen::VectorXd& q) { return robot.jacobian(q)(0, 0); });
  const KDL::Chain chain = detail::toKdlChain(robot);
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  KDL::JntArray jq(robot.dof());
  KDL::Frame out;
  rate("kdl_calls_per_s", [&](const Eigen::VectorXd& q) {
    for (int i = 0; i < robot.dof(); ++i) jq(i) = q[i];
    kdl_fk.JntToCart(jq, out);
    return out.p.x();
  });
  report.add("checksum", sink);
  report.print(json);
  return 0;
}

}  // namespace

CMAPLAN_BENCH_COMMAND("ik", "IK solve rate and time on random reachable poses (KDL LMA and NR_JL beside)", benchIk);
CMAPLAN_BENCH_COMMAND("fk", "forward kinematics calls per second (tool, all links, Jacobian; KDL beside)", benchFk);

}  // namespace cmaplan::bench
