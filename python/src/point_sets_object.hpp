#pragma once
/// \file
/// The C++ side of `sphns.PointSets`: one sphns::PointSets of the right dimension and precision,
/// and each set's coordinates, borrowed from a NumPy array (kept alive by an opaque owner) or
/// copied into the object. Nothing here touches Python objects, so that all of it can run without
/// the GIL.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "options.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/stats.hpp"

namespace sphns::python {

/// Keeps the memory of a borrowed array alive (a Python reference whose deleter takes the GIL).
/// Type-erased, so that this layer needs no Python.
using Owner = std::shared_ptr<const void>;

/// Dimension- and precision-specific state: the library's PointSets and each set's storage.
/// Set indices are checked by PointSetsObject.
class SetsEngine {
 public:
  virtual ~SetsEngine() = default;
  /// Takes `owner` when the points are borrowed, leaves it otherwise (see PointSetsObject::add).
  virtual std::size_t add(const PointsView& points, Owner& owner) = 0;
  /// As add(); returns the set's previous owner.
  virtual Owner update(std::size_t set, const PointsView& points, Owner& owner) = 0;
  virtual void set_active(std::size_t query_set, std::size_t source_set, bool active) = 0;
  [[nodiscard]] virtual bool is_active(std::size_t query_set, std::size_t source_set) const = 0;
  virtual void find() = 0;
  [[nodiscard]] virtual const NeighbourList& neighbours(std::size_t query_set,
                                                        std::size_t source_set) const = 0;
  [[nodiscard]] virtual std::size_t set_size(std::size_t set) const = 0;
  [[nodiscard]] virtual bool copied(std::size_t set) const = 0;
  virtual void invalidate() = 0;
  [[nodiscard]] virtual SearchStats stats() const = 0;
  [[nodiscard]] virtual std::size_t bytes() const = 0;
  [[nodiscard]] virtual double cell_side() const = 0;
};

/// What `sphns.PointSets` wraps (contract: docs/python.md, "sphns.PointSets"). As SearchObject,
/// every public function locks the object, and callers must release the GIL first: an Owner
/// dropped while the lock is held (error paths only) takes the GIL, so a thread that waited for
/// the lock holding the GIL would deadlock with it. A set index that does not
/// exist throws std::out_of_range (Python's IndexError) naming it; the rest is the library's
/// PointSets contract. Sets are only ever added, so an index once valid stays valid.
class PointSetsObject {
 public:
  /// Validates the options (InvalidParameter); the library object is made by the first add().
  explicit PointSetsObject(SearchOptions options);

  /// Adds a set and returns its index. `points` are read in place when their layout allows it
  /// (column-major, the working precision), and then `owner` is taken and kept until the set is
  /// given new points; otherwise they are copied and `owner` is left to the caller. (Owners are
  /// dropped by the caller, holding the GIL, wherever possible.) The first call fixes the
  /// dimension (unless the box did) and, without an explicit precision, the precision;
  /// InvalidInput for points of another dimension.
  std::size_t add(const PointsView& points, Owner& owner);
  /// Gives set `set` new points (any size), as add(). Returns the previous owner.
  Owner update(std::int64_t set, const PointsView& points, Owner& owner);
  void set_active(std::int64_t query_set, std::int64_t source_set, bool active);
  [[nodiscard]] bool is_active(std::int64_t query_set, std::int64_t source_set) const;
  /// Searches every active pair of sets (nothing when there is no set).
  void find();
  /// A copy of the list of the last find() for the pair (rows: the query set's points, indices
  /// local to the source set; 0 rows before the pair's first search).
  [[nodiscard]] NeighbourList neighbours(std::int64_t query_set, std::int64_t source_set) const;
  [[nodiscard]] std::size_t set_count() const;
  [[nodiscard]] std::size_t set_size(std::int64_t set) const;
  /// Whether the set's points were copied by the add() or update() that gave them.
  [[nodiscard]] bool input_copied(std::int64_t set) const;
  void invalidate();
  [[nodiscard]] SearchStats stats() const;
  [[nodiscard]] std::size_t bytes() const;
  [[nodiscard]] double cell_side() const;
  [[nodiscard]] Shape shape() const;
  [[nodiscard]] const SearchOptions& options() const noexcept { return options_; }

 private:
  /// `set` as an index, or std::out_of_range naming it (`what`: "set", "query set", ...).
  [[nodiscard]] std::size_t checked(std::int64_t set, const char* what) const;

  SearchOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<SetsEngine> engine_;
  Shape shape_;
  std::size_t set_count_ = 0;
};

}  // namespace sphns::python
