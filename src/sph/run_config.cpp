#include "sphns/sph/run_config.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include "sphns/core/error.hpp"

namespace sphns {

namespace {

// One configuration value as read from TOML (file or --set), with where it came from.
struct Value {
  const toml::node* node;
  std::string origin;  // "file.toml:12" or "--set"
};

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what) {
  throw InvalidParameter((origin.empty() ? std::string() : origin + ": ") + key + ": " + what);
}

std::string type_name(const toml::node& n) {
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

std::string format_number(double v) {
  std::ostringstream s;
  s << std::setprecision(std::numeric_limits<double>::max_digits10 - 2) << v;
  std::string t = s.str();
  if (t.find_first_of(".eEn") == std::string::npos)
    t += ".0";
  return t;
}

double as_real(const Value& v, const std::string& key) {
  if (const auto* f = v.node->as_floating_point())
    return f->get();
  if (const auto* i = v.node->as_integer())
    return static_cast<double>(i->get());
  fail(v.origin, key, "expected a number, got " + type_name(*v.node));
}
long long as_int(const Value& v, const std::string& key) {
  if (const auto* i = v.node->as_integer())
    return i->get();
  fail(v.origin, key, "expected an integer, got " + type_name(*v.node));
}
bool as_bool(const Value& v, const std::string& key) {
  if (const auto* b = v.node->as_boolean())
    return b->get();
  fail(v.origin, key, "expected true or false, got " + type_name(*v.node));
}
std::string as_string(const Value& v, const std::string& key) {
  if (const auto* s = v.node->as_string())
    return s->get();
  fail(v.origin, key, "expected a string, got " + type_name(*v.node));
}

double positive(const Value& v, const std::string& key) {
  const double x = as_real(v, key);
  if (!std::isfinite(x) || x <= 0)
    fail(v.origin, key, "must be > 0 (got " + format_number(x) + ")");
  return x;
}
double non_negative(const Value& v, const std::string& key) {
  const double x = as_real(v, key);
  if (!std::isfinite(x) || x < 0) {
    fail(v.origin, key, "must be >= 0 (got " + format_number(x) + ")");
  }
  return x;
}
int int_in(const Value& v, const std::string& key, long long lo, long long hi) {
  const long long x = as_int(v, key);
  if (x < lo || x > hi) {
    fail(v.origin, key,
         "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
             std::to_string(x) + ")");
  }
  return static_cast<int>(x);
}

// Parses an enumeration value with the library's parser, re-throwing with the key and origin.
template <class F>
auto parse_named(const Value& v, const std::string& key, F&& parse) {
  const std::string s = as_string(v, key);
  try {
    return parse(s);
  } catch (const InvalidParameter& e) {
    fail(v.origin, key, e.what());
  }
}

SpatialCurve parse_curve(std::string_view s) {
  if (const auto c = parse_spatial_curve(s))
    return *c;
  throw InvalidParameter("unknown curve '" + std::string(s) + "' (accepted: cells, z-order)");
}

KernelKind parse_kernel(std::string_view s) {
  if (s == "cubic-spline")
    return KernelKind::cubic_spline;
  if (s == "wendland-c2")
    return KernelKind::wendland_c2;
  throw InvalidParameter("unknown kernel '" + std::string(s) +
                         "' (accepted: cubic-spline, wendland-c2)");
}

using Setter = std::function<void(RunConfig&, const Value&, const std::string& key)>;
struct KeyDef {
  std::string_view key;  // "section.name" or "name" for the top level
  Setter set;
};

const std::vector<KeyDef>& key_table() {
  static const std::vector<KeyDef> table = {
      {"threads", [](RunConfig& c, const Value& v, const std::string& k) {
         c.threads = int_in(v, k, 0, 1024);
       }},
      {"case.name", [](RunConfig& c, const Value& v, const std::string& k) {
         c.case_name = as_string(v, k);
         if (c.case_name != "dam-break") {
           fail(v.origin, k, "unknown case '" + c.case_name + "' (accepted: dam-break)");
         }
       }},
      {"case.dimension", [](RunConfig& c, const Value& v, const std::string& k) {
         c.dimension = int_in(v, k, 2, 3);
       }},
      {"case.column_width", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.column_width = positive(v, k);
       }},
      {"case.column_height", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.column_height = positive(v, k);
       }},
      {"case.channel_length", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.channel_length = positive(v, k);
       }},
      {"case.wall_height", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.wall_height = positive(v, k);
       }},
      {"case.channel_width", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.channel_width = positive(v, k);
       }},
      {"case.spacing", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.spacing = positive(v, k);
       }},
      {"case.boundary_layers", [](RunConfig& c, const Value& v, const std::string& k) {
         c.geometry.boundary_layers = int_in(v, k, 1, 8);
       }},
      {"time.step", [](RunConfig& c, const Value& v, const std::string& k) {
         c.time.step = positive(v, k);
       }},
      {"time.end", [](RunConfig& c, const Value& v, const std::string& k) {
         c.time.end = non_negative(v, k);
       }},
      {"time.variable", [](RunConfig& c, const Value& v, const std::string& k) {
         c.time.variable = as_bool(v, k);
       }},
      {"time.cfl", [](RunConfig& c, const Value& v, const std::string& k) {
         c.time.cfl = positive(v, k);
         if (c.time.cfl > 1) fail(v.origin, k, "must be in (0, 1] (got " + format_number(c.time.cfl) + ")");
       }},
      {"time.max_step", [](RunConfig& c, const Value& v, const std::string& k) {
         c.time.max_step = non_negative(v, k);
       }},
      {"sph.kernel", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.kernel = parse_named(v, k, parse_kernel);
       }},
      {"sph.h_factor", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.h_factor = positive(v, k);
       }},
      {"sph.density", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.density = positive(v, k);
       }},
      {"sph.gravity", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.gravity = positive(v, k);
       }},
      {"sph.viscosity", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.viscosity = non_negative(v, k);
       }},
      {"sph.eta2_factor", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.eta2_factor = positive(v, k);
       }},
      {"sph.sound_speed_factor", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.sound_speed_factor = positive(v, k);
       }},
      {"sph.xsph", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.xsph = non_negative(v, k);
         if (c.sph.xsph > 1) fail(v.origin, k, "must be in [0, 1] (got " + format_number(c.sph.xsph) + ")");
       }},
      {"sph.shepard_every", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.shepard_every = int_in(v, k, 0, 1000000);
       }},
      {"sph.repulsion_strength", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.repulsion_strength = non_negative(v, k);
       }},
      {"sph.repulsion_radius", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.repulsion_radius = positive(v, k);
       }},
      {"sph.repulsion_p1", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.repulsion_p1 = int_in(v, k, 2, 32);
       }},
      {"sph.repulsion_p2", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.repulsion_p2 = int_in(v, k, 1, 31);
       }},
      {"sph.max_lost_fraction", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.max_lost_fraction = non_negative(v, k);
         if (c.sph.max_lost_fraction > 1) {
           fail(v.origin, k, "must be in [0, 1] (got " + format_number(c.sph.max_lost_fraction) + ")");
         }
       }},
      {"sph.sort_neighbours", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.sort_neighbours = as_bool(v, k);
       }},
      {"sph.reorder_every", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.reorder_every = int_in(v, k, 0, 1000000000);
       }},
      {"sph.reorder_curve", [](RunConfig& c, const Value& v, const std::string& k) {
         c.sph.reorder_curve = parse_named(v, k, parse_curve);
       }},
      {"search.buffered_lists", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.buffered_lists = as_bool(v, k);
       }},
      {"search.method", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.method = parse_named(v, k, parse_method);
       }},
      {"search.cell_size", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.cell_size = non_negative(v, k);
       }},
      {"search.alpha", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.alpha = positive(v, k);
         if (c.search.alpha < 1) {
           fail(v.origin, k, "must be >= 1 (rv = alpha rc; got " + format_number(c.search.alpha) + ")");
         }
       }},
      {"search.refresh", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.refresh = parse_named(v, k, parse_refresh_policy);
       }},
      {"search.cell_update", [](RunConfig& c, const Value& v, const std::string& k) {
         c.search.cell_update = parse_named(v, k, parse_cell_update);
       }},
      {"output.directory", [](RunConfig& c, const Value& v, const std::string& k) {
         c.output.directory = as_string(v, k);
         if (c.output.directory.empty()) fail(v.origin, k, "must not be empty");
       }},
      {"output.interval", [](RunConfig& c, const Value& v, const std::string& k) {
         c.output.interval = positive(v, k);
       }},
      {"output.vtk", [](RunConfig& c, const Value& v, const std::string& k) {
         c.output.vtk = as_bool(v, k);
       }},
      {"output.progress", [](RunConfig& c, const Value& v, const std::string& k) {
         const std::string s = as_string(v, k);
         if (s != "auto" && s != "bar" && s != "lines" && s != "off") {
           fail(v.origin, k, "unknown progress mode '" + s + "' (accepted: auto, bar, lines, off)");
         }
         c.output.progress = s;
       }},
      {"output.checkpoint", [](RunConfig& c, const Value& v, const std::string& k) {
         c.output.checkpoint = as_bool(v, k);
       }},
      {"output.checkpoint_interval", [](RunConfig& c, const Value& v, const std::string& k) {
         c.output.checkpoint_interval = non_negative(v, k);
       }},
  };
  return table;
}

