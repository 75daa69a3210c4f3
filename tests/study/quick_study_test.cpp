// A quick study end to end through the library: the outputs are complete and consistent. No
// timing is asserted (the machine is shared); only that ratios are finite and positive, the
// reference's ratios are 1, and exact configurations miss no pair.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "csv_split.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {
namespace {

namespace fs = std::filesystem;

TEST(QuickStudy, WritesCompleteAndConsistentOutputs) {
  const fs::path dir = fs::temp_directory_path() / "sphns_study_quick_test";
  fs::remove_all(dir);
  const std::vector<std::string> overrides = {"output.directory=" + dir.string()};
  StudySetup setup = load_study_setup(std::nullopt, overrides, true);
  std::ostringstream log;
  StudyContext context;
  context.command = "test";
  const StudyReport report = run_study(setup, log, context);
  const double rc = 2 * setup.run.smoothing_length();
  const auto grid = make_grid(setup.options, rc);
  const std::size_t windows = setup.options.windows.size();
  EXPECT_EQ(report.measurements,
            grid.size() * windows * static_cast<std::size_t>(setup.options.repeats));
  EXPECT_EQ(report.rows.size(), grid.size() * (windows + 1));

  std::ifstream in(dir / "study.csv");
  ASSERT_TRUE(in);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, csv_header());
  const auto header = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < header.size(); ++k)
    col[header[k]] = k;
  std::size_t n = 0;
  std::map<std::string, std::size_t> per_window;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    ++n;
    ++per_window[f[col["window"]]];
    for (const char* k : {"tau_s", "tau_tot", "tau_s_ratio", "tau_tot_ratio",
                          "tau_s_amortized_ratio", "tau_tot_amortized_ratio"}) {
      const double v = std::stod(f[col[k]]);
      EXPECT_TRUE(std::isfinite(v) && v > 0) << k << " in " << line;
    }
    const std::string method = f[col["method"]];
    if (method == "brute-force") {
      EXPECT_EQ(std::stod(f[col["tau_s_ratio"]]), 1.0);
      EXPECT_EQ(std::stod(f[col["tau_tot_ratio"]]), 1.0);
    }
    // Every search of the measured steps was audited: exact configurations miss nothing.
    ASSERT_FALSE(f[col["missed_pairs"]].empty()) << line;
    if (f[col["refresh"]] != "paper") {
      EXPECT_EQ(f[col["missed_pairs"]], "0") << line;
    }
    if (method != "brute-force") {
      EXPECT_GT(std::stoull(f[col["audited_pairs"]]), 0u) << line;
    }
    EXPECT_EQ(std::stoull(f[col["searches"]]),
              2 * std::stoull(f[col["steps"]]))  // two searches per step
        << line;
  }
  EXPECT_EQ(n, grid.size() * (windows + 1));
  EXPECT_EQ(per_window["all"], grid.size());
  EXPECT_EQ(per_window["0"], grid.size());

  std::ifstream md(dir / "study.md");
  ASSERT_TRUE(md);
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("The optimum against the paper's"), std::string::npos);
  EXPECT_NE(text.str().find("<!-- discussion"), std::string::npos);
  EXPECT_NE(log.str().find("sphns study: done"), std::string::npos);

  // A hand-written discussion below the marker survives a rerun.
  {
    std::ofstream app(dir / "study.md", std::ios::app);
    app << "\nHAND-WRITTEN DISCUSSION\n";
  }
  setup.options.repeats = 1;
  setup.options.windows = {0.0};
  context.command = "test again";
  (void)run_study(setup, log, context);
  std::ifstream md2(dir / "study.md");
  std::stringstream text2;
  text2 << md2.rdbuf();
  EXPECT_NE(text2.str().find("HAND-WRITTEN DISCUSSION"), std::string::npos);
  EXPECT_NE(text2.str().find("test again"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sphns::study
