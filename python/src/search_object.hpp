#pragma once
/// \file
/// The C++ side of `sphns.NeighbourSearch`: options as Python gives them, the view of a NumPy
/// points array, and the object that owns one sphns::NeighbourSearch of the right dimension and
/// precision. Nothing here touches Python objects, so that all of it can run without the GIL.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/stats.hpp"

namespace sphns::python {

/// The working precision of a search.
enum class Precision : std::uint8_t { single, double_ };

[[nodiscard]] std::string to_string(Precision p);

/// The constructor's keyword arguments, checked for consistency but not yet bound to a
/// dimension or precision (both may be known only at the first `find`).
struct SearchOptions {
  double radius = 0;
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
};

/// Dimension- and precision-specific state: one search method and its input buffers.
class Engine {
 public:
  virtual ~Engine() = default;
  /// Searches `points` into `out`. Sets `copied` to whether the points were copied (another
  /// dtype, or axes not contiguous).
  virtual void find(const PointsView& points, NeighbourList& out, bool& copied) = 0;
  virtual void invalidate() = 0;
  [[nodiscard]] virtual SearchStats stats() const = 0;
  [[nodiscard]] virtual double cell_side() const = 0;
};

/// What `sphns.NeighbourSearch` wraps. Every public function locks the object, so that two
/// Python threads sharing one object are serialized rather than racing (the C++ methods are not
/// thread-safe); callers release the GIL before calling them.
class SearchObject {
 public:
  explicit SearchObject(SearchOptions options);

  /// The neighbour list of `points` in a fresh NeighbourList (the arrays handed to Python own
  /// its buffers). The first call fixes the dimension (unless the box did) and, without an
  /// explicit precision, the precision. Throws InvalidInput for a dimension other than the
  /// object's, and whatever the library throws.
  NeighbourList find(const PointsView& points);
  void invalidate();
  [[nodiscard]] SearchStats stats() const;
  [[nodiscard]] double cell_side() const;
  /// Whether the last find() copied its input.
  [[nodiscard]] bool input_copied() const;
  [[nodiscard]] std::optional<int> dimension() const;
  [[nodiscard]] std::optional<Precision> precision() const;
  [[nodiscard]] const SearchOptions& options() const noexcept { return options_; }

 private:
  void ensure_engine(const PointsView& points);

  SearchOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<Engine> engine_;
  std::optional<int> dim_;
  std::optional<Precision> precision_;
  std::size_t last_pairs_ = 0;  ///< Size of the previous list, to reserve the next one.
  bool input_copied_ = false;
};

}  // namespace sphns::python
