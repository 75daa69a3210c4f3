#pragma once
// MPI helpers shared by the distributed domain (src/mpi/domain.cpp) and the decomposed solver
// (src/run/mpi/solver_distribution.cpp, a layer above): a detail of the library, not an interface
// for users.
#include <mpi.h>

#include <concepts>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace sphns::mpi::detail {

template <class T>
MPI_Datatype mpi_type() {
  if constexpr (std::same_as<T, float>)
    return MPI_FLOAT;
  else if constexpr (std::same_as<T, double>)
    return MPI_DOUBLE;
  else if constexpr (std::same_as<T, std::uint32_t>)
    return MPI_UINT32_T;
  else if constexpr (std::same_as<T, char>)
    return MPI_CHAR;
  else
    return MPI_UINT64_T;
}

/// Collective: rank `root`'s `text` on every rank (the others' `text` is ignored).
inline std::string broadcast_text(MPI_Comm comm, int root, int rank, const std::string& text) {
  auto length = static_cast<std::uint64_t>(rank == root ? text.size() : 0);
  MPI_Bcast(&length, 1, MPI_UINT64_T, root, comm);
  std::string out = rank == root ? text : std::string(length, '\0');
  MPI_Bcast(out.data(), static_cast<int>(length), MPI_CHAR, root, comm);
  return out;
}

/// Collective: every rank's `local` concatenated on rank 0, by rank, with each rank's count in
/// `counts` (rank 0; empty vectors elsewhere).
template <class T>
std::vector<T> gather_values(const std::vector<T>& local, MPI_Comm comm, int rank, int size,
                             std::vector<int>* counts = nullptr) {
  const int count = static_cast<int>(local.size());
  std::vector<int> each(static_cast<std::size_t>(size)), offsets(each.size() + 1, 0);
  MPI_Gather(&count, 1, MPI_INT, each.data(), 1, MPI_INT, 0, comm);
  std::partial_sum(each.begin(), each.end(), offsets.begin() + 1);
  std::vector<T> all(rank == 0 ? static_cast<std::size_t>(offsets.back()) : 0);
  MPI_Gatherv(local.data(), count, mpi_type<T>(), all.data(), each.data(), offsets.data(),
              mpi_type<T>(), 0, comm);
  if (counts != nullptr)
    *counts = rank == 0 ? each : std::vector<int>{};
  return all;
}

}  // namespace sphns::mpi::detail
