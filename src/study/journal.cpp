// The study's resume files: the measurement order, the setup fingerprint, the journal
// (measurements.csv) and the window states (windows.bin).
#include "sphns/study/journal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include "sphns/core/checksum.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"

namespace sphns::study {

namespace {

constexpr std::string_view journal_magic = "# sphns study journal, format 1";
constexpr std::string_view journal_columns =
    "repeat,window,configuration,label,tau_s,tau_tot,tau_s_amortized,tau_tot_amortized,"
    "build_seconds,expected_refreshes,searches,refreshes,refreshed_particles,"
    "distance_evaluations,axis_tests,filled_cells,grid_cells,pairs,missed_pairs,audited_pairs,"
    "check";
constexpr std::size_t journal_fields = 21;

std::string hex16(std::uint64_t v) {
  return fmt::format("{:016x}", v);
}

// A header value on one line.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}
// A label as one field of a measurement line.
std::string one_field(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  return one_line(s);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = line.find(',', from);
    out.push_back(line.substr(from, comma == std::string_view::npos ? comma : comma - from));
    if (comma == std::string_view::npos)
      return out;
    from = comma + 1;
  }
}

}  // namespace

std::vector<MeasurementKey> measurement_order(std::size_t windows, std::size_t configurations,
                                              int repeats, std::uint64_t seed) {
  std::vector<MeasurementKey> order;
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> shuffled(configurations);
  for (int rep = 0; rep < repeats; ++rep) {
    for (std::size_t w = 0; w < windows; ++w) {
      std::iota(shuffled.begin(), shuffled.end(), std::size_t{0});
      std::shuffle(shuffled.begin(), shuffled.end(), rng);
      for (const std::size_t ci : shuffled)
        order.push_back({rep, w, ci});
    }
  }
  return order;
}

std::string measurement_plan(const StudySetup& setup) {
  StudySetup plan = setup;
  plan.run.output.directory = "(any)";  // a study may be resumed from a moved directory
  return plan.to_toml();
}

std::string setup_fingerprint(const StudySetup& setup) {
  return hex16(fnv1a64(measurement_plan(setup)));
}

std::string journal_header_text(const JournalHeader& header) {
  std::string text(journal_magic);
  text +=
      "\n# fingerprint: " + header.fingerprint + "\n# command: " + one_line(header.command) + "\n";
  return text + "# columns: " + std::string(journal_columns) + "\n";
}

std::string journal_line(const Measurement& m, const std::string& label) {
  std::string line;
  // Field by field with +=: GCC 12 warns (-Wrestrict, falsely) on "," + std::string.
  const auto field = [&line](const std::string& text) {
    if (!line.empty())
      line += ',';
    line += text;
  };
  field(std::to_string(m.key.repeat));
  field(std::to_string(m.key.window));
  field(std::to_string(m.key.configuration));
  field(one_field(label));
  for (const double v : {m.tau_s, m.tau_tot, m.tau_s_amortized, m.tau_tot_amortized,
                         m.build_seconds, m.expected_refreshes})
    field(shortest(v));
  for (const std::uint64_t v :
       {m.searches, m.refreshes, m.refreshed_particles, m.distance_evaluations, m.axis_tests,
        m.filled_cells, m.grid_cells, m.pairs})
    field(std::to_string(v));
  field(m.missed_pairs ? std::to_string(*m.missed_pairs) : std::string());
  field(m.audited_pairs ? std::to_string(*m.audited_pairs) : std::string());
  const std::string check = hex16(fnv1a64(line));
  field(check);
  line += '\n';
  return line;
}

// ---------------------------------------------------------------------------------------------
// Reading the journal back.

namespace {

// The journal's lines with their numbers, and the messages naming them.
class JournalReader {
 public:
  JournalReader(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  // The next line without its '\n'; nullopt at the end. Throws for a last line without '\n'.
  std::optional<std::string_view> next() {
    ++line_;  // at the end too: "the header is incomplete" names the missing line
    if (at_ >= text_.size())
      return std::nullopt;
    const std::size_t end = text_.find('\n', at_);
    if (end == std::string_view::npos) {
      fail(
          "the line is incomplete (the file is truncated); remove it to resume from the "
          "measurements before it");
    }
    const std::string_view line = text_.substr(at_, end - at_);
    at_ = end + 1;
    return line;
  }
  // "# key: value" -> value, else throws naming the expected key.
  std::string header_value(std::string_view key) {
    const std::string line = header_line();
    const std::string prefix = std::string(key) + ": ";
    if (!line.starts_with(prefix))
      fail("expected the header line '# " + prefix + "...'");
    return line.substr(prefix.size());
  }
  // "# text" -> "text", else throws.
  std::string header_line() {
    const auto line = next();
    if (!line || !line->starts_with("# "))
      fail("expected a header line ('# ...'): the header is incomplete");
    return std::string(line->substr(2));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(line_) + ": " + what);
  }

