// sphns.PointSets: point sets that search each other selectively, over the C++ sphns::PointSets
// (include/sphns/search/point_sets.hpp). Contracts: docs/python.md, "sphns.PointSets".
#include <cstdint>
#include <string>

#include "convert.hpp"
#include "keywords.hpp"
#include "point_sets_object.hpp"

namespace sphns::python {

namespace {

/// Keeps `a` alive while a set borrows its memory. The deleter takes the GIL, since the last
/// reference may go in a thread that released it.
Owner owner_of(const py::array& a) {
  return Owner(new py::object(a), [](const void* p) {
    const py::gil_scoped_acquire gil;
    delete static_cast<const py::object*>(p);
  });
}

std::size_t add(PointSetsObject& self, const py::object& points, const py::object& radii) {
  const py::array a = points_array(points);
  PointsView view = view_of(a, 0);
  const py::object kept = add_radii(radii, view);
  Owner owner = owner_of(a);  // dropped here, with the GIL, unless the set borrows `a`
  return without_gil([&] { return self.add(view, owner); });
}

void update(PointSetsObject& self, std::int64_t set, const py::object& points,
            const py::object& radii) {
  const py::array a = points_array(points);
  PointsView view = view_of(a, 0);
  const py::object kept = add_radii(radii, view);
  Owner owner = owner_of(a);
  // The previous points' owner is dropped here, after the GIL is back.
  const Owner previous = without_gil([&] { return self.update(set, view, owner); });
}

std::string repr(const PointSetsObject& self) {
  const SearchOptions& o = self.options();
  const std::size_t sets = without_gil([&] { return self.set_count(); });
  return repr_start("PointSets", o) + ", half=" + (o.half ? "True" : "False") +
         ", sets=" + std::to_string(sets) + ")";
}

constexpr const char* kClassIntro =
    R"doc(Point sets that search each other selectively (fluid against fluid and boundary,
boundary against nothing), with one activation table and one search for all of them.)doc";

constexpr const char* kClassBody =
    R"doc(The options are those of NeighbourSearch. Usage:

    ps = sphns.PointSets(0.05)
    fluid = ps.add(fluid_points)           # (n, 2) or (n, 3); returns 0, 1, ...
    wall = ps.add(wall_points)
    ps.set_active(wall, fluid, False)      # default: every pair active, (a, a) included
    ps.set_active(wall, wall, False)
    ps.find()                              # once per step, after update()s
    offsets, indices = ps.neighbours(fluid, wall)

After find(), neighbours(q, s) has one row per point of set q; row i holds the indices local
to set s (0 .. set_size(s) - 1) of the points j of s with squared distance < radius**2
(strict, summed over the axes in the working precision, minimum image on periodic axes),
j != i when s == q. An inactive pair gives set_size(q) rows of length 0. half=True makes the
lists of a set against itself half lists (row i: only j > i) and keeps the lists between two
different sets full.

All sets are searched together by one search of the chosen method (query sets first, then
the sets that are only sources): each pair of sets is searched once, the Verlet lists and
grids are shared, and the rows are split by source set afterwards.

Points: a column-major array of the working precision (np.asfortranarray(p), or q.T for a
C-ordered (d, n) q) is borrowed: the object keeps a reference to it and reads it at every
find(), so changes made to it in place are seen. Any other array is copied at add() /
update() into the set's own buffers (input_copied(set) tells which). Call update() after the
points of a set have changed (a borrowed array: it costs nothing) and always when their
number has.

The first add() fixes the dimension (unless box did) and, with precision=None, the
precision. Calls on one object from several threads are serialized; the GIL is released
during find().

Errors: IndexError for a set index that does not exist; ValueError for invalid parameters or
input (NaN or infinite coordinates, naming the set, the point and the axis; points outside
the box; points of another dimension); TypeError for a points array of the wrong dtype or
shape; MemoryError when the memory limit would be exceeded.)doc";

constexpr const char* kNeighboursDoc =
    R"doc(neighbours(query_set, source_set) -> (offsets, indices)

The pair's list from the last find(), in CSR form: offsets int64 (set_size(query_set) + 1
entries at that find), indices uint32, local to source_set. Rows are in the method's own
deterministic order. A copy (O(its size)): the arrays stay valid after the next find().
Before the pair's first find(), 0 rows (offsets == [0]).)doc";

