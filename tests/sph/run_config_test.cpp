// The run configuration: every error path names the key and where it was set.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/sph/run_config.hpp"

namespace {

namespace fs = std::filesystem;
using sphns::load_run_config;

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "sphns_run_config_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// Expects `f` to throw E with a message containing every fragment.
template <class E, class F>
void expect_error(F&& f, const std::vector<std::string>& fragments) {
  try {
    f();
    FAIL() << "no exception";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const auto& frag : fragments) {
      EXPECT_NE(what.find(frag), std::string::npos) << "'" << what << "' lacks '" << frag << "'";
    }
  }
}

TEST(RunConfig, DefaultsAreThePapersDamBreak) {
  const auto c = load_run_config(std::nullopt, {});
  EXPECT_EQ(c.dimension, 2);
  EXPECT_DOUBLE_EQ(c.geometry.column_width, 10.0);
  EXPECT_DOUBLE_EQ(c.geometry.column_height, 7.0);
  EXPECT_DOUBLE_EQ(c.geometry.spacing, 0.04);
  EXPECT_DOUBLE_EQ(c.time.step, 1e-4);
  EXPECT_NEAR(2 * c.smoothing_length(), 2.6 * 0.04, 1e-15);  // rc = 2.6 d0
  const auto sp = c.sph_params();
  EXPECT_NEAR(sp.sound_speed, 10 * std::sqrt(9.81 * 7.0), 1e-12);
  EXPECT_NEAR(sp.repulsion_strength, 5 * 9.81 * 7.0, 1e-12);
  EXPECT_DOUBLE_EQ(sp.repulsion_radius, 0.04);
  EXPECT_DOUBLE_EQ(sp.particle_mass, 1000 * 0.04 * 0.04);
}

TEST(RunConfig, FileAndOverridesApplyInOrder) {
  const auto f = write_file("ok.toml",
                            "threads = 2\n[case]\nspacing = 0.1\ncolumn_width = 5\n"
                            "[time]\nstep = 2e-4\nvariable = true\n[search]\nmethod = "
                            "\"cell-verlet\"\nalpha = 1.2\n[output]\ndirectory = \"x\"\n");
  const std::vector<std::string> sets = {"case.spacing=0.05", "search.method=verlet-list",
                                         "sph.kernel=wendland-c2", "output.vtk=false"};
  const auto c = load_run_config(f, sets);
  EXPECT_EQ(c.threads, 2);
  EXPECT_DOUBLE_EQ(c.geometry.spacing, 0.05);
  EXPECT_DOUBLE_EQ(c.geometry.column_width, 5.0);
  EXPECT_TRUE(c.time.variable);
  EXPECT_EQ(c.search.method, sphns::Method::verlet_list);
  EXPECT_DOUBLE_EQ(c.search.alpha, 1.2);
  EXPECT_EQ(c.sph.kernel, sphns::KernelKind::wendland_c2);
  EXPECT_FALSE(c.output.vtk);
  EXPECT_EQ(c.output.directory, "x");
}

TEST(RunConfig, PrintedConfigReadsBackToTheSameConfig) {
  const std::vector<std::string> sets = {"case.dimension=3",     "case.channel_width=0.5",
                                         "sph.shepard_every=30", "sph.repulsion_radius=0.035",
                                         "search.refresh=paper", "time.end=0.25"};
  const auto c = load_run_config(std::nullopt, sets);
  const auto f = write_file("printed.toml", c.to_toml());
  const auto d = load_run_config(f, {});
  EXPECT_EQ(c.to_toml(), d.to_toml());
  EXPECT_EQ(d.dimension, 3);
  EXPECT_EQ(d.search.refresh, sphns::RefreshPolicy::paper);
}

TEST(RunConfig, UnknownKeyNamesKeyAndLine) {
  const auto f = write_file("unknown_key.toml", "[case]\nspacing = 0.1\ncolumn_widht = 3\n");
  expect_error<sphns::InvalidParameter>(
      [&] { (void)load_run_config(f, {}); },
      {"unknown_key.toml:3", "case.column_widht", "unknown key", "column_width"});
}

TEST(RunConfig, UnknownSectionNamesLine) {
  const auto f = write_file("unknown_section.toml", "threads = 1\n\n[physics]\nalpha = 1\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(f, {}); },
                                        {"unknown_section.toml:3", "[physics]", "unknown section"});
}

TEST(RunConfig, UnknownTopLevelKey) {
  const auto f = write_file("top.toml", "thread = 1\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(f, {}); },
                                        {"top.toml:1", "thread", "unknown key"});
}

