// Points CSV reader: see include/sphns/io/csv_points.hpp for the format and the errors.
#include "sphns/io/csv_points.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <system_error>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

namespace {

constexpr std::string_view blanks = " \t";

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(blanks);
  if (first == std::string_view::npos)
    return {};
  const auto last = s.find_last_not_of(blanks);
  return s.substr(first, last - first + 1);
}

// One physical line of the text, without its line end.
struct Line {
  std::string_view text;
  std::size_t number = 0;  // 1-based
};

// Iterates over the lines of a text, yielding only data lines (not blank, not comment).
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  // The next data line, or false at the end of the text.
  bool next(Line& line) {
    while (pos_ < text_.size()) {
      const auto end = text_.find('\n', pos_);
      std::string_view raw =
          text_.substr(pos_, end == std::string_view::npos ? text_.npos : end - pos_);
      pos_ = end == std::string_view::npos ? text_.size() : end + 1;
      ++number_;
      if (!raw.empty() && raw.back() == '\r')
        raw.remove_suffix(1);
      const std::string_view content = trim(raw);
      if (content.empty() || content.front() == '#')
        continue;
      line = Line{raw, number_};
      return true;
    }
    return false;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

std::size_t count_fields(std::string_view line) {
  std::size_t n = 1;
  for (const char c : line)
    n += c == ',' ? 1 : 0;
  return n;
}

// Calls f(field, column) for each comma-separated field of the line, column 1-based.
template <class F>
void for_each_field(std::string_view line, F&& f) {
  std::size_t column = 1;
  while (true) {
    const auto comma = line.find(',');
    f(line.substr(0, comma), column);
    if (comma == std::string_view::npos)
      return;
    line.remove_prefix(comma + 1);
    ++column;
  }
}

std::string quoted(std::string_view field) {
  constexpr std::size_t max_shown = 40;  // a runaway field (binary data) must not flood stderr
  if (field.size() > max_shown)
    return "'" + std::string(field.substr(0, max_shown)) + "...'";
  return "'" + std::string(field) + "'";
}

enum class ParseStatus { ok, empty, not_number, out_of_range };

// Whether a numeral that from_chars read completely but reported out of range is too large
// (true) or too small (false) in magnitude. An out-of-range value is beyond 1e38 or below
// 1e-38 for float and double alike, so the sign of the decimal exponent of its leading nonzero
// digit decides; that exponent is counted here without converting anything.
bool exceeds_range(std::string_view s) {
  long long lead = 0;  // decimal exponent of the leading nonzero digit, before the 'e' part
  bool found = false;
  bool fraction = false;
  long long fraction_digits = 0;
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+'))
    ++i;
  for (; i < s.size() && s[i] != 'e' && s[i] != 'E'; ++i) {
    const char c = s[i];
    if (c == '.') {
      fraction = true;
    } else if (!fraction) {
      if (found) {
        ++lead;
      } else if (c != '0') {
        found = true;
      }
    } else {
      ++fraction_digits;
      if (!found && c != '0') {
        found = true;
        lead = -fraction_digits;
      }
    }
  }
  long long exponent = 0;
  if (i < s.size()) {
    ++i;
    bool negative = false;
    if (i < s.size() && (s[i] == '-' || s[i] == '+'))
      negative = s[i++] == '-';
    for (; i < s.size(); ++i) {
      exponent = std::min<long long>(exponent * 10 + (s[i] - '0'), 1'000'000'000'000LL);
    }
    if (negative)
      exponent = -exponent;
  }
  return lead + exponent > 0;
}

// Strict conversion of one field: the whole trimmed field must be the number.
template <std::floating_point Real>
ParseStatus parse_field(std::string_view field, Real& value) {
  std::string_view s = trim(field);
  if (s.empty())
    return ParseStatus::empty;
  std::string_view digits = s;
  // from_chars rejects a leading '+', which printf("%+g") and many writers produce.
  if (digits.front() == '+') {
    digits.remove_prefix(1);
    if (digits.empty() || digits.front() == '+' || digits.front() == '-') {
      return ParseStatus::not_number;
    }
  }
  const char* const last = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), last, value, std::chars_format::general);
  if (ec == std::errc::invalid_argument || ptr != last)
    return ParseStatus::not_number;
  if (ec == std::errc::result_out_of_range) {
    if (exceeds_range(digits))
      return ParseStatus::out_of_range;
    value = digits.front() == '-' ? -Real(0) : Real(0);  // underflow rounds to zero
  }
  return ParseStatus::ok;
}

