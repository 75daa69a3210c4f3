#pragma once
/// \file
/// Solid shapes for describing a case's geometry, and the lattice fill of a shape: the fluid
/// regions and wall bodies of a user's case are built from these.
///
/// A shape is a closed region of space with a name. contains(p) is true for the points inside it
/// and on its surface; bounds() is a box that holds every such point. Shapes combine by union
/// and difference (constructive solid geometry). Coordinates are double: the fill converts the
/// lattice points to the working precision at the end.

#include <array>
#include <concepts>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "sphns/cases/point_cloud.hpp"

namespace sphns {

template <int Dim>
using Point = std::array<double, std::size_t{Dim}>;

/// An axis-aligned box [lower, upper] (lower <= upper on every axis).
template <int Dim>
struct Bounds {
  Point<Dim> lower{}, upper{};
};

/// A closed region of space (see the file comment).
template <int Dim>
class Shape {
 public:
  explicit Shape(std::string name) : name_(std::move(name)) {}
  virtual ~Shape() = default;
  Shape(const Shape&) = delete;
  Shape& operator=(const Shape&) = delete;

  /// Whether p is inside the shape or on its surface.
  [[nodiscard]] virtual bool contains(const Point<Dim>& p) const = 0;
  /// A box holding every point the shape contains.
  [[nodiscard]] virtual Bounds<Dim> bounds() const = 0;
  /// The name the case gives the shape: errors and outputs name it.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  std::string name_;
};

template <int Dim>
using ShapePtr = std::shared_ptr<const Shape<Dim>>;

/// The box [lower, upper]. Throws InvalidParameter (naming the shape) unless every coordinate
/// is finite and lower <= upper.
template <int Dim>
[[nodiscard]] ShapePtr<Dim> make_box(std::string name, const Point<Dim>& lower,
                                     const Point<Dim>& upper);

/// The disc (2D) or ball (3D) |p - centre| <= radius. Throws InvalidParameter unless the centre
/// is finite and the radius finite and > 0.
template <int Dim>
[[nodiscard]] ShapePtr<Dim> make_ball(std::string name, const Point<Dim>& centre, double radius);

/// The solid cylinder of `radius` around the segment from `base` to `top` (3D): the points whose
/// projection on the axis falls within the segment and whose distance to the axis is at most
/// the radius. Throws InvalidParameter for a non-finite input, a radius <= 0 or base == top.
[[nodiscard]] ShapePtr<3> make_cylinder(std::string name, const Point<3>& base, const Point<3>& top,
                                        double radius);

/// The polygon (2D) with these vertices in order, the last joined to the first: the points of
/// nonzero winding number and those on its edges. Any orientation; self-intersecting outlines
/// count every region they wind around. Throws InvalidParameter for fewer than 3 vertices, a
/// non-finite vertex or a zero signed area.
[[nodiscard]] ShapePtr<2> make_polygon(std::string name, std::vector<Point<2>> vertices);

/// The union of the parts (at least one): the points any of them contains.
template <int Dim>
[[nodiscard]] ShapePtr<Dim> make_union(std::string name, std::vector<ShapePtr<Dim>> parts);

/// `base` without `removed`: the points of base that removed does not contain (removed's
/// surface goes with it).
template <int Dim>
[[nodiscard]] ShapePtr<Dim> make_difference(std::string name, ShapePtr<Dim> base,
                                            ShapePtr<Dim> removed);

/// The lattice points origin + spacing * (i_0, ..., i_{Dim-1}), i integer, that `shape`
/// contains, the last axis fastest. The coordinates are computed in double and then converted
/// to Real. Throws InvalidParameter for a spacing that is not finite and > 0, a non-finite
/// origin, or a lattice over the shape's bounds of more than `max_points` points (naming the
/// shape and the count). n_moving of the result is its size.
template <int Dim, std::floating_point Real>
[[nodiscard]] PointCloud<Dim, Real> fill_lattice(const Shape<Dim>& shape, double spacing,
                                                 const Point<Dim>& origin = {},
                                                 std::size_t max_points = std::size_t{1} << 31);

}  // namespace sphns
