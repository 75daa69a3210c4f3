#pragma once
// The configuration machinery of `sphns run` and `sphns study` (private to the library, so that
// toml++ stays out of the installed headers): one table of keys per configuration type, each
// key a KeyDef made from a value kind (RealKind, IntKind, ...) and an accessor of the field.
// The kind holds the type check and the range check (once: the setter and validate() both call
// it) and writes the value as TOML text, so parsing, messages, to_toml(), config_value() and
// differing_keys() all come from the same entry.
//
// Messages: "<origin>: <key>: <what>", origin "run.toml:12" or "--set time.step=-1"; an
// element of an array adds " (item N of the list)".

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <list>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"
#include "sphns/run/run_config.hpp"

namespace sphns::detail {

/// The sections of a configuration file, in the order to_toml() writes them. `sphns run` and
/// `sphns study` read the same files: [study] belongs to the study's table.
inline constexpr std::array<std::string_view, 7> config_sections = {
    "case", "time", "sph", "search", "output", "mpi", "study"};

/// Where a value was given, for messages.
struct Where {
  std::string origin;    ///< "run.toml:12", "--set time.step=1", "--quick"; may be empty.
  std::string_view key;  ///< "section.name".
  int item = -1;         ///< Position (1-based) in an array, or -1.
};
[[noreturn]] void config_fail(const Where& where, const std::string& what);

/// "a string", "an integer", ... for "expected X, got Y".
[[nodiscard]] std::string node_type_name(const toml::node& node);
/// `s` as a TOML basic string (quoted, escaped).
[[nodiscard]] std::string toml_string(std::string_view s);
/// "[2, 3]", "> 0", "(0, 1]": the range of a number as the messages and docs write it.
[[nodiscard]] std::string range_text(double lo, double hi, bool lo_open, bool hi_open);

// ---------------------------------------------------------------------------------------------
// Value kinds. Each has T (what read returns and check takes), read (type check), check (range
// check), write (TOML text) and accepted (the accepted values, for messages and docs).

/// A finite number in a range (integers are accepted and converted).
struct RealKind {
  using T = double;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::string_view quantity;  ///< Names the value in range messages ("alpha = rv / rc").
  [[nodiscard]] double read(const toml::node& node, const Where& where) const;
  void check(double v, const Where& where) const;
  [[nodiscard]] std::string write(double v) const { return toml_float(v); }
  [[nodiscard]] std::string accepted() const;
};

/// An integer in [lo, hi].
struct IntKind {
  using T = long long;
  long long lo = 0;
  long long hi = std::numeric_limits<long long>::max();
  [[nodiscard]] long long read(const toml::node& node, const Where& where) const;
  void check(long long v, const Where& where) const;
  [[nodiscard]] std::string write(long long v) const { return std::to_string(v); }
  [[nodiscard]] std::string accepted() const { return "integer " + accepted_range(); }
  [[nodiscard]] std::string accepted_range() const;  ///< "in [lo, hi]" or ">= lo".
};

struct BoolKind {
  using T = bool;
  [[nodiscard]] bool read(const toml::node& node, const Where& where) const;
  void check(bool, const Where&) const {}
  [[nodiscard]] std::string write(bool v) const { return v ? "true" : "false"; }
  [[nodiscard]] std::string accepted() const { return "true, false"; }
};

/// A string: any non-empty one, or one of `values`.
struct TextKind {
  using T = std::string;
  std::vector<std::string_view> values;  ///< Empty: any non-empty string.
  [[nodiscard]] std::string read(const toml::node& node, const Where& where) const;
  void check(const std::string& v, const Where& where) const;
  [[nodiscard]] std::string write(const std::string& v) const { return toml_string(v); }
  [[nodiscard]] std::string accepted() const;
};

/// The ranges of the tables.
[[nodiscard]] inline RealKind real_in(double lo, double hi, bool lo_open = false,
                                      bool hi_open = false, std::string_view quantity = {}) {
  RealKind k;
  k.lo = lo;
  k.hi = hi;
  k.lo_open = lo_open;
  k.hi_open = hi_open;
  k.quantity = quantity;
  return k;
}
[[nodiscard]] inline RealKind positive() {
  return real_in(0, std::numeric_limits<double>::infinity(), true);
}
[[nodiscard]] inline RealKind at_least(double lo) {
  return real_in(lo, std::numeric_limits<double>::infinity());
}
[[nodiscard]] inline IntKind int_in(long long lo, long long hi) {
  IntKind k;
  k.lo = lo;
  k.hi = hi;
  return k;
}

/// Reads a string from `node` ("expected a string, got ...").
[[nodiscard]] std::string read_string(const toml::node& node, const Where& where);
/// "a, b, c" of the names.
[[nodiscard]] std::string join_names(std::span<const std::string_view> names);

/// An enumeration written by its to_string (found by argument-dependent lookup) and accepting
/// exactly the names of `values`.
template <class E>
struct NamedKind {
  using T = E;
  std::vector<E> values;
  [[nodiscard]] E read(const toml::node& node, const Where& where) const {
    const std::string s = read_string(node, where);
    for (const E v : values) {
      if (to_string(v) == s)
        return v;
    }
    config_fail(where, "must be one of " + accepted() + " (got '" + s + "')");
  }
  void check(E v, const Where& where) const {
    if (std::find(values.begin(), values.end(), v) == values.end())
      config_fail(where, "must be one of " + accepted() + " (got '" + write_name(v) + "')");
  }
  [[nodiscard]] std::string write(E v) const { return toml_string(write_name(v)); }
  [[nodiscard]] std::string accepted() const {
    std::vector<std::string_view> names;
    for (const E v : values)
      names.push_back(to_string(v));
    return join_names(names);
  }

