#pragma once
// The instruction set the vectorised kernels (obstacle forces, DTW point costs) run on: the best the
// CPU offers, or less when asked, so that every path can be measured on one machine. The environment
// variable CMAPLAN_SIMD (scalar, avx2 or avx512) sets the starting choice; setInstructionSet changes
// it at run time (for benchmarks and tests; not while kernels run on other threads).

#include <string>

namespace cmaplan {

enum class InstructionSet { Scalar = 0, Avx2 = 1, Avx512 = 2 };

/// "scalar", "avx2", "avx512".
const char* toString(InstructionSet set);
/// The set of that name; throws std::invalid_argument naming the choices otherwise.
InstructionSet parseInstructionSet(const std::string& name);

/// The widest set this CPU and this build support (AVX2 needs FMA too; AVX-512 needs AVX-512F).
InstructionSet supportedInstructionSet();
/// The set the kernels use now: CMAPLAN_SIMD's (an unknown value is reported on stderr once and the
/// best set used), else the supported one.
InstructionSet activeInstructionSet();
/// Uses `set`, or the supported set when the CPU lacks `set`; returns the set now in use.
InstructionSet setInstructionSet(InstructionSet set);

}  // namespace cmaplan
