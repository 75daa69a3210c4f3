// The compiled core of the Python package: `sphns._sphns`. A thin layer over the C++ API
// (include/sphns/search/neighbour_search.hpp); the package's __init__.py re-exports it and adds
// the pure-Python helpers. Contracts: docs/python.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "search_object.hpp"
#include "sphns/core/error.hpp"

namespace py = pybind11;

namespace sphns::python {

namespace {

// The offsets (std::size_t) are handed to NumPy as int64 without a conversion pass.
static_assert(sizeof(std::size_t) == sizeof(std::int64_t), "sphns needs a 64-bit size_t");

/// Runs f() with the GIL released: searches are long, and SearchObject's lock must never be
/// waited for while holding the GIL (the thread inside a search needs the GIL back to return).
template <class F>
auto without_gil(F&& f) {
  const py::gil_scoped_release release;
  return f();
}

/// The list's buffers become the arrays' memory: one heap NeighbourList owned by a capsule that
/// both arrays reference, freed when the last of them goes.
py::tuple to_numpy(NeighbourList&& list) {
  auto owner = std::make_unique<NeighbourList>(std::move(list));
  const NeighbourList& l = *owner;
  const py::capsule base(owner.get(), [](void* p) { delete static_cast<NeighbourList*>(p); });
  owner.release();
  const auto rows = static_cast<py::ssize_t>(l.offsets.size());
  const auto entries = static_cast<py::ssize_t>(l.indices.size());
  py::array_t<std::int64_t> offsets({rows}, {py::ssize_t{sizeof(std::int64_t)}},
                                    reinterpret_cast<const std::int64_t*>(l.offsets.data()), base);
  py::array_t<Index> indices({entries}, {py::ssize_t{sizeof(Index)}}, l.indices.data(), base);
  return py::make_tuple(offsets, indices);
}

/// `points` as an (n, 2) or (n, 3) float32/float64 array in native byte order (converted from
/// other array-likes by NumPy); TypeError otherwise.
py::array points_array(const py::object& points) {
  py::array a = py::array::ensure(points);
  if (!a)
    throw py::type_error("points must be an (n, 2) or (n, 3) array of float32 or float64");
  const py::dtype dt = a.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8)) {
    throw py::type_error("points must be float32 or float64; got dtype " +
                         dt.attr("name").cast<std::string>());
  }
  if (a.ndim() != 2 || (a.shape(1) != 2 && a.shape(1) != 3)) {
    throw py::type_error("points must have shape (n, 2) or (n, 3); got shape " +
                         py::str(a.attr("shape")).cast<std::string>());
  }
  if (!dt.attr("isnative").cast<bool>())
    a = a.attr("astype")(dt.attr("newbyteorder")("="));
  return a;
}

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

PointsView view_of(const py::array& a, std::size_t n_moving) {
  PointsView v;
  v.data = static_cast<const char*>(a.data());
  v.n = static_cast<std::size_t>(a.shape(0));
  v.dim = static_cast<int>(a.shape(1));
  v.precision = a.itemsize() == 4 ? Precision::single : Precision::double_;
  v.row_stride = a.strides(0);
  v.axis_stride = a.strides(1);
  v.aligned = (a.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_) != 0;
  v.n_moving = n_moving;
  return v;
}

py::tuple find(SearchObject& self, const py::object& points, const py::object& moving) {
  const py::array a = points_array(points);  // keeps the data alive while the GIL is released
  const PointsView view = view_of(a, moving_count(moving, static_cast<std::size_t>(a.shape(0))));
  return to_numpy(without_gil([&] { return self.find(view); }));
}

py::dict stats_dict(const SearchObject& self) {
  const SearchStats s = without_gil([&] { return self.stats(); });
  py::dict d;
  d["searches"] = s.searches;
  d["distance_evaluations"] = s.distance_evaluations;
  d["axis_tests"] = s.axis_tests;
  d["full_rebuilds"] = s.full_rebuilds;
  d["refreshed_particles"] = s.refreshed_particles;
  d["cell_migrations"] = s.cell_migrations;
  d["grid_rebuilds"] = s.grid_rebuilds;
  d["filled_cells"] = s.filled_cells;
  d["grid_cells"] = s.grid_cells;
  d["bytes"] = s.bytes;
  return d;
}