const KeyDef* find_key(std::string_view key) {
  for (const auto& d : key_table()) {
    if (d.key == key)
      return &d;
  }
  return nullptr;
}

std::string known_keys_of(std::string_view section) {
  std::string out;
  for (const auto& d : key_table()) {
    const std::string_view k = d.key;
    const auto dot = k.find('.');
    const std::string_view sec =
        dot == std::string_view::npos ? std::string_view{} : k.substr(0, dot);
    if (sec != section)
      continue;
    if (!out.empty())
      out += ", ";
    out += std::string(dot == std::string_view::npos ? k : k.substr(dot + 1));
  }
  return out;
}

bool is_section(std::string_view s) {
  return s == "case" || s == "time" || s == "sph" || s == "search" || s == "output";
}

void apply(RunConfig& c, const std::string& key, const Value& v) {
  const KeyDef* d = find_key(key);
  if (d == nullptr) {
    const auto dot = key.find('.');
    if (dot == std::string::npos) {
      if (is_section(key))
        fail(v.origin, key, "is a section, not a key (write [" + key + "])");
      fail(v.origin, key,
           "unknown key (top-level keys: " + known_keys_of("") +
               "; sections: case, time, sph, search, output)");
    }
    const std::string sec = key.substr(0, dot);
    if (!is_section(sec)) {
      fail(v.origin, key, "unknown section [" + sec + "] (known: case, time, sph, search, output)");
    }
    fail(v.origin, key, "unknown key (known keys of [" + sec + "]: " + known_keys_of(sec) + ")");
  }
  d->set(c, v, key);
  c.origin[key] = v.origin;
}

