// Interrupt and resume of the run driver: a run stopped by a StopRequest and resumed
// ends with the same files as an uninterrupted one; a finished run extended to a later end
// equals a run made to that end directly; bad checkpoints are refused with the problem named.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_files.hpp"
#include "sphns/core/error.hpp"
#include "sphns/run/run.hpp"

namespace {

namespace fs = std::filesystem;
using sphns_test::lines;
using sphns_test::read;
using sphns_test::tiny;

// series.csv without its wall-clock columns (search_seconds, total_seconds: the last two).
std::vector<std::string> series_without_timers(const fs::path& dir) {
  std::vector<std::string> rows;
  for (const auto& line : lines(read(dir / "series.csv"))) {
    const auto cut = line.rfind(',', line.rfind(',') - 1);
    rows.push_back(line.substr(0, cut));
  }
  return rows;
}

std::set<std::string> snapshot_names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".vtp")
      names.insert(entry.path().filename().string());
  }
  return names;
}

// Every result file of `b` equals `a`'s byte for byte (series.csv without the timers).
void expect_same_results(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(series_without_timers(a), series_without_timers(b));
  const auto names = snapshot_names(a);
  EXPECT_FALSE(names.empty());
  EXPECT_EQ(names, snapshot_names(b));
  for (const auto& name : names)
    EXPECT_TRUE(read(a / name) == read(b / name)) << name;
  EXPECT_EQ(read(a / "particles.pvd"), read(b / "particles.pvd"));
  // The case's probes (wall pressure sensors, analytic errors) where it has them.
  EXPECT_EQ(fs::exists(a / "probes.csv"), fs::exists(b / "probes.csv"));
  if (fs::exists(a / "probes.csv")) {
    EXPECT_EQ(read(a / "probes.csv"), read(b / "probes.csv"));
  }
  const std::string checkpoint = read(a / "checkpoint.bin");
  EXPECT_FALSE(checkpoint.empty());
  EXPECT_TRUE(checkpoint == read(b / "checkpoint.bin")) << "checkpoint.bin differs";
}

sphns::RunReport run(const sphns::RunConfig& c, const sphns::RunControl& control = {}) {
  std::ostringstream log;
  return sphns::run_simulation(c, log, false, control);
}

// `name` made unique to the running test: CTest runs the tests of this file side by side.
std::string unique(const std::string& name) {
  const auto* test = testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::string(test->test_suite_name()) + "." + test->name();
  std::replace(id.begin(), id.end(), '/', '_');
  return name + "." + id;
}

sphns::RunConfig fresh(const std::string& name, const std::vector<std::string>& extra = {}) {
  auto c = tiny(unique(name), extra);
  fs::remove_all(c.output.directory);
  return c;
}

const std::vector<std::string> periodic = {"output.checkpoint_interval=0.01"};

TEST(Resume, InterruptedRunsResumedToTheEndEqualAnUninterruptedOne) {
  const auto reference = fresh("sphns_resume_reference", periodic);
  ASSERT_TRUE(run(reference).completed());
  const auto c = fresh("sphns_resume_interrupted", periodic);
  const fs::path dir = c.output.directory;
  sphns::StopRequest stop;
  stop.request(SIGINT);  // already requested: each session stops after its first step
  sphns::RunControl control;
  control.stop = &stop;
  auto r = run(c, control);
  EXPECT_EQ(r.status, sphns::RunStatus::interrupted);
  EXPECT_EQ(r.steps, 1u);
  EXPECT_EQ(r.signal, SIGINT);
  const std::string summary = read(dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"signal\": \"SIGINT\""), std::string::npos) << summary;
  control.resume = true;
  for (std::uint64_t session = 2; session <= 3; ++session) {
    r = run(sphns::load_resume_config(dir, {}), control);
    EXPECT_EQ(r.steps, session);
    EXPECT_TRUE(r.resumed);
  }
  control.stop = nullptr;
  r = run(sphns::load_resume_config(dir, {}), control);
  EXPECT_TRUE(r.completed());
  EXPECT_EQ(r.resumed_from_step, 3u);
  EXPECT_EQ(r.steps, 200u);
  expect_same_results(reference.output.directory, dir);
  EXPECT_NE(read(dir / "summary.json").find("\"sessions\": 4"), std::string::npos);
}