template <std::floating_point Real>
std::string largest() {
  std::ostringstream s;
  s << std::numeric_limits<Real>::max();
  return s.str();
}

std::string where(std::string_view source, std::size_t line) {
  return std::string(source) + ":" + std::to_string(line) + ": ";
}

bool is_header(std::string_view line) {
  bool any_number = false;
  for_each_field(line, [&](std::string_view field, std::size_t) {
    double v = 0;
    const ParseStatus status = parse_field(field, v);
    if (status == ParseStatus::ok || status == ParseStatus::out_of_range)
      any_number = true;
  });
  return !any_number;
}

std::string columns_hint(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " column" : " columns") +
         "; a points file has 2 (x, y) or 3 (x, y, z)";
}

// The layout of a points CSV: its coordinate column count, whether its first data line is a
// header, and which field (1-based) holds the radius (0: none).
struct Layout {
  int columns = 0;
  std::size_t first_line = 0;  // line number of the header or first data line
  bool header = false;
  std::size_t radius_field = 0;
  [[nodiscard]] std::size_t fields() const {
    return static_cast<std::size_t>(columns) + (radius_field != 0 ? 1 : 0);
  }
};

// The field of the header named `name` (1-based), or 0.
std::size_t field_named(std::string_view header, std::string_view name) {
  std::size_t found = 0;
  for_each_field(header, [&](std::string_view field, std::size_t column) {
    if (found == 0 && trim(field) == name)
      found = column;
  });
  return found;
}

Layout detect_layout(std::string_view text, std::string_view source,
                     std::string_view radius_column = {}) {
  LineReader reader(text);
  Line line;
  if (!reader.next(line)) {
    throw InvalidInput(std::string(source) +
                       ": no points (the file is empty or holds only comments and blank lines)");
  }
  std::size_t n = count_fields(line.text);
  const bool header = is_header(line.text);
  std::size_t radius_field = 0;
  if (!radius_column.empty()) {
    if (!header) {
      throw InvalidInput(where(source, line.number) + "no header naming the radius column '" +
                         std::string(radius_column) + "' (the first line holds numbers)");
    }
    radius_field = field_named(line.text, radius_column);
    if (radius_field == 0) {
      throw InvalidInput(where(source, line.number) + "the header has no column '" +
                         std::string(radius_column) + "' (it names " +
                         std::string(trim(line.text)) + ")");
    }
    --n;
  }
  if (n != 2 && n != 3) {
    throw InvalidInput(where(source, line.number) + (header ? "header has " : "") +
                       columns_hint(n) + (radius_field != 0 ? " besides the radius" : ""));
  }
  return Layout{static_cast<int>(n), line.number, header, radius_field};
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InvalidInput("cannot read '" + path + "': it is a directory");
  }
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                             &std::fclose);
  if (!file) {
    throw InvalidInput("cannot open '" + path + "': " + std::strerror(errno));
  }
  std::string text;
  char buffer[1 << 16];
  while (true) {
    const std::size_t got = std::fread(buffer, 1, sizeof buffer, file.get());
    text.append(buffer, got);
    if (got < sizeof buffer)
      break;
  }
  if (std::ferror(file.get())) {
    throw InvalidInput("cannot read '" + path + "': " + std::strerror(errno));
  }
  return text;
}

int points_csv_columns(std::string_view text, std::string_view source) {
  return detect_layout(text, source).columns;
}

int points_csv_file_columns(const std::string& path) {
  return points_csv_columns(read_text_file(path), path);
}