std::string line_of(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line);
}

void apply_table(RunConfig& c, const toml::table& root, const std::string& file) {
  for (auto&& [k, node] : root) {
    const std::string name(k.str());
    if (const auto* sec = node.as_table()) {
      if (!is_section(name)) {
        fail(line_of(file, k.source()), "[" + name + "]",
             "unknown section (known: case, time, sph, search, output)");
      }
      for (auto&& [k2, node2] : *sec) {
        const std::string key = name + "." + std::string(k2.str());
        if (node2.is_table()) {
          fail(line_of(file, k2.source()), key, "unknown sub-table (sections do not nest)");
        }
        apply(c, key, Value{&node2, line_of(file, k2.source())});
      }
    } else {
      apply(c, name, Value{&node, line_of(file, k.source())});
    }
  }
}

}  // namespace

double RunConfig::sound_speed() const noexcept {
  return sph.sound_speed_factor * std::sqrt(sph.gravity * depth());
}

SphParams RunConfig::sph_params() const {
  SphParams p;
  const double d0 = geometry.spacing;
  p.kernel = sph.kernel;
  p.smoothing_length = smoothing_length();
  p.reference_density = sph.density;
  p.particle_mass = sph.density * std::pow(d0, dimension);
  p.gravity = sph.gravity;
  p.sound_speed = sound_speed();
  p.viscosity_alpha = sph.viscosity;
  p.viscosity_eta2_factor = sph.eta2_factor;
  p.xsph_epsilon = sph.xsph;
  p.shepard_every = sph.shepard_every;
  p.repulsion_strength = sph.repulsion_strength.value_or(5.0 * sph.gravity * depth());
  p.repulsion_radius = sph.repulsion_radius.value_or(d0);
  p.repulsion_p1 = sph.repulsion_p1;
  p.repulsion_p2 = sph.repulsion_p2;
  p.sort_neighbours = sph.sort_neighbours;
  p.reorder_every = sph.reorder_every;
  p.reorder_curve = sph.reorder_curve;
  p.buffered_lists = search.buffered_lists;
  p.threads = threads;
  return p;
}

