// Names, parsing and validate() messages of the search parameters.
#include <gtest/gtest.h>

#include "sphns/core/error.hpp"
#include "sphns/search/params.hpp"

namespace sphns {
namespace {

TEST(SearchParams, NamesRoundTrip) {
  for (Method m :
       {Method::brute_force, Method::verlet_list, Method::cell_list, Method::cell_verlet}) {
    EXPECT_EQ(parse_method(to_string(m)), m);
  }
  for (RefreshPolicy p : {RefreshPolicy::paper, RefreshPolicy::safe}) {
    EXPECT_EQ(parse_refresh_policy(to_string(p)), p);
  }
  for (CellUpdate u : {CellUpdate::incremental, CellUpdate::rebuild}) {
    EXPECT_EQ(parse_cell_update(to_string(u)), u);
  }
  for (ListKind k : {ListKind::full, ListKind::half})
    EXPECT_EQ(parse_list_kind(to_string(k)), k);
}

TEST(SearchParams, UnknownNamesListTheAcceptedOnes) {
  try {
    (void)parse_method("octree");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("octree"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cell-verlet"), std::string::npos);
  }
  EXPECT_THROW((void)parse_refresh_policy("sometimes"), InvalidParameter);
}

TEST(SearchParams, ValidateNamesTheField) {
  SearchParams<2, double> p;
  p.radius = -2;
  try {
    p.validate();
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
  }
  p.radius = 1;
  p.method = Method::cell_verlet;
  try {
    p.validate();
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("skin"), std::string::npos);
  }
  p.verlet.skin = 0.3;
  EXPECT_DOUBLE_EQ(p.verlet_radius(), 1.3);
  EXPECT_NO_THROW(p.validate());
}

}  // namespace
}  // namespace sphns