namespace {
// The data lines of `text` by `layout`: point i's coordinates into the cloud and, with a radius
// column, its radius into `radii`.
template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> parse_rows(std::string_view text, std::string_view source,
                                 const Layout& layout, std::vector<Real>* radii) {
  if (layout.columns != Dim) {
    throw InvalidInput(std::string(source) + ": has " + std::to_string(layout.columns) +
                       " columns (line " + std::to_string(layout.first_line) + ") but " +
                       std::to_string(Dim) + "D points were requested");
  }
  constexpr std::size_t max_points = std::numeric_limits<Index>::max() - 1;
  PointCloud<Dim, Real> cloud;
  LineReader reader(text);
  Line line;
  if (layout.header)
    reader.next(line);
  std::array<Real, Dim> x{};
  Real r = 0;
  const std::size_t fields = layout.fields();
  while (reader.next(line)) {
    const std::size_t n = count_fields(line.text);
    if (n != fields) {
      throw InvalidInput(where(source, line.number) + std::to_string(n) +
                         (n == 1 ? " column" : " columns") + ", expected " +
                         std::to_string(fields) + " as on line " +
                         std::to_string(layout.first_line));
    }
    for_each_field(line.text, [&](std::string_view field, std::size_t column) {
      const std::string at = where(source, line.number) + "column " + std::to_string(column) + ": ";
      const bool is_radius = column == layout.radius_field;
      const std::size_t axis =
          column - 1 - (layout.radius_field != 0 && column > layout.radius_field);
      Real& v = is_radius ? r : x[axis];
      switch (parse_field(field, v)) {
        case ParseStatus::ok:
          break;
        case ParseStatus::empty:
          throw InvalidInput(at + "empty field");
        case ParseStatus::not_number:
          throw InvalidInput(at + quoted(trim(field)) + " is not a number");
        case ParseStatus::out_of_range:
          throw InvalidInput(at + quoted(trim(field)) + " overflows " +
                             (sizeof(Real) == sizeof(float) ? "float" : "double") +
                             " (largest finite value " + largest<Real>() + ")");
      }
      if (!std::isfinite(v)) {
        throw InvalidInput(at + quoted(trim(field)) + " is not a finite number");
      }
      if (is_radius && v < 0) {
        throw InvalidInput(at + "radius " + quoted(trim(field)) + " is negative");
      }
    });
    if (cloud.size() >= max_points) {
      throw InvalidInput(where(source, line.number) + "more than " + std::to_string(max_points) +
                         " points (the 32-bit index limit)");
    }
    cloud.push_back(x);
    if (radii != nullptr)
      radii->push_back(r);
  }
  if (cloud.size() == 0) {
    throw InvalidInput(std::string(source) + ": no points (only a header on line " +
                       std::to_string(layout.first_line) + ")");
  }
  cloud.n_moving = cloud.size();
  return cloud;
}
}  // namespace

std::size_t points_csv_line(std::string_view text, std::size_t point) {
  LineReader reader(text);
  Line line;
  bool first = true;
  std::size_t seen = 0;
  while (reader.next(line)) {
    if (std::exchange(first, false) && is_header(line.text))
      continue;
    if (seen++ == point)
      return line.number;
  }
  return 0;
}

int points_csv_columns(std::string_view text, std::string_view source,
                       std::string_view radius_column) {
  return detect_layout(text, source, radius_column).columns;
}

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> parse_points_csv(std::string_view text, std::string_view source) {
  return parse_rows<Dim, Real>(text, source, detect_layout(text, source), nullptr);
}

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> parse_points_csv(std::string_view text, std::string_view source,
                                       std::string_view radius_column, std::vector<Real>& radii) {
  radii.clear();
  return parse_rows<Dim, Real>(text, source, detect_layout(text, source, radius_column), &radii);
}

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> read_points_csv(const std::string& path) {
  return parse_points_csv<Dim, Real>(read_text_file(path), path);
}

#define SPHNS_INST(D, R)                                                                \
  template PointCloud<D, R> parse_points_csv<D, R>(std::string_view, std::string_view); \
  template PointCloud<D, R> parse_points_csv<D, R>(std::string_view, std::string_view,  \
                                                   std::string_view, std::vector<R>&);  \
  template PointCloud<D, R> read_points_csv<D, R>(const std::string&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
