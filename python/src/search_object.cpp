// The dimension- and precision-specific half of sphns.NeighbourSearch (no Python in here).
#include "search_object.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns::python {

namespace {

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

/// Calls f.template operator()<Dim, Real>() for the given dimension and precision.
template <class F>
decltype(auto) dispatch(int dim, Precision precision, F&& f) {
  const bool single = precision == Precision::single;
  if (dim == 2)
    return single ? f.template operator()<2, float>() : f.template operator()<2, double>();
  return single ? f.template operator()<3, float>() : f.template operator()<3, double>();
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

template <int Dim, std::floating_point Real>
class TypedEngine final : public Engine {
 public:
  explicit TypedEngine(const SearchOptions& options)
      : search_(make_search(make_params<Dim, Real>(options))) {}

  void find(const PointsView& points, NeighbourList& out, bool& copied) override {
    copied = !borrowable(points);
    search_->find_neighbours(positions(points, copied), out);
  }
  void invalidate() override { search_->invalidate(); }
  [[nodiscard]] SearchStats stats() const override { return search_->stats(); }
  [[nodiscard]] double cell_side() const override { return search_->cell_side(); }

 private:
  /// Whether every axis of `v` is a contiguous, aligned array of Real (column-major input).
  static bool borrowable(const PointsView& v) {
    return v.precision == precision_of<Real>() && v.aligned &&
           (v.n <= 1 || v.row_stride == static_cast<std::ptrdiff_t>(sizeof(Real)));
  }
  /// The structure-of-arrays view of `v`: its own columns, or copies in columns_.
  Positions<Dim, Real> positions(const PointsView& v, bool copy) {
    Positions<Dim, Real> p;
    p.n_moving = v.n_moving;
    for (int k = 0; k < Dim; ++k) {
      if (!copy) {
        p.coord[k] = {reinterpret_cast<const Real*>(v.data + k * v.axis_stride), v.n};
        continue;
      }
      if (v.precision == Precision::single)
        copy_axis<float>(v, k, columns_[k]);
      else
        copy_axis<double>(v, k, columns_[k]);
      p.coord[k] = columns_[k];
    }
    return p;
  }

  std::unique_ptr<NeighbourSearch<Dim, Real>> search_;
  std::array<std::vector<Real>, Dim> columns_;  ///< Reused between calls.
};

}  // namespace

std::string to_string(Precision p) {
  return p == Precision::single ? "float32" : "float64";
}

std::optional<int> SearchOptions::dimension() const {
  std::optional<int> dim;
  if (lower) {
    if (!upper || lower->size() != upper->size()) {
      throw InvalidParameter("box: lower and upper corners must have the same number of values");
    }
    dim = static_cast<int>(lower->size());
  }
  if (!periodic.empty()) {
    const auto axes = static_cast<int>(periodic.size());
    if (dim && *dim != axes) {
      throw InvalidParameter("periodic has " + std::to_string(axes) + " flags but the box has " +
                             std::to_string(*dim) + " axes");
    }
    dim = axes;
  }
  if (dim && *dim != 2 && *dim != 3)
    throw InvalidParameter("box / periodic: " + std::to_string(*dim) +
                           " axes given; sphns handles 2 or 3");
  return dim;
}

double SearchOptions::resolved_skin() const {
  if (skin && alpha)
    throw InvalidParameter("give skin or alpha (= rv / rc), not both");
  if (alpha) {
    if (!(*alpha >= 1))
      throw InvalidParameter("alpha = rv / rc must be >= 1 (got " + std::to_string(*alpha) + ")");
    return (*alpha - 1) * radius;
  }
  return skin.value_or(0.0);
}

void SearchOptions::validate() const {
  const std::optional<int> dim = dimension();
  if (all_periodic && !lower)
    throw InvalidParameter("domain: periodic = True needs a box");
  dispatch(dim.value_or(2), precision.value_or(Precision::double_),
           [&]<int Dim, class Real>() { make_params<Dim, Real>(*this).validate(); });
}

SearchObject::SearchObject(SearchOptions options) : options_(std::move(options)) {
  options_.validate();
  dim_ = options_.dimension();
  precision_ = options_.precision;
}

void SearchObject::ensure_engine(const PointsView& points) {
  if (dim_ && *dim_ != points.dim) {
    throw InvalidInput("points have " + std::to_string(points.dim) +
                       " columns but this search is " + std::to_string(*dim_) +
                       "-dimensional (fixed by its box or its first call)");
  }
  if (engine_)
    return;
  const Precision precision = precision_.value_or(points.precision);
  engine_ = dispatch(points.dim, precision, [&]<int Dim, class Real>() -> std::unique_ptr<Engine> {
    return std::make_unique<TypedEngine<Dim, Real>>(options_);
  });
  dim_ = points.dim;
  precision_ = precision;
}

NeighbourList SearchObject::find(const PointsView& points) {
  const std::lock_guard lock(mutex_);
  ensure_engine(points);
  NeighbourList out;
  // The previous list went to Python; reserve its size (+6%) so that this one is written
  // without reallocations.
  out.offsets.reserve(points.n_moving + 1);
  out.indices.reserve(last_pairs_ + last_pairs_ / 16);
  engine_->find(points, out, input_copied_);
  last_pairs_ = out.indices.size();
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
  return dim_;
}

std::optional<Precision> SearchObject::precision() const {
  const std::lock_guard lock(mutex_);
  return precision_;
}

}  // namespace sphns::python
