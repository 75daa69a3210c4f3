#pragma once
/// \file
/// Reading point coordinates from CSV files (the input of `sphns neighbours`).
///
/// Accepted format ("points CSV"):
///  - one point per line, 2 (x, y) or 3 (x, y, z) comma-separated numeric fields, the same count
///    on every line;
///  - lines whose first non-blank character is `#` are comments, lines holding only spaces or
///    tabs are blank; both are ignored wherever they are;
///  - the first line that is neither comment nor blank may be a header: it is one when none of
///    its fields is a number (for example `x,y,z`). It must have 2 or 3 fields and then fixes the
///    column count. A later non-numeric line is an error, not a second header;
///  - a field is a decimal floating-point number as std::from_chars (chars_format::general)
///    reads it, with an optional leading `+`, and with spaces or tabs around it. The whole field
///    must be the number: `1.5x`, `1 5`, an empty field, or hexadecimal are
///    errors. Numbers are rounded to the nearest value of the working precision (read directly
///    in float for float, so there is no double rounding); a value too small for it becomes
///    zero (or a subnormal), a value too large is an error;
///  - line ends `\n` or `\r\n`; the last line needs no line end.
///
/// Errors are thrown as InvalidInput with a message that starts with the source name and line
/// number and names the column: `points.csv:7: column 2: 'abc' is not a number`. The errors:
/// the file cannot be opened or read; no point at all (empty file, or only comments, blank lines
/// and a header); a header or first line with other than 2 or 3 fields; a line whose field count
/// differs from the file's; an empty or non-numeric field; a NaN or infinite value (`nan`, `inf`
/// are read and rejected); a value that overflows the working precision (`1e39` in float,
/// `1e400` in double); more than 2^32 - 1 points (the Index limit); a file whose column count
/// is not the requested dimension.

#include <concepts>
#include <string>
#include <string_view>
#include <vector>

#include "sphns/cases/point_cloud.hpp"

namespace sphns {

/// The whole content of a file. Throws InvalidInput naming the path and the system's reason
/// when it cannot be opened or read (missing, a directory, no permission).
[[nodiscard]] std::string read_text_file(const std::string& path);

/// The column count (2 or 3) of points CSV `text`, decided by its header or first data line.
/// Only that line is checked; `source` names the text in messages. Throws InvalidInput when
/// there is no data line or that line has another field count.
[[nodiscard]] int points_csv_columns(std::string_view text, std::string_view source);

/// The coordinate column count (2 or 3) of points CSV `text` whose header names a radius column
/// `radius_column` besides the coordinates. Throws InvalidInput when the first line is not a
/// header, names no such column, or leaves other than 2 or 3 coordinate columns.
[[nodiscard]] int points_csv_columns(std::string_view text, std::string_view source,
                                     std::string_view radius_column);

/// The line number (1-based) of point `point` (0-based) of a points CSV that parsed, for
/// messages about a point; 0 when there are fewer points.
[[nodiscard]] std::size_t points_csv_line(std::string_view text, std::size_t point);

/// points_csv_columns() of the file at `path` (read with read_text_file()).
[[nodiscard]] int points_csv_file_columns(const std::string& path);

/// Parses points CSV `text` of exactly `Dim` columns into a cloud of all-moving points in file
/// order (point i is the i-th data line). `source` names the text in messages. Throws
/// InvalidInput for every error listed in this file's description.
template <int Dim, std::floating_point Real>
[[nodiscard]] PointCloud<Dim, Real> parse_points_csv(std::string_view text,
                                                     std::string_view source);

/// parse_points_csv() of a file with a radius column (see points_csv_columns with
/// `radius_column`): the other columns are the coordinates in their order, and radii[i] is
/// point i's radius. A negative radius is InvalidInput naming the line and the column, as are
/// the errors of the coordinates (NaN, infinite, overflow, not a number).
template <int Dim, std::floating_point Real>
[[nodiscard]] PointCloud<Dim, Real> parse_points_csv(std::string_view text, std::string_view source,
                                                     std::string_view radius_column,
                                                     std::vector<Real>& radii);

/// parse_points_csv() of the file at `path`; messages name the path.
template <int Dim, std::floating_point Real>
[[nodiscard]] PointCloud<Dim, Real> read_points_csv(const std::string& path);

}  // namespace sphns