 private:
  static std::string write_name(E v) { return std::string(to_string(v)); }
};

/// An optional value: unset means a default derived from other keys (written commented out).
template <class Kind>
struct OptionalKind {
  using T = std::optional<typename Kind::T>;
  Kind inner;
  [[nodiscard]] T read(const toml::node& node, const Where& where) const {
    return inner.read(node, where);
  }
  void check(const T& v, const Where& where) const {
    if (v)
      inner.check(*v, where);
  }
  [[nodiscard]] std::optional<std::string> write(const T& v) const {
    if (!v)
      return std::nullopt;
    return inner.write(*v);
  }
  [[nodiscard]] std::string accepted() const { return inner.accepted() + ", or unset"; }
};

/// A non-empty array of Kind's values; a single value is a list of one.
template <class Kind>
struct ListKind {
  using T = std::vector<typename Kind::T>;
  Kind item;
  [[nodiscard]] T read(const toml::node& node, const Where& where) const {
    const auto* array = node.as_array();
    if (array == nullptr)
      return T{item.read(node, where)};
    T out;
    for (std::size_t i = 0; i < array->size(); ++i)
      out.push_back(item.read(*array->get(i), item_where(where, i)));
    return out;
  }
  void check(const T& v, const Where& where) const {
    if (v.empty())
      config_fail(where, "needs at least one entry");
    for (std::size_t i = 0; i < v.size(); ++i)
      item.check(v[i], item_where(where, i));
  }
  [[nodiscard]] std::string write(const T& v) const {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
      out += (i > 0 ? ", " : "") + item.write(v[i]);
    return out + "]";
  }
  [[nodiscard]] std::string accepted() const { return "a list of: " + item.accepted(); }

