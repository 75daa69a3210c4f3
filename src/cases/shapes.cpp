#include "sphns/cases/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

namespace {

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw InvalidParameter("shape '" + name + "': " + what);
}

template <int Dim>
void require_finite(const std::string& name, const Point<Dim>& p, const char* what) {
  for (const double x : p) {
    if (!std::isfinite(x))
      bad(name, std::string(what) + " has a non-finite coordinate");
  }
}

void require_positive(const std::string& name, double v, const char* what) {
  if (!(std::isfinite(v) && v > 0)) {
    std::ostringstream s;
    s << what << " must be finite and > 0 (got " << v << ")";
    bad(name, s.str());
  }
}

template <int Dim>
class Box final : public Shape<Dim> {
 public:
  Box(std::string name, const Point<Dim>& lower, const Point<Dim>& upper)
      : Shape<Dim>(std::move(name)), box_{lower, upper} {}
  [[nodiscard]] bool contains(const Point<Dim>& p) const override {
    for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
      if (p[k] < box_.lower[k] || p[k] > box_.upper[k])
        return false;
    }
    return true;
  }
  [[nodiscard]] Bounds<Dim> bounds() const override { return box_; }

 private:
  Bounds<Dim> box_;
};

template <int Dim>
class Ball final : public Shape<Dim> {
 public:
  Ball(std::string name, const Point<Dim>& centre, double radius)
      : Shape<Dim>(std::move(name)), centre_(centre), radius_(radius) {}
  [[nodiscard]] bool contains(const Point<Dim>& p) const override {
    double d2 = 0;
    for (std::size_t k = 0; k < std::size_t{Dim}; ++k)
      d2 += (p[k] - centre_[k]) * (p[k] - centre_[k]);
    return d2 <= radius_ * radius_;
  }
  [[nodiscard]] Bounds<Dim> bounds() const override {
    Bounds<Dim> b;
    for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
      b.lower[k] = centre_[k] - radius_;
      b.upper[k] = centre_[k] + radius_;
    }
    return b;
  }

 private:
  Point<Dim> centre_;
  double radius_;
};

class Cylinder final : public Shape<3> {
 public:
  Cylinder(std::string name, const Point<3>& base, const Point<3>& top, double radius)
      : Shape<3>(std::move(name)), base_(base), radius_(radius) {
    for (std::size_t k = 0; k < 3; ++k) {
      axis_[k] = top[k] - base[k];
      length2_ += axis_[k] * axis_[k];
    }
    top_ = top;
  }
  [[nodiscard]] bool contains(const Point<3>& p) const override {
    // t = (p - base) . axis / |axis|^2 in [0, 1]; the distance to the axis from
    // |p - base|^2 - t^2 |axis|^2, compared as squares.
    double dot = 0, r2 = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double d = p[k] - base_[k];
      dot += d * axis_[k];
      r2 += d * d;
    }
    if (dot < 0 || dot > length2_)
      return false;
    return r2 - dot * dot / length2_ <= radius_ * radius_;
  }
  [[nodiscard]] Bounds<3> bounds() const override {
    // Each end disc reaches radius * sqrt(1 - (axis_k / |axis|)^2) along axis k.
    Bounds<3> b;
    for (std::size_t k = 0; k < 3; ++k) {
      const double reach = radius_ * std::sqrt(std::max(0.0, 1 - axis_[k] * axis_[k] / length2_));
      b.lower[k] = std::min(base_[k], top_[k]) - reach;
      b.upper[k] = std::max(base_[k], top_[k]) + reach;
    }
    return b;
  }

 private:
  Point<3> base_, top_{}, axis_{};
  double radius_;
  double length2_ = 0;
};

