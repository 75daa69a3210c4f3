// The non-template parts of the configuration machinery (config_table.hpp): value readers,
// messages, and reading files and overrides into entries.
#include "config_table.hpp"

#include <fmt/format.h>
#include <cmath>

#include "sphns/core/error.hpp"

namespace sphns::detail {

void config_fail(const Where& where, const std::string& what) {
  std::string text = where.origin.empty() ? std::string() : where.origin + ": ";
  text += std::string(where.key) + ": " + what;
  if (where.item > 0)
    text += " (item " + std::to_string(where.item) + " of the list)";
  throw InvalidParameter(text);
}

std::string node_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date/time";
  }
}

std::string toml_string(std::string_view s) {
  std::string q = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      q += '\\';
      q += ch;
    } else if (u < 0x20 || u == 0x7f) {
      q += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
    } else {
      q += ch;
    }
  }
  return q + "\"";
}

std::string range_text(double lo, double hi, bool lo_open, bool hi_open) {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string(lo_open ? "(" : "[") + shortest(lo) + ", " + shortest(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo)
    return (lo_open ? "> " : ">= ") + shortest(lo);
  if (has_hi)
    return (hi_open ? "< " : "<= ") + shortest(hi);
  return "any number";
}

std::string join_names(std::span<const std::string_view> names) {
  std::string out;
  for (const auto n : names)
    out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

std::string read_string(const toml::node& node, const Where& where) {
  if (const auto* s = node.as_string())
    return s->get();
  config_fail(where, "expected a string, got " + node_type_name(node));
}

// ---------------------------------------------------------------------------------------------
double RealKind::read(const toml::node& node, const Where& where) const {
  if (const auto* f = node.as_floating_point())
    return f->get();
  if (const auto* i = node.as_integer())
    return static_cast<double>(i->get());
  config_fail(where, "expected a number, got " + node_type_name(node));
}

void RealKind::check(double v, const Where& where) const {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (ok)
    return;
  const std::string range = range_text(lo, hi, lo_open, hi_open);
  const bool interval = std::isfinite(lo) && std::isfinite(hi);
  std::string what = quantity.empty() ? std::string() : std::string(quantity) + " ";
  what += std::string("must be ") + (interval ? "in " : "") + range + " (got " + shortest(v) + ")";
  config_fail(where, what);
}

std::string RealKind::accepted() const {
  const bool interval = std::isfinite(lo) && std::isfinite(hi);
  return std::string("number ") + (interval ? "in " : "") + range_text(lo, hi, lo_open, hi_open);
}

long long IntKind::read(const toml::node& node, const Where& where) const {
  if (const auto* i = node.as_integer())
    return i->get();
  config_fail(where, "expected an integer, got " + node_type_name(node));
}

void IntKind::check(long long v, const Where& where) const {
  if (v < lo || v > hi)
    config_fail(where, "must be " + accepted_range() + " (got " + std::to_string(v) + ")");
}

std::string IntKind::accepted_range() const {
  if (hi == std::numeric_limits<long long>::max())
    return ">= " + std::to_string(lo);
  return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

bool BoolKind::read(const toml::node& node, const Where& where) const {
  if (const auto* b = node.as_boolean())
    return b->get();
  config_fail(where, "expected true or false, got " + node_type_name(node));
}

std::string TextKind::read(const toml::node& node, const Where& where) const {
  return read_string(node, where);
}

void TextKind::check(const std::string& v, const Where& where) const {
  if (values.empty()) {
    if (v.empty())
      config_fail(where, "must not be empty");
    return;
  }
  if (std::find(values.begin(), values.end(), v) == values.end())
    config_fail(where, "must be one of " + join_names(values) + " (got '" + v + "')");
}

std::string TextKind::accepted() const {
  return values.empty() ? "a non-empty string" : join_names(values);
}

// ---------------------------------------------------------------------------------------------
std::string_view section_of(std::string_view key) {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string_view name_of(std::string_view key) {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

namespace {

bool is_section(std::string_view s) {
  return std::find(config_sections.begin(), config_sections.end(), s) != config_sections.end();
}

std::string sections_text() {
  return join_names(config_sections);
}

std::string line_of(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line);
}

[[noreturn]] void fail_at(const std::string& origin, const std::string& key,
                          const std::string& what) {
  config_fail(Where{origin, key}, what);
}

}  // namespace

void unknown_key(const ConfigEntry& e, const std::string& known) {
  const std::string_view section = section_of(e.key);
  if (section.empty()) {
    if (is_section(e.key))
      fail_at(e.origin, e.key, "is a section, not a key (write [" + e.key + "])");
    fail_at(e.origin, e.key,
            "unknown key (top-level keys: " + known + "; sections: " + sections_text() + ")");
  }
  if (!is_section(section)) {
    fail_at(e.origin, e.key,
            "unknown section [" + std::string(section) + "] (known: " + sections_text() + ")");
  }
  fail_at(e.origin, e.key,
          "unknown key (known keys of [" + std::string(section) + "]: " + known + ")");
}

void ConfigInput::read_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InvalidInput(name + ": cannot read the configuration file (no such file)");
  try {
    storage_.push_back(toml::parse_file(name));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    if (b.line == 0)
      throw InvalidInput(name + ": cannot read: " + std::string(e.description()));
    throw InvalidInput(name + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                       ": invalid TOML: " + std::string(e.description()));
  }
  add_table(storage_.back(), name);
}

void ConfigInput::read_text(std::string_view text, const std::string& name) {
  try {
    storage_.push_back(toml::parse(text, name));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InvalidInput(name + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                       ": invalid TOML: " + std::string(e.description()));
  }
  add_table(storage_.back(), name);
}

void ConfigInput::add_table(const toml::table& root, const std::string& file) {
  for (auto&& [k, node] : root) {
    const std::string name(k.str());
    const auto* section = node.as_table();
    if (section == nullptr) {
      entries_.push_back({name, &node, line_of(file, k.source())});
      continue;
    }
    if (!is_section(name)) {
      fail_at(line_of(file, k.source()), "[" + name + "]",
              "unknown section (known: " + sections_text() + ")");
    }
    for (auto&& [k2, node2] : *section) {
      const std::string key = name + "." + std::string(k2.str());
      if (node2.is_table())
        fail_at(line_of(file, k2.source()), key, "unknown sub-table (sections do not nest)");
      entries_.push_back({key, &node2, line_of(file, k2.source())});
    }
  }
}

namespace {

// `v = text` as TOML, or nothing.
std::optional<toml::table> parse_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.size() == 1 && t.contains("v"))
      return t;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

std::string trimmed(std::string_view s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string_view::npos)
    return {};
  return std::string(s.substr(a, s.find_last_not_of(" \t") - a + 1));
}

// A value that is not TOML: a bare string, or an array of items each TOML or a bare string
// (--set study.cell_sizes=[none,rc/2,0.1] without shell quoting).
toml::table bare_value(const std::string& text) {
  toml::table t;
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') {
    t.insert("v", text);
    return t;
  }
  toml::array items;
  std::string_view rest = std::string_view(text).substr(1, text.size() - 2);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = trimmed(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    if (auto parsed = parse_value(item)) {
      items.push_back(*parsed->get("v"));
    } else {
      items.push_back(item);
    }
  }
  t.insert("v", std::move(items));
  return t;
}

}  // namespace

void ConfigInput::add_override(const std::string& text, const std::string& origin) {
  const std::string where = origin.empty() ? "--set " + text : origin;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InvalidParameter(where + ": expected section.key=value");
  const std::string key = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  if (value.empty())
    fail_at(where, key, "missing value");
  auto parsed = parse_value(value);
  storage_.push_back(parsed ? std::move(*parsed) : bare_value(value));
  entries_.push_back({key, storage_.back().get("v"), where});
}

}  // namespace sphns::detail
