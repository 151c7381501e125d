// libFuzzer target: a demonstration from CSV text, then the DMP imitating it and a rollout.
//
// Every input must give a demonstration (and a trained DMP with a finite rollout) or a
// std::invalid_argument; anything else (a crash, another exception such as std::bad_alloc, a
// sanitizer report, a non-finite rollout of an accepted demonstration) is a finding.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmaplan/dmp/cartesian_dmp.hpp"
#include "cmaplan/dmp/demonstration.hpp"

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_demonstration: %s\n", what);
  std::abort();
}

void checkDemonstration(const cmaplan::Demonstration& demo) {
  if (demo.size() < cmaplan::kMinDemonstrationSamples) fail("accepted too few samples");
  for (int i = 0; i < demo.size(); ++i) {
    if (!std::isfinite(demo.t[i]) || !demo.poses[i].matrix().allFinite()) fail("accepted a non-finite sample");
    if (i > 0 && !(demo.t[i] > demo.t[i - 1])) fail("accepted times that do not increase");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const cmaplan::Demonstration demo = cmaplan::parseDemonstrationCsv(text, "fuzz.csv");
    checkDemonstration(demo);
    const std::vector<double> times(demo.t.data(), demo.t.data() + demo.t.size());
    // Under ASan and UBSan a rollout step costs some 60 times what it does in a release build (a
    // 533,000-step rollout: 41 s against 0.7 s). Rollouts beyond 10,000 steps get a coarser step to
    // keep each input within a second, except beyond the rollout bound, whose refusal (before
    // anything is allocated) is what such inputs check.
    cmaplan::DmpSettings settings;
    const double steps = demo.duration() / settings.dt;
    if (steps > 1e4 && steps <= cmaplan::kMaxDmpSubsteps) settings.dt = demo.duration() / 1e4;
    cmaplan::CartesianDmp dmp(settings);
    dmp.imitate(times, demo.poses);
    const cmaplan::DmpRollout rollout = dmp.rollout();
    for (const auto& pose : rollout.poses) {
      if (!pose.matrix().allFinite()) fail("non-finite rollout of an accepted demonstration");
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
