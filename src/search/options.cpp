// The search's option table (sphns/search/options.hpp).
#include "sphns/search/options.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"
#include "sphns/search/params.hpp"

namespace sphns {

namespace {

using enum SearchOptionType;
constexpr unsigned every_front = front_config | front_cli | front_python;
constexpr unsigned direct = front_cli | front_python;  // the search called directly
constexpr double inf = std::numeric_limits<double>::infinity();

// The rows; their help texts are the docs' (docs/cli.md, docs/python.md, docs/config.md).
const std::array<SearchOption, 15> table = {{
    {"radius", number, "The cut-off rc: j is a neighbour of i when |x_i - x_j| < rc.", direct, 0,
     true},
    {"method", method,
     "The search method: the paper's four (brute-force, verlet-list, cell-list, cell-verlet), "
     "sorted-cells (the fastest single search), sorted-verlet (the fastest over a run) or auto "
     "(the online auto-tuner).",
     every_front},
    {"cell_size", number,
     "The cell side L_c of the cell methods; 0 means the reach radius (rc, or rv = rc + skin "
     "for the Verlet methods).",
     every_front, 0},
    {"skin", number,
     "The Verlet skin rv - rc of the Verlet methods (verlet-list, cell-verlet, sorted-verlet); "
     "give skin or alpha, not both.",
     direct, 0},
    {"alpha", number, "rv / rc, instead of the skin: skin = (alpha - 1) rc.", every_front, 1, false,
     inf, "alpha = rv / rc"},
    {"refresh", refresh,
     "When the Verlet lists are rebuilt: safe (every list, once twice the largest displacement "
     "reaches the skin: never misses a pair) or paper (the paper's per-particle criterion, "
     "Eq. 3, which can miss pairs).",
     every_front},
    {"radius_rule", rule,
     "With a radius per point, how a pair's radius r_ij follows from the two: gather (the "
     "query's, r_i), scatter (the neighbour's, r_j), max or mean; j is a neighbour of i when "
     "|x_i - x_j| < r_ij, and the radius is their upper bound.",
     direct},
    {"cell_update", update,
     "How the sparse cell list follows the particles: incremental (only the particles that "
     "changed cell move) or rebuild (every search bins every particle).",
     front_config},
    {"buffered_lists", flag,
     "Verlet methods: the pair loops read the lists within rv and cut them at 2h, instead of "
     "exact lists filtered at every step.",
     front_config},
    {"box", box,
     "A fixed domain, a lower and an upper corner; a point outside it is an error (wrap points "
     "on a periodic axis into [lower, upper) first).",
     direct},
    {"periodic", axes,
     "The periodic axes (minimum image); they need a box, and rc below half its side on each.",
     direct},
    {"threads", count,
     "OpenMP threads of sorted-cells and sorted-verlet (0: OpenMP's default); the lists are the "
     "same for any count.",
     direct, 0, false, 256},
    {"half", flag, "Half lists: each pair once, in the row of its smaller index (j > i).", direct},
    {"precision", precision, "The working precision: float or double.", direct},
    {"memory_limit", number,
     "The cap on the grid structures' memory (sphns neighbours: MiB; Python: bytes); a search "
     "that needs more fails with a message naming the size.",
     direct, 0, true},
}};

template <class E, std::size_t N>
std::string names_of(const E (&values)[N]) {
  std::string out;
  for (const E v : values)
    out += (out.empty() ? "" : ", ") + std::string(to_string(v));
  return out;
}

}  // namespace

using T = SearchOptionType;

std::string SearchOption::flag() const {
  std::string f = "--" + std::string(name);
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

std::string SearchOption::accepted() const {
  switch (type) {
    case T::number:
      return std::string(least_open ? "> " : ">= ") + shortest(least);
    case T::count:
      return "0 to " + shortest(most);
    case T::flag:
      return "true or false";
    case T::method:
      return names_of(all_methods);
    case T::refresh: {
      constexpr RefreshPolicy values[] = {RefreshPolicy::safe, RefreshPolicy::paper};
      return names_of(values);
    }
    case T::update: {
      constexpr CellUpdate values[] = {CellUpdate::incremental, CellUpdate::rebuild};
      return names_of(values);
    }
    case T::box:
      return "a lower and an upper corner of 2 or 3 values each";
    case T::axes:
      return "x, y, z (some of them)";
    case T::precision:
      return "float, double";
    case T::rule: {
      constexpr RadiusRule values[] = {RadiusRule::gather, RadiusRule::scatter, RadiusRule::max,
                                       RadiusRule::mean};
      return names_of(values);
    }
  }
  return {};
}

bool SearchOption::in_range(double v) const noexcept {
  if (!std::isfinite(v))
    return false;
  if (type == T::count)
    return v >= 0 && v <= most && v == std::floor(v);
  return least_open ? v > least : v >= least;
}

std::span<const SearchOption> search_options() noexcept {
  return table;
}

const SearchOption& search_option(std::string_view name) {
  for (const SearchOption& o : table) {
    if (o.name == name)
      return o;
  }
  throw InvalidParameter("no search option '" + std::string(name) + "'");
}

}  // namespace sphns
