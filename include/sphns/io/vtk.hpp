#pragma once
/// \file
/// Particle snapshots that ParaView opens: VTK XML PolyData (.vtp) files and a .pvd collection.

#include <concepts>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sphns/sph/particle_set.hpp"

namespace sphns {

/// Writes the particles as a VTK XML PolyData file: one vertex cell per particle, point fields
/// velocity (3 components, 0 for the missing one in 2D), density, pressure and kind (0 fluid,
/// 1 boundary), positions padded to 3D, and the simulated time as field data TimeValue. Binary,
/// appended raw, little endian, Float32 fields and Int32 connectivity (about 40 bytes per
/// particle). The file is replaced atomically (AtomicFile: temporary name, fsync, rename), so a
/// snapshot is never seen half written. Throws OutputError naming the file when it cannot be
/// written.
template <int Dim, std::floating_point Real>
void write_vtp(const std::filesystem::path& file, const ParticleSet<Dim, Real>& particles,
               double time);

/// Writes a parallel PolyData file (.pvtp) whose pieces are the .vtp files `pieces` (paths
/// relative to its folder) written by write_vtp, one per rank of a distributed run. Replaced
/// atomically; throws OutputError naming the file.
void write_pvtp(const std::filesystem::path& file, const std::vector<std::string>& pieces);

/// A ParaView .pvd collection of snapshots. The file is replaced atomically after each `add()`
/// (write_file_atomically), so that it stays valid, and lists every snapshot written, if the
/// run stops or is killed.
class PvdCollection {
 public:
  /// A collection written to `file` that already lists `entries` ((time, snapshot) in order; a
  /// resumed run passes those of its checkpoint). Nothing is written before the first add().
  explicit PvdCollection(std::filesystem::path file,
                         std::vector<std::pair<double, std::string>> entries = {});
  /// Records `snapshot` (a path relative to the .pvd's folder) at `time` and rewrites the file.
  /// Throws OutputError naming the file when it cannot be written.
  void add(double time, const std::string& snapshot);
  /// The entries so far, in order (what a checkpoint stores).
  [[nodiscard]] const std::vector<std::pair<double, std::string>>& entries() const noexcept {
    return entries_;
  }

 private:
  std::filesystem::path file_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace sphns
