// The compiled core of the Python package: `sphns._sphns`. A thin layer over the C++ API
// (include/sphns/search/neighbour_search.hpp); the package's __init__.py re-exports it and adds
// the pure-Python helpers. Contracts: docs/python.md.
#include <cstddef>
#include <string>

#include "convert.hpp"
#include "keywords.hpp"
#include "search_object.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/version.hpp"

namespace py = pybind11;

namespace sphns::python {

namespace {

/// `moving` as a count in [0, n] (None: n). TypeError for a non-integer, ValueError out of range.
std::size_t moving_count(const py::object& moving, std::size_t n) {
  if (moving.is_none())
    return n;
  const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(moving.ptr()));
  if (!index)
    throw py::error_already_set();
  const long long m = PyLong_AsLongLong(index.ptr());
  if (m == -1 && PyErr_Occurred())
    PyErr_Clear();
  else if (m >= 0 && static_cast<unsigned long long>(m) <= n)
    return static_cast<std::size_t>(m);
  throw py::value_error("moving = " + py::str(moving).cast<std::string>() +
                        " is out of range: it must be in [0, " + std::to_string(n) + "] for " +
                        std::to_string(n) + " points");
}

py::tuple find(SearchObject& self, const py::object& points, const py::object& moving,
               const py::object& radii) {
  const py::array a = points_array(points);  // keeps the data alive while the GIL is released
  PointsView view = view_of(a, moving_count(moving, static_cast<std::size_t>(a.shape(0))));
  const py::object kept = add_radii(radii, view);
  return to_numpy(without_gil([&] { return self.find(view); }), self.pool());
}

std::string repr(const SearchObject& self) {
  const SearchOptions& o = self.options();
  return repr_start("NeighbourSearch", o) + ", half=" + (o.half ? "True" : "False") +
         ", threads=" + std::to_string(o.threads) + ")";
}

void register_errors() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const ResourceLimit& e) {
      PyErr_SetString(PyExc_MemoryError, e.what());
    } catch (const Error& e) {  // InvalidParameter, InvalidInput
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

constexpr const char* kClassIntro =
    "Exact fixed-radius neighbour search, one object per particle system.";

constexpr const char* kClassBody =
    R"doc(j != i is a neighbour of query i exactly when the squared distance, summed over the
axes in the working precision, is strictly below radius**2 (minimum image on periodic axes).
Every method returns exactly that set (refresh="paper" excepted, which is the paper's
criterion and may miss pairs).

The object keeps its Verlet lists, grids and input buffers between calls: call find() once per
time step with the current positions. The first call fixes the dimension (unless box did).
Calls on one object from several threads are serialized; use one object per thread for
parallel searches. The GIL is released during a search.

Errors: ValueError for invalid parameters or input (NaN or infinite coordinates, a particle
outside the box, moving out of range), TypeError for a points array of the wrong dtype or
shape, MemoryError when the memory limit would be exceeded; the message is the library's.)doc";

constexpr const char* kFindDoc =
    R"doc(find(points, *, moving=None, radii=None) -> (offsets, indices)

The neighbour lists of the query points in CSR form: the neighbours of query i are
indices[offsets[i]:offsets[i + 1]].

points : (n, 2) or (n, 3) array of float32 or float64
    A column-major array of the working precision (np.asfortranarray(p), or q.T for a
    C-ordered (d, n) array q) is read in place. Anything else (the C-ordered default of NumPy,
    another dtype, strided views) is copied once into the object's own buffer, which is reused
    by the next calls. input_copied tells which happened.
moving : int, optional
    The queries are the first `moving` points (default all); the others are fixed sources
    (the paper's boundary particles). 0 <= moving <= n.
radii : (n,) array of float32 or float64, optional
    A radius per point, each finite and in [0, radius]: j is then a neighbour of query i when
    the squared distance is below r_ij**2, r_ij by radius_rule (gather: r_i, scatter: r_j,
    max, mean), and radius is their upper bound. Copied into the working precision.

Returns offsets (int64, moving + 1 entries, offsets[0] == 0) and indices (uint32). The arrays
own the list's memory (no copy is made after the search); each call returns new arrays. Rows
are in the method's own deterministic order; sort them for a canonical form.)doc";

constexpr const char* kStatsDoc =
    R"doc(The work counters since construction (dict): searches, distance_evaluations, axis_tests,
full_rebuilds, refreshed_particles, cell_migrations, grid_rebuilds, and the gauges
filled_cells, grid_cells, bytes (the method's current state).)doc";

void bind_properties(py::class_<SearchObject>& c) {
  def_option_properties(c);
  c.def_property_readonly(
      "dimension", [](const SearchObject& s) { return without_gil([&] { return s.dimension(); }); },
      "2 or 3 once fixed by the box or the first find(); None before.");
  c.def_property_readonly(
      "precision",
      [](const SearchObject& s) {
        return precision_object(without_gil([&] { return s.precision(); }));
      },
      "'float32' or 'float64' once fixed; None before the first find().");
  c.def_property_readonly(
      "cell_side", [](const SearchObject& s) { return without_gil([&] { return s.cell_side(); }); },
      "The cell side the method's grid uses (0 without cells or before the first search).");
  c.def_property_readonly(
      "input_copied",
      [](const SearchObject& s) { return without_gil([&] { return s.input_copied(); }); },
      "Whether the last find() copied its points (see find).");
  c.def_property_readonly(
      "stats",
      [](const SearchObject& s) { return stats_dict(without_gil([&] { return s.stats(); })); },
      kStatsDoc);
}

void bind_search(py::module_& m) {
  const std::string doc = class_doc("NeighbourSearch", kClassIntro, kClassBody);
  py::class_<SearchObject> c(m, "NeighbourSearch", doc.c_str());
  def_init(c);
  c.def("find", &find, py::arg("points"), py::kw_only(), py::arg("moving") = py::none(),
        py::arg("radii") = py::none(), kFindDoc);
  c.def(
      "invalidate", [](SearchObject& s) { without_gil([&] { s.invalidate(); }); },
      "Forget every cached structure: call after reordering, adding or removing particles.");
  c.def("__repr__", &repr);
  bind_properties(c);
}

/// The rows of a CSR list as an (m, 2) uint32 array of (row, entry) pairs, row by row: what
/// sphns.pairs returns, written in one pass without the GIL (NumPy's repeat and two strided
/// column copies took a third of sphns.pairs on the 3D block).
py::array_t<Index> csr_pairs(const py::array_t<std::int64_t, py::array::c_style>& offsets,
                             const py::array_t<Index, py::array::c_style>& indices) {
  if (offsets.ndim() != 1 || indices.ndim() != 1 || offsets.size() < 1)
    throw py::value_error("offsets and indices must be one-dimensional CSR arrays");
  const std::int64_t* o = offsets.data();
  const auto rows = static_cast<std::size_t>(offsets.size() - 1);
  const auto m = static_cast<std::size_t>(indices.size());
  if (o[0] != 0 || static_cast<std::size_t>(o[rows]) != m)
    throw py::value_error("offsets must start at 0 and end at the number of indices");
  py::array_t<Index> out({static_cast<py::ssize_t>(m), py::ssize_t{2}});
  Index* p = out.mutable_data();
  const Index* j = indices.data();
  without_gil([&] {
    for (std::size_t i = 0; i < rows; ++i) {
      for (auto e = o[i]; e < o[i + 1]; ++e) {
        p[2 * e] = static_cast<Index>(i);
        p[2 * e + 1] = j[e];
      }
    }
  });
  return out;
}

}  // namespace

void bind_csr_pairs(py::module_& m) {
  m.def("csr_pairs", &csr_pairs, py::arg("offsets"), py::arg("indices"),
        "csr_pairs(offsets, indices) -> (m, 2) uint32 array of the (row, index) pairs of a CSR "
        "list, row by row (what sphns.pairs returns).");
}

}  // namespace sphns::python

PYBIND11_MODULE(_sphns, m) {
  m.doc() = "The compiled core of sphns (use the package sphns).";
  m.attr("__version__") = sphns::version;
  py::tuple methods(std::size(sphns::all_methods));
  for (std::size_t i = 0; i < std::size(sphns::all_methods); ++i)
    methods[i] = std::string(sphns::to_string(sphns::all_methods[i]));
  m.attr("METHODS") = methods;
  m.attr("OPTIONS") = sphns::python::option_table();
  m.attr("SEARCH_OPTIONS") = sphns::python::search_option_table();
  sphns::python::register_errors();
  sphns::python::bind_search(m);
  sphns::python::bind_csr_pairs(m);
  sphns::python::bind_point_sets(m);
}
