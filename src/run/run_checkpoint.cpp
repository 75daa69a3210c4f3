#include "run_checkpoint.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "sphns/core/atomic_file.hpp"
#include "sphns/core/binary_codec.hpp"
#include "sphns/core/checksum.hpp"
#include "sphns/core/error.hpp"

namespace sphns::detail {

namespace {

static_assert(std::endian::native == std::endian::little, "checkpoints are little endian");

constexpr std::string_view magic = "SPHNSRUN";
constexpr std::size_t checksum_bytes = sizeof(std::uint64_t);

// A field past the end of the body: the file was cut short.
BinaryReader body_reader(std::string_view body, const std::string& file) {
  return BinaryReader(body, file, body.size() + checksum_bytes,
                      " (a partial copy? resume from a complete checkpoint)");
}

RunCheckpoint read_sections(BinaryReader& in) {
  RunCheckpoint c;
  c.sphns_version = in.get_string("sphns version");
  c.config_toml = in.get_string("configuration");
  c.series_rows = in.get<std::uint64_t>("series row count");
  c.next_output = in.get<std::uint64_t>("output index");
  c.next_checkpoint = in.get<std::uint64_t>("checkpoint index");
  c.last_output_time = in.get<double>("last output time");
  c.probe_rows = in.get<std::uint64_t>("probe row count");
  c.next_probe = in.get<std::uint64_t>("probe index");
  const auto snapshots = in.get<std::uint64_t>("snapshot count");
  for (std::uint64_t s = 0; s < snapshots; ++s) {
    const double t = in.get<double>("snapshot time");
    c.snapshots.emplace_back(t, in.get_string("snapshot name"));
  }
  c.solver_state = in.get_string("solver state");
  return c;
}

void check_header(std::string_view bytes, const std::string& file) {
  if (bytes.size() < magic.size() || bytes.substr(0, magic.size()) != magic)
    throw InvalidInput(file + ": not an sphns run checkpoint (bad magic)");
  if (bytes.size() < magic.size() + sizeof(std::uint32_t) + checksum_bytes)
    throw InvalidInput(file + ": truncated: " + std::to_string(bytes.size()) + " bytes");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + magic.size(), sizeof version);
  if (version != run_checkpoint_version) {
    throw InvalidInput(file + ": checkpoint format version " + std::to_string(version) +
                       ", but this sphns reads version " + std::to_string(run_checkpoint_version) +
                       " (resume it with the sphns that wrote it)");
  }
}

}  // namespace

std::string encode_run_checkpoint(const RunCheckpoint& c) {
  BinaryWriter out;
  out.bytes().append(magic);
  out.put(run_checkpoint_version);
  out.put_string(c.sphns_version);
  out.put_string(c.config_toml);
  out.put(c.series_rows);
  out.put(c.next_output);
  out.put(c.next_checkpoint);
  out.put(c.last_output_time);
  out.put(c.probe_rows);
  out.put(c.next_probe);
  out.put(std::uint64_t{c.snapshots.size()});
  for (const auto& [t, name] : c.snapshots) {
    out.put(t);
    out.put_string(name);
  }
  out.put_string(c.solver_state);
  out.put(fnv1a64(out.bytes()));
  return std::move(out.bytes());
}

RunCheckpoint decode_run_checkpoint(std::string_view bytes, const std::string& file) {
  check_header(bytes, file);
  const std::string_view body = bytes.substr(0, bytes.size() - checksum_bytes);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body.size(), sizeof stored);
  const std::size_t header = magic.size() + sizeof(std::uint32_t);
  if (fnv1a64(body) != stored) {
    // A truncated file fails the checksum too; walking the sections tells the two apart.
    BinaryReader walk = body_reader(body, file);
    walk.take(header, "header");
    (void)read_sections(walk);
    throw InvalidInput(file + ": corrupt: the checksum does not match the contents (" +
                       std::to_string(bytes.size()) + " bytes; the file was changed after it " +
                       "was written)");
  }
  BinaryReader in = body_reader(body, file);
  in.take(header, "header");
  RunCheckpoint c = read_sections(in);
  if (in.position() != body.size())
    throw InvalidInput(file + ": corrupt: bytes after the solver state");
  return c;
}

void write_run_checkpoint(const std::filesystem::path& file, const RunCheckpoint& c) {
  write_file_atomically(file, encode_run_checkpoint(c));
}

RunCheckpoint read_run_checkpoint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw InvalidInput(file.string() + ": cannot open the checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw InvalidInput(file.string() + ": cannot read the checkpoint");
  return decode_run_checkpoint(bytes, file.string());
}

}  // namespace sphns::detail
