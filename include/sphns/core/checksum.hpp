#pragma once
/// \file
/// The checksum of the files sphns reads back (checkpoint.bin, the study's journal and window
/// states): it detects corruption and truncation, not tampering.

#include <cstdint>
#include <string_view>

namespace sphns {

/// FNV-1a, 64 bits (Fowler, Noll and Vo), over `bytes`.
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 14695981039346656037ull;
  for (const char ch : bytes) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace sphns
