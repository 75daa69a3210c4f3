// The study's configuration: the [study] key table, load_study_setup and StudySetup's checks
// and TOML (the machinery is src/io/config_table.hpp, shared with sphns run).
#include <string>
#include <vector>

#include "../io/config_keys.hpp"
#include "sphns/core/error.hpp"
#include "sphns/io/text.hpp"
#include "sphns/study/study.hpp"

namespace sphns {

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

void StudySetup::validate() const {
  run.validate();
  options.validate();
  if (run.time.variable) {
    fail_key(run.origin, "time.variable",
             "the study needs a fixed step (the paper's 1e-4 s) so that every configuration takes "
             "the same steps");
  }
  // Windows must not overlap: each one takes warm-up + measured steps from its start.
  const auto& w = options.windows;
  const double span = double(options.warmup_steps + options.window_steps) * run.time.step;
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i] - w[i - 1] < span - 1e-12) {
      fail_key(options.origin, "study.windows",
               "windows " + shortest(w[i - 1]) + " and " + shortest(w[i]) +
                   " s overlap (each takes (warmup_steps + window_steps) time.step = " +
                   shortest(span) + " s)");
    }
  }
}

std::string StudySetup::to_toml() const {
  return "# sphns study: the effective configuration (sphns run reads it too and ignores "
         "[study]; docs/cli.md lists the keys)\n" +
         detail::write_toml(detail::run_key_table(), run) + "\n" +
         detail::write_toml(detail::study_key_table(), options);
}

StudySetup load_study_setup(const std::optional<std::string>& file,
                            std::span<const std::string> overrides, bool quick) {
  detail::ConfigInput input;
  if (quick) {
    for (const auto& o : quick_run_overrides())
      input.add_override(o, "--quick (" + o + ")");
  }
  if (file)
    input.read_file(*file);
  for (const auto& o : overrides)
    input.add_override(o);
  StudySetup setup;
  // The study's defaults that differ from sphns run's; the entries below win.
  setup.run.threads = 1;
  setup.run.output.directory = "sphns-study";
  setup.run.output.vtk = false;
  if (quick)
    setup.options = quick_options();
  detail::apply_entries(input, setup.run, setup.options);
  setup.validate();
  return setup;
}

std::optional<std::string> config_value(const StudySetup& setup, std::string_view key) {
  if (detail::section_of(key) == "study")
    return detail::value_of(detail::study_key_table(), setup.options, key);
  return config_value(setup.run, key);
}

std::vector<std::string> differing_keys(const StudySetup& a, const StudySetup& b) {
  auto out = differing_keys(a.run, b.run);
  for (auto& k : detail::differing(detail::study_key_table(), a.options, b.options))
    out.push_back(std::move(k));
  return out;
}

}  // namespace study
}  // namespace sphns
