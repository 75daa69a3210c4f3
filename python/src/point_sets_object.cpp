// The dimension- and precision-specific half of sphns.PointSets (no Python in here).
#include "point_sets_object.hpp"

#include <array>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sphns/search/point_sets.hpp"
#include "typed.hpp"

namespace sphns::python {

namespace {

template <int Dim, std::floating_point Real>
class TypedSets final : public SetsEngine {
 public:
  explicit TypedSets(const SearchOptions& options) : sets_(make_params<Dim, Real>(options)) {}

  std::size_t add(const PointsView& points, Owner& owner) override {
    // A deque: adding a set never moves the storage that the library's spans point into.
    stored_.emplace_back();
    try {
      const auto columns = store(stored_.back(), points, owner);
      return sets_.add_set(columns, radii_of<Real>(points, stored_.back().radii));
    } catch (...) {
      stored_.pop_back();
      throw;
    }
  }
  Owner update(std::size_t set, const PointsView& points, Owner& owner) override {
    Stored& s = stored_[set];
    Owner previous = std::move(s.owner);
    try {
      const auto columns = store(s, points, owner);
      sets_.update_set(set, columns, radii_of<Real>(points, s.radii));
    } catch (...) {
      // The copy failed half-way (memory): the library must not keep spans into the buffers.
      sets_.update_set(set, {});
      s = Stored{};
      throw;
    }
    return previous;
  }
  void set_active(std::size_t query_set, std::size_t source_set, bool active) override {
    sets_.set_active(query_set, source_set, active);
  }
  [[nodiscard]] bool is_active(std::size_t query_set, std::size_t source_set) const override {
    return sets_.is_active(query_set, source_set);
  }
  void find() override { sets_.find_neighbours(); }
  [[nodiscard]] const NeighbourList& neighbours(std::size_t query_set,
                                                std::size_t source_set) const override {
    return sets_.neighbours(query_set, source_set);
  }
  [[nodiscard]] std::size_t set_size(std::size_t set) const override { return sets_.set_size(set); }
  [[nodiscard]] bool copied(std::size_t set) const override { return stored_[set].copied; }
  void invalidate() override { sets_.invalidate(); }
  [[nodiscard]] SearchStats stats() const override { return sets_.stats(); }
  [[nodiscard]] std::size_t bytes() const override {
    std::size_t b = sets_.bytes();
    for (const Stored& s : stored_) {
      for (const auto& axis : s.buffer)
        b += axis.capacity() * sizeof(Real);
      b += s.radii.capacity() * sizeof(Real);
    }
    return b;
  }
  [[nodiscard]] double cell_side() const override { return sets_.search().cell_side(); }

 private:
  /// A set's coordinates: the caller's array (kept alive by `owner`) or a copy in `buffer`.
  struct Stored {
    std::array<std::vector<Real>, Dim> buffer;  ///< Reused by the set's next update().
    std::vector<Real> radii;                    ///< The set's radii (a copy), or empty.
    Owner owner;
    bool copied = false;
  };

  /// Borrows or copies `points` into `s`; takes `owner` only when borrowing.
  typename PointSets<Dim, Real>::Coordinates store(Stored& s, const PointsView& points,
                                                   Owner& owner) {
    const auto columns = columns_of<Dim, Real>(points, s.buffer, s.copied);
    if (!s.copied)
      s.owner = std::move(owner);
    return columns;
  }

  PointSets<Dim, Real> sets_;
  std::deque<Stored> stored_;  ///< stored_[s]: set s.
};

}  // namespace

PointSetsObject::PointSetsObject(SearchOptions options) : options_(std::move(options)) {
  options_.validate();
  shape_ = {options_.dimension(), options_.precision};
}

std::size_t PointSetsObject::checked(std::int64_t set, const char* what) const {
  if (set < 0 || static_cast<std::uint64_t>(set) >= set_count_) {
    throw std::out_of_range(std::string("point sets: ") + what + " " + std::to_string(set) +
                            " does not exist (" + std::to_string(set_count_) + " sets)");
  }
  return static_cast<std::size_t>(set);
}

std::size_t PointSetsObject::add(const PointsView& points, Owner& owner) {
  const std::lock_guard lock(mutex_);
  ensure_engine(engine_, shape_, points, "its box or its first set",
                [&]<int Dim, class Real>() -> std::unique_ptr<SetsEngine> {
                  return std::make_unique<TypedSets<Dim, Real>>(options_);
                });
  const std::size_t set = engine_->add(points, owner);
  set_count_ = set + 1;
  return set;
}

Owner PointSetsObject::update(std::int64_t set, const PointsView& points, Owner& owner) {
  const std::lock_guard lock(mutex_);
  const std::size_t s = checked(set, "set");
  check_dimension(shape_.dim, points, "its box or its first set");
  return engine_->update(s, points, owner);
}

void PointSetsObject::set_active(std::int64_t query_set, std::int64_t source_set, bool active) {
  const std::lock_guard lock(mutex_);
  const std::size_t q = checked(query_set, "query set");
  const std::size_t s = checked(source_set, "source set");
  engine_->set_active(q, s, active);
}

bool PointSetsObject::is_active(std::int64_t query_set, std::int64_t source_set) const {
  const std::lock_guard lock(mutex_);
  const std::size_t q = checked(query_set, "query set");
  const std::size_t s = checked(source_set, "source set");
  return engine_->is_active(q, s);
}

void PointSetsObject::find() {
  const std::lock_guard lock(mutex_);
  if (engine_)
    engine_->find();
}

NeighbourList PointSetsObject::neighbours(std::int64_t query_set, std::int64_t source_set) const {
  const std::lock_guard lock(mutex_);
  const std::size_t q = checked(query_set, "query set");
  const std::size_t s = checked(source_set, "source set");
  return engine_->neighbours(q, s);
}

std::size_t PointSetsObject::set_count() const {
  const std::lock_guard lock(mutex_);
  return set_count_;
}

std::size_t PointSetsObject::set_size(std::int64_t set) const {
  const std::lock_guard lock(mutex_);
  const std::size_t s = checked(set, "set");
  return engine_->set_size(s);
}

bool PointSetsObject::input_copied(std::int64_t set) const {
  const std::lock_guard lock(mutex_);
  const std::size_t s = checked(set, "set");
  return engine_->copied(s);
}

void PointSetsObject::invalidate() {
  const std::lock_guard lock(mutex_);
  if (engine_)
    engine_->invalidate();
}

SearchStats PointSetsObject::stats() const {
  const std::lock_guard lock(mutex_);
  return engine_ ? engine_->stats() : SearchStats{};
}

std::size_t PointSetsObject::bytes() const {
  const std::lock_guard lock(mutex_);
  return engine_ ? engine_->bytes() : 0;
}

double PointSetsObject::cell_side() const {
  const std::lock_guard lock(mutex_);
  return engine_ ? engine_->cell_side() : 0.0;
}

Shape PointSetsObject::shape() const {
  const std::lock_guard lock(mutex_);
  return shape_;
}

}  // namespace sphns::python
