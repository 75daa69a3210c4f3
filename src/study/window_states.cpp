// windows.bin: the flow's states at the measuring windows, kept so that a resumed study does not
// advance the flow again.
#include <cstring>
#include <string>
#include <utility>

#include "sphns/core/binary_codec.hpp"
#include "sphns/core/checksum.hpp"
#include "sphns/core/error.hpp"
#include "sphns/study/journal.hpp"

namespace sphns::study {

namespace {

constexpr char windows_magic[8] = {'S', 'P', 'H', 'N', 'S', 'W', 'I', 'N'};
constexpr std::uint64_t windows_version = 1;

using detail::BinaryReader;
using detail::BinaryWriter;

}  // namespace

std::string encode_windows(const AdvancedFlow& flow, const std::string& fingerprint) {
  BinaryWriter out;
  out.bytes().append(windows_magic, sizeof windows_magic);
  out.put(windows_version);
  out.put_string(fingerprint);
  out.put(std::uint64_t{flow.fluid});
  out.put(std::uint64_t{flow.boundary});
  out.put(flow.advance_seconds);
  out.put(std::uint64_t{flow.windows.size()});
  for (const WindowState& w : flow.windows) {
    out.put(w.start);
    out.put(w.measured);
    out.put(std::uint64_t{w.fluid});
    out.put_string(w.at_start);
    out.put_string(w.at_measure);
  }
  out.put(fnv1a64(out.bytes()));
  return std::move(out.bytes());
}

AdvancedFlow decode_windows(std::string_view bytes, const std::string& name,
                            const std::string& fingerprint) {
  BinaryReader head(bytes, name, bytes.size());
  if (bytes.size() < sizeof windows_magic ||
      std::memcmp(bytes.data(), windows_magic, sizeof windows_magic) != 0) {
    head.fail("not an sphns study windows file (bad magic)");
  }
  head.take(sizeof windows_magic, "magic");
  if (const auto version = head.get<std::uint64_t>("version"); version != windows_version) {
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
  BinaryReader in(body, name, bytes.size());
  in.take(sizeof windows_magic + sizeof(std::uint64_t), "header");
  if (in.get_string("fingerprint") != fingerprint) {
    in.fail(
        "written by a study with another configuration (its fingerprint differs from "
        "config.toml's)");
  }
  AdvancedFlow flow;
  flow.fluid = in.get<std::uint64_t>("fluid count");
  flow.boundary = in.get<std::uint64_t>("boundary count");
  flow.advance_seconds = in.get<double>("advance time");
  const auto count = in.get<std::uint64_t>("window count");
  for (std::uint64_t k = 0; k < count; ++k) {
    WindowState w;
    w.start = in.get<double>("window start");
    w.measured = in.get<double>("window time");
    w.fluid = in.get<std::uint64_t>("window fluid count");
    w.at_start = in.get_string("window state");
    w.at_measure = in.get_string("window state");
    flow.windows.push_back(std::move(w));
  }
  if (!in.at_end())
    in.fail("unexpected bytes after the last window");
  return flow;
}

}  // namespace sphns::study
