#pragma once
/// \file
/// The C++ side of `sphns.NeighbourSearch`: the object that owns one sphns::NeighbourSearch of
/// the right dimension and precision. Nothing here touches Python objects, so that all of it can
/// run without the GIL.

#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>

#include "list_pool.hpp"
#include "options.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/stats.hpp"

namespace sphns::python {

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

  /// The neighbour list of `points` in a list of pool() (a returned one, or a new one; the
  /// arrays handed to Python own it and give it back). The first call fixes the dimension
  /// (unless the box did) and, without an explicit precision, the precision. Throws
  /// InvalidInput for a dimension other than the object's, and whatever the library throws.
  std::unique_ptr<NeighbourList> find(const PointsView& points);
  /// Where the lists of find() return when Python frees their arrays.
  [[nodiscard]] const std::shared_ptr<ListPool>& pool() const noexcept { return pool_; }
  void invalidate();
  [[nodiscard]] SearchStats stats() const;
  [[nodiscard]] double cell_side() const;
  /// Whether the last find() copied its input.
  [[nodiscard]] bool input_copied() const;
  [[nodiscard]] std::optional<int> dimension() const;
  [[nodiscard]] std::optional<Precision> precision() const;
  [[nodiscard]] const SearchOptions& options() const noexcept { return options_; }

 private:
  SearchOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<Engine> engine_;
  std::shared_ptr<ListPool> pool_ = std::make_shared<ListPool>();
  Shape shape_;
  std::size_t last_pairs_ = 0;  ///< Size of the previous list, to reserve the next one.
  bool input_copied_ = false;
};

}  // namespace sphns::python
