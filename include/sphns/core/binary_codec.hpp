#pragma once
/// \file
/// The codec of the binary files sphns reads back (the solver's state, checkpoint.bin of
/// `sphns run`, windows.bin of the study): fields in native byte order (little endian, checked
/// where the formats are defined), strings and blobs prefixed by their u64 length, and every
/// field read back with its length checked against the bytes there are, so that a damaged file
/// is an InvalidInput naming it, never a read past the end. A detail of the library
/// (sphns::detail), not an interface for users.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "sphns/core/error.hpp"

namespace sphns::detail {

/// Appends fields to a byte string.
class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  /// The u64 length, then the bytes.
  void put_string(std::string_view s) {
    put(std::uint64_t{s.size()});
    bytes_.append(s);
  }
  [[nodiscard]] std::string& bytes() noexcept { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads the fields of `bytes` in order. A field that runs past the end throws InvalidInput
/// "FILE: truncated: the file ends at byte FILE_SIZE while reading the WHAT" + `advice`.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, std::string file, std::uint64_t file_size,
               std::string advice = "")
      : bytes_(bytes), file_(std::move(file)), file_size_(file_size), advice_(std::move(advice)) {}

  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    std::memcpy(&v, take(sizeof v, what).data(), sizeof v);
    return v;
  }
  /// A string written by BinaryWriter::put_string.
  std::string get_string(const char* what) {
    return std::string(take(get<std::uint64_t>(what), what));
  }
  std::string_view take(std::uint64_t n, const char* what) {
    if (n > bytes_.size() - at_) {
      fail("truncated: the file ends at byte " + std::to_string(file_size_) +
           " while reading the " + what + advice_);
    }
    const std::string_view piece = bytes_.substr(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return piece;
  }
  [[nodiscard]] std::size_t position() const noexcept { return at_; }
  [[nodiscard]] bool at_end() const noexcept { return at_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(file_ + ": " + what); }

 private:
  std::string_view bytes_;
  std::string file_;
  std::uint64_t file_size_;
  std::string advice_;
  std::size_t at_ = 0;
};

}  // namespace sphns::detail
