#include "sphns/io/vtk.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "../search/instantiate.hpp"
#include "sphns/core/error.hpp"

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

  std::ofstream out(file, std::ios::binary);
  if (!out)
    throw InvalidInput("cannot write " + file.string());
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
      << "<PolyData>\n"
      << "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
         "format=\"ascii\">"
      << std::setprecision(17) << time << "</DataArray></FieldData>\n"
      << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
      << "<PointData Scalars=\"density\" Vectors=\"velocity\">\n";
  for (int b = 0; b < 5; ++b)
    out << blocks[b].header << "\n";
  out << "</PointData>\n<Points>\n" << blocks[5].header << "\n</Points>\n<Verts>\n";
  out << blocks[6].header << "\n" << blocks[7].header << "\n</Verts>\n</Piece>\n</PolyData>\n";
  out << "<AppendedData encoding=\"raw\">\n_";
  for (const auto& b : blocks) {
    const std::uint64_t size = b.bytes.size();
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(b.bytes.data(), static_cast<std::streamsize>(b.bytes.size()));
  }
  out << "\n</AppendedData>\n</VTKFile>\n";
  if (!out)
    throw InvalidInput("write failed: " + file.string());
}

void PvdCollection::add(double time, const std::string& snapshot) {
  entries_.emplace_back(time, snapshot);
  const auto tmp = std::filesystem::path(file_.string() + ".tmp");
  {
    std::ofstream out(tmp);
    if (!out)
      throw InvalidInput("cannot write " + tmp.string());
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
        << "<Collection>\n";
    out << std::setprecision(17);
    for (const auto& [t, f] : entries_) {
      out << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << f << "\"/>\n";
    }
    out << "</Collection>\n</VTKFile>\n";
    if (!out)
      throw InvalidInput("write failed: " + tmp.string());
  }
  std::filesystem::rename(tmp, file_);
}

#define SPHNS_INST(D, R) \
  template void write_vtp<D, R>(const std::filesystem::path&, const ParticleSet<D, R>&, double);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
