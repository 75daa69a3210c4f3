// sphns: command-line entry point. Dispatches to the subcommands of commands.hpp, and holds the
// two options that concern the whole program: --version and --simd.
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mpi_session.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/version.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/sph/solver.hpp"

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names)
    out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// `sphns 0.1.0 (SIMD: AVX3; available targets: AVX3, AVX2, SSE4, SSSE3, EMU128)`: the target
/// the SIMD kernels (the search's and the solver's pair loop) run on now (after --simd) and every
/// one this build and CPU offer.
std::string version_line(const std::vector<std::string>& available) {
  return std::string("sphns ") + sphns::version + " (SIMD: " + sphns::simd_target() +
         "; available targets: " + joined(available) + ")";
}

/// --simd TARGET: the library checks the name and throws InvalidParameter listing the available
/// targets (exit status 2). Empty: the dispatcher's own choice, the best target of the CPU.
void apply_simd_option(const std::string& target) {
  if (!target.empty())
    sphns::force_simd_target(target);
}

}  // namespace

namespace {

// An error under mpirun: a blow-up is seen by every rank at the same step (the solver agrees on
// it), so rank 0 reports it and all exit; any other error may be one rank's alone, and ends
// every rank at once (MPI_Abort) instead of leaving the others waiting.
int distributed_error(const sphns::cli::MpiSession& mpi, const std::exception& e, int status) {
  if (dynamic_cast<const sphns::SimulationDiverged*>(&e) != nullptr) {
    if (mpi.rank() == 0)
      std::cerr << "sphns: error: " << e.what() << "\n";
    return status;
  }
  mpi.abort(e.what(), status);
}

}  // namespace

int main(int argc, char** argv) {
  const sphns::cli::MpiSession mpi(argc, argv);
  CLI::App app{"sphns: exact neighbour search and weakly compressible SPH"};
  app.require_subcommand(1);
  // Listed before any forcing: once a target is forced, the library lists only that one.
  const std::vector<std::string> available = sphns::available_simd_targets();
  std::string simd;
  // Stored as soon as it is parsed, so that --version reports it wherever it stands.
  app.add_option("--simd", simd,
                 "Run the SIMD kernels (search and pair loop) on this target, one of " +
                     joined(available) + " (default: the first, the best)")
      ->type_name("TARGET")
      ->trigger_on_parse();
  app.set_version_flag(
      "--version",
      [&simd, &available] {
        apply_simd_option(simd);
        return version_line(available);
      },
      "Print the version and the SIMD target, then exit");
  std::map<std::string, sphns::cli::Action> actions;
  actions["neighbours"] = sphns::cli::add_neighbours_command(app);
  actions["run"] = sphns::cli::add_run_command(app);
  actions["study"] = sphns::cli::add_study_command(app);
  try {
    app.parse(argc, argv);
    apply_simd_option(simd);
    if (mpi.size() > 1 && !app.got_subcommand("run"))
      mpi.abort("only `sphns run` runs distributed; start the other commands without mpirun", 2);
    for (auto& [name, action] : actions) {
      if (app.got_subcommand(name))
        return action();
    }
  } catch (const CLI::Success& e) {
    // --help, --help-all and --version: the text on stdout, exit status 0.
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Unknown options, missing or malformed values: exit status 2 with CLI11's message.
    std::cerr << "sphns: error: " << e.what() << "\n";
    return 2;
  } catch (const sphns::Error& e) {
    if (mpi.active())
      return distributed_error(mpi, e, 2);
    std::cerr << "sphns: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    if (mpi.active())
      return distributed_error(mpi, e, 3);
    std::cerr << "sphns: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
