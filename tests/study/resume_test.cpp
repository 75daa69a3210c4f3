// Interruption, resume and figures through the library (the signals themselves: resume.sh):
// a stopped study writes no report and resumes to the end; a complete journal resumed gives the
// same study.csv byte for byte (the measurements read back exactly); a changed setup is refused;
// study.md links the figures only when the figure maker made them.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/study/journal.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  return read_study_file(p);
}

std::size_t journal_measurements(const fs::path& dir) {
  std::istringstream in(read(dir / journal_file_name));
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);)
    n += line.rfind('#', 0) != 0;
  return n;
}

// The quick study, one repeat, into a fresh directory `name`.
StudySetup small_setup(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  const std::vector<std::string> overrides = {"output.directory=" + dir.string(),
                                              "study.repeats=1"};
  return load_study_setup(std::nullopt, overrides, true);
}

TEST(StudyResume, StoppedStudyWritesNoReportAndResumesToTheEnd) {
  const StudySetup setup = small_setup("sphns_study_resume_stop");
  const fs::path dir = setup.run.output.directory;
  StopRequest stop;
  stop.request(SIGINT);  // before the first step: stops while advancing to the second window
  StudyContext context;
  context.stop = &stop;
  std::ostringstream log;
  const StudyReport stopped = run_study(setup, log, context);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.measurements, 0u);
  EXPECT_TRUE(stopped.rows.empty());
  EXPECT_FALSE(fs::exists(dir / "study.csv"));
  EXPECT_FALSE(fs::exists(dir / "study.md"));
  EXPECT_FALSE(fs::exists(dir / windows_file_name));
  EXPECT_EQ(journal_measurements(dir), 0u);

  context.stop = nullptr;
  context.resume = true;
  const StudyReport resumed = run_study(setup, log, context);
  const std::size_t total = make_grid(setup.options, 2 * setup.run.smoothing_length()).size() *
                            setup.options.windows.size();
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.measurements, total);
  EXPECT_EQ(resumed.resumed, 0u);
  EXPECT_EQ(journal_measurements(dir), total);
  EXPECT_TRUE(fs::exists(dir / "study.csv"));
  EXPECT_TRUE(fs::exists(dir / windows_file_name));
  fs::remove_all(dir);
}

TEST(StudyResume, CompleteJournalGivesTheSameCsvAndAChangedSetupIsRefused) {
  StudySetup setup = small_setup("sphns_study_resume_same");
  const fs::path dir = setup.run.output.directory;
  StudyContext context;
  std::ostringstream log;
  const StudyReport first = run_study(setup, log, context);
  const std::string csv = read(dir / "study.csv");
  context.resume = true;
  const StudyReport again = run_study(setup, log, context);
  EXPECT_EQ(again.measurements, 0u);
  EXPECT_EQ(again.resumed, first.measurements);
  EXPECT_EQ(read(dir / "study.csv"), csv);  // aggregated from the journal: the same bytes
  EXPECT_NE(log.str().find("reloaded the states of 2 window(s)"), std::string::npos);
  EXPECT_NE(read(dir / "study.md").find("- Resumed: " + std::to_string(first.measurements)),
            std::string::npos);

  setup.options.seed += 1;
  try {
    (void)run_study(setup, log, context);
    ADD_FAILURE() << "a journal of another setup was resumed";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("written by a study with another configuration"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(StudyFigures, LinkedOnlyWhenMadeAfterTheCsvBeforeTheReport) {
  const StudySetup setup = small_setup("sphns_study_figures");
  const fs::path dir = setup.run.output.directory;
  bool csv_before = false, md_before = true;
  StudyContext context;
  context.figures = [&](const fs::path& d) {
    csv_before = fs::exists(d / "study.csv");
    md_before = fs::exists(d / "study.md");
    return FigureOutcome{false, "no plot: matplotlib is missing here"};
  };
  std::ostringstream log;
  const StudyReport none = run_study(setup, log, context);
  EXPECT_FALSE(none.figures_made);
  EXPECT_TRUE(csv_before);
  EXPECT_FALSE(md_before);
  const std::string without = read(dir / "study.md");
  EXPECT_EQ(without.find(".png)"), std::string::npos);
  EXPECT_NE(without.find("Not made: no plot: matplotlib is missing here. `python3 "
                         "tools/sphns_tools/plot_study.py"),
            std::string::npos);

  context.figures = [](const fs::path&) { return FigureOutcome{true, "plotted"}; };
  const StudyReport made = run_study(setup, log, context);
  EXPECT_TRUE(made.figures_made);
  const std::string with = read(dir / "study.md");
  EXPECT_NE(with.find("](fig13.png)"), std::string::npos);
  EXPECT_NE(with.find("](fig14.png)"), std::string::npos);
  EXPECT_EQ(with.find("Not made"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sphns::study