// Twice the signed area of the triangle (a, b, p): > 0 when p is left of a -> b.
double cross(const Point<2>& a, const Point<2>& b, const Point<2>& p) {
  return (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
}

class Polygon final : public Shape<2> {
 public:
  Polygon(std::string name, std::vector<Point<2>> vertices)
      : Shape<2>(std::move(name)), vertices_(std::move(vertices)) {
    box_.lower = box_.upper = vertices_[0];
    for (const Point<2>& v : vertices_) {
      for (std::size_t k = 0; k < 2; ++k) {
        box_.lower[k] = std::min(box_.lower[k], v[k]);
        box_.upper[k] = std::max(box_.upper[k], v[k]);
      }
    }
  }
  // The winding number by crossings of the upward and downward edges (Sunday 2001), with a
  // point on an edge counted inside. A point exactly on an edge has cross == 0 there; the
  // crossing rule (y_a <= y < y_b upward, y_b <= y < y_a downward) counts a vertex once.
  [[nodiscard]] bool contains(const Point<2>& p) const override {
    int winding = 0;
    const std::size_t n = vertices_.size();
    for (std::size_t e = 0; e < n; ++e) {
      const Point<2>& a = vertices_[e];
      const Point<2>& b = vertices_[(e + 1) % n];
      const double c = cross(a, b, p);
      if (c == 0 && std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
          std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1])) {
        return true;  // on the edge
      }
      if (a[1] <= p[1]) {
        if (b[1] > p[1] && c > 0)
          ++winding;
      } else if (b[1] <= p[1] && c < 0) {
        --winding;
      }
    }
    return winding != 0;
  }
  [[nodiscard]] Bounds<2> bounds() const override { return box_; }

 private:
  std::vector<Point<2>> vertices_;
  Bounds<2> box_;
};

template <int Dim>
class Union final : public Shape<Dim> {
 public:
  Union(std::string name, std::vector<ShapePtr<Dim>> parts)
      : Shape<Dim>(std::move(name)), parts_(std::move(parts)) {}
  [[nodiscard]] bool contains(const Point<Dim>& p) const override {
    return std::any_of(parts_.begin(), parts_.end(),
                       [&](const ShapePtr<Dim>& s) { return s->contains(p); });
  }
  [[nodiscard]] Bounds<Dim> bounds() const override {
    Bounds<Dim> b = parts_[0]->bounds();
    for (const ShapePtr<Dim>& s : parts_) {
      const Bounds<Dim> c = s->bounds();
      for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
        b.lower[k] = std::min(b.lower[k], c.lower[k]);
        b.upper[k] = std::max(b.upper[k], c.upper[k]);
      }
    }
    return b;
  }

 private:
  std::vector<ShapePtr<Dim>> parts_;
};

template <int Dim>
class Difference final : public Shape<Dim> {
 public:
  Difference(std::string name, ShapePtr<Dim> base, ShapePtr<Dim> removed)
      : Shape<Dim>(std::move(name)), base_(std::move(base)), removed_(std::move(removed)) {}
  [[nodiscard]] bool contains(const Point<Dim>& p) const override {
    return base_->contains(p) && !removed_->contains(p);
  }
  [[nodiscard]] Bounds<Dim> bounds() const override { return base_->bounds(); }

 private:
  ShapePtr<Dim> base_, removed_;
};

}  // namespace

template <int Dim>
ShapePtr<Dim> make_box(std::string name, const Point<Dim>& lower, const Point<Dim>& upper) {
  require_finite<Dim>(name, lower, "the lower corner");
  require_finite<Dim>(name, upper, "the upper corner");
  for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
    if (lower[k] > upper[k]) {
      std::ostringstream s;
      s << "lower corner " << lower[k] << " above the upper corner " << upper[k] << " on axis "
        << k;
      bad(name, s.str());
    }
  }
  return std::make_shared<Box<Dim>>(std::move(name), lower, upper);
}

template <int Dim>
ShapePtr<Dim> make_ball(std::string name, const Point<Dim>& centre, double radius) {
  require_finite<Dim>(name, centre, "the centre");
  require_positive(name, radius, "the radius");
  return std::make_shared<Ball<Dim>>(std::move(name), centre, radius);
}

ShapePtr<3> make_cylinder(std::string name, const Point<3>& base, const Point<3>& top,
                          double radius) {
  require_finite<3>(name, base, "the base");
  require_finite<3>(name, top, "the top");
  require_positive(name, radius, "the radius");
  if (base == top)
    bad(name, "the base and the top are the same point");
  return std::make_shared<Cylinder>(std::move(name), base, top, radius);
}

ShapePtr<2> make_polygon(std::string name, std::vector<Point<2>> vertices) {
  if (vertices.size() < 3) {
    bad(name, "a polygon needs at least 3 vertices (got " + std::to_string(vertices.size()) + ")");
  }
  double area2 = 0;
  for (std::size_t e = 0; e < vertices.size(); ++e) {
    require_finite<2>(name, vertices[e], ("vertex " + std::to_string(e)).c_str());
    const Point<2>& a = vertices[e];
    const Point<2>& b = vertices[(e + 1) % vertices.size()];
    area2 += a[0] * b[1] - b[0] * a[1];
  }
  if (area2 == 0)
    bad(name, "the polygon has zero area");
  return std::make_shared<Polygon>(std::move(name), std::move(vertices));
}

