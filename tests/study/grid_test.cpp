// The study's configuration grid, options, CSV writer and helpers (no timing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "csv_split.hpp"
#include "sphns/core/error.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {
namespace {

constexpr double rc = 0.104;  // 2.6 d0 at d0 = 0.04 m

TEST(StudyGrid, DefaultGridMapsCellsAndAlphaToThePapersMethods) {
  const StudyOptions o;
  const auto grid = make_grid(o, rc);
  // 1 brute force + 9 cell sizes x 1 cell-list + 10 x 7 alphas x 2 policies + sorted-cells.
  EXPECT_EQ(grid.size(), 1u + 9u + 10u * 7u * 2u + 1u);
  ASSERT_FALSE(grid.empty());
  EXPECT_EQ(grid.front().method, Method::brute_force);
  EXPECT_FALSE(grid.front().cell_size.has_value());
  std::set<std::string> labels;
  for (const auto& c : grid) {
    EXPECT_TRUE(labels.insert(c.label()).second) << "duplicate " << c.label();
    if (c.method == Method::sorted_cells) {
      EXPECT_FALSE(c.paper);
      continue;
    }
    EXPECT_TRUE(c.paper);
    EXPECT_NEAR(c.skin, (c.alpha - 1) * rc, 1e-15);
    const bool cells = c.cell_size.has_value();
    const bool verlet = c.alpha > 1;
    EXPECT_EQ(c.refresh.has_value(), verlet) << c.label();
    if (!cells && !verlet) {
      EXPECT_EQ(c.method, Method::brute_force);
    }
    if (!cells && verlet) {
      EXPECT_EQ(c.method, Method::verlet_list);
    }
    if (cells && !verlet) {
      EXPECT_EQ(c.method, Method::cell_list);
    }
    if (cells && verlet) {
      EXPECT_EQ(c.method, Method::cell_verlet);
    }
  }
  // The paper's optimum and the required cell sizes are in.
  bool paper_optimum = false;
  std::set<double> sides;
  for (const auto& c : grid) {
    if (c.cell_size && c.method != Method::sorted_cells)
      sides.insert(*c.cell_size);
    if (c.method == Method::cell_verlet && std::abs(*c.cell_size - 0.25) < 1e-12 &&
        std::abs(c.alpha - 1.3) < 1e-12 && c.refresh == RefreshPolicy::paper) {
      paper_optimum = true;
    }
  }
  EXPECT_TRUE(paper_optimum);
  for (const double s : {0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, rc, rc / 2}) {
    EXPECT_TRUE(sides.contains(s)) << s;
  }
}

TEST(StudyGrid, ConfigurationAppliesItsSearchToTheRunConfig) {
  RunConfig base;
  StudyConfiguration c;
  c.method = Method::cell_verlet;
  c.cell_size = 0.25;
  c.cell_label = "0.25";
  c.alpha = 1.3;
  c.refresh = RefreshPolicy::paper;
  const RunConfig r = c.apply(base);
  EXPECT_EQ(r.search.method, Method::cell_verlet);
  EXPECT_DOUBLE_EQ(r.search.cell_size, 0.25);
  EXPECT_DOUBLE_EQ(r.search.alpha, 1.3);
  EXPECT_EQ(r.search.refresh, RefreshPolicy::paper);
  const auto p = r.search_params<2>();
  EXPECT_NEAR(p.verlet.skin, 0.3 * p.radius, 1e-15);
  EXPECT_EQ(c.label(), "cell-verlet Lc=0.25 alpha=1.3 paper");
}

TEST(StudyGrid, DuplicateCellSizesAndAlphasAreKeptOnce) {
  StudyOptions o;
  o.cell_sizes = {CellSizeSpec::parse("rc", "k"), CellSizeSpec::parse("0.104", "k"),
                  CellSizeSpec::parse("none", "k")};
  o.alphas = {1.0, 1.3, 1.3};
  o.refresh = {RefreshPolicy::safe};
  o.fast = false;
  const auto grid = make_grid(o, rc);
  // brute, verlet-list 1.3, cell-list rc, cell-verlet rc 1.3
  ASSERT_EQ(grid.size(), 4u);
  EXPECT_EQ(grid[1].method, Method::verlet_list);
  EXPECT_EQ(grid[2].method, Method::cell_list);
  EXPECT_EQ(grid[2].cell_label, "rc");
  EXPECT_EQ(grid[3].method, Method::cell_verlet);
}

TEST(StudyGrid, BruteForceIsAlwaysTheFirstConfiguration) {
  StudyOptions o;
  o.cell_sizes = {CellSizeSpec::parse("0.25", "k")};
  o.alphas = {1.2};
  const auto grid = make_grid(o, rc);
  ASSERT_GE(grid.size(), 2u);
  EXPECT_EQ(grid.front().method, Method::brute_force);
}

TEST(StudyOptions, CellSizeSpecs) {
  EXPECT_FALSE(CellSizeSpec::parse("none", "k").resolve(rc).has_value());
  EXPECT_DOUBLE_EQ(*CellSizeSpec::parse("rc", "k").resolve(rc), rc);
  EXPECT_DOUBLE_EQ(*CellSizeSpec::parse("rc/2", "k").resolve(rc), rc / 2);
  EXPECT_DOUBLE_EQ(*CellSizeSpec::parse("0.25", "k").resolve(rc), 0.25);
  EXPECT_EQ(CellSizeSpec::parse("rc/2", "k").label(), "rc/2");
  EXPECT_THROW((void)CellSizeSpec::parse("-1", "k"), InvalidParameter);
  EXPECT_THROW((void)CellSizeSpec::parse("0", "k"), InvalidParameter);
  EXPECT_THROW((void)CellSizeSpec::parse("big", "k"), InvalidParameter);
}

std::string message_of(const std::vector<std::string>& overrides) {
  try {
    (void)load_study_setup(std::nullopt, overrides, true);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StudyOptions, OverridesAreParsedAndRunKeysPassedOn) {
  const std::vector<std::string> o = {"study.alphas=[1.0, 1.5]", "study.cell_sizes=[none,rc,0.5]",
                                      "study.windows=[0, 0.1]",  "study.repeats=5",
                                      "study.refresh=safe",      "study.audit=false",
                                      "case.spacing=0.25",       "threads=2",
                                      "study.audit_steps=7"};
  const auto s = load_study_setup(std::nullopt, o, true);
  EXPECT_EQ(s.options.alphas, (std::vector<double>{1.0, 1.5}));
  ASSERT_EQ(s.options.cell_sizes.size(), 3u);
  EXPECT_EQ(s.options.cell_sizes[1].kind, CellSizeSpec::Kind::rc);
  EXPECT_EQ(s.options.windows, (std::vector<double>{0.0, 0.1}));
  EXPECT_EQ(s.options.repeats, 5);
  EXPECT_EQ(s.options.refresh, (std::vector<RefreshPolicy>{RefreshPolicy::safe}));
  EXPECT_FALSE(s.options.audit);
  EXPECT_EQ(s.options.audit_steps, 7);
  EXPECT_TRUE(s.options.quick);
  EXPECT_DOUBLE_EQ(s.run.geometry.spacing, 0.25);  // the user's key beats --quick's
  EXPECT_EQ(s.run.threads, 2);
}

TEST(StudyOptions, StudyDefaultsDifferFromRun) {
  const auto s = load_study_setup(std::nullopt, {}, false);
  EXPECT_EQ(s.run.threads, 1);
  EXPECT_EQ(s.run.output.directory, "sphns-study");
  EXPECT_DOUBLE_EQ(s.run.geometry.spacing, 0.04);  // the paper's dam break
  EXPECT_EQ(s.options.windows.size(), 3u);
  EXPECT_GE(s.options.repeats, 3);
}

TEST(StudyOptions, BadInputNamesTheKey) {
  EXPECT_NE(message_of({"study.alphaz=1"}).find("study.alphaz: unknown key"), std::string::npos);
  EXPECT_NE(message_of({"study.alphas=[0.9]"}).find("study.alphas"), std::string::npos);
  EXPECT_NE(message_of({"study.alphas=1.1,x"}).find("study.alphas: expected a number"),
            std::string::npos);
  EXPECT_NE(message_of({"study.windows=[0.5,0.2]"}).find("study.windows"), std::string::npos);
  EXPECT_NE(message_of({"study.warmup_steps=-1"}).find("study.warmup_steps"), std::string::npos);
  EXPECT_NE(message_of({"study.audit=maybe"}).find("study.audit: expected true or false"),
            std::string::npos);
  EXPECT_NE(message_of({"study.repeats"}).find("expected section.key=value"), std::string::npos);
  EXPECT_NE(message_of({"study.refresh=[]"}).find("study.refresh"), std::string::npos);
  EXPECT_NE(message_of({"case.colum_width=3"}).find("case.colum_width"), std::string::npos);
}

TEST(StudyCsv, HeaderHoldsTheIssuesColumns) {
  const auto columns = split(csv_header());
  for (const char* col : {"window", "method", "cell_size", "alpha", "skin", "refresh", "tau_s",
                          "tau_tot", "tau_s_ratio", "tau_tot_ratio", "refreshes",
                          "distance_evaluations", "filled_cells", "missed_pairs"}) {
    EXPECT_NE(std::find(columns.begin(), columns.end(), col), columns.end()) << col;
  }
}

TEST(StudyCsv, RowsHaveAsManyFieldsAsTheHeaderAndEmptyCellSizeForNoCells) {
  const auto header = split(csv_header());
  StudyRow brute;
  brute.window = "0";
  brute.window_start = 0.5;
  brute.steps = 8;
  brute.tau_s = 2;
  brute.tau_tot = 2.5;
  brute.tau_s_ratio = 1;
  brute.tau_tot_ratio = 1;
  brute.missed_pairs = 0;
  StudyRow cv = brute;
  cv.window = "all";
  cv.window_start.reset();
  cv.config.method = Method::cell_verlet;
  cv.config.cell_size = 0.25;
  cv.config.cell_label = "0.25";
  cv.config.alpha = 1.3;
  cv.config.skin = 0.0312;
  cv.config.refresh = RefreshPolicy::paper;
  cv.missed_pairs = 17;
  cv.audited_pairs = 1000;
  StudyRow fast = brute;
  fast.config.method = Method::sorted_cells;
  fast.config.paper = false;
  fast.config.cell_size = 0.052;
  std::ostringstream out;
  const std::vector<StudyRow> rows{brute, cv, fast};
  write_csv(out, rows);
  std::istringstream in(out.str());
  std::string line;
  std::vector<std::vector<std::string>> lines;
  while (std::getline(in, line))
    lines.push_back(split(line));
  ASSERT_EQ(lines.size(), 4u);
  auto col = [&](const char* name) {
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] == name)
        return k;
    }
    ADD_FAILURE() << name;
    return std::size_t{0};
  };
  for (std::size_t i = 1; i < lines.size(); ++i)
    EXPECT_EQ(lines[i].size(), header.size()) << i;
  EXPECT_EQ(lines[1][col("method")], "brute-force");
  EXPECT_EQ(lines[1][col("cell_size")], "");
  EXPECT_EQ(lines[1][col("window_start")], "0.5");
  EXPECT_EQ(lines[2][col("window")], "all");
  EXPECT_EQ(lines[2][col("window_start")], "");
  EXPECT_EQ(lines[2][col("cell_size")], "0.25");
  EXPECT_EQ(lines[2][col("alpha")], "1.3");
  EXPECT_EQ(lines[2][col("skin_rc")], "0.3");
  EXPECT_EQ(lines[2][col("refresh")], "paper");
  EXPECT_EQ(lines[2][col("missed_pairs")], "17");
  EXPECT_EQ(lines[3][col("paper_method")], "false");
  EXPECT_EQ(lines[3][col("alpha")], "");
}

TEST(StudyHelpers, Median) {
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_DOUBLE_EQ(median({3}), 3);
  EXPECT_DOUBLE_EQ(median({5, 1, 3}), 3);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
}

TEST(StudyHelpers, LocalMinimaOfAGrid) {
  const double nan = std::nan("");
  // Two valleys: (0, 0) and (2, 2); (1, 1) is a saddle-free ridge.
  const std::vector<std::vector<double>> v = {
      {1.0, 2.0, 3.0},
      {2.0, 3.0, 2.5},
      {3.0, 2.5, 1.5},
  };
  const auto m = local_minima(v);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].i, 0u);
  EXPECT_EQ(m[0].j, 0u);
  EXPECT_DOUBLE_EQ(m[0].margin, 1.0);
  EXPECT_EQ(m[1].i, 2u);
  EXPECT_EQ(m[1].j, 2u);
  EXPECT_NEAR(m[1].margin, 1.0 / 1.5, 1e-15);
  // Missing entries are skipped; ties are not minima.
  const auto t = local_minima({{1.0, 1.0}, {nan, 2.0}});
  EXPECT_TRUE(t.empty());
}

}  // namespace
}  // namespace sphns::study
