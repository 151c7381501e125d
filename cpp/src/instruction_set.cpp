#include "cmaplan/instruction_set.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace cmaplan {
namespace {

InstructionSet detect() {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return InstructionSet::Scalar;
  return __builtin_cpu_supports("avx512f") ? InstructionSet::Avx512 : InstructionSet::Avx2;
#else
  return InstructionSet::Scalar;  // the kernels' target pragmas need GCC on x86-64
#endif
}

InstructionSet fromEnvironment() {
  const InstructionSet supported = supportedInstructionSet();
  const char* value = std::getenv("CMAPLAN_SIMD");
  if (value == nullptr || *value == '\0') return supported;
  try {
    return std::min(parseInstructionSet(value), supported);
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "cmaplan: CMAPLAN_SIMD: %s; using %s\n", error.what(), toString(supported));
    return supported;
  }
}

std::atomic<InstructionSet>& active() {
  static std::atomic<InstructionSet> set{fromEnvironment()};
  return set;
}

}  // namespace

const char* toString(InstructionSet set) {
  switch (set) {
    case InstructionSet::Scalar: return "scalar";
    case InstructionSet::Avx2: return "avx2";
    case InstructionSet::Avx512: return "avx512";
  }
  return "unknown";
}

InstructionSet parseInstructionSet(const std::string& name) {
  for (InstructionSet set : {InstructionSet::Scalar, InstructionSet::Avx2, InstructionSet::Avx512}) {
    if (name == toString(set)) return set;
  }
  throw std::invalid_argument("expected scalar, avx2 or avx512, got '" + name + "'");
}

InstructionSet supportedInstructionSet() {
  static const InstructionSet supported = detect();
  return supported;
}

InstructionSet activeInstructionSet() { return active().load(std::memory_order_relaxed); }

InstructionSet setInstructionSet(InstructionSet set) {
  const InstructionSet used = std::min(set, supportedInstructionSet());
  active().store(used, std::memory_order_relaxed);
  return used;
}

}  // namespace cmaplan