template <int Dim>
ShapePtr<Dim> make_union(std::string name, std::vector<ShapePtr<Dim>> parts) {
  if (parts.empty())
    bad(name, "a union needs at least one part");
  for (const ShapePtr<Dim>& s : parts) {
    if (!s)
      bad(name, "a part of the union is null");
  }
  return std::make_shared<Union<Dim>>(std::move(name), std::move(parts));
}

template <int Dim>
ShapePtr<Dim> make_difference(std::string name, ShapePtr<Dim> base, ShapePtr<Dim> removed) {
  if (!base || !removed)
    bad(name, "a difference needs a base and a removed shape");
  return std::make_shared<Difference<Dim>>(std::move(name), std::move(base), std::move(removed));
}

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> fill_lattice(const Shape<Dim>& shape, double spacing,
                                   const Point<Dim>& origin, std::size_t max_points) {
  require_positive(shape.name(), spacing, "the lattice spacing");
  require_finite<Dim>(shape.name(), origin, "the lattice origin");
  const Bounds<Dim> b = shape.bounds();
  // Integer lattice indices covering the bounds: first[k] .. first[k] + count[k] - 1.
  std::array<double, std::size_t{Dim}> lo{}, n{};
  double total = 1;
  for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
    lo[k] = std::ceil((b.lower[k] - origin[k]) / spacing);
    const double hi = std::floor((b.upper[k] - origin[k]) / spacing);
    n[k] = hi >= lo[k] ? hi - lo[k] + 1 : 0;
    total *= n[k];
  }
  if (!(total <= double(max_points))) {
    std::ostringstream s;
    s << "the lattice of spacing " << spacing << " over the shape's bounds has " << total
      << " points, above the limit " << max_points;
    bad(shape.name(), s.str());
  }
  std::array<long long, std::size_t{Dim}> first{};
  std::array<std::size_t, std::size_t{Dim}> count{};
  for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
    if (total > 0 && !(std::abs(lo[k]) < 0x1p62)) {
      bad(shape.name(), "its bounds lie more than 2^62 lattice spacings from the origin on axis " +
                            std::to_string(k));
    }
    first[k] = total > 0 ? static_cast<long long>(lo[k]) : 0;
    count[k] = static_cast<std::size_t>(n[k]);
  }
  PointCloud<Dim, Real> cloud;
  std::array<std::size_t, std::size_t{Dim}> i{};
  for (std::size_t visited = 0; visited < static_cast<std::size_t>(total); ++visited) {
    Point<Dim> p;
    for (std::size_t k = 0; k < std::size_t{Dim}; ++k)
      p[k] = origin[k] + spacing * double(first[k] + static_cast<long long>(i[k]));
    if (shape.contains(p)) {
      std::array<Real, std::size_t{Dim}> x;
      for (std::size_t k = 0; k < std::size_t{Dim}; ++k)
        x[k] = static_cast<Real>(p[k]);
      cloud.push_back(x);
    }
    for (std::size_t k = std::size_t{Dim}; k-- > 0;) {  // the last axis fastest
      if (++i[k] < count[k])
        break;
      i[k] = 0;
    }
  }
  cloud.n_moving = cloud.size();
  return cloud;
}

#define SPHNS_SHAPES(D)                                                            \
  template ShapePtr<D> make_box<D>(std::string, const Point<D>&, const Point<D>&); \
  template ShapePtr<D> make_ball<D>(std::string, const Point<D>&, double);         \
  template ShapePtr<D> make_union<D>(std::string, std::vector<ShapePtr<D>>);       \
  template ShapePtr<D> make_difference<D>(std::string, ShapePtr<D>, ShapePtr<D>);
SPHNS_SHAPES(2)
SPHNS_SHAPES(3)
#undef SPHNS_SHAPES
#define SPHNS_FILL(D, R)                                                                 \
  template PointCloud<D, R> fill_lattice<D, R>(const Shape<D>&, double, const Point<D>&, \
                                               std::size_t);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_FILL)
#undef SPHNS_FILL

}  // namespace sphns
