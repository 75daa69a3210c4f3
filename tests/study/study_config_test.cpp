// The study's configuration: the [study] keys in the same table machinery as sphns run's (file
// and --set alike), every key round-tripping through the written config.toml (the tests
// enumerate the tables), the messages, and the docs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {
namespace {

namespace fs = std::filesystem;

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "sphns_study_config_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// The message of the InvalidParameter that `f` throws ("" and a failure if none).
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InvalidParameter";
  return "";
}

void expect_contains(const std::string& text, const std::vector<std::string>& fragments) {
  for (const auto& f : fragments)
    EXPECT_NE(text.find(f), std::string::npos) << "'" << text << "' lacks '" << f << "'";
}

// Every run key and every study key.
std::vector<ConfigKey> all_keys() {
  auto keys = run_config_keys();
  for (auto& k : study_config_keys())
    keys.push_back(std::move(k));
  return keys;
}

// Writes setup.to_toml(), loads it (without --quick) and checks every key and the text.
void expect_round_trip(const StudySetup& s, const std::string& name) {
  const std::string text = s.to_toml();
  const StudySetup r = load_study_setup(write_file(name, text), {}, false);
  for (const ConfigKey& k : all_keys())
    EXPECT_EQ(config_value(r, k.key), config_value(s, k.key)) << k.key;
  EXPECT_TRUE(differing_keys(s, r).empty());
  EXPECT_EQ(r.to_toml(), text);
}

StudySetup default_setup() {
  return load_study_setup(std::nullopt, {}, false);
}

TEST(StudyConfigKeys, EveryStudyKeyHasAnExampleOtherThanItsDefault) {
  const auto keys = study_config_keys();
  ASSERT_EQ(keys.size(), 14u);
  for (const ConfigKey& k : keys) {
    SCOPED_TRACE(k.key);
    EXPECT_EQ(k.key.rfind("study.", 0), 0u);
    EXPECT_FALSE(k.description.empty());
    EXPECT_EQ(k.default_value, config_value(default_setup(), k.key));
    ASSERT_FALSE(k.example.empty());
    EXPECT_NE(std::optional<std::string>(k.example), k.default_value);
  }
}

TEST(StudyConfigKeys, EveryStudyKeyRoundTripsBySetAndByFile) {
  for (const ConfigKey& k : study_config_keys()) {
    SCOPED_TRACE(k.key + " = " + k.example);
    const std::vector<std::string> sets = {k.key + "=" + k.example};
    const StudySetup by_set = load_study_setup(std::nullopt, sets, false);
    EXPECT_EQ(config_value(by_set, k.key), k.example);
    EXPECT_EQ(differing_keys(default_setup(), by_set), std::vector<std::string>{k.key});
    const std::string name = k.key.substr(6);
    const auto file = write_file("key.toml", "[study]\n" + name + " = " + k.example + "\n");
    const StudySetup by_file = load_study_setup(file, {}, false);
    EXPECT_EQ(by_file.to_toml(), by_set.to_toml());
    expect_round_trip(by_set, "study_key_written.toml");
  }
}

TEST(StudyConfigKeys, EveryRunKeyRoundTripsThroughTheStudysConfig) {
  for (const ConfigKey& k : run_config_keys()) {
    // time.variable: the study refuses a variable step (tested below).
    if (k.example.empty() || k.key == "time.variable")
      continue;
    SCOPED_TRACE(k.key + " = " + k.example);
    std::vector<std::string> sets = k.example_context;  // what the example needs beside it
    sets.push_back(k.key + "=" + k.example);
    const StudySetup s = load_study_setup(std::nullopt, sets, false);
    EXPECT_EQ(config_value(s, k.key), k.example);
    expect_round_trip(s, "study_run_key_written.toml");
  }
}

TEST(StudyConfigKeys, QuickDefaultsYieldToTheUsersKeysAndRoundTripWithoutQuick) {
  const auto file = write_file("quick.toml", "[study]\nrepeats = 4\n[output]\nvtk = true\n");
  const std::vector<std::string> sets = {"case.spacing=0.25", "study.alphas=[1.0, 1.5]"};
  const StudySetup s = load_study_setup(file, sets, true);
  EXPECT_TRUE(s.options.quick);
  EXPECT_EQ(s.options.repeats, 4);                                  // the file beats --quick
  EXPECT_DOUBLE_EQ(s.run.geometry.spacing, 0.25);                   // --set beats --quick
  EXPECT_EQ(s.options.window_steps, quick_options().window_steps);  // --quick's default
  EXPECT_EQ(s.options.alphas, (std::vector<double>{1.0, 1.5}));
  EXPECT_TRUE(s.run.output.vtk);  // the file beats the study's default
  EXPECT_EQ(s.run.threads, 1);    // the study's default
  expect_round_trip(s, "quick_written.toml");
  // --quick's case.spacing when the user sets none.
  EXPECT_DOUBLE_EQ(load_study_setup(std::nullopt, {}, true).run.geometry.spacing, 0.2);
}

