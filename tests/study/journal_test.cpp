// The study's resume files: the interleaved order, the journal (lines read back exactly, every
// kind of damage refused with its line) and windows.bin (every truncation and every flipped
// byte refused, never a crash).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/study/journal.hpp"

namespace sphns::study {
namespace {

TEST(MeasurementOrder, EveryMeasurementOnceRepeatByRepeatWindowByWindow) {
  const auto order = measurement_order(3, 7, 2, 42);
  ASSERT_EQ(order.size(), 3u * 7u * 2u);
  std::set<std::tuple<int, std::size_t, std::size_t>> seen;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& key = order[k];
    EXPECT_TRUE(seen.insert({key.repeat, key.window, key.configuration}).second);
    // Blocks of 7: repeat 0 window 0, repeat 0 window 1, ..., repeat 1 window 2.
    EXPECT_EQ(key.repeat, static_cast<int>(k / 21));
    EXPECT_EQ(key.window, (k / 7) % 3);
  }
  EXPECT_EQ(measurement_order(3, 7, 2, 42), order);  // replayable
  EXPECT_NE(measurement_order(3, 7, 2, 43), order);  // shuffled by the seed
}

Measurement sample_measurement() {
  Measurement m;
  m.key = {1, 2, 3};
  m.tau_s = 0.1;
  m.tau_tot = 1.0 / 3.0;
  m.tau_s_amortized = 1e-300;
  m.tau_tot_amortized = 123456.789;
  m.build_seconds = 0;
  m.expected_refreshes = 2.5e-7;
  m.searches = 6;
  m.refreshes = 1;
  m.refreshed_particles = std::numeric_limits<std::uint64_t>::max();
  m.distance_evaluations = 99;
  m.axis_tests = 7;
  m.filled_cells = 5;
  m.grid_cells = 8;
  m.pairs = 1234;
  m.missed_pairs = 0;
  return m;  // audited_pairs left empty
}

const std::vector<std::string> labels = {"brute-force alpha=1", "verlet-list alpha=1.3 safe",
                                         "cell-list Lc=rc alpha=1", "sorted-cells Lc=rc/2"};

std::string sample_journal() {
  JournalHeader h{"0123456789abcdef", "sphns study --quick --set study.alphas=[1,1.3]"};
  Measurement first = sample_measurement();
  first.key = {0, 0, 1};
  return journal_header_text(h) + journal_line(first, labels[1]) +
         journal_line(sample_measurement(), labels[3]);
}

TEST(Journal, LinesAndHeaderReadBackExactly) {
  const auto j = parse_journal(sample_journal(), "j.csv", labels, 3, 2);
  EXPECT_EQ(j.header.fingerprint, "0123456789abcdef");
  EXPECT_EQ(j.header.command, "sphns study --quick --set study.alphas=[1,1.3]");
  ASSERT_EQ(j.measurements.size(), 2u);
  const Measurement& m = j.measurements[1];
  const Measurement e = sample_measurement();
  EXPECT_EQ(m.key, e.key);
  for (auto field : {&Measurement::tau_s, &Measurement::tau_tot, &Measurement::tau_s_amortized,
                     &Measurement::tau_tot_amortized, &Measurement::build_seconds,
                     &Measurement::expected_refreshes})
    EXPECT_EQ(m.*field, e.*field);  // bit for bit: a resumed study aggregates the same values
  EXPECT_EQ(m.refreshed_particles, e.refreshed_particles);
  EXPECT_EQ(m.pairs, e.pairs);
  EXPECT_EQ(m.missed_pairs, std::optional<std::uint64_t>(0));
  EXPECT_FALSE(m.audited_pairs.has_value());
  EXPECT_EQ(parse_journal_header(sample_journal(), "j.csv").command, j.header.command);
}

// The message of parse_journal on `text`, which must throw InvalidInput.
std::string refusal(const std::string& text, int windows = 3, int repeats = 2) {
  try {
    (void)parse_journal(text, "j.csv", labels, static_cast<std::size_t>(windows), repeats);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

TEST(Journal, DamageIsRefusedWithItsLine) {
  const std::string good = sample_journal();
  const std::size_t last = good.rfind('\n', good.size() - 2) + 1;  // start of line 6
  std::string flipped = good;
  flipped[last + 10] = flipped[last + 10] == '1' ? '2' : '1';
  EXPECT_NE(refusal(flipped).find("j.csv:6: checksum mismatch"), std::string::npos);
  EXPECT_NE(refusal(good.substr(0, good.size() - 1)).find("j.csv:6: the line is incomplete"),
            std::string::npos);
  EXPECT_NE(refusal(good.substr(0, last - 5)).find("incomplete"), std::string::npos);
  EXPECT_NE(refusal("hello\n").find("j.csv:1: not an sphns study journal"), std::string::npos);
  EXPECT_NE(refusal(good.substr(0, good.find("# columns"))).find("j.csv:4"), std::string::npos);
  EXPECT_NE(refusal(good + good.substr(last))
                .find("j.csv:7: the measurement is in the journal "
                      "twice"),
            std::string::npos);
  EXPECT_NE(refusal(good, 2).find("j.csv:6: measurement (repeat 1, window 2, configuration 3) is "
                                  "not part of this study"),
            std::string::npos);
  std::vector<std::string> other = labels;
  other[1] = "verlet-list alpha=1.3 paper";
  try {
    (void)parse_journal(good, "j.csv", other, 3, 2);
    ADD_FAILURE() << "a journal of another grid was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("j.csv:5: configuration 1 is"), std::string::npos);
  }
}

AdvancedFlow sample_flow() {
  AdvancedFlow flow;
  flow.fluid = 12;
  flow.boundary = 30;
  flow.advance_seconds = 1.5;
  flow.windows.push_back({0.0, 0.0002, std::string("state\0a", 7), "state b", 12});
  flow.windows.push_back({0.5, 0.5002, "c", std::string(40, 'd'), 11});
  return flow;
}

TEST(WindowStates, RoundTripAndRefusals) {
  const std::string bytes = encode_windows(sample_flow(), "fp");
  const AdvancedFlow back = decode_windows(bytes, "w.bin", "fp");
  ASSERT_EQ(back.windows.size(), 2u);
  EXPECT_EQ(back.fluid, 12u);
  EXPECT_EQ(back.boundary, 30u);
  EXPECT_EQ(back.advance_seconds, 1.5);
  EXPECT_EQ(back.windows[0].at_start, std::string("state\0a", 7));
  EXPECT_EQ(back.windows[1].at_measure, std::string(40, 'd'));
  EXPECT_EQ(back.windows[1].measured, 0.5002);
  EXPECT_EQ(back.windows[1].fluid, 11u);
  EXPECT_THROW((void)decode_windows(bytes, "w.bin", "another"), InvalidInput);
  // Every truncation and every flipped byte: a clear error naming the file, never a crash.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_THROW((void)decode_windows(bytes.substr(0, n), "w.bin", "fp"), InvalidInput) << n;
    std::string flipped = bytes;
    flipped[n] = static_cast<char>(flipped[n] ^ 0x10);
    try {
      (void)decode_windows(flipped, "w.bin", "fp");
      ADD_FAILURE() << "byte " << n << " flipped and accepted";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(std::string(e.what()).rfind("w.bin: ", 0), 0u) << e.what();
    }
  }
}

TEST(StudyKeys, TheWrittenConfigurationReloadsToTheSameFingerprint) {
  const std::vector<std::string> run = {"case.spacing=0.2"};
  StudySetup a = load_study_setup(std::nullopt, run, true);
  a.options.audit = false;
  a.options.seed = 9;
  a.options.cell_sizes.push_back({CellSizeSpec::Kind::half_rc, 0});
  a.options.refresh = {RefreshPolicy::safe};
  a.options.advance_method = Method::cell_list;
  const std::string file =
      (std::filesystem::temp_directory_path() / "sphns_journal_test_config.toml").string();
  std::ofstream(file) << a.to_toml();
  const StudySetup b = load_study_setup(file, {}, false);
  EXPECT_EQ(measurement_plan(b), measurement_plan(a));
  EXPECT_EQ(setup_fingerprint(b), setup_fingerprint(a));
  StudySetup c = a;
  c.run.output.directory = "elsewhere";  // a moved directory is the same study
  EXPECT_EQ(setup_fingerprint(c), setup_fingerprint(a));
  c.run.threads = 2;
  EXPECT_NE(setup_fingerprint(c), setup_fingerprint(a));
}

}  // namespace
}  // namespace sphns::study
