// The study's configuration: load_study_setup and StudySetup's checks and TOML (the [study]
// keys are in src/run/study_options.cpp, the machinery in src/run/config_table.hpp).
#include <string>
#include <vector>

#include "run/config_keys.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"
#include "sphns/study/study.hpp"

namespace sphns {

namespace study {

using detail::fail_key;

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