/// `box`: None, or (lower, upper) / a (2, d) array.
void parse_box(const py::object& box, SearchOptions& o) {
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
void parse_periodic(const py::object& periodic, SearchOptions& o) {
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

std::optional<Precision> parse_precision(const py::object& precision) {
  if (precision.is_none())
    return std::nullopt;
  const py::dtype dt = py::dtype::from_args(precision);
  if (dt.kind() == 'f' && dt.itemsize() == 4)
    return Precision::single;
  if (dt.kind() == 'f' && dt.itemsize() == 8)
    return Precision::double_;
  throw py::value_error("precision must be None, 'float32' or 'float64'; got " +
                        py::str(precision).cast<std::string>());
}

std::unique_ptr<SearchObject> construct(double radius, const std::string& method, double cell_size,
                                        std::optional<double> skin, std::optional<double> alpha,
                                        const std::string& refresh, const py::object& box,
                                        const py::object& periodic, int threads, bool half,
                                        const py::object& precision,
                                        std::optional<std::size_t> memory_limit) {
  SearchOptions o;
  o.radius = radius;
  o.method = parse_method(method);
  o.cell_size = cell_size;
  o.skin = skin;
  o.alpha = alpha;
  o.refresh = parse_refresh_policy(refresh);
  parse_box(box, o);
  parse_periodic(periodic, o);
  o.threads = threads;
  o.half = half;
  o.precision = parse_precision(precision);
  o.memory_limit = memory_limit;
  return std::make_unique<SearchObject>(std::move(o));
}

py::object optional_precision(const SearchObject& self) {
  const auto p = without_gil([&] { return self.precision(); });
  return p ? py::object(py::str(to_string(*p))) : py::object(py::none());
}

std::string repr(const SearchObject& self) {
  const SearchOptions& o = self.options();
  return "sphns.NeighbourSearch(radius=" + py::repr(py::float_(o.radius)).cast<std::string>() +
         ", method='" + std::string(sphns::to_string(o.method)) +
         "', half=" + (o.half ? "True" : "False") + ", threads=" + std::to_string(o.threads) + ")";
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

constexpr const char* kClassDoc =
    R"doc(Exact fixed-radius neighbour search, one object per particle system.

NeighbourSearch(radius, *, method="sorted-cells", cell_size=0, skin=None, alpha=None,
                refresh="safe", box=None, periodic=None, threads=1, half=False,
                precision=None, memory_limit=None)

j != i is a neighbour of query i exactly when the squared distance, summed over the axes in
the working precision, is strictly below radius**2 (minimum image on periodic axes). Every
method returns exactly that set (refresh="paper" excepted, which is the paper's criterion and
may miss pairs).

Parameters
----------
radius : float
    The cut-off rc (> 0).
method : str
    "brute-force", "verlet-list", "cell-list", "cell-verlet", "sorted-cells" (the fastest),
    "sorted-verlet" or "auto" (the online auto-tuner).
cell_size : float
    Cell side of the cell methods; 0 means the reach radius (rc, or rv for Verlet lists).
skin, alpha : float, optional
    Verlet skin rv - rc, or alpha = rv / rc (skin = (alpha - 1) * rc); give at most one. The
    Verlet methods (verlet-list, cell-verlet, sorted-verlet) need one of them.
refresh : str
    "safe" (all lists rebuilt when twice the largest displacement reaches the skin: never
    misses a pair) or "paper" (the paper's per-particle criterion, Eq. 3).
box : (lower, upper), optional
    A fixed domain, each corner 2 or 3 values; particles must lie inside it.
periodic : bool or sequence of bool, optional
    Periodic axes (True: every axis); needs a box and radius < L/2 on each periodic axis.
    Particles must lie in [lower, upper) on a periodic axis: wrap them first.
threads : int
    OpenMP threads of sorted-cells / sorted-verlet (0: OpenMP's default). The list is the same
    for any thread count.
half : bool
    False: row i holds every neighbour of i. True: only j > i, so each pair appears once.
precision : None, "float32" or "float64"
    Working precision. None: the dtype of the first points array; later arrays of the other
    dtype are converted.
memory_limit : int, optional
    Cap in bytes on the grid structures (default 4 GiB); exceeding it raises MemoryError.

The object keeps its Verlet lists, grids and input buffers between calls: call find() once per
time step with the current positions. The first call fixes the dimension (unless box did).
Calls on one object from several threads are serialized; use one object per thread for
parallel searches. The GIL is released during a search.

Errors: ValueError for invalid parameters or input (NaN or infinite coordinates, a particle
outside the box, moving out of range), TypeError for a points array of the wrong dtype or
shape, MemoryError when the memory limit would be exceeded; the message is the library's.)doc";

constexpr const char* kFindDoc = R"doc(find(points, *, moving=None) -> (offsets, indices)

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

Returns offsets (int64, moving + 1 entries, offsets[0] == 0) and indices (uint32). The arrays
own the list's memory (no copy is made after the search); each call returns new arrays. Rows
are in the method's own deterministic order; sort them for a canonical form.)doc";

constexpr const char* kStatsDoc =
    R"doc(The work counters since construction (dict): searches, distance_evaluations, axis_tests,
full_rebuilds, refreshed_particles, cell_migrations, grid_rebuilds, and the gauges
filled_cells, grid_cells, bytes (the method's current state).)doc";

void bind_properties(py::class_<SearchObject>& c) {
  c.def_property_readonly(
      "radius", [](const SearchObject& s) { return s.options().radius; }, "The cut-off radius rc.");
  c.def_property_readonly(
      "method", [](const SearchObject& s) { return std::string(to_string(s.options().method)); },
      "The method's name.");
  c.def_property_readonly(
      "half", [](const SearchObject& s) { return s.options().half; },
      "Whether lists are half (each pair once, j > i).");
  c.def_property_readonly(
      "threads", [](const SearchObject& s) { return s.options().threads; },
      "Threads of the search (0: OpenMP's default).");
  c.def_property_readonly(
      "dimension", [](const SearchObject& s) { return without_gil([&] { return s.dimension(); }); },
      "2 or 3 once fixed by the box or the first find(); None before.");
  c.def_property_readonly("precision", &optional_precision,
                          "'float32' or 'float64' once fixed; None before the first find().");
  c.def_property_readonly(
      "cell_side", [](const SearchObject& s) { return without_gil([&] { return s.cell_side(); }); },
      "The cell side the method's grid uses (0 without cells or before the first search).");
  c.def_property_readonly(
      "input_copied",
      [](const SearchObject& s) { return without_gil([&] { return s.input_copied(); }); },
      "Whether the last find() copied its points (see find).");
  c.def_property_readonly("stats", &stats_dict, kStatsDoc);
}

void bind_search(py::module_& m) {
  py::class_<SearchObject> c(m, "NeighbourSearch", kClassDoc);
  c.def(py::init(&construct), py::arg("radius"), py::kw_only(), py::arg("method") = "sorted-cells",
        py::arg("cell_size") = 0.0, py::arg("skin") = py::none(), py::arg("alpha") = py::none(),
        py::arg("refresh") = "safe", py::arg("box") = py::none(), py::arg("periodic") = py::none(),
        py::arg("threads") = 1, py::arg("half") = false, py::arg("precision") = py::none(),
        py::arg("memory_limit") = py::none());
  c.def("find", &find, py::arg("points"), py::kw_only(), py::arg("moving") = py::none(), kFindDoc);
  c.def(
      "invalidate", [](SearchObject& s) { without_gil([&] { s.invalidate(); }); },
      "Forget every cached structure: call after reordering, adding or removing particles.");
  c.def("__repr__", &repr);
  bind_properties(c);
}

}  // namespace

}  // namespace sphns::python

PYBIND11_MODULE(_sphns, m) {
  m.doc() = "The compiled core of sphns (use the package sphns).";
  m.attr("__version__") = SPHNS_VERSION;
  py::tuple methods(std::size(sphns::all_methods));
  for (std::size_t i = 0; i < std::size(sphns::all_methods); ++i)
    methods[i] = std::string(sphns::to_string(sphns::all_methods[i]));
  m.attr("METHODS") = methods;
  sphns::python::register_errors();
  sphns::python::bind_search(m);
  // Point sets (sphns.PointSets: sets that search each other, the activation table) bind here
  // once the C++ type exists: a bind_point_sets(m) in python/src/point_sets.cpp.
}