 private:
  std::string_view text_;
  const std::string& name_;
  std::size_t at_ = 0;
  std::size_t line_ = 0;
};

JournalHeader read_header(JournalReader& in) {
  const auto first = in.next();
  if (!first || *first != journal_magic) {
    in.fail(first && first->starts_with("# sphns study journal")
                ? "journal format '" + std::string(*first) + "', this program reads '" +
                      std::string(journal_magic) + "'"
                : "not an sphns study journal (expected '" + std::string(journal_magic) + "')");
  }
  JournalHeader h;
  h.fingerprint = in.header_value("fingerprint");
  h.command = in.header_value("command");
  if (in.header_line() != "columns: " + std::string(journal_columns))
    in.fail("expected the columns of this program: '# columns: " + std::string(journal_columns) +
            "'");
  return h;
}

template <class T>
T number_field(JournalReader& in, std::string_view field, std::size_t column) {
  T v{};
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (field.empty() || ec != std::errc() || end != field.data() + field.size()) {
    const auto names = split_fields(journal_columns);
    in.fail("column " + std::string(names[column]) + ": '" + std::string(field) +
            "' is not a valid number");
  }
  return v;
}

Measurement read_measurement(JournalReader& in, std::string_view line,
                             std::span<const std::string> labels, std::size_t windows,
                             int repeats) {
  const auto f = split_fields(line);
  if (f.size() != journal_fields) {
    in.fail(std::to_string(f.size()) + " fields, expected " + std::to_string(journal_fields));
  }
  if (f.back() != hex16(fnv1a64(line.substr(0, line.size() - f.back().size() - 1))))
    in.fail("checksum mismatch: the line is corrupt");
  Measurement m;
  m.key.repeat = number_field<int>(in, f[0], 0);
  m.key.window = number_field<std::size_t>(in, f[1], 1);
  m.key.configuration = number_field<std::size_t>(in, f[2], 2);
  if (m.key.repeat < 0 || m.key.repeat >= repeats || m.key.window >= windows ||
      m.key.configuration >= labels.size()) {
    in.fail("measurement (repeat " + std::string(f[0]) + ", window " + std::string(f[1]) +
            ", configuration " + std::string(f[2]) + ") is not part of this study");
  }
  if (f[3] != one_field(labels[m.key.configuration])) {
    in.fail("configuration " + std::string(f[2]) + " is '" + std::string(f[3]) +
            "' in the journal but '" + labels[m.key.configuration] + "' in this study's grid");
  }
  double* reals[] = {&m.tau_s,           &m.tau_tot,
                     &m.tau_s_amortized, &m.tau_tot_amortized,
                     &m.build_seconds,   &m.expected_refreshes};
  for (std::size_t k = 0; k < std::size(reals); ++k)
    *reals[k] = number_field<double>(in, f[4 + k], 4 + k);
  std::uint64_t* counts[] = {
      &m.searches,   &m.refreshes,    &m.refreshed_particles, &m.distance_evaluations,
      &m.axis_tests, &m.filled_cells, &m.grid_cells,          &m.pairs};
  for (std::size_t k = 0; k < std::size(counts); ++k)
    *counts[k] = number_field<std::uint64_t>(in, f[10 + k], 10 + k);
  if (!f[18].empty())
    m.missed_pairs = number_field<std::uint64_t>(in, f[18], 18);
  if (!f[19].empty())
    m.audited_pairs = number_field<std::uint64_t>(in, f[19], 19);
  return m;
}

}  // namespace

std::string read_study_file(const std::filesystem::path& path, const std::string& missing) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw InvalidInput(path.string() + (std::filesystem::exists(path, ec)
                                            ? ": cannot be read"
                                            : ": does not exist" + missing));
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad())
    throw InvalidInput(path.string() + ": read failed");
  return s.str();
}

JournalHeader parse_journal_header(std::string_view text, const std::string& name) {
  JournalReader in(text, name);
  return read_header(in);
}

JournalContents parse_journal(std::string_view text, const std::string& name,
                              std::span<const std::string> labels, std::size_t windows,
                              int repeats) {
  JournalReader in(text, name);
  JournalContents contents;
  contents.header = read_header(in);
  std::set<std::tuple<int, std::size_t, std::size_t>> seen;
  while (const auto line = in.next()) {
    Measurement m = read_measurement(in, *line, labels, windows, repeats);
    if (!seen.insert({m.key.repeat, m.key.window, m.key.configuration}).second)
      in.fail("the measurement is in the journal twice");
    contents.measurements.push_back(m);
  }
  return contents;
}

}  // namespace sphns::study