TEST(RunConfig, WrongTypesNameKeyAndLine) {
  const auto f = write_file("types.toml", "[time]\nstep = \"small\"\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(f, {}); },
                                        {"types.toml:2", "time.step", "expected a number"});
  const auto g = write_file("types2.toml", "[sph]\nshepard_every = 2.5\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(g, {}); },
                                        {"types2.toml:2", "sph.shepard_every", "integer"});
  const auto h = write_file("types3.toml", "[output]\nvtk = 1\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(h, {}); },
                                        {"types3.toml:2", "output.vtk", "true or false"});
}

TEST(RunConfig, BadValuesNameKey) {
  struct Case {
    std::string set, key, what;
  };
  const std::vector<Case> cases = {
      {"time.step=0", "time.step", "> 0"},
      {"time.end=-1", "time.end", ">= 0"},
      {"time.cfl=2", "time.cfl", "(0, 1]"},
      {"case.spacing=-0.1", "case.spacing", "> 0"},
      {"case.dimension=4", "case.dimension", "[2, 3]"},
      {"case.boundary_layers=0", "case.boundary_layers", "[1, 8]"},
      {"sph.kernel=gaussian", "sph.kernel", "cubic-spline"},
      {"sph.xsph=1.5", "sph.xsph", "[0, 1]"},
      {"sph.h_factor=0", "sph.h_factor", "> 0"},
      {"sph.viscosity=-0.1", "sph.viscosity", ">= 0"},
      {"sph.max_lost_fraction=2", "sph.max_lost_fraction", "[0, 1]"},
      {"search.method=octree", "search.method", "brute-force"},
      {"search.refresh=sometimes", "search.refresh", "safe"},
      {"search.alpha=0.5", "search.alpha", ">= 1"},
      {"search.cell_size=-1", "search.cell_size", ">= 0"},
      {"output.progress=loud", "output.progress", "auto"},
      {"output.interval=0", "output.interval", "> 0"},
      {"threads=-2", "threads", "[0, 1024]"},
      {"case.name=sloshing", "case.name", "dam-break"},
      {"sph.reorder_every=-1", "sph.reorder_every", "[0, "},
      {"sph.reorder_curve=hilbert", "sph.reorder_curve", "cells, z-order"},
      {"search.buffered_lists=3", "search.buffered_lists", "true or false"},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.set);
    const std::vector<std::string> sets = {k.set};
    expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, sets); },
                                          {"--set " + k.set, k.key, k.what});
  }
}

TEST(RunConfig, CrossFieldChecksNameTheKey) {
  const auto f = write_file("cross.toml", "[case]\ncolumn_width = 25.0\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(f, {}); },
                                        {"cross.toml:2", "case.column_width", "downstream wall"});
  const std::vector<std::string> tall = {"case.column_height=12"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, tall); },
                                        {"case.column_height", "wall_height"});
  const std::vector<std::string> exps = {"sph.repulsion_p1=4", "sph.repulsion_p2=6"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, exps); },
                                        {"sph.repulsion_p2", "smaller"});
  const std::vector<std::string> verlet = {"search.method=cell-verlet", "search.alpha=1"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, verlet); },
                                        {"search.alpha", "> 1"});
  const std::vector<std::string> r0 = {"sph.repulsion_radius=1"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, r0); },
                                        {"sph.repulsion_radius", "2h"});
  const std::vector<std::string> interval = {"output.interval=1e-5"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, interval); },
                                        {"output.interval", "time.step"});
}

TEST(RunConfig, MalformedOverrides) {
  for (const std::string s : {"time.step", "=3", "time.step="}) {
    SCOPED_TRACE(s);
    const std::vector<std::string> sets = {s};
    EXPECT_THROW((void)load_run_config(std::nullopt, sets), sphns::InvalidParameter);
  }
  const std::vector<std::string> section = {"case=1"};
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(std::nullopt, section); },
                                        {"case", "section"});
}

TEST(RunConfig, InvalidTomlAndMissingFile) {
  const auto f = write_file("broken.toml", "[case]\nspacing = = 0.1\n");
  expect_error<sphns::InvalidInput>([&] { (void)load_run_config(f, {}); },
                                    {"broken.toml:2", "invalid TOML"});
  expect_error<sphns::InvalidInput>(
      [&] { (void)load_run_config(fs::path("/nonexistent/dir/run.toml"), {}); },
      {"/nonexistent/dir/run.toml", "cannot read"});
  const auto nested = write_file("nested.toml", "[case.inner]\nx = 1\n");
  expect_error<sphns::InvalidParameter>([&] { (void)load_run_config(nested, {}); },
                                        {"nested.toml", "case.inner"});
}

}  // namespace
