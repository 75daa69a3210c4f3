#pragma once
/// \file
/// Numbers and durations as text: the one set of formatters of the reports, configuration files
/// and progress lines (implemented with fmt).

#include <string>

namespace sphns {

/// The shortest text that reads back as exactly `v` ("0.1", "1e-05", "3"); "nan", "inf" or
/// "-inf" for non-finite values.
[[nodiscard]] std::string shortest(double v);
/// `v` as a TOML float: shortest(v) with ".0" added where it would read as an integer, and
/// nan / +inf / -inf spelled as TOML spells them.
[[nodiscard]] std::string toml_float(double v);
/// `v` with `digits` significant digits, trailing zeros dropped ("%.{digits}g"); `missing`
/// for a non-finite value.
[[nodiscard]] std::string significant(double v, int digits, const std::string& missing = "-");
/// `v` with `decimals` digits after the point ("%.{decimals}f"); `missing` for a non-finite
/// value.
[[nodiscard]] std::string fixed(double v, int decimals, const std::string& missing = "-");
/// A duration in seconds as "42s", "3m07s" or "2h05m09s" (rounded to the second); "?" for a
/// negative or non-finite one.
[[nodiscard]] std::string duration(double seconds);

}  // namespace sphns
