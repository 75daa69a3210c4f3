#include "sphns/io/vtk.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string_view>

#include "sphns/core/atomic_file.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/text.hpp"

namespace sphns {

namespace {
static_assert(std::endian::native == std::endian::little, "VTK writer assumes little endian");

struct Block {
  std::string header;  // the DataArray element, with its offset
  std::vector<char> bytes;
};

template <class T>
std::vector<char> raw(const std::vector<T>& v) {
  std::vector<char> b(v.size() * sizeof(T));
  if (!b.empty())
    std::memcpy(b.data(), v.data(), b.size());
  return b;
}
}  // namespace

template <int Dim, std::floating_point Real>
void write_vtp(const std::filesystem::path& file, const ParticleSet<Dim, Real>& p, double time) {
  const std::size_t n = p.size();
  std::vector<float> points(3 * n, 0.0f), velocity(3 * n, 0.0f), density(n), pressure(n);
  std::vector<std::uint8_t> kind(n);
  // The input number of each particle (ParticleSet::id; i when the set carries none), so that
  // ParaView can follow a particle across snapshots even after losses.
  std::vector<std::uint32_t> id(n);
  std::vector<std::int32_t> connectivity(n), offsets(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k) {
      points[3 * i + k] = static_cast<float>(p.position[k][i]);
      velocity[3 * i + k] = static_cast<float>(p.velocity[k][i]);
    }
    density[i] = static_cast<float>(p.density[i]);
    pressure[i] = static_cast<float>(p.pressure[i]);
    kind[i] = i < p.n_fluid ? 0 : 1;
    id[i] = p.id.size() == n ? p.id[i] : static_cast<std::uint32_t>(i);
    connectivity[i] = static_cast<std::int32_t>(i);
    offsets[i] = static_cast<std::int32_t>(i + 1);
  }
  std::vector<Block> blocks;
  std::uint64_t offset = 0;
  auto add = [&](const std::string& type, const std::string& name, int components,
                 std::vector<char> bytes) {
    std::ostringstream h;
    h << "<DataArray type=\"" << type << "\"";
    if (!name.empty())
      h << " Name=\"" << name << "\"";
    h << " NumberOfComponents=\"" << components << "\" format=\"appended\" offset=\"" << offset
      << "\"/>";
    offset += sizeof(std::uint64_t) + bytes.size();
    blocks.push_back({h.str(), std::move(bytes)});
  };
  add("Float32", "velocity", 3, raw(velocity));
  add("Float32", "density", 1, raw(density));
  add("Float32", "pressure", 1, raw(pressure));
  add("UInt8", "kind", 1, raw(kind));
  add("UInt32", "id", 1, raw(id));
  add("Float32", "", 3, raw(points));
  add("Int32", "connectivity", 1, raw(connectivity));
  add("Int32", "offsets", 1, raw(offsets));

  std::ostringstream head;
  head << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n"
       << "<PolyData>\n"
       << "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
          "format=\"ascii\">"
       << shortest(time) << "</DataArray></FieldData>\n"
       << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
       << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
       << "<PointData Scalars=\"density\" Vectors=\"velocity\">\n";
  for (int b = 0; b < 5; ++b)
    head << blocks[b].header << "\n";
  head << "</PointData>\n<Points>\n" << blocks[5].header << "\n</Points>\n<Verts>\n";
  head << blocks[6].header << "\n" << blocks[7].header << "\n</Verts>\n</Piece>\n</PolyData>\n";
  head << "<AppendedData encoding=\"raw\">\n_";
  // Temporary name, fsync, rename: a snapshot is whole or absent, also after a crash.
  AtomicFile out(file);
  out.write(head.str());
  for (const auto& b : blocks) {
    const std::uint64_t size = b.bytes.size();
    out.write(std::string_view(reinterpret_cast<const char*>(&size), sizeof size));
    out.write(std::string_view(b.bytes.data(), b.bytes.size()));
  }
  out.write("\n</AppendedData>\n</VTKFile>\n");
  out.commit();
}

void write_pvtp(const std::filesystem::path& file, const std::vector<std::string>& pieces) {
  // The arrays of write_vtp's pieces, by name, type and components (no data here).
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "<PPolyData GhostLevel=\"0\">\n"
      "<PPointData Scalars=\"density\" Vectors=\"velocity\">\n"
      "<PDataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\"/>\n"
      "<PDataArray type=\"Float32\" Name=\"density\" NumberOfComponents=\"1\"/>\n"
      "<PDataArray type=\"Float32\" Name=\"pressure\" NumberOfComponents=\"1\"/>\n"
      "<PDataArray type=\"UInt8\" Name=\"kind\" NumberOfComponents=\"1\"/>\n"
      "<PDataArray type=\"UInt32\" Name=\"id\" NumberOfComponents=\"1\"/>\n"
      "</PPointData>\n"
      "<PPoints><PDataArray type=\"Float32\" NumberOfComponents=\"3\"/></PPoints>\n";
  for (const std::string& piece : pieces)
    text += "<Piece Source=\"" + piece + "\"/>\n";
  text += "</PPolyData>\n</VTKFile>\n";
  write_file_atomically(file, text);
}

PvdCollection::PvdCollection(std::filesystem::path file,
                             std::vector<std::pair<double, std::string>> entries)
    : file_(std::move(file)), entries_(std::move(entries)) {}

void PvdCollection::add(double time, const std::string& snapshot) {
  entries_.emplace_back(time, snapshot);
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      "<Collection>\n";
  for (const auto& [t, f] : entries_)
    text += "<DataSet timestep=\"" + shortest(t) + "\" part=\"0\" file=\"" + f + "\"/>\n";
  text += "</Collection>\n</VTKFile>\n";
  write_file_atomically(file_, text);
}

#define SPHNS_INST(D, R) \
  template void write_vtp<D, R>(const std::filesystem::path&, const ParticleSet<D, R>&, double);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
