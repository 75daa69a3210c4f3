// windows.bin: the flow's states at the measuring windows, kept so that a resumed study does not
// advance the flow again.
#include <cstring>

#include "sphns/core/error.hpp"
#include "sphns/io/checksum.hpp"
#include "sphns/study/journal.hpp"

namespace sphns::study {

namespace {

constexpr char windows_magic[8] = {'S', 'P', 'H', 'N', 'S', 'W', 'I', 'N'};
constexpr std::uint64_t windows_version = 1;

void put(std::string& out, const void* data, std::size_t size) {
  out.append(static_cast<const char*>(data), size);
}
void put_u64(std::string& out, std::uint64_t v) {
  put(out, &v, sizeof v);
}
void put_f64(std::string& out, double v) {
  put(out, &v, sizeof v);
}
void put_bytes(std::string& out, std::string_view bytes) {
  put_u64(out, bytes.size());
  out.append(bytes);
}

// Reads the fields back, never past the end of the checked bytes.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}
  std::string_view take(std::uint64_t n) {
    if (n > bytes_.size() - at_)
      fail("truncated (a field runs past the end of the file)");
    const std::string_view s = bytes_.substr(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    std::memcpy(&v, take(sizeof v).data(), sizeof v);
    return v;
  }
  double f64() {
    double v = 0;
    std::memcpy(&v, take(sizeof v).data(), sizeof v);
    return v;
  }
  std::string bytes() { return std::string(take(u64())); }
  [[nodiscard]] bool at_end() const noexcept { return at_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(name_ + ": " + what); }

 private:
  std::string_view bytes_;
  const std::string& name_;
  std::size_t at_ = 0;
};

}  // namespace

std::string encode_windows(const AdvancedFlow& flow, const std::string& fingerprint) {
  std::string out(windows_magic, sizeof windows_magic);
  put_u64(out, windows_version);
  put_bytes(out, fingerprint);
  put_u64(out, flow.fluid);
  put_u64(out, flow.boundary);
  put_f64(out, flow.advance_seconds);
  put_u64(out, flow.windows.size());
  for (const WindowState& w : flow.windows) {
    put_f64(out, w.start);
    put_f64(out, w.measured);
    put_u64(out, w.fluid);
    put_bytes(out, w.at_start);
    put_bytes(out, w.at_measure);
  }
  put_u64(out, fnv1a64(out));
  return out;
}

AdvancedFlow decode_windows(std::string_view bytes, const std::string& name,
                            const std::string& fingerprint) {
  Reader head(bytes, name);
  if (bytes.size() < sizeof windows_magic ||
      std::memcmp(bytes.data(), windows_magic, sizeof windows_magic) != 0) {
    head.fail("not an sphns study windows file (bad magic)");
  }
  head.take(sizeof windows_magic);
  if (const std::uint64_t version = head.u64(); version != windows_version) {
    head.fail("format version " + std::to_string(version) + ", this program reads " +
              std::to_string(windows_version));
  }
  if (bytes.size() < sizeof windows_magic + 2 * sizeof(std::uint64_t))
    head.fail("truncated (no checksum)");
  const std::string_view body = bytes.substr(0, bytes.size() - sizeof(std::uint64_t));
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body.size(), sizeof stored);
  if (stored != fnv1a64(body))
    head.fail("checksum mismatch: the file is corrupt or truncated");
  Reader in(body, name);
  in.take(sizeof windows_magic + sizeof(std::uint64_t));
  if (in.bytes() != fingerprint) {
    in.fail(
        "written by a study with another configuration (its fingerprint differs from "
        "config.toml's)");
  }
  AdvancedFlow flow;
  flow.fluid = in.u64();
  flow.boundary = in.u64();
  flow.advance_seconds = in.f64();
  const std::uint64_t count = in.u64();
  for (std::uint64_t k = 0; k < count; ++k) {
    WindowState w;
    w.start = in.f64();
    w.measured = in.f64();
    w.fluid = in.u64();
    w.at_start = in.bytes();
    w.at_measure = in.bytes();
    flow.windows.push_back(std::move(w));
  }
  if (!in.at_end())
    in.fail("unexpected bytes after the last window");
  return flow;
}

}  // namespace sphns::study
