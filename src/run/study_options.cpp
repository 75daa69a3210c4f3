// The [study] section of the configuration files: the study's options, their defaults and
// their key table (the configuration machinery of config_table.hpp, shared with the run's keys).
// The keys live in the run layer because `sphns run` and `sphns study` read the same files:
// `sphns run` checks the [study] keys (a typo is an error) and ignores them.
#include "sphns/run/study_options.hpp"

#include <charconv>
#include <string>
#include <vector>

#include "config_keys.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"

namespace sphns {

namespace study {

// ---------------------------------------------------------------------------------------------
std::optional<double> CellSizeSpec::resolve(double rc) const {
  switch (kind) {
    case Kind::none:
      return std::nullopt;
    case Kind::metres:
      return metres;
    case Kind::rc:
      return rc;
    case Kind::half_rc:
      return rc / 2;
  }
  return std::nullopt;
}

std::string CellSizeSpec::label() const {
  switch (kind) {
    case Kind::none:
      return "none";
    case Kind::metres:
      return significant(metres, 6);
    case Kind::rc:
      return "rc";
    case Kind::half_rc:
      return "rc/2";
  }
  return "?";
}

CellSizeSpec CellSizeSpec::parse(const std::string& t, const std::string& key) {
  CellSizeSpec s;
  if (t == "none")
    return s;
  if (t == "rc") {
    s.kind = Kind::rc;
    return s;
  }
  if (t == "rc/2") {
    s.kind = Kind::half_rc;
    return s;
  }
  double v = 0;
  const char* b = t.data();
  const char* e = b + t.size();
  const auto [p, ec] = std::from_chars(b, e, v);
  if (t.empty() || ec != std::errc() || p != e || !std::isfinite(v) || v <= 0) {
    throw InvalidParameter(key +
                           ": a cell size is a positive number of metres, 'rc', 'rc/2' or "
                           "'none', got '" +
                           t + "'");
  }
  s.kind = Kind::metres;
  s.metres = v;
  return s;
}

// ---------------------------------------------------------------------------------------------
StudyOptions::StudyOptions() {
  // At d0 = 0.04 m (rc = 0.104 m): the paper's range of Fig. 13/14 plus rc and rc/2.
  using K = CellSizeSpec::Kind;
  cell_sizes = {{K::none, 0},      {K::half_rc, 0},  {K::metres, 0.1},  {K::rc, 0},
                {K::metres, 0.15}, {K::metres, 0.2}, {K::metres, 0.25}, {K::metres, 0.3},
                {K::metres, 0.4},  {K::metres, 0.5}};
}

}  // namespace study

namespace detail {
namespace {

using study::CellSizeSpec;
using study::StudyOptions;
using StudyKey = KeyDef<StudyOptions>;

/// A cell size of the sweep: a number (metres, > 0) or "none", "rc", "rc/2".
struct CellSizeKind {
  using T = CellSizeSpec;
  [[nodiscard]] CellSizeSpec read(const toml::node& node, const Where& where) const {
    if (node.is_number()) {
      CellSizeSpec s;
      s.kind = CellSizeSpec::Kind::metres;
      s.metres = RealKind{}.read(node, where);
      return s;
    }
    const std::string text = read_string(node, where);
    try {
      return CellSizeSpec::parse(text, std::string(where.key));
    } catch (const InvalidParameter&) {
      config_fail(where, "must be " + accepted() + " (got '" + text + "')");
    }
  }
  void check(const CellSizeSpec& s, const Where& where) const {
    if (s.kind == CellSizeSpec::Kind::metres)
      metres.check(s.metres, where);
  }
  [[nodiscard]] std::string write(const CellSizeSpec& s) const {
    return s.kind == CellSizeSpec::Kind::metres ? toml_float(s.metres) : toml_string(s.label());
  }
  [[nodiscard]] std::string accepted() const {
    return "a number of metres > 0, \"rc\", \"rc/2\" or \"none\"";
  }
  RealKind metres = positive();
};

template <class Kind, class Access>
StudyKey key(std::string_view name, Kind kind, Access access, std::string description,
             std::string example) {
  return make_key<StudyOptions>(name, std::move(kind), access, std::move(description),
                                std::move(example));
}

// Methods that advance the flow: exact and without Verlet lists (their lists would be rebuilt
// at every window start anyway).
std::vector<Method> advance_methods() {
  std::vector<Method> out;
  for (const Method m : all_methods) {
    if (!keeps_verlet_lists(m))
      out.push_back(m);
  }
  return out;
}

void add_window_keys(KeyTable<StudyOptions>& t) {
  t.push_back(key(
      "study.windows", ListKind<RealKind>{at_least(0)}, [](auto& o) -> auto& { return o.windows; },
      "simulated start times of the measuring windows [s], increasing", "[0.0, 0.25]"));
  t.push_back(key(
      "study.window_steps", int_in(1, 1000000), [](auto& o) -> auto& { return o.window_steps; },
      "measured steps per window (W)", "20"));
  t.push_back(key(
      "study.warmup_steps", int_in(0, 1000000), [](auto& o) -> auto& { return o.warmup_steps; },
      "unmeasured steps before each window (U; >= 2 for the amortisation)", "5"));
  t.push_back(key(
      "study.repeats", int_in(1, 1000), [](auto& o) -> auto& { return o.repeats; },
      "repeats of each measurement (medians are reported)", "5"));
}

void add_grid_keys(KeyTable<StudyOptions>& t) {
  t.push_back(key(
      "study.cell_sizes", ListKind<CellSizeKind>{}, [](auto& o) -> auto& { return o.cell_sizes; },
      "cell sizes of the sweep (none: no cells)", "[\"none\", \"rc\", 0.25]"));
  t.push_back(key(
      "study.alphas", ListKind<RealKind>{real_in(1, 10, false, false, "alpha = rv / rc")},
      [](auto& o) -> auto& { return o.alphas; }, "Verlet ratios rv / rc of the sweep",
      "[1.0, 1.3]"));
  t.push_back(key(
      "study.refresh",
      ListKind<NamedKind<RefreshPolicy>>{{{RefreshPolicy::paper, RefreshPolicy::safe}}},
      [](auto& o) -> auto& { return o.refresh; }, "refresh policies of the Verlet configurations",
      "[\"safe\"]"));
  t.push_back(key(
      "study.audit", BoolKind{}, [](auto& o) -> auto& { return o.audit; },
      "count missed pairs against an exact search (first repeat)", "false"));
  t.push_back(key(
      "study.audit_steps", int_in(0, 1000000), [](auto& o) -> auto& { return o.audit_steps; },
      "further audited, untimed steps after each window (older lists)", "7"));
  t.push_back(key(
      "study.fast", BoolKind{}, [](auto& o) -> auto& { return o.fast; },
      "add the sorted-cells row (beyond the paper)", "false"));
}

void add_run_keys(KeyTable<StudyOptions>& t) {
  t.push_back(key(
      "study.seed", IntKind{}, [](auto& o) -> auto& { return o.seed; },
      "seed of the interleaving shuffle", "7"));
  t.push_back(key(
      "study.advance_method", NamedKind<Method>{advance_methods()},
      [](auto& o) -> auto& { return o.advance_method; },
      "exact method without Verlet lists that advances the flow to the windows", "\"cell-list\""));
  t.push_back(key(
      "study.advance_threads", int_in(0, 1024), [](auto& o) -> auto& { return o.advance_threads; },
      "threads while advancing and auditing (0: OpenMP's default)", "2"));
  t.push_back(key(
      "study.quick", BoolKind{}, [](auto& o) -> auto& { return o.quick; },
      "the --quick defaults were applied (recorded in study.md)", "true"));
}

}  // namespace

const KeyTable<StudyOptions>& study_key_table() {
  static const KeyTable<StudyOptions> table =
      build_table<StudyOptions>({add_window_keys, add_grid_keys, add_run_keys});
  return table;
}

}  // namespace detail

namespace study {

using detail::fail_key;

void StudyOptions::validate() const {
  detail::check_all(detail::study_key_table(), *this, origin);
  for (std::size_t i = 1; i < windows.size(); ++i) {
    if (!(windows[i] > windows[i - 1]))
      fail_key(origin, "study.windows", "start times must be increasing");
  }
}

std::vector<ConfigKey> study_config_keys() {
  return detail::public_keys(detail::study_key_table(), StudyOptions{});
}

}  // namespace study

}  // namespace sphns
