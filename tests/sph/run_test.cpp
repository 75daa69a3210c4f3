// The run driver: the outputs a run leaves in its directory, also when it blows up.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_files.hpp"
#include "sphns/run/run.hpp"
#include "sphns/search/simd.hpp"

namespace {

namespace fs = std::filesystem;

using sphns_test::lines;
using sphns_test::read;
using sphns_test::tiny;

TEST(Run, WritesSeriesSnapshotsCollectionAndSummary) {
  const auto c = tiny("sphns_run_test_ok");
  fs::remove_all(c.output.directory);
  std::ostringstream log;
  const auto r = sphns::run_simulation(c, log, false);
  EXPECT_TRUE(r.completed());
  EXPECT_EQ(r.steps, 200u);
  EXPECT_NEAR(r.simulated_time, 0.02, 1e-12);
  const fs::path dir = c.output.directory;
  const auto series = lines(read(dir / "series.csv"));
  ASSERT_EQ(series.size(), 1u + 5u);  // header + t = 0, 0.005, ..., 0.02
  EXPECT_EQ(series[0].rfind("time,step,fluid,lost,front,residual_height,kinetic_energy,max_speed,"
                            "max_density_error,search_seconds,total_seconds",
                            0),
            0u);
  EXPECT_EQ(series[5].rfind("0.02,200,", 0), 0u) << series[5];
  for (int k = 0; k < 5; ++k) {
    std::ostringstream name;
    name << "particles_0000" << k << ".vtp";
    EXPECT_TRUE(fs::exists(dir / name.str())) << name.str();
    EXPECT_NE(read(dir / "particles.pvd").find(name.str()), std::string::npos);
  }
  const std::string vtp = read(dir / "particles_00004.vtp");
  for (const char* field : {"\"velocity\"", "\"density\"", "\"pressure\"", "\"kind\"", "\"id\""}) {
    EXPECT_NE(vtp.find(field), std::string::npos) << field;
  }
  const std::string summary = read(dir / "summary.json");
  for (const char* key :
       {"\"case\"", "\"particles\"", "\"fluid\"", "\"boundary\"", "\"steps\": 200",
        "\"simulated_time\"", "\"tau_s\"", "\"tau_int\"", "\"tau_tot\"", "\"refreshes\"",
        "\"distance_evaluations\"", "\"cells\"", "\"memory\"", "\"status\": \"completed\""}) {
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  }
  // The SIMD target that ran the search kernels, so that a figure names the path it measured.
  EXPECT_NE(summary.find("\"simd\": \"" + sphns::simd_target() + "\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
  EXPECT_TRUE(fs::exists(dir / "config.toml"));
  EXPECT_NE(log.str().find("steps/s"), std::string::npos) << log.str();
}

// The raw bytes of a named DataArray of a .vtp written by write_vtp (appended raw data: each
// block is a uint64 byte count followed by the bytes).
template <class T>
std::vector<T> vtp_array(const std::string& vtp, const std::string& name) {
  const std::size_t tag = name.empty() ? vtp.find("<Points>") : vtp.find("Name=\"" + name + "\"");
  EXPECT_NE(tag, std::string::npos) << name;
  const std::size_t at = vtp.find("offset=\"", tag) + 8;
  const std::size_t offset = std::stoull(vtp.substr(at, vtp.find('"', at) - at));
  const std::size_t base = vtp.find("<AppendedData encoding=\"raw\">\n_") + 31;
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, vtp.data() + base + offset, sizeof bytes);
  std::vector<T> out(bytes / sizeof(T));
  std::memcpy(out.data(), vtp.data() + base + offset + sizeof bytes, bytes);
  return out;
}

TEST(Run, ReorderedRunsWriteSnapshotsInTheInputNumbering) {
  auto plain = tiny("sphns_run_test_plain");
  auto reordered = tiny("sphns_run_test_reordered");
  reordered.sph.reorder_every = 3;
  for (const auto* c : {&plain, &reordered}) {
    fs::remove_all(c->output.directory);
    std::ostringstream log;
    ASSERT_TRUE(sphns::run_simulation(*c, log, false).completed());
  }
  const std::string a = read(fs::path(plain.output.directory) / "particles_00004.vtp");
  const std::string b = read(fs::path(reordered.output.directory) / "particles_00004.vtp");
  const auto ids = vtp_array<std::uint32_t>(b, "id");
  ASSERT_FALSE(ids.empty());
  for (std::size_t i = 0; i < ids.size(); ++i)
    ASSERT_EQ(ids[i], i) << "snapshot row " << i;
  // Particle k is the same particle in both runs: same position to rounding (float output).
  const auto pa = vtp_array<float>(a, "");
  const auto pb = vtp_array<float>(b, "");
  ASSERT_EQ(pa.size(), 3 * ids.size());
  ASSERT_EQ(pa.size(), pb.size());
  float worst = 0;
  for (std::size_t i = 0; i < pa.size(); ++i)
    worst = std::max(worst, std::abs(pa[i] - pb[i]));
  EXPECT_LT(worst, 1e-5f);
  EXPECT_NE(
      read(fs::path(reordered.output.directory) / "summary.json").find("\"reorder_every\": 3"),
      std::string::npos);
}

TEST(Run, ABlowUpKeepsItsOutputsAndSaysWhy) {
  auto c = tiny("sphns_run_test_blowup");
  c.time.step = 5e-3;
  c.time.end = 2.0;
  c.output.interval = 0.05;
  fs::remove_all(c.output.directory);
  std::ostringstream log;
  EXPECT_THROW((void)sphns::run_simulation(c, log, false), sphns::SimulationDiverged);
  EXPECT_NE(log.str().find("warning: time.step"), std::string::npos) << log.str();
  const fs::path dir = c.output.directory;
  EXPECT_NE(read(dir / "summary.json").find("\"status\": \"diverged\""), std::string::npos);
  EXPECT_GE(lines(read(dir / "series.csv")).size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "particles.pvd"));
}

// The message of the OutputError that running `c` throws (a failure if it throws none).
std::string output_error(const sphns::RunConfig& c) {
  std::ostringstream log;
  try {
    (void)sphns::run_simulation(c, log, false);
  } catch (const sphns::OutputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no OutputError for " << c.output.directory;
  return "";
}

TEST(Run, UnwritableOutputDirectoryIsAnErrorNamingIt) {
  auto c = tiny("sphns_run_test_unwritable");
  c.output.directory = "/proc/sphns_cannot_write_here";
  const std::string e = output_error(c);
  EXPECT_NE(e.find("/proc/sphns_cannot_write_here"), std::string::npos) << e;
}

// A directory that cannot exist (its parent is a regular file): the error names the path.
TEST(Run, OutputDirectoryUnderARegularFileIsAnErrorNamingIt) {
  const fs::path file = fs::temp_directory_path() / "sphns_run_test_regular_file";
  fs::remove_all(file);
  std::ofstream(file) << "not a directory\n";
  const std::string e = output_error(tiny("sphns_run_test_regular_file/out"));
  EXPECT_NE(e.find("sphns_run_test_regular_file/out"), std::string::npos) << e;
  fs::remove(file);
}

}  // namespace
