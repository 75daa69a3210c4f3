// The options shared by sphns.NeighbourSearch and sphns.PointSets (no Python in here).
#include "options.hpp"

#include <string>

#include "sphns/core/error.hpp"
#include "typed.hpp"

namespace sphns::python {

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
  visit_dim_real(dim.value_or(2), precision.value_or(Precision::double_),
                 [&]<int Dim, class Real>() { make_params<Dim, Real>(*this).validate(); });
}

void check_dimension(std::optional<int> fixed, const PointsView& points, const char* fixed_by) {
  if (fixed && *fixed != points.dim) {
    throw InvalidInput("points have " + std::to_string(points.dim) +
                       " columns but this search is " + std::to_string(*fixed) +
                       "-dimensional (fixed by " + fixed_by + ")");
  }
}

}  // namespace sphns::python