 private:
  static Where item_where(const Where& w, std::size_t i) {
    return Where{w.origin, w.key, static_cast<int>(i) + 1};
  }
};

// ---------------------------------------------------------------------------------------------
/// One key of a table: everything the parser, the writer, the comparison and the docs need.
template <class Config>
struct KeyDef {
  std::string_view key;  ///< "section.name", or "name" at the top level.
  std::string accepted;
  std::string description;
  std::string example;  ///< A valid non-default value as TOML text (empty: only one accepted).
  /// Overrides ("key=value") the example needs beside it to validate (ConfigKey).
  std::vector<std::string> example_context;
  std::function<void(Config&, const toml::node&, const Where&)> set;  ///< Type and range.
  std::function<void(const Config&, const Where&)> check;             ///< Range of the value.
  std::function<std::optional<std::string>(const Config&)> get;       ///< nullopt: unset.
  /// A comment for to_toml() (derived values); for an unset optional key, what follows
  /// "# name = " in its commented-out line: the value it stands for and how it is derived.
  std::function<std::string(const Config&)> note;
};

/// The entry of `key` for `kind` and the field `access(config)` (a generic lambda returning a
/// reference, used with const and non-const configurations).
template <class Config, class Kind, class Access>
KeyDef<Config> make_key(std::string_view key, Kind kind, Access access, std::string description,
                        std::string example,
                        std::function<std::string(const Config&)> note = nullptr) {
  using T = typename Kind::T;
  KeyDef<Config> d;
  d.key = key;
  d.accepted = kind.accepted();
  d.description = std::move(description);
  d.example = std::move(example);
  d.set = [kind, access](Config& c, const toml::node& node, const Where& w) {
    const T v = kind.read(node, w);
    kind.check(v, w);
    using Field = std::remove_cvref_t<decltype(access(c))>;
    access(c) = static_cast<Field>(v);
  };
  d.check = [kind, access](const Config& c, const Where& w) {
    kind.check(static_cast<T>(access(c)), w);
  };
  d.get = [kind, access](const Config& c) -> std::optional<std::string> {
    return kind.write(static_cast<T>(access(c)));
  };
  d.note = std::move(note);
  return d;
}

template <class Config>
using KeyTable = std::vector<KeyDef<Config>>;

/// A table from the functions that add its parts, in order.
template <class Config>
KeyTable<Config> build_table(std::initializer_list<void (*)(KeyTable<Config>&)> parts) {
  KeyTable<Config> t;
  for (const auto add : parts)
    add(t);
  return t;
}

/// The section of "section.name" ("" at the top level) and the name in it.
[[nodiscard]] std::string_view section_of(std::string_view key);
[[nodiscard]] std::string_view name_of(std::string_view key);

/// One value to apply: a key of a file or an override, with where it came from.
struct ConfigEntry {
  std::string key;
  const toml::node* node = nullptr;
  std::string origin;
};

/// The values of one load, in order: a file's keys (in file order), then the overrides. Checks
/// the file's structure (known sections, no nested tables); keys are checked by the tables.
class ConfigInput {
 public:
  /// Throws InvalidInput when the file cannot be read or is not TOML (with line and column).
  void read_file(const std::filesystem::path& file);
  /// The same for TOML `text` held in memory; `name` stands for the file in messages.
  void read_text(std::string_view text, const std::string& name);
  /// "section.key=value": the value in TOML syntax; otherwise a bare string, and in an array
  /// written with brackets each item that is not TOML is a bare string ([none, rc/2, 0.1]).
  /// `origin` is "--set " + text unless given.
  void add_override(const std::string& text, const std::string& origin = "");
  [[nodiscard]] const std::vector<ConfigEntry>& entries() const noexcept { return entries_; }