void bind_sets(py::class_<PointSetsObject>& c) {
  c.def("add", &add, py::arg("points"), py::kw_only(), py::arg("radii") = py::none(),
        "add(points, *, radii=None) -> int\n\nAdds a set of (n, 2) or (n, 3) points (n = 0 "
        "allowed), active against every set, itself included; returns its index 0, 1, ... in "
        "the order of the calls. radii: a radius per point, as in NeighbourSearch.find (every "
        "searched set gives radii, or none does).");
  c.def("update", &update, py::arg("set"), py::arg("points"), py::kw_only(),
        py::arg("radii") = py::none(),
        "update(set, points, *, radii=None)\n\nGives the set new points (any number) and "
        "radii; as add().");
  c.def(
      "set_active",
      [](PointSetsObject& s, std::int64_t q, std::int64_t src, bool active) {
        without_gil([&] { s.set_active(q, src, active); });
      },
      py::arg("query_set"), py::arg("source_set"), py::arg("active"),
      "Whether the points of query_set look for neighbours among those of source_set (not "
      "symmetric: set_active(a, b, ...) says nothing about (b, a)).");
  c.def(
      "is_active",
      [](const PointSetsObject& s, std::int64_t q, std::int64_t src) {
        return without_gil([&] { return s.is_active(q, src); });
      },
      py::arg("query_set"), py::arg("source_set"), "Whether the pair is active.");
  c.def(
      "find", [](PointSetsObject& s) { without_gil([&] { s.find(); }); },
      "Searches every active pair (once per step); neighbours() then gives the lists.");
  c.def(
      "neighbours",
      [](const PointSetsObject& s, std::int64_t q, std::int64_t src) {
        return to_numpy(without_gil([&] { return s.neighbours(q, src); }));
      },
      py::arg("query_set"), py::arg("source_set"), kNeighboursDoc);
  c.def(
      "set_size",
      [](const PointSetsObject& s, std::int64_t set) {
        return without_gil([&] { return s.set_size(set); });
      },
      py::arg("set"), "The number of points of the set.");
  c.def(
      "input_copied",
      [](const PointSetsObject& s, std::int64_t set) {
        return without_gil([&] { return s.input_copied(set); });
      },
      py::arg("set"), "Whether the set's points were copied (False: borrowed, read in place).");
  c.def(
      "invalidate", [](PointSetsObject& s) { without_gil([&] { s.invalidate(); }); },
      "Forget the search's cached structures: call after reordering the points of a set.");
}

void bind_properties(py::class_<PointSetsObject>& c) {
  def_option_properties(c);
  const auto count = [](const PointSetsObject& s) {
    return without_gil([&] { return s.set_count(); });
  };
  c.def("__len__", count);
  c.def_property_readonly("set_count", count, "The number of sets (len(ps)).");
  c.def_property_readonly(
      "dimension",
      [](const PointSetsObject& s) { return without_gil([&] { return s.shape(); }).dim; },
      "2 or 3 once fixed by the box or the first add(); None before.");
  c.def_property_readonly(
      "precision",
      [](const PointSetsObject& s) {
        return precision_object(without_gil([&] { return s.shape(); }).precision);
      },
      "'float32' or 'float64' once fixed; None before the first add().");
  c.def_property_readonly(
      "cell_side",
      [](const PointSetsObject& s) { return without_gil([&] { return s.cell_side(); }); },
      "The cell side the method's grid uses (0 without cells or before the first search).");
  c.def_property_readonly(
      "stats",
      [](const PointSetsObject& s) { return stats_dict(without_gil([&] { return s.stats(); })); },
      "The counters of the one search of all sets (dict, as NeighbourSearch.stats): a find() "
      "counts as one search.");
  c.def_property_readonly(
      "bytes", [](const PointSetsObject& s) { return without_gil([&] { return s.bytes(); }); },
      "Bytes held: the search's structures, the combined coordinates, the per-pair lists and "
      "the sets' copies.");
}

}  // namespace

void bind_point_sets(py::module_& m) {
  const std::string doc = class_doc("PointSets", kClassIntro, kClassBody);
  py::class_<PointSetsObject> c(m, "PointSets", doc.c_str());
  def_init(c);
  bind_sets(c);
  bind_properties(c);
  c.def("__repr__", &repr);
}

}  // namespace sphns::python
