// The dimension- and precision-specific half of sphns.NeighbourSearch (no Python in here).
#include "search_object.hpp"

#include <utility>

#include "sphns/search/neighbour_search.hpp"
#include "typed.hpp"

namespace sphns::python {

namespace {

template <int Dim, std::floating_point Real>
class TypedEngine final : public Engine {
 public:
  explicit TypedEngine(const SearchOptions& options)
      : search_(make_search(make_params<Dim, Real>(options))) {}

  void find(const PointsView& points, NeighbourList& out, bool& copied) override {
    Positions<Dim, Real> p;
    p.coord = columns_of<Dim, Real>(points, columns_, copied);
    p.n_moving = points.n_moving;
    p.radii = radii_of<Real>(points, radii_);
    search_->find_neighbours(p, out);
  }
  void invalidate() override { search_->invalidate(); }
  [[nodiscard]] SearchStats stats() const override { return search_->stats(); }
  [[nodiscard]] double cell_side() const override { return search_->cell_side(); }

 private:
  std::unique_ptr<NeighbourSearch<Dim, Real>> search_;
  std::array<std::vector<Real>, Dim> columns_;  ///< Reused between calls.
  std::vector<Real> radii_;                     ///< Reused between calls.
};

}  // namespace

SearchObject::SearchObject(SearchOptions options) : options_(std::move(options)) {
  options_.validate();
  shape_ = {options_.dimension(), options_.precision};
}

std::unique_ptr<NeighbourList> SearchObject::find(const PointsView& points) {
  const std::lock_guard lock(mutex_);
  ensure_engine(engine_, shape_, points, "its box or its first call",
                [&]<int Dim, class Real>() -> std::unique_ptr<Engine> {
                  return std::make_unique<TypedEngine<Dim, Real>>(options_);
                });
  std::unique_ptr<NeighbourList> out = pool_->take();
  // A new list, or a returned one too small: room for the previous list's size (+6%), so that
  // this one is written without reallocations (cleared first: its old entries need no copy).
  if (out->indices.capacity() < last_pairs_) {
    out->indices.clear();
    out->indices.reserve(last_pairs_ + last_pairs_ / 16);
  }
  if (out->offsets.capacity() < points.n_moving + 1) {
    out->offsets.clear();
    out->offsets.reserve(points.n_moving + 1);
  }
  engine_->find(points, *out, input_copied_);
  last_pairs_ = out->indices.size();
  return out;
}

void SearchObject::invalidate() {
  const std::lock_guard lock(mutex_);
  if (engine_)
    engine_->invalidate();
}

SearchStats SearchObject::stats() const {
  const std::lock_guard lock(mutex_);
  return engine_ ? engine_->stats() : SearchStats{};
}

double SearchObject::cell_side() const {
  const std::lock_guard lock(mutex_);
  return engine_ ? engine_->cell_side() : 0.0;
}

bool SearchObject::input_copied() const {
  const std::lock_guard lock(mutex_);
  return input_copied_;
}

std::optional<int> SearchObject::dimension() const {
  const std::lock_guard lock(mutex_);
  return shape_.dim;
}

std::optional<Precision> SearchObject::precision() const {
  const std::lock_guard lock(mutex_);
  return shape_.precision;
}

}  // namespace sphns::python
