// The one table of the constructor's arguments of sphns.NeighbourSearch and sphns.PointSets, and
// what is made from it (see keywords.hpp).
#include "keywords.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "options.hpp"
#include "point_sets_object.hpp"
#include "search_object.hpp"
#include "sphns/search/options.hpp"

namespace sphns::python {

namespace {

/// One argument of the constructors. pybind11 converts the Python value to T; `set` stores it.
template <class T>
struct Keyword {
  using type = T;
  const char* name;
  const char* default_value;  ///< A Python literal; nullptr: required (the positional radius).
  const char* annotation;     ///< Its type as the stubs write it (python/sphns/_sphns.pyi).
  /// What the docstrings add to the option's meaning in the search's option table
  /// (sphns/search/options.hpp), which names every row: Python's own forms of the value.
  const char* note;
  void (*set)(SearchOptions&, const T&);
};

/// `box`: None, or (lower, upper) / a (2, d) array.
void parse_box(SearchOptions& o, const py::object& box) {
  if (box.is_none())
    return;
  constexpr const char* expected = "box must be (lower, upper): two sequences of 2 or 3 numbers";
  py::array_t<double, py::array::c_style | py::array::forcecast> b;
  try {
    b = py::array_t<double, py::array::c_style | py::array::forcecast>(box);
  } catch (const py::error_already_set&) {
    throw py::value_error(expected);
  }
  if (b.ndim() != 2 || b.shape(0) != 2)
    throw py::value_error(expected);
  o.lower.emplace(b.data(0, 0), b.data(0, 0) + b.shape(1));
  o.upper.emplace(b.data(1, 0), b.data(1, 0) + b.shape(1));
}

/// `periodic`: None, one flag for every axis, or one flag per axis.
void parse_periodic(SearchOptions& o, const py::object& periodic) {
  if (periodic.is_none())
    return;
  if (py::isinstance<py::str>(periodic))
    throw py::type_error("periodic must be a bool or a sequence of bools, not a string");
  if (!py::isinstance<py::iterable>(periodic)) {
    o.all_periodic = py::bool_(periodic);
    return;
  }
  for (const py::handle flag : periodic)
    o.periodic.push_back(py::bool_(py::reinterpret_borrow<py::object>(flag)));
}

void parse_precision(SearchOptions& o, const py::object& precision) {
  if (precision.is_none())
    return;
  const py::dtype dt = py::dtype::from_args(precision);
  if (dt.kind() == 'f' && dt.itemsize() == 4) {
    o.precision = Precision::single;
  } else if (dt.kind() == 'f' && dt.itemsize() == 8) {
    o.precision = Precision::double_;
  } else {
    throw py::value_error("precision must be None, 'float32' or 'float64'; got " +
                          py::str(precision).cast<std::string>());
  }
}

// The table. Its order is the signature's and the order in which the values are parsed (the
// first invalid one raises); the first row is the only positional one, the others are
// keyword-only.
constexpr std::tuple kKeywords{
    Keyword<double>{"radius", nullptr, "float", "",
                    [](SearchOptions& o, const double& v) { o.radius = v; }},
    Keyword<std::string>{
        "method", R"("sorted-cells")", "str", "sphns.METHODS lists the names.",
        [](SearchOptions& o, const std::string& v) { o.method = parse_method(v); }},
    Keyword<double>{"cell_size", "0.0", "float", "",
                    [](SearchOptions& o, const double& v) { o.cell_size = v; }},
    Keyword<std::optional<double>>{
        "skin", "None", "float | None", "",
        [](SearchOptions& o, const std::optional<double>& v) { o.skin = v; }},
    Keyword<std::optional<double>>{
        "alpha", "None", "float | None", "",
        [](SearchOptions& o, const std::optional<double>& v) { o.alpha = v; }},
    Keyword<std::string>{
        "refresh", R"("safe")", "str", "",
        [](SearchOptions& o, const std::string& v) { o.refresh = parse_refresh_policy(v); }},
    Keyword<std::string>{
        "radius_rule", R"("gather")", "str", "",
        [](SearchOptions& o, const std::string& v) { o.radius_rule = parse_radius_rule(v); }},
    Keyword<py::object>{"box", "None", "npt.ArrayLike | None",
                        "As (lower, upper), each corner 2 or 3 values, or a (2, d) array.",
                        &parse_box},
    Keyword<py::object>{"periodic", "None", "bool | Sequence[bool] | None",
                        "True: every axis; or one flag per axis.", &parse_periodic},
    Keyword<int>{"threads", "1", "int", "", [](SearchOptions& o, const int& v) { o.threads = v; }},
    Keyword<bool>{"half", "False", "bool", "False: row i holds every neighbour of i.",
                  [](SearchOptions& o, const bool& v) { o.half = v; }},
    Keyword<py::object>{
        "precision", "None", "str | np.dtype | type | None",
        R"("float32" or "float64", or a NumPy float dtype. None: the dtype of the first points)"
        R"( array; later arrays of the other dtype are converted.)",
        &parse_precision},
    Keyword<std::optional<std::size_t>>{
        "memory_limit", "None", "int | None", "None: 4 GiB. Exceeding it raises MemoryError.",
        [](SearchOptions& o, const std::optional<std::size_t>& v) { o.memory_limit = v; }},
};

using Keywords = std::remove_const_t<decltype(kKeywords)>;
constexpr std::size_t kCount = std::tuple_size_v<Keywords>;

template <std::size_t I>
using KeywordType = typename std::tuple_element_t<I, Keywords>::type;

/// f(row) for every row of the table, in order.
template <class F>
void for_each_keyword(F&& f) {
  std::apply([&](const auto&... row) { (f(row), ...); }, kKeywords);
}

/// The pybind11 argument of row I (I > 0): its name and its default, the value of the literal
/// (whose repr is what pybind11's signatures show).
template <std::size_t I>
py::arg_v keyword_arg() {
  const auto& row = std::get<I>(kKeywords);
  return {row.name, py::module_::import("ast").attr("literal_eval")(row.default_value)};
}

template <class Object, std::size_t... I>
void def_init(py::class_<Object>& c, std::index_sequence<I...> /*rows 1 ...*/) {
  static_assert(std::get<0>(kKeywords).default_value == nullptr &&
                    ((std::get<I + 1>(kKeywords).default_value != nullptr) && ...),
                "the first row is the one required argument; every other has a default");
  c.def(py::init([](const KeywordType<0>& first, const KeywordType<I + 1>&... rest) {
          SearchOptions o;
          std::get<0>(kKeywords).set(o, first);
          (std::get<I + 1>(kKeywords).set(o, rest), ...);
          return std::make_unique<Object>(std::move(o));
        }),
        py::arg(std::get<0>(kKeywords).name), py::kw_only(), keyword_arg<I + 1>()...);
}

constexpr std::size_t kWidth = 92;  ///< Docstring lines at most this long.

/// `words` joined by spaces into lines of at most kWidth characters (a longer word stands
/// alone), the first indented by `first_indent` spaces, the others by `indent`.
std::string wrap(const std::vector<std::string>& words, std::size_t first_indent,
                 std::size_t indent) {
  std::string out;
  std::string line(first_indent, ' ');
  bool empty = true;
  for (const std::string& word : words) {
    if (!empty && line.size() + 1 + word.size() > kWidth) {
      out += line + '\n';
      line.assign(indent, ' ');
      empty = true;
    }
    line += (empty ? "" : " ") + word;
    empty = false;
  }
  return out + line;
}

std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> words;
  for (std::size_t begin = 0; begin < text.size();) {
    const std::size_t end = std::min(text.find(' ', begin), text.size());
    if (end > begin)
      words.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return words;
}

/// A row's description: the option table's meaning, its accepted values and the row's note.
template <class Row>
std::string description(const Row& row) {
  const SearchOption& o = search_option(row.name);
  std::string d = std::string(o.help) + " Accepted: " + o.accepted() + ".";
  if (*row.note != '\0')
    d += std::string(" ") + row.note;
  return d;
}

/// "name(radius, *, method="sorted-cells", ...)", wrapped under the opening parenthesis.
std::string signature(const std::string& name) {
  std::vector<std::string> pieces;
  for_each_keyword([&](const auto& row) {
    if (row.default_value)
      pieces.push_back(std::string(row.name) + '=' + row.default_value + ',');
    else
      pieces.push_back(std::string(row.name) + ",");
    if (pieces.size() == 1)
      pieces.emplace_back("*,");
  });
  pieces.front().insert(0, name + '(');
  pieces.back().back() = ')';
  return wrap(pieces, 0, name.size() + 1);
}

/// The numpydoc Parameters section: "name : annotation, default ..." and the description.
std::string parameters() {
  std::string out = "Parameters\n----------";
  for_each_keyword([&](const auto& row) {
    out += std::string("\n") + row.name + " : " + row.annotation;
    if (row.default_value)
      out += std::string(", default ") + row.default_value;
    out += '\n' + wrap(words_of(description(row)), 4, 4);
  });
  return out;
}

}  // namespace

template <class Object>
void def_init(py::class_<Object>& c) {
  def_init(c, std::make_index_sequence<kCount - 1>{});
}

template void def_init(py::class_<SearchObject>& c);
template void def_init(py::class_<PointSetsObject>& c);

std::string class_doc(const char* name, const char* intro, const char* body) {
  return std::string(intro) + "\n\n" + signature(name) + "\n\n" + parameters() + "\n\n" + body;
}

py::tuple option_table() {
  py::tuple table(kCount);
  std::size_t i = 0;
  for_each_keyword([&](const auto& row) {
    const py::object default_value =
        row.default_value ? py::object(py::str(row.default_value)) : py::object(py::none());
    table[i++] = py::make_tuple(row.name, default_value, row.annotation, description(row));
  });
  return table;
}

py::tuple search_option_table() {
  const auto options = search_options();
  py::tuple table(options.size());
  std::size_t i = 0;
  for (const SearchOption& o : options) {
    py::list fronts;
    for (const auto& [front, name] :
         {std::pair{front_config, "config"}, std::pair{front_cli, "cli"},
          std::pair{front_python, "python"}}) {
      if (o.offered_by(front))
        fronts.append(name);
    }
    table[i++] = py::make_tuple(std::string(o.name), o.flag(), py::tuple(fronts), o.accepted(),
                                std::string(o.help));
  }
  return table;
}

}  // namespace sphns::python
