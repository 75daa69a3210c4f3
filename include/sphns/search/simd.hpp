#pragma once
/// \file
/// Which SIMD instruction set the search kernels run on. The kernels are compiled for several
/// targets (Google Highway, on x86-64: SSSE3, SSE4, AVX2, AVX3 and AVX3_DL (AVX-512), and the
/// portable fallback, named SCALAR or EMU128 by the Highway build) and the best one the CPU
/// supports is chosen at run time, so a plain build runs the CPU's best kernels without
/// -march=native. Every target returns bit-identical lists.

#include <string>
#include <string_view>
#include <vector>

namespace sphns {

/// The target the dispatcher uses now, e.g. "AVX3" (AVX-512), "AVX2", "SSE4", "SCALAR".
[[nodiscard]] std::string simd_target();

/// Every target compiled into the library that this CPU can run, best first.
[[nodiscard]] std::vector<std::string> available_simd_targets();

/// For tests and benchmarks: make the dispatcher use the named target (one of
/// available_simd_targets()) from now on, process-wide. Throws InvalidParameter naming the
/// available targets otherwise. Not thread-safe: call it while no search runs.
void force_simd_target(std::string_view name);

/// Undoes force_simd_target: the dispatcher picks the best target again.
void reset_simd_target();

}  // namespace sphns
