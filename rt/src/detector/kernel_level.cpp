// Run-time choice of the row kernels from the CPU's features.
#include "dartcatch/rt/detector/kernel_level.hpp"

#include <array>

#include "detector/row_kernels.hpp"

namespace dartcatch::rt {

namespace {

constexpr std::array kCompiled = {
    KernelLevel::scalar,
#ifdef DARTCATCH_HAVE_AVX2
    KernelLevel::avx2,
#endif
#ifdef DARTCATCH_HAVE_AVX512
    KernelLevel::avx512,
#endif
};

bool cpu_has(KernelLevel level) {
  // __builtin_cpu_supports also checks that the OS saves the wide registers (XCR0).
  switch (level) {
    case KernelLevel::scalar:
      return true;
    case KernelLevel::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2") &&
             __builtin_cpu_supports("popcnt");
    case KernelLevel::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("bmi2") &&
             __builtin_cpu_supports("popcnt");
  }
  return false;
}

}  // namespace

std::string_view kernel_level_name(KernelLevel level) {
  switch (level) {
    case KernelLevel::scalar: return "scalar";
    case KernelLevel::avx2: return "avx2";
    case KernelLevel::avx512: return "avx512";
  }
  return "unknown";
}

std::optional<KernelLevel> parse_kernel_level(std::string_view name) {
  for (KernelLevel level : {KernelLevel::scalar, KernelLevel::avx2, KernelLevel::avx512}) {
    if (kernel_level_name(level) == name) return level;
  }
  return std::nullopt;
}

std::span<const KernelLevel> compiled_kernel_levels() { return kCompiled; }

bool kernel_level_runs_here(KernelLevel level) {
  for (KernelLevel compiled : kCompiled) {
    if (compiled == level) return cpu_has(level);
  }
  return false;
}

KernelLevel best_kernel_level() {
  KernelLevel best = KernelLevel::scalar;
  for (KernelLevel level : kCompiled) {
    if (cpu_has(level)) best = level;
  }
  return best;
}

namespace detail {

// The table of a level that runs here (callers check kernel_level_runs_here first).
const RowKernels& row_kernels_for(KernelLevel level) {
  switch (level) {
    case KernelLevel::avx512:
#ifdef DARTCATCH_HAVE_AVX512
      return *avx512_row_kernels();
#else
      break;
#endif
    case KernelLevel::avx2:
#ifdef DARTCATCH_HAVE_AVX2
      return *avx2_row_kernels();
#else
      break;
#endif
    case KernelLevel::scalar:
      break;
  }
  return scalar_row_kernels();
}

}  // namespace detail

}  // namespace dartcatch::rt
