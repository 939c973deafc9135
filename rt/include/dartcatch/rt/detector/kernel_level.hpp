#pragma once
// Which implementation of the per-pixel stages a FastDetector runs. Chosen at run time from the
// CPU's features, because the target box may have AVX-512, only AVX2, or neither; tests and
// benchmarks force each level.
#include <optional>
#include <span>
#include <string_view>

namespace dartcatch::rt {

enum class KernelLevel : int {
  scalar = 0,  // portable C++: runs everywhere (the fallback below AVX2)
  avx2 = 1,    // AVX2 + BMI2 + POPCNT
  avx512 = 2,  // AVX-512 F/BW/VL + BMI2 + POPCNT
};

std::string_view kernel_level_name(KernelLevel level);
std::optional<KernelLevel> parse_kernel_level(std::string_view name);  // "scalar", "avx2", "avx512"

// The levels compiled into this binary, lowest first (scalar is always there).
std::span<const KernelLevel> compiled_kernel_levels();
// Compiled in and supported by this CPU.
bool kernel_level_runs_here(KernelLevel level);
// The best level that runs here.
KernelLevel best_kernel_level();

}  // namespace dartcatch::rt