 private:
  void add_table(const toml::table& root, const std::string& file);
  std::list<toml::table> storage_;  // stable addresses for the entries' nodes
  std::vector<ConfigEntry> entries_;
};

/// The known keys of `section` of `table`, for "unknown key" messages.
template <class Config>
std::string keys_of_section(const KeyTable<Config>& table, std::string_view section) {
  std::string out;
  for (const auto& d : table) {
    if (section_of(d.key) == section)
      out += (out.empty() ? "" : ", ") + std::string(name_of(d.key));
  }
  return out;
}

/// Fails for a key no table knows: a section written as a key, an unknown section, or an
/// unknown key of a known section (listing `known`, the section's keys).
[[noreturn]] void unknown_key(const ConfigEntry& entry, const std::string& known);

template <class Config>
const KeyDef<Config>* find_key(const KeyTable<Config>& table, std::string_view key) {
  for (const auto& d : table) {
    if (d.key == key)
      return &d;
  }
  return nullptr;
}

/// Applies `entry` with `table` to `config` and records its origin.
template <class Config>
void apply_entry(const KeyTable<Config>& table, Config& config,
                 std::map<std::string, std::string>& origin, const ConfigEntry& entry) {
  const KeyDef<Config>* d = find_key(table, entry.key);
  if (d == nullptr)
    unknown_key(entry, keys_of_section(table, section_of(entry.key)));
  d->set(config, *entry.node, Where{entry.origin, d->key});
  origin[entry.key] = entry.origin;
}

/// Where `key` was last set according to `origin` ("" when it was not).
[[nodiscard]] inline std::string origin_of(const std::map<std::string, std::string>& origin,
                                           std::string_view key) {
  const auto it = origin.find(std::string(key));
  return it == origin.end() ? std::string() : it->second;
}
/// Fails naming `key` and where `origin` says it was set.
[[noreturn]] inline void fail_key(const std::map<std::string, std::string>& origin,
                                  std::string_view key, const std::string& what) {
  config_fail(Where{origin_of(origin, key), key}, what);
}

/// Runs every key's range check on the current values (validate()), naming where each was set.
template <class Config>
void check_all(const KeyTable<Config>& table, const Config& config,
               const std::map<std::string, std::string>& origin) {
  for (const auto& d : table) {
    d.check(config, Where{origin_of(origin, d.key), d.key});
  }
}

/// One `name = value` line per key, sections in table order ("[section]" headers, top-level
/// keys first); an unset optional key as a commented-out line with the value it stands for, so
/// that reading the text back leaves it unset.
template <class Config>
std::string write_toml(const KeyTable<Config>& table, const Config& config) {
  std::string out;
  std::string_view section;
  for (const auto& d : table) {
    const std::string_view s = section_of(d.key);
    if (s != section) {
      out += (out.empty() ? "[" : "\n[") + std::string(s) + "]\n";
      section = s;
    }
    const auto value = d.get(config);
    const std::string note = d.note ? d.note(config) : std::string();
    const std::string name(name_of(d.key));
    if (value) {
      out += name + " = " + *value + (note.empty() ? "" : "  # " + note) + "\n";
    } else {
      out += "# " + name + " = " + note + "\n";
    }
  }
  return out;
}

/// The keys whose values differ between `a` and `b` (set / unset included), in table order.
template <class Config>
std::vector<std::string> differing(const KeyTable<Config>& table, const Config& a,
                                   const Config& b) {
  std::vector<std::string> out;
  for (const auto& d : table) {
    if (d.get(a) != d.get(b))
      out.emplace_back(d.key);
  }
  return out;
}

/// The public view of the entries.
template <class Config>
std::vector<ConfigKey> public_keys(const KeyTable<Config>& table, const Config& defaults) {
  std::vector<ConfigKey> out;
  for (const auto& d : table) {
    ConfigKey k;
    k.key = d.key;
    k.default_value = d.get(defaults);
    k.accepted = d.accepted;
    k.description = d.description;
    k.example = d.example;
    k.example_context = d.example_context;
    out.push_back(std::move(k));
  }
  return out;
}

/// `key`'s value as TOML text, nullopt when unset; InvalidParameter for an unknown key.
template <class Config>
std::optional<std::string> value_of(const KeyTable<Config>& table, const Config& config,
                                    std::string_view key) {
  if (const auto* d = find_key(table, key))
    return d->get(config);
  throw InvalidParameter(std::string(key) + ": unknown key");
}

}  // namespace sphns::detail
