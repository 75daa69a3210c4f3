#include "sphns/search/simd.hpp"

#include <hwy/highway.h>
#include <hwy/targets.h>

#include <cstdint>

#include "sphns/core/error.hpp"
#include "sphns/search/detail/cell_scan.hpp"

namespace sphns {

namespace {
/// The target force_simd_target set (a Highway bit), 0 when none.
std::int64_t forced_target = 0;

/// The compiled targets this CPU supports, as Highway bits, best (lowest bit) first. A forced
/// target mocks SupportedTargets(), so the mock is lifted while the CPU is asked.
std::vector<std::int64_t> runnable_targets() {
  if (forced_target != 0)
    hwy::SetSupportedTargetsForTest(0);
  const std::int64_t supported = hwy::SupportedTargets();
  if (forced_target != 0)
    hwy::SetSupportedTargetsForTest(forced_target);
  std::vector<std::int64_t> out;
  for (std::int64_t bits = supported & HWY_TARGETS; bits != 0; bits &= bits - 1)
    out.push_back(bits & -bits);
  return out;
}
}  // namespace

std::string simd_target() {
  return detail::dispatched_target_name();
}

std::vector<std::string> available_simd_targets() {
  std::vector<std::string> names;
  for (const std::int64_t t : runnable_targets())
    names.emplace_back(hwy::TargetName(t));
  return names;
}

void force_simd_target(std::string_view name) {
  std::string accepted;
  for (const std::int64_t t : runnable_targets()) {
    if (name == hwy::TargetName(t)) {
      forced_target = t;
      hwy::SetSupportedTargetsForTest(t);
      return;
    }
    accepted += (accepted.empty() ? "" : ", ") + std::string(hwy::TargetName(t));
  }
  throw InvalidParameter("SIMD target '" + std::string(name) +
                         "' is not available; this build and CPU offer: " + accepted);
}

void reset_simd_target() {
  forced_target = 0;
  hwy::SetSupportedTargetsForTest(0);
}

}  // namespace sphns
