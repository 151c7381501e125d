// cmaplan-bench dtw: exact DTW (full and Sakoe-Chiba banded) and FastDTW on random smooth series.
//
// Inputs are random walks with seeded Gaussian steps, x of n samples and y of round(ratio * n)
// samples (REFERENCE.md section 4 measured its peers with the second series 1.1 n long). The plain
// keys mean_ms / median_ms are the banded exact DTW (window 0.1 n), the one the scorer uses.

#include <cmath>
#include <random>

#include "bench.hpp"
#include "cmaplan/dmp/dtw.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan::bench {
namespace {

Series randomWalk(long n, long d, std::mt19937_64& rng) {
  std::normal_distribution<double> step(0.0, 0.1);
  Series s(n, d);
  for (long j = 0; j < d; ++j) s(0, j) = step(rng);
  for (long i = 1; i < n; ++i) {
    for (long j = 0; j < d; ++j) s(i, j) = s(i - 1, j) + step(rng);
  }
  return s;
}

template <typename Fn>
void measure(Report& report, const std::string& prefix, const std::vector<std::pair<Series, Series>>& pairs,
             long samples, double& checksum, Fn fn) {
  std::vector<double> ms;
  ms.reserve(samples);
  for (long s = 0; s < samples; ++s) {
    const auto& [x, y] = pairs[static_cast<size_t>(s) % pairs.size()];
    const auto start = std::chrono::steady_clock::now();
    checksum += fn(x, y);
    ms.push_back(elapsedMs(start));
  }
  const Timing t = summarize(ms);
  report.add(prefix + "mean_ms", t.mean_ms);
  report.add(prefix + "median_ms", t.median_ms);
  report.add(prefix + "p90_ms", t.p90_ms);
}

int benchDtw(const Args& args) {
  const long n = args.getInt("n", 300);
  const long d = args.getInt("d", 6);
  const double ratio = args.getDouble("ratio", 1.1);
  const long samples = args.getInt("samples", 2000);
  const auto seed = static_cast<std::uint64_t>(args.getInt("seed", 1));
  const long radius = args.getInt("radius", 1);
  const bool json = args.flag("json");
  args.rejectUnused();
  require(n >= 2 && d >= 1, "--n: expected >= 2 and --d >= 1");
  require(ratio > 0, "--ratio: expected > 0");
  require(samples > 0, "--samples: expected > 0");
  const long m = std::max(2L, std::lround(ratio * static_cast<double>(n)));
  const long window = std::lround(0.1 * static_cast<double>(n));

  // A pool of distinct pairs, cycled through, keeps memory bounded for large --samples.
  std::mt19937_64 rng(seed);
  std::vector<std::pair<Series, Series>> pairs;
  for (long k = 0; k < std::min(samples, 64L); ++k) pairs.emplace_back(randomWalk(n, d, rng), randomWalk(m, d, rng));

  Report report;
  report.add("command", std::string("dtw"));
  report.add("n", n);
  report.add("m", m);
  report.add("d", d);
  report.add("window", window);
  report.add("radius", radius);
  report.add("samples", samples);
  report.add("seed", static_cast<long>(seed));
  double checksum = 0;
  measure(report, "", pairs, samples, checksum,
          [&](const Series& x, const Series& y) { return dtwDistance(x, y, window); });
  measure(report, "full_", pairs, samples, checksum,
          [&](const Series& x, const Series& y) { return dtwDistance(x, y, -1); });
  measure(report, "banded_path_", pairs, samples, checksum, [&](const Series& x, const Series& y) {
    DtwSettings s;
    s.window = window;
    s.return_path = true;
    return dtw(x, y, s).distance;
  });
  measure(report, "fastdtw_", pairs, samples, checksum,
          [&](const Series& x, const Series& y) { return fastDtw(x, y, radius).distance; });
  // How far the approximations are from the exact distance on these inputs.
  double band_excess = 0, fast_excess = 0;
  for (const auto& [x, y] : pairs) {
    const double exact = dtwDistance(x, y, -1);
    band_excess += dtwDistance(x, y, window) / exact - 1;
    fast_excess += fastDtw(x, y, radius).distance / exact - 1;
  }
  report.add("banded_mean_excess", band_excess / static_cast<double>(pairs.size()));
  report.add("fastdtw_mean_excess", fast_excess / static_cast<double>(pairs.size()));
  report.add("checksum", checksum);
  report.print(json);
  return 0;
}

}  // namespace

CMAPLAN_BENCH_COMMAND("dtw", "exact DTW (banded, full) and FastDTW on random walks [--n 300 --d 6 --ratio 1.1]",
                      benchDtw);

}  // namespace cmaplan::bench