template <int Dim>
SearchParams<Dim, double> RunConfig::search_params() const {
  SearchParams<Dim, double> p;
  p.method = search.method;
  p.radius = 2.0 * smoothing_length();
  p.list_kind = ListKind::full;
  p.verlet.skin = (search.alpha - 1.0) * p.radius;
  p.verlet.refresh = search.refresh;
  p.grid.cell_size = search.cell_size;
  p.grid.update = search.cell_update;
  p.threads = threads;
  return p;
}
template SearchParams<2, double> RunConfig::search_params<2>() const;
template SearchParams<3, double> RunConfig::search_params<3>() const;

void RunConfig::validate() const {
  auto where = [&](const std::string& key) {
    const auto it = origin.find(key);
    return it == origin.end() ? std::string() : it->second;
  };
  const auto& g = geometry;
  if (g.column_width + g.spacing > g.channel_length * (1 + 1e-12)) {
    fail(where("case.column_width"), "case.column_width",
         "the column (" + format_number(g.column_width) +
             " m) must leave at least one spacing to the downstream wall (case.channel_length = " +
             format_number(g.channel_length) + " m)");
  }
  if (g.column_height > g.wall_height) {
    fail(where("case.column_height"), "case.column_height",
         "exceeds case.wall_height (" + format_number(g.wall_height) + " m)");
  }
  if (dimension == 3 && g.channel_width < 2 * g.spacing) {
    fail(where("case.channel_width"), "case.channel_width",
         "must hold at least one particle across (>= 2 case.spacing)");
  }
  const double cells = (g.channel_length / g.spacing) * (g.wall_height / g.spacing) *
                       (dimension == 3 ? g.channel_width / g.spacing : 1.0);
  if (cells > 2e8) {
    fail(where("case.spacing"), "case.spacing",
         "too small for the channel (more than 2e8 lattice sites)");
  }
  if (sph.repulsion_p2 >= sph.repulsion_p1) {
    fail(where("sph.repulsion_p2"), "sph.repulsion_p2", "must be smaller than sph.repulsion_p1");
  }
  const double h = smoothing_length();
  if (sph.repulsion_radius && *sph.repulsion_radius > 2 * h) {
    fail(where("sph.repulsion_radius"), "sph.repulsion_radius",
         "must not exceed the kernel support 2h = " + format_number(2 * h) + " m");
  }
  if (keeps_verlet_lists(search.method) && search.alpha <= 1.0) {
    fail(where("search.alpha"), "search.alpha",
         "must be > 1 for " + std::string(to_string(search.method)) + " (rv = alpha rc)");
  }
  if (output.interval < time.step && !time.variable) {
    fail(where("output.interval"), "output.interval",
         "is shorter than time.step (" + format_number(time.step) + " s)");
  }
  // The library's own checks, with the key names of this file.
  try {
    g.validate();
  } catch (const InvalidParameter& e) {
    fail(where("case.spacing"), "case", e.what());
  }
  sph_params().validate("sph.");
  time.validate("time.");
}

