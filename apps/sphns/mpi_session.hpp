#pragma once
// `mpirun -np P sphns run ...` (docs/mpi.md): MPI is started only when the program was launched
// by an MPI launcher, so that a plain `sphns run` needs no MPI runtime at all.
#include <string>

#include "sphns/run/run.hpp"

namespace sphns::cli {

/// MPI for the program's lifetime: initialised when an MPI launcher started it (Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment) and the build has MPI,
/// finalised by the destructor. Without a launcher (or MPI): rank 0 of 1, inactive.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  /// Ends every rank now (MPI_Abort) after printing `message` prefixed with this rank: what an
  /// error that not every rank saw must do, or the others would wait for it forever.
  [[noreturn]] void abort(const std::string& message, int status) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

/// The session started by main(); nullptr before.
const MpiSession* mpi_session() noexcept;

/// Makes `control` distribute the run over the session's ranks (RunControl::distribute_*,
/// rank_reports) with config's [mpi] settings, when a session is active (also with one rank:
/// `mpirun -np 1` runs the distributed code, whose results equal the serial run's).
void distribute_run(const RunConfig& config, RunControl& control);

}  // namespace sphns::cli
