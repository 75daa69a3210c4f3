#pragma once
/// \file
/// What the Python classes sphns.NeighbourSearch and sphns.PointSets share on the C++ side: the
/// constructor's options as Python gives them and the view of a NumPy points array. Nothing here
/// touches Python objects, so that all of it can run without the GIL.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sphns/core/dispatch.hpp"
#include "sphns/search/params.hpp"

namespace sphns::python {

[[nodiscard]] std::string to_string(Precision p);

/// The constructor's keyword arguments, checked for consistency but not yet bound to a
/// dimension or precision (both may be known only once points are given).
struct SearchOptions {
  double radius = 0;
  RadiusRule radius_rule = RadiusRule::gather;
  Method method = Method::sorted_cells;
  double cell_size = 0;
  std::optional<double> skin;
  std::optional<double> alpha;  ///< rv / rc; skin = (alpha - 1) * radius.
  RefreshPolicy refresh = RefreshPolicy::safe;
  std::optional<std::vector<double>> lower;  ///< Box lower corner (with `upper`).
  std::optional<std::vector<double>> upper;
  std::vector<bool> periodic;  ///< Per axis; empty: no axis is periodic.
  bool all_periodic = false;   ///< `periodic=True`: every axis of the box.
  int threads = 1;
  bool half = false;
  std::optional<std::size_t> memory_limit;
  std::optional<Precision> precision;

  /// The dimension fixed by the box or the periodic flags, if any. Throws InvalidParameter when
  /// they disagree or name neither 2 nor 3 axes.
  [[nodiscard]] std::optional<int> dimension() const;
  /// rv - rc from `skin` or `alpha` (0 when neither is given). Throws InvalidParameter when both
  /// are given or alpha < 1.
  [[nodiscard]] double resolved_skin() const;
  /// Throws InvalidParameter naming the first invalid option (the library's validate()).
  void validate() const;
};

/// A borrowed (n, d) array of float32 or float64 as NumPy describes it (byte strides).
struct PointsView {
  const char* data = nullptr;
  std::size_t n = 0;
  int dim = 0;
  Precision precision = Precision::double_;
  std::ptrdiff_t row_stride = 0;   ///< Bytes from point i to point i + 1.
  std::ptrdiff_t axis_stride = 0;  ///< Bytes from coordinate k to k + 1 of a point.
  bool aligned = true;
  std::size_t n_moving = 0;
  /// A radius per point (a 1-D array of n float32 or float64), or nullptr.
  const char* radii = nullptr;
  Precision radii_precision = Precision::double_;
  std::ptrdiff_t radii_stride = 0;  ///< Bytes from radius i to i + 1.
};

/// The dimension and precision of an object: fixed by its options or, where they leave them
/// open, by the first points it is given.
struct Shape {
  std::optional<int> dim;
  std::optional<Precision> precision;
};

/// Throws InvalidInput when `points` do not have the `fixed` dimension of an object (when it is
/// fixed); `fixed_by` says what fixed it, for the message.
void check_dimension(std::optional<int> fixed, const PointsView& points, const char* fixed_by);

}  // namespace sphns::python
