#include "mpi_session.hpp"

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#ifdef SPHNS_WITH_MPI
#include <mpi.h>

#include "sphns/run/solver_distribution.hpp"
#endif

namespace sphns::cli {
namespace {
const MpiSession* current = nullptr;

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(name) != nullptr)
      return true;
  }
  return false;
}
}  // namespace

const MpiSession* mpi_session() noexcept {
  return current;
}

#ifdef SPHNS_WITH_MPI

MpiSession::MpiSession(int& argc, char**& argv) {
  current = this;
  if (!launched_by_mpi())
    return;
  int provided = 0;
  // The solver's OpenMP threads never call MPI: only the main thread does.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  active_ = true;
}

MpiSession::~MpiSession() {
  if (active_)
    MPI_Finalize();
  current = nullptr;
}

void MpiSession::abort(const std::string& message, int status) const {
  // One write: the ranks' lines must not interleave, and the first rank to abort kills the
  // others, so each prints its whole line before it aborts.
  std::cerr << ("sphns: error: rank " + std::to_string(rank_) + " of " + std::to_string(size_) +
                ": " + message + "\n")
            << std::flush;
  if (active_)
    MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);
}

namespace {

// Every rank's counts and times (a JSON object each) as one array on rank 0.
template <int Dim>
std::string rank_reports(const Solver<Dim, double>& solver) {
  auto* d = dynamic_cast<mpi::SolverDistribution<Dim, double>*>(solver.distribution());
  const mpi::RankReport r = d->report();
  const SolverTimers& t = solver.timers();
  const nlohmann::ordered_json mine{{"rank", r.rank},
                                    {"owned", r.owned},
                                    {"ghosts", r.ghosts},
                                    {"boundary", r.boundary},
                                    {"halo_choices", r.halo_choices},
                                    {"tau_tot", t.total},
                                    {"tau_s", t.search},
                                    {"pair_loop_seconds", t.pair_loop},
                                    {"partition_seconds", r.comm.partition_seconds},
                                    {"migration_seconds", r.comm.migration_seconds},
                                    {"halo_seconds", r.comm.halo_seconds},
                                    {"partitions", r.comm.partitions},
                                    {"migrations", r.comm.migrations},
                                    {"migrated_points", r.comm.migrated_points},
                                    {"halo_exchanges", r.comm.halo_exchanges},
                                    {"halo_values", r.comm.halo_values}};
  const std::vector<std::string> all = d->gather_text(mine.dump());
  if (d->rank() != 0)
    return {};
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (const std::string& text : all)
    array.push_back(nlohmann::ordered_json::parse(text));
  return array.dump();
}

}  // namespace

void distribute_run(const RunConfig& config, RunControl& control) {
  if (current == nullptr || !current->active())
    return;
  mpi::SolverDistributionParams params;
  params.halo_skin = config.mpi.halo_skin;
  params.rebalance_threshold = config.mpi.rebalance_threshold;
  // The solver the run distributes, for its summary's per-rank figures.
  auto solver2 = std::make_shared<const Solver<2, double>*>(nullptr);
  auto solver3 = std::make_shared<const Solver<3, double>*>(nullptr);
  control.distribute_2d = [params, solver2](Solver<2, double>& s) {
    mpi::distribute_solver(MPI_COMM_WORLD, s, params);
    *solver2 = &s;
  };
  control.distribute_3d = [params, solver3](Solver<3, double>& s) {
    mpi::distribute_solver(MPI_COMM_WORLD, s, params);
    *solver3 = &s;
  };
  control.rank_reports = [solver2, solver3] {
    return *solver2 != nullptr ? rank_reports(**solver2) : rank_reports(**solver3);
  };
}

#else  // a build without MPI: never a launcher's session

MpiSession::MpiSession(int&, char**&) {
  current = this;
  if (launched_by_mpi()) {
    std::cerr << "sphns: warning: started by an MPI launcher, but this build has no MPI "
                 "(SPHNS_WITH_MPI off): every rank runs the whole case on its own\n";
  }
}
MpiSession::~MpiSession() {
  current = nullptr;
}
void MpiSession::abort(const std::string& message, int status) const {
  std::cerr << "sphns: error: " << message << std::endl;
  std::exit(status);
}
void distribute_run(const RunConfig&, RunControl&) {}

#endif

}  // namespace sphns::cli