// Extending a finished run whose end lies on the output and checkpoint intervals. The search
// is invalidated at every checkpoint, so this holds even where the search's history changes
// the results: the paper's refresh policy, rows in the search's own order.
class Extension : public testing::TestWithParam<std::vector<std::string>> {};

TEST_P(Extension, AFinishedRunExtendedEqualsARunToTheLaterEnd) {
  // Long enough for particles to change cells and for the paper's policy to refresh lists.
  std::vector<std::string> sets = {"time.end=0.1", "output.interval=0.01",
                                   "output.checkpoint_interval=0.05"};
  sets.insert(sets.end(), GetParam().begin(), GetParam().end());
  const auto direct = fresh("sphns_extend_direct", sets);
  ASSERT_TRUE(run(direct).completed());
  sets.push_back("time.end=0.05");
  const auto first = fresh("sphns_extend_first", sets);
  ASSERT_TRUE(run(first).completed());
  sphns::RunControl control;
  control.resume = true;
  const std::vector<std::string> later = {"time.end=0.1"};
  const auto r = run(sphns::load_resume_config(first.output.directory, later), control);
  EXPECT_TRUE(r.completed());
  EXPECT_EQ(r.steps, 1000u);
  expect_same_results(direct.output.directory, first.output.directory);
}

INSTANTIATE_TEST_SUITE_P(Searches, Extension,
                         testing::Values(std::vector<std::string>{},
                                         std::vector<std::string>{
                                             "search.method=verlet-list", "search.refresh=paper",
                                             "search.alpha=1.02", "sph.sort_neighbours=false"},
                                         std::vector<std::string>{"search.method=cell-list",
                                                                  "sph.sort_neighbours=false"}));

// The same for the options beyond the paper and their probes.csv: dummy walls with a wall
// pressure sensor, and the periodic Taylor-Green box with its analytic errors.
INSTANTIATE_TEST_SUITE_P(
    Cases, Extension,
    testing::Values(std::vector<std::string>{"sph.boundary=dummy", "sph.wall=no-slip",
                                             "sph.density_diffusion=fourtakas",
                                             "output.probe_interval=0.002",
                                             "output.sensors=[\"S 1.6 0.02\"]"},
                    std::vector<std::string>{"case.name=taylor-green", "case.length=1.0",
                                             "sph.gravity=0", "sph.viscosity_model=laminar",
                                             "sph.kinematic_viscosity=0.01", "sph.shifting=2",
                                             "sph.background_pressure=100",
                                             "output.probe_interval=0.002"}));

// The message of the InvalidInput a resume of `dir` throws ("" and a failure if none).
std::string resume_error(const fs::path& dir, const std::vector<std::string>& sets = {}) {
  sphns::RunControl control;
  control.resume = true;
  try {
    (void)run(sphns::load_resume_config(dir, sets), control);
  } catch (const sphns::InvalidInput& e) {
    return e.what();
  }
  ADD_FAILURE() << "resuming " << dir << " did not throw InvalidInput";
  return "";
}

class BadCheckpoint : public testing::Test {
 protected:
  void SetUp() override {
    const auto c = fresh("sphns_resume_bad_source");
    ASSERT_TRUE(run(c).completed());
    source_ = c.output.directory;
  }
  // A copy of the finished run, to damage.
  fs::path copy(const std::string& name) const {
    const fs::path dir = fs::temp_directory_path() / unique("sphns_resume_bad_" + name);
    fs::remove_all(dir);
    fs::copy(source_, dir, fs::copy_options::recursive);
    return dir;
  }
  static void rewrite(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }
  fs::path source_;
};

