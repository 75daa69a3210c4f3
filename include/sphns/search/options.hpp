#pragma once
/// \file
/// The search's options, named once for every front end: the one table from which the key
/// `search.<name>` of a run configuration (`sphns run`, `sphns study`), the option
/// `--<name>` of `sphns neighbours` (with '-' for '_') and the keyword `<name>` of Python's
/// `sphns.NeighbourSearch` and `sphns.PointSets` take their name, their accepted values, their
/// range and their meaning. Each front end reads its own input (a TOML node, a command-line
/// text, a Python object) into its own settings, and offers exactly the table's options that
/// name it (tests/cli and tests/python check every front end against the table).

#include <limits>
#include <span>
#include <string>
#include <string_view>

namespace sphns {

/// The front ends that offer an option (bit flags of SearchOption::fronts).
enum SearchFront : unsigned {
  front_config = 1u,  ///< `search.<name>` in a run configuration
  front_cli = 2u,     ///< `sphns neighbours --<name>`
  front_python = 4u,  ///< `sphns.NeighbourSearch(..., <name>=...)` and `sphns.PointSets`
};

/// What an option's value is.
enum class SearchOptionType {
  number,     ///< a finite real at least `least` (above it when `least_open`)
  count,      ///< a non-negative integer at most `most`
  flag,       ///< true or false
  method,     ///< a Method by its name (params.hpp)
  refresh,    ///< a RefreshPolicy by its name
  update,     ///< a CellUpdate by its name
  box,        ///< a lower and an upper corner
  axes,       ///< periodic axes
  precision,  ///< float or double
  rule        ///< a RadiusRule by its name
};

/// One option of the search.
struct SearchOption {
  std::string_view name;  ///< snake_case: the key, the keyword, and the flag with '-' for '_'
  SearchOptionType type;
  std::string_view help;  ///< Its meaning, without a default (each front end has its own).
  unsigned fronts;        ///< SearchFront flags.
  double least = -std::numeric_limits<double>::infinity();  ///< number: the lower bound
  bool least_open = false;                                  ///< number: the bound itself is refused
  double most = std::numeric_limits<double>::infinity();    ///< count: the upper bound
  std::string_view quantity = {};  ///< What the range messages call the value ("rv / rc")

  /// Whether `front` offers the option.
  [[nodiscard]] constexpr bool offered_by(SearchFront front) const noexcept {
    return (fronts & front) != 0;
  }
  /// "--cell-size": the option of `sphns neighbours`.
  [[nodiscard]] std::string flag() const;
  /// The accepted values as the docs and messages write them: "> 0", ">= 1", "0 to 256",
  /// "brute-force, verlet-list, ...", "true or false", ...
  [[nodiscard]] std::string accepted() const;
  /// Whether a number (or a count) is in the option's range.
  [[nodiscard]] bool in_range(double v) const noexcept;
};

/// The table, in the order the front ends list the options.
[[nodiscard]] std::span<const SearchOption> search_options() noexcept;

/// The option called `name`. Throws InvalidParameter when there is none (a front end asking for
/// an option the table does not have is a programming error that a test catches).
[[nodiscard]] const SearchOption& search_option(std::string_view name);

}  // namespace sphns
