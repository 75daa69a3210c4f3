#pragma once
/// \file
/// The conversions between Python objects and the core types that the bindings of
/// sphns.NeighbourSearch (module.cpp) and sphns.PointSets (point_sets.cpp) share.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "list_pool.hpp"
#include "options.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/stats.hpp"

namespace sphns::python {

namespace py = pybind11;

/// Runs f() with the GIL released: searches are long, and an object's lock must never be
/// waited for while holding the GIL (the thread inside a search needs the GIL back to return).
template <class F>
auto without_gil(F&& f) {
  const py::gil_scoped_release release;
  return f();
}

/// The list's buffers become the arrays' memory (offsets int64, indices uint32): one heap
/// NeighbourList owned by a capsule that both arrays reference, freed when the last goes.
py::tuple to_numpy(NeighbourList&& list);
/// The same for a list of `pool`, to which it returns when the last array goes (freed instead
/// when the pool is gone or full).
py::tuple to_numpy(std::unique_ptr<NeighbourList> list, const std::shared_ptr<ListPool>& pool);

/// `points` as an (n, 2) or (n, 3) float32/float64 array in native byte order (converted from
/// other array-likes by NumPy); TypeError otherwise.
py::array points_array(const py::object& points);

/// The view of an array returned by points_array(); the array must outlive its use.
PointsView view_of(const py::array& a, std::size_t n_moving);

/// `radii` (None: none) as a 1-D float32/float64 array of `points` entries in native byte
/// order, added to the view `v`; the returned array (None without radii) must outlive its use.
/// TypeError for another dtype or shape, ValueError for another length.
py::object add_radii(const py::object& radii, PointsView& v);

py::dict stats_dict(const SearchStats& s);

/// "float32" / "float64", or None when not fixed yet.
py::object precision_object(const std::optional<Precision>& p);

/// The read-only properties radius, method, half and threads (the options) of either class.
template <class Object>
void def_option_properties(py::class_<Object>& c) {
  c.def_property_readonly(
      "radius", [](const Object& s) { return s.options().radius; }, "The cut-off radius rc.");
  c.def_property_readonly(
      "method", [](const Object& s) { return std::string(to_string(s.options().method)); },
      "The method's name.");
  c.def_property_readonly(
      "half", [](const Object& s) { return s.options().half; },
      "Whether lists are half (each pair once, j > i).");
  c.def_property_readonly(
      "threads", [](const Object& s) { return s.options().threads; },
      "Threads of the search (0: OpenMP's default).");
}

/// The opening of __repr__: "sphns.<name>(radius=..., method='...'" (no closing parenthesis).
std::string repr_start(const char* name, const SearchOptions& o);

/// Defines sphns._sphns.PointSets (point_sets.cpp).
void bind_point_sets(py::module_& m);

}  // namespace sphns::python
