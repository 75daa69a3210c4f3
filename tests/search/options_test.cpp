// The search's option table (sphns/search/options.hpp): its rows, their flags, accepted values
// and ranges. tests/python/test_option_table.py checks the front ends against it.
#include "sphns/search/options.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <string>

#include "sphns/core/error.hpp"

namespace {

using sphns::search_option;
using sphns::search_options;

TEST(SearchOptions, NamesAreUniqueAndEveryRowHasAFrontEndAndAMeaning) {
  std::set<std::string> names;
  for (const auto& o : search_options()) {
    EXPECT_TRUE(names.insert(std::string(o.name)).second) << o.name;
    EXPECT_NE(o.fronts, 0u) << o.name;
    EXPECT_FALSE(o.help.empty()) << o.name;
    EXPECT_FALSE(o.accepted().empty()) << o.name;
  }
}

TEST(SearchOptions, FlagsSpellTheNameWithDashes) {
  EXPECT_EQ(search_option("cell_size").flag(), "--cell-size");
  EXPECT_EQ(search_option("memory_limit").flag(), "--memory-limit");
  EXPECT_EQ(search_option("radius").flag(), "--radius");
}

TEST(SearchOptions, RangesAreTheLibrarys) {
  const auto& radius = search_option("radius");
  EXPECT_EQ(radius.accepted(), "> 0");
  EXPECT_FALSE(radius.in_range(0));
  EXPECT_TRUE(radius.in_range(1e-300));
  EXPECT_FALSE(radius.in_range(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(radius.in_range(std::numeric_limits<double>::infinity()));
  const auto& alpha = search_option("alpha");
  EXPECT_EQ(alpha.accepted(), ">= 1");
  EXPECT_TRUE(alpha.in_range(1));
  EXPECT_FALSE(alpha.in_range(0.999));
  EXPECT_EQ(search_option("cell_size").accepted(), ">= 0");
  const auto& threads = search_option("threads");
  EXPECT_EQ(threads.accepted(), "0 to 256");
  EXPECT_TRUE(threads.in_range(256));
  EXPECT_FALSE(threads.in_range(257));
  EXPECT_FALSE(threads.in_range(1.5));
  EXPECT_FALSE(threads.in_range(-1));
}

TEST(SearchOptions, NamedValuesAreTheParsersNames) {
  EXPECT_EQ(search_option("method").accepted(),
            "brute-force, verlet-list, cell-list, cell-verlet, sorted-cells, sorted-verlet, auto");
  EXPECT_EQ(search_option("refresh").accepted(), "safe, paper");
  EXPECT_EQ(search_option("cell_update").accepted(), "incremental, rebuild");
}

TEST(SearchOptions, FrontEndsOfferWhatTheTableSays) {
  using sphns::front_cli;
  using sphns::front_config;
  using sphns::front_python;
  EXPECT_TRUE(search_option("method").offered_by(front_config));
  EXPECT_TRUE(search_option("method").offered_by(front_cli));
  EXPECT_TRUE(search_option("method").offered_by(front_python));
  EXPECT_FALSE(search_option("radius").offered_by(front_config));  // the run derives it: 2h
  EXPECT_FALSE(search_option("cell_update").offered_by(front_python));
}

TEST(SearchOptions, AnUnknownNameIsAnError) {
  EXPECT_THROW(static_cast<void>(search_option("kd_tree")), sphns::InvalidParameter);
}

}  // namespace
