#pragma once
/// \file
/// The dimension- and precision-specific helpers of the Python classes: the library's
/// parameters for the options, the engine made for the run-time <Dim, Real> (visit_dim_real), and
/// the structure-of-arrays view of a NumPy array (borrowed or copied). No Python in here.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstring>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "options.hpp"
#include "sphns/core/dispatch.hpp"
#include "sphns/search/params.hpp"

namespace sphns::python {

template <class Real>
constexpr Precision precision_of() {
  return std::is_same_v<Real, float> ? Precision::single : Precision::double_;
}

/// The library's parameters for these options in dimension Dim and precision Real.
template <int Dim, std::floating_point Real>
SearchParams<Dim, Real> make_params(const SearchOptions& o) {
  SearchParams<Dim, Real> p;
  p.method = o.method;
  p.radius = static_cast<Real>(o.radius);
  p.radius_rule = o.radius_rule;
  p.list_kind = o.half ? ListKind::half : ListKind::full;
  p.verlet.skin = static_cast<Real>(o.resolved_skin());
  p.verlet.refresh = o.refresh;
  p.grid.cell_size = static_cast<Real>(o.cell_size);
  if (o.memory_limit)
    p.grid.memory_limit_bytes = *o.memory_limit;
  p.threads = o.threads;
  if (o.lower) {
    Box<Dim, Real> box;
    for (int k = 0; k < Dim; ++k) {
      box.lower[k] = static_cast<Real>((*o.lower)[k]);
      box.upper[k] = static_cast<Real>((*o.upper)[k]);
    }
    p.domain.box = box;
  }
  for (int k = 0; k < Dim; ++k)
    p.domain.periodic[k] = o.all_periodic || (!o.periodic.empty() && o.periodic[k]);
  return p;
}

/// Makes `engine` on first use, by make.template operator()<Dim, Real>(), for the dimension and
/// precision of `shape` or, where it has none, of `points`; `shape` is then fixed. Throws
/// InvalidInput when `points` are not of the fixed dimension (`fixed_by` says what fixed it).
template <class Engine, class Make>
void ensure_engine(std::unique_ptr<Engine>& engine, Shape& shape, const PointsView& points,
                   const char* fixed_by, Make&& make) {
  check_dimension(shape.dim, points, fixed_by);
  if (engine)
    return;
  const Precision precision = shape.precision.value_or(points.precision);
  engine = visit_dim_real(points.dim, precision, make);
  shape = {points.dim, precision};
}

/// Copies coordinate k of every point from a strided array of Source into `column`, converting.
template <class Source, class Real>
void copy_axis(const PointsView& v, int k, std::vector<Real>& column) {
  column.resize(v.n);
  const char* base = v.data + k * v.axis_stride;
  for (std::size_t i = 0; i < v.n; ++i) {
    Source x;
    std::memcpy(&x, base + static_cast<std::ptrdiff_t>(i) * v.row_stride, sizeof(Source));
    column[i] = static_cast<Real>(x);
  }
}

/// Whether `v` holds aligned values of Real at strides (in both directions) that are whole
/// elements, the point stride not negative: any such layout (C order, Fortran order, a column
/// slice of a wider array) is read in place through AxisView.
template <std::floating_point Real>
bool borrowable(const PointsView& v) {
  constexpr auto size = static_cast<std::ptrdiff_t>(sizeof(Real));
  return v.precision == precision_of<Real>() && v.aligned && v.row_stride >= 0 &&
         v.row_stride % size == 0 && v.axis_stride % size == 0;
}

/// One view per axis over `v`: its own values in place when borrowable (any element strides),
/// otherwise copies (converted) into `buffer`, whose capacity is reused by the next calls. Sets
/// `copied` accordingly.
template <int Dim, std::floating_point Real>
std::array<AxisView<Real>, Dim> columns_of(const PointsView& v,
                                           std::array<std::vector<Real>, Dim>& buffer,
                                           bool& copied) {
  copied = !borrowable<Real>(v);
  std::array<AxisView<Real>, Dim> columns;
  const auto stride = static_cast<std::size_t>(v.row_stride) / sizeof(Real);
  for (int k = 0; k < Dim; ++k) {
    if (!copied) {
      columns[k] = {reinterpret_cast<const Real*>(v.data + k * v.axis_stride), v.n, stride};
      continue;
    }
    if (v.precision == Precision::single)
      copy_axis<float>(v, k, buffer[k]);
    else
      copy_axis<double>(v, k, buffer[k]);
    columns[k] = buffer[k];
  }
  return columns;
}

/// The radii of `v` in the working precision, copied (converted) into `buffer`; empty without
/// radii. (A copy of n values: under 2% of a search.)
template <std::floating_point Real>
std::span<const Real> radii_of(const PointsView& v, std::vector<Real>& buffer) {
  buffer.clear();
  if (v.radii == nullptr)
    return {};
  buffer.resize(v.n);
  for (std::size_t i = 0; i < v.n; ++i) {
    const char* at = v.radii + static_cast<std::ptrdiff_t>(i) * v.radii_stride;
    if (v.radii_precision == Precision::single) {
      float r;
      std::memcpy(&r, at, sizeof r);
      buffer[i] = static_cast<Real>(r);
    } else {
      double r;
      std::memcpy(&r, at, sizeof r);
      buffer[i] = static_cast<Real>(r);
    }
  }
  return buffer;
}

}  // namespace sphns::python