std::string RunConfig::to_toml() const {
  std::ostringstream o;
  const auto num = [](double v) { return format_number(v); };
  const auto str = [](const std::string& s) {
    std::string q = "\"";
    for (char ch : s) {
      if (ch == '"' || ch == '\\')
        q += '\\';
      q += ch;
    }
    return q + "\"";
  };
  const auto boolean = [](bool b) { return b ? "true" : "false"; };
  const SphParams p = sph_params();
  o << "# sphns run: effective configuration\n";
  o << "threads = " << threads << "  # 0: OpenMP default\n\n";
  o << "[case]\n"
    << "name = " << str(case_name) << "\n"
    << "dimension = " << dimension << "\n"
    << "column_width = " << num(geometry.column_width) << "\n"
    << "column_height = " << num(geometry.column_height) << "\n"
    << "channel_length = " << num(geometry.channel_length) << "\n"
    << "wall_height = " << num(geometry.wall_height) << "\n"
    << "channel_width = " << num(geometry.channel_width) << "  # 3D only\n"
    << "spacing = " << num(geometry.spacing) << "\n"
    << "boundary_layers = " << geometry.boundary_layers << "\n\n";
  o << "[time]\n"
    << "step = " << num(time.step) << "\n"
    << "end = " << num(time.end) << "\n"
    << "variable = " << boolean(time.variable) << "\n"
    << "cfl = " << num(time.cfl) << "\n"
    << "max_step = " << num(time.max_step) << "  # 0: no limit\n\n";
  o << "[sph]\n"
    << "kernel = " << str(std::string(to_string(sph.kernel))) << "\n"
    << "h_factor = " << num(sph.h_factor) << "  # h = " << num(p.smoothing_length)
    << " m, rc = 2h = " << num(2 * p.smoothing_length) << " m\n"
    << "density = " << num(sph.density) << "\n"
    << "gravity = " << num(sph.gravity) << "\n"
    << "viscosity = " << num(sph.viscosity) << "\n"
    << "eta2_factor = " << num(sph.eta2_factor) << "\n"
    << "sound_speed_factor = " << num(sph.sound_speed_factor) << "  # c0 = " << num(p.sound_speed)
    << " m/s\n"
    << "xsph = " << num(sph.xsph) << "\n"
    << "shepard_every = " << sph.shepard_every << "  # 0: off\n"
    << (sph.repulsion_strength ? "" : "# (default 5 g H) ")
    << "repulsion_strength = " << num(p.repulsion_strength) << "\n"
    << (sph.repulsion_radius ? "" : "# (default d0) ")
    << "repulsion_radius = " << num(p.repulsion_radius) << "\n"
    << "repulsion_p1 = " << sph.repulsion_p1 << "\n"
    << "repulsion_p2 = " << sph.repulsion_p2 << "\n"
    << "max_lost_fraction = " << num(sph.max_lost_fraction) << "\n"
    << "sort_neighbours = " << boolean(sph.sort_neighbours) << "\n"
    << "reorder_every = " << sph.reorder_every
    << "  # steps between Z-order reorderings, 0: never\n\n";
  const double rc = 2 * p.smoothing_length;
  o << "[search]\n"
    << "method = " << str(std::string(to_string(search.method))) << "\n"
    << "cell_size = " << num(search.cell_size) << "  # 0: the reach radius\n"
    << "alpha = " << num(search.alpha) << "  # rv = " << num(search.alpha * rc) << " m\n"
    << "refresh = " << str(std::string(to_string(search.refresh))) << "\n"
    << "cell_update = " << str(std::string(to_string(search.cell_update))) << "\n"
    << "buffered_lists = " << boolean(search.buffered_lists)
    << "  # Verlet methods: the pair loops cut the lists at 2h\n\n";
  o << "[output]\n"
    << "directory = " << str(output.directory) << "\n"
    << "interval = " << num(output.interval) << "\n"
    << "vtk = " << boolean(output.vtk) << "\n"
    << "progress = " << str(output.progress) << "\n"
    << "checkpoint = " << boolean(output.checkpoint) << "\n"
    << "checkpoint_interval = " << num(output.checkpoint_interval)
    << "  # simulated seconds, 0: only when interrupted and at the end\n";
  return o.str();
}

RunConfig load_run_config(const std::optional<std::filesystem::path>& file,
                          std::span<const std::string> overrides) {
  RunConfig c;
  if (file) {
    const std::string name = file->string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*file, ec)) {
      throw InvalidInput(name + ": cannot read the configuration file (no such file)");
    }
    toml::table root;
    try {
      root = toml::parse_file(name);
    } catch (const toml::parse_error& e) {
      const auto& b = e.source().begin;
      if (b.line == 0)
        throw InvalidInput(name + ": cannot read: " + std::string(e.description()));
      throw InvalidInput(name + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                         ": invalid TOML: " + std::string(e.description()));
    }
    apply_table(c, root, name);
  }
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InvalidParameter("--set " + o + ": expected section.key=value");
    }
    const std::string key = o.substr(0, eq);
    const std::string text = o.substr(eq + 1);
    const std::string origin = "--set " + o;
    if (text.empty())
      fail(origin, key, "missing value");
    // The value in TOML syntax (1e-4, true, "x"); anything else is taken as a bare string so
    // that --set search.method=cell-list works without quotes.
    toml::table parsed;
    bool ok = true;
    try {
      parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
      ok = false;
    }
    if (ok && parsed.size() == 1 && parsed.contains("v")) {
      apply(c, key, Value{parsed.get("v"), origin});
    } else {
      toml::value<std::string> s(text);
      apply(c, key, Value{&s, origin});
    }
  }
  c.validate();
  return c;
}

}  // namespace sphns
