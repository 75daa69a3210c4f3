// sphns: command-line entry point. Dispatches to the subcommands of commands.hpp, and holds the
// two options that concern the whole program: --version and --simd.
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sphns/core/error.hpp"
#include "sphns/search/simd.hpp"

#ifndef SPHNS_VERSION
#error "SPHNS_VERSION (the CMake project version) must be defined by the build"
#endif

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names)
    out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// `sphns 0.1.0 (SIMD: AVX3; available targets: AVX3, AVX2, SSE4, SSSE3, EMU128)`: the target
/// the search kernels run on now (after --simd) and every one this build and CPU offer.
std::string version_line(const std::vector<std::string>& available) {
  return std::string("sphns ") + SPHNS_VERSION + " (SIMD: " + sphns::simd_target() +
         "; available targets: " + joined(available) + ")";
}

/// --simd TARGET: the library checks the name and throws InvalidParameter listing the available
/// targets (exit status 2). Empty: the dispatcher's own choice, the best target of the CPU.
void apply_simd_option(const std::string& target) {
  if (!target.empty())
    sphns::force_simd_target(target);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphns: exact neighbour search and weakly compressible SPH"};
  app.require_subcommand(1);
  // Listed before any forcing: once a target is forced, the library lists only that one.
  const std::vector<std::string> available = sphns::available_simd_targets();
  std::string simd;
  // Stored as soon as it is parsed, so that --version reports it wherever it stands.
  app.add_option("--simd", simd,
                 "Run the search kernels on this SIMD target, one of " + joined(available) +
                     " (default: the first, the best)")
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
    std::cerr << "sphns: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sphns: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
