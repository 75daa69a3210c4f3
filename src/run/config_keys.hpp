#pragma once
// The two key tables (sphns run's and sphns study's) and the dispatch between them. One file
// serves both commands: `sphns run` checks the [study] keys (a typo is still an error) and
// ignores them.

#include "config_table.hpp"
#include "sphns/run/study_options.hpp"

namespace sphns::detail {

/// Every key of RunConfig (src/run/run_config.cpp).
[[nodiscard]] const KeyTable<RunConfig>& run_key_table();
/// Every [study] key of StudyOptions (src/run/study_options.cpp).
[[nodiscard]] const KeyTable<study::StudyOptions>& study_key_table();
/// Applies the entries in order: [study] keys to `study`, the others to `run` (origins
/// recorded in their `origin` maps). Throws InvalidParameter naming the entry's origin and key.
void apply_entries(const ConfigInput& input, RunConfig& run, study::StudyOptions& study);

}  // namespace sphns::detail