TEST_F(BadCheckpoint, AFlippedByteIsCorrupt) {
  const fs::path dir = copy("flipped");
  std::string bytes = read(dir / "checkpoint.bin");
  bytes[bytes.size() - 100] = static_cast<char>(bytes[bytes.size() - 100] ^ 0x10);
  rewrite(dir / "checkpoint.bin", bytes);
  const std::string series = read(dir / "series.csv");
  const std::string e = resume_error(dir, {"time.end=0.03"});
  EXPECT_NE(e.find("checkpoint.bin: corrupt: the checksum does not match"), std::string::npos) << e;
  EXPECT_EQ(read(dir / "series.csv"), series) << "a refused resume must leave the run alone";
}

TEST_F(BadCheckpoint, ATruncatedFileSaysWhereItEnds) {
  const fs::path dir = copy("truncated");
  const std::string bytes = read(dir / "checkpoint.bin");
  rewrite(dir / "checkpoint.bin", bytes.substr(0, bytes.size() / 2));
  const std::string e = resume_error(dir);
  EXPECT_NE(e.find("checkpoint.bin: truncated: the file ends at byte " +
                   std::to_string(bytes.size() / 2)),
            std::string::npos)
      << e;
}

TEST_F(BadCheckpoint, AnotherFormatVersionIsNamed) {
  const fs::path dir = copy("version");
  std::string bytes = read(dir / "checkpoint.bin");
  bytes[8] = 7;  // the u32 after the magic
  rewrite(dir / "checkpoint.bin", bytes);
  const std::string e = resume_error(dir);
  EXPECT_NE(e.find("checkpoint format version 7, but this sphns reads version 2"),
            std::string::npos)
      << e;
}

TEST_F(BadCheckpoint, NotACheckpointAtAll) {
  const fs::path dir = copy("magic");
  rewrite(dir / "checkpoint.bin", "SPHNSCK2 an old solver checkpoint");
  EXPECT_NE(resume_error(dir).find("not an sphns run checkpoint"), std::string::npos);
}

TEST_F(BadCheckpoint, AnEditedConfigurationNamesTheKey) {
  const fs::path dir = copy("config");
  std::string toml = read(dir / "config.toml");
  const auto at = toml.find("viscosity = 0.05");
  ASSERT_NE(at, std::string::npos) << toml;
  toml.replace(at, 16, "viscosity = 0.08");
  rewrite(dir / "config.toml", toml);
  const std::string e = resume_error(dir);
  EXPECT_NE(e.find("made with another configuration: sph.viscosity = 0.05 in the checkpoint, "
                   "0.08 in"),
            std::string::npos)
      << e;
}

TEST_F(BadCheckpoint, AMissingCheckpointOrSeriesIsNamed) {
  const fs::path dir = copy("missing");
  fs::resize_file(dir / "series.csv", 10);
  EXPECT_NE(resume_error(dir).find("series.csv"), std::string::npos);
  fs::remove(dir / "checkpoint.bin");
  EXPECT_NE(resume_error(dir).find("no checkpoint.bin to resume from"), std::string::npos);
  fs::remove(dir / "config.toml");
  EXPECT_NE(resume_error(dir).find("not the output directory of a run"), std::string::npos);
}

TEST_F(BadCheckpoint, AnEndBeforeTheCheckpointIsRefused) {
  const fs::path dir = copy("end");
  EXPECT_NE(resume_error(dir, {"time.end=0.01"}).find("after time.end = 0.01 s"),
            std::string::npos);
}

TEST(Resume, OnlyTheResumableKeysMayBeSet) {
  const fs::path dir = fs::temp_directory_path() / unique("sphns_resume_keys");
  try {
    (void)sphns::load_resume_config(dir, std::vector<std::string>{"sph.viscosity=0.1"});
    FAIL() << "no InvalidParameter";
  } catch (const sphns::InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("--set sph.viscosity: cannot change on --resume"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