TEST(StudyConfigKeys, SphnsRunReadsTheStudysConfigAndIgnoresStudy) {
  const std::vector<std::string> sets = {"study.repeats=5", "case.spacing=0.1"};
  const StudySetup s = load_study_setup(std::nullopt, sets, false);
  const RunConfig run = load_run_config(fs::path(write_file("for_run.toml", s.to_toml())), {});
  EXPECT_EQ(run.to_toml(), s.run.to_toml());
  EXPECT_NE(s.to_toml().find("[study]\nwindows = [0.0, 0.5, 1.0]\n"), std::string::npos);
}

TEST(StudyConfigKeys, StudyKeysInAFileNameLineKeyAndAcceptedValues) {
  struct Case {
    std::string body;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"alphas = [1.0, 0.5]",
       {":3", "study.alphas", "alpha = rv / rc must be in [1, 10]", "got 0.5", "item 2"}},
      {"alphaz = [1.0]", {":3", "study.alphaz", "unknown key", "alphas", "cell_sizes"}},
      {"repeats = \"many\"", {":3", "study.repeats", "expected an integer, got a string"}},
      {"repeats = 0", {":3", "study.repeats", "must be in [1, 1000] (got 0)"}},
      {"advance_method = \"verlet-list\"",
       {":3", "study.advance_method", "brute-force, cell-list, sorted-cells, auto"}},
      {"refresh = [\"paper\", \"sometimes\"]", {":3", "study.refresh", "paper, safe", "item 2"}},
      {"cell_sizes = [\"none\", \"huge\"]", {":3", "study.cell_sizes", "\"rc/2\"", "'huge'"}},
      {"cell_sizes = [\"none\", -1]", {":3", "study.cell_sizes", "> 0", "item 2"}},
      {"cell_sizes = []", {":3", "study.cell_sizes", "at least one"}},
      {"audit = \"yes\"", {":3", "study.audit", "expected true or false"}},
      {"windows = [0.5, 0.2]", {":3", "study.windows", "increasing"}},
      {"windows = [0.0, 0.0001]", {":3", "study.windows", "overlap"}},
      {"[study.inner]\nx = 1", {":3", "study.inner", "sections do not nest"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.body);
    const auto file = write_file("bad_study.toml", "# a study\n[study]\n" + c.body + "\n");
    const std::string what = message_of([&] { (void)load_study_setup(file, {}, false); });
    expect_contains(what, c.fragments);
    expect_contains(what, {"bad_study.toml"});
  }
}

TEST(StudyConfigKeys, OverridesUseTheSameValueParsing) {
  const std::vector<std::string> sets = {"study.cell_sizes=[none, rc/2, 0.1]", "study.refresh=safe",
                                         "study.windows=[0,0.5]", "study.seed=42"};
  const StudySetup s = load_study_setup(std::nullopt, sets, false);
  EXPECT_EQ(config_value(s, "study.cell_sizes"), "[\"none\", \"rc/2\", 0.1]");
  EXPECT_EQ(config_value(s, "study.refresh"), "[\"safe\"]");  // a single value: a list of one
  EXPECT_EQ(config_value(s, "study.windows"), "[0.0, 0.5]");
  EXPECT_EQ(s.options.seed, 42u);
  const std::vector<std::string> bad = {"study.window_steps=2.5"};
  expect_contains(message_of([&] { (void)load_study_setup(std::nullopt, bad, false); }),
                  {"--set study.window_steps=2.5", "study.window_steps", "expected an integer"});
  const std::vector<std::string> variable = {"time.variable=true"};
  expect_contains(message_of([&] { (void)load_study_setup(std::nullopt, variable, false); }),
                  {"--set time.variable=true", "time.variable", "fixed step"});
}

TEST(StudyConfigKeys, ValidateUsesTheKeysRangeChecks) {
  StudyOptions o;
  o.alphas = {1.0, 0.5};
  expect_contains(message_of([&] { o.validate(); }), {"study.alphas", "[1, 10]", "item 2"});
  StudyOptions p;
  p.advance_method = Method::sorted_verlet;
  expect_contains(message_of([&] { p.validate(); }), {"study.advance_method", "sorted-cells"});
  StudyOptions q;
  q.refresh.clear();
  expect_contains(message_of([&] { q.validate(); }), {"study.refresh", "at least one"});
}

TEST(StudyConfigKeys, DifferingKeysCoversRunAndStudyKeys) {
  const StudySetup a = default_setup();
  StudySetup b = a;
  EXPECT_TRUE(differing_keys(a, b).empty());
  b.run.search.alpha = 1.3;
  b.options.repeats = 9;
  b.options.cell_sizes.pop_back();
  EXPECT_EQ(differing_keys(a, b),
            (std::vector<std::string>{"search.alpha", "study.repeats", "study.cell_sizes"}));
}

TEST(StudyConfigKeys, DocsHoldTheGeneratedKeyTables) {
  std::ifstream in(std::string(SPHNS_SOURCE_DIR) + "/docs/cli.md");
  ASSERT_TRUE(in) << "docs/cli.md";
  const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto keys = study_config_keys();
  for (const ConfigKey& k : keys)
    EXPECT_NE(docs.find("| `" + k.key + "` |"), std::string::npos) << k.key;
  const std::string table = config_keys_markdown(keys);
  EXPECT_NE(docs.find(table), std::string::npos)
      << "docs/cli.md must hold the table of the [study] keys as generated:\n"
      << table;
}

}  // namespace
}  // namespace sphns::study
