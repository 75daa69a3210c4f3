// Conversions between Python objects and the core types (see convert.hpp).
#include "convert.hpp"

#include <cstdint>
#include <memory>
#include <utility>

namespace sphns::python {

// The offsets (std::size_t) are handed to NumPy as int64 without a conversion pass.
static_assert(sizeof(std::size_t) == sizeof(std::int64_t), "sphns needs a 64-bit size_t");

namespace {
// What the arrays' capsule owns: the list and, where it came from one, its pool.
struct Owned {
  std::unique_ptr<NeighbourList> list;
  std::weak_ptr<ListPool> pool;
};

py::tuple arrays_of(std::unique_ptr<Owned> owned) {
  const NeighbourList& l = *owned->list;
  const py::capsule base(owned.get(), [](void* p) {
    std::unique_ptr<Owned> o(static_cast<Owned*>(p));
    if (const auto pool = o->pool.lock())
      pool->give(std::move(o->list));
  });
  owned.release();
  const auto rows = static_cast<py::ssize_t>(l.offsets.size());
  const auto entries = static_cast<py::ssize_t>(l.indices.size());
  py::array_t<std::int64_t> offsets({rows}, {py::ssize_t{sizeof(std::int64_t)}},
                                    reinterpret_cast<const std::int64_t*>(l.offsets.data()), base);
  py::array_t<Index> indices({entries}, {py::ssize_t{sizeof(Index)}}, l.indices.data(), base);
  return py::make_tuple(offsets, indices);
}
}  // namespace

py::tuple to_numpy(NeighbourList&& list) {
  return arrays_of(std::make_unique<Owned>(
      Owned{std::make_unique<NeighbourList>(std::move(list)), std::weak_ptr<ListPool>()}));
}

py::tuple to_numpy(std::unique_ptr<NeighbourList> list, const std::shared_ptr<ListPool>& pool) {
  return arrays_of(std::make_unique<Owned>(Owned{std::move(list), pool}));
}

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

py::object add_radii(const py::object& radii, PointsView& v) {
  if (radii.is_none())
    return radii;
  py::array a = py::array::ensure(radii);
  if (!a)
    throw py::type_error("radii must be a 1-D array of float32 or float64");
  const py::dtype dt = a.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8)) {
    throw py::type_error("radii must be float32 or float64; got dtype " +
                         dt.attr("name").cast<std::string>());
  }
  if (a.ndim() != 1) {
    throw py::type_error("radii must be a 1-D array (one radius per point); got shape " +
                         py::str(a.attr("shape")).cast<std::string>());
  }
  if (static_cast<std::size_t>(a.shape(0)) != v.n) {
    throw py::value_error("radii has " + std::to_string(a.shape(0)) + " values for " +
                          std::to_string(v.n) + " points");
  }
  if (!dt.attr("isnative").cast<bool>())
    a = a.attr("astype")(dt.attr("newbyteorder")("="));
  v.radii = static_cast<const char*>(a.data());
  v.radii_precision = a.itemsize() == 4 ? Precision::single : Precision::double_;
  v.radii_stride = a.strides(0);
  return a;
}

py::dict stats_dict(const SearchStats& s) {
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

py::object precision_object(const std::optional<Precision>& p) {
  return p ? py::object(py::str(to_string(*p))) : py::object(py::none());
}

std::string repr_start(const char* name, const SearchOptions& o) {
  return std::string("sphns.") + name +
         "(radius=" + py::repr(py::float_(o.radius)).cast<std::string>() + ", method='" +
         std::string(sphns::to_string(o.method)) + "'";
}

}  // namespace sphns::python
