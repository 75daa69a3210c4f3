#pragma once
/// \file
/// Borrowed, structure-of-arrays particle positions: the input of every search method.

#include <array>
#include <compare>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <ranges>
#include <span>
#include <type_traits>

namespace sphns {

/// Index type of particles in neighbour lists. 32 bits halve the memory of the lists; it limits a
/// search to 2^32 - 1 particles, which `check_positions` enforces.
using Index = std::uint32_t;

/// The default of Positions::n_moving: every particle is a query (a moving one).
inline constexpr std::size_t all_moving = std::numeric_limits<std::size_t>::max();

/// How a pair's radius r_ij follows from the radii of its two points when each point has its
/// own (Positions::radii): j is a neighbour of the query i when d^2 < r_ij * r_ij.
/// - gather: r_ij = r_i, the query's own radius (SciPy's query_ball_point with one radius per
///   query; SPH's "gather" form of a variable smoothing length);
/// - scatter: r_ij = r_j, the neighbour's radius (the neighbour "scatters" onto the query);
/// - max: r_ij = max(r_i, r_j), symmetric;
/// - mean: r_ij = (r_i + r_j) * 0.5, symmetric (the mean smoothing length of Hernquist & Katz).
/// gather and scatter are not symmetric (j may be a neighbour of i but not i of j), so they
/// give full lists only.
enum class RadiusRule : std::uint8_t { gather, scatter, max, mean };

/// Whether r_ij = r_ji for every pair (max, mean): the rules that allow half lists.
[[nodiscard]] constexpr bool is_symmetric(RadiusRule rule) noexcept {
  return rule == RadiusRule::max || rule == RadiusRule::mean;
}

/// The pair radius r_ij of the rule, in the working precision: *the* expression of the contract
/// (every method and SIMD target computes exactly these operations, so that all agree bit for
/// bit at the cut-off). ri is the query's radius, rj the candidate's.
template <std::floating_point Real>
[[nodiscard]] constexpr Real pair_radius(RadiusRule rule, Real ri, Real rj) noexcept {
  switch (rule) {
    case RadiusRule::gather:
      return ri;
    case RadiusRule::scatter:
      return rj;
    case RadiusRule::max:
      return ri < rj ? rj : ri;
    case RadiusRule::mean:
      return (ri + rj) * Real(0.5);
  }
  return ri;
}

/// One coordinate of every particle, borrowed: size() values, value i at first()[i * stride()].
/// stride 1 is a plain array (structure of arrays); stride Dim, starting at element k, is axis k
/// of an interleaved x0 y0 z0 x1 y1 z1 ... array (NumPy's C order, what nanoflann and
/// TreeNSearch take); any other stride is an array of records (x y z h ...). It converts
/// implicitly from any contiguous range of Real (std::vector, std::span, std::array), as
/// std::span<const Real> does, so `Positions<2, double> p{{x, y}}` reads two arrays. The search
/// reads the values in place: no layout needs a copy by the caller.
template <std::floating_point Real>
class AxisView {
 public:
  constexpr AxisView() noexcept = default;
  /// `size` values starting at `first`, `stride` elements apart (stride 0: one value for all,
  /// as a NumPy broadcast axis).
  constexpr AxisView(const Real* first, std::size_t size, std::size_t stride = 1) noexcept
      : first_(first), size_(size), stride_(stride) {}
  /// The whole of a contiguous range, stride 1.
  template <std::ranges::contiguous_range R>
  requires std::ranges::sized_range<R> &&
      std::same_as<std::remove_cv_t<std::ranges::range_value_t<R>>, Real>
  constexpr AxisView(const R& values) noexcept  // NOLINT(google-explicit-constructor): as span
      : AxisView(std::ranges::data(values), std::ranges::size(values), 1) {}

  [[nodiscard]] constexpr Real operator[](std::size_t i) const noexcept {
    return first_[i * stride_];
  }
  [[nodiscard]] constexpr std::size_t size() const noexcept { return size_; }
  [[nodiscard]] constexpr bool empty() const noexcept { return size_ == 0; }
  /// Elements between the values of consecutive particles (1: contiguous).
  [[nodiscard]] constexpr std::size_t stride() const noexcept { return stride_; }
  /// The address of value 0 (the values are stride() elements apart, not contiguous unless
  /// stride() == 1).
  [[nodiscard]] constexpr const Real* first() const noexcept { return first_; }
  /// The values [offset, offset + count) as a view of the same stride.
  [[nodiscard]] constexpr AxisView part(std::size_t offset, std::size_t count) const noexcept {
    return {first_ + offset * stride_, count, stride_};
  }

  /// A read-only random-access iterator over the values, so that the standard algorithms and
  /// containers take a view as they take a span. It counts values, not addresses: stride 0 is
  /// a valid view.
  class iterator {
   public:
    using iterator_concept = std::random_access_iterator_tag;
    using iterator_category = std::random_access_iterator_tag;
    using value_type = Real;
    using difference_type = std::ptrdiff_t;
    using reference = const Real&;
    using pointer = const Real*;

    constexpr iterator() noexcept = default;
    constexpr iterator(const Real* first, std::size_t stride, difference_type i) noexcept
        : first_(first), stride_(stride), i_(i) {}
    [[nodiscard]] constexpr reference operator*() const noexcept { return (*this)[0]; }
    [[nodiscard]] constexpr reference operator[](difference_type n) const noexcept {
      return first_[static_cast<std::size_t>(i_ + n) * stride_];
    }
    constexpr iterator& operator++() noexcept { return *this += 1; }
    constexpr iterator operator++(int) noexcept {
      iterator old = *this;
      ++*this;
      return old;
    }
    constexpr iterator& operator--() noexcept { return *this -= 1; }
    constexpr iterator operator--(int) noexcept {
      iterator old = *this;
      --*this;
      return old;
    }
    constexpr iterator& operator+=(difference_type n) noexcept {
      i_ += n;
      return *this;
    }
    constexpr iterator& operator-=(difference_type n) noexcept { return *this += -n; }
    [[nodiscard]] friend constexpr iterator operator+(iterator a, difference_type n) noexcept {
      return a += n;
    }
    [[nodiscard]] friend constexpr iterator operator+(difference_type n, iterator a) noexcept {
      return a += n;
    }
    [[nodiscard]] friend constexpr iterator operator-(iterator a, difference_type n) noexcept {
      return a -= n;
    }
    [[nodiscard]] friend constexpr difference_type operator-(const iterator& a,
                                                             const iterator& b) noexcept {
      return a.i_ - b.i_;
    }
    [[nodiscard]] friend constexpr bool operator==(const iterator& a, const iterator& b) noexcept {
      return a.i_ == b.i_;
    }
    [[nodiscard]] friend constexpr auto operator<=>(const iterator& a, const iterator& b) noexcept {
      return a.i_ <=> b.i_;
    }

   private:
    const Real* first_ = nullptr;
    std::size_t stride_ = 1;
    difference_type i_ = 0;
  };
  [[nodiscard]] constexpr iterator begin() const noexcept { return {first_, stride_, 0}; }
  [[nodiscard]] constexpr iterator end() const noexcept {
    return {first_, stride_, static_cast<std::ptrdiff_t>(size_)};
  }

 private:
  const Real* first_ = nullptr;
  std::size_t size_ = 0;
  std::size_t stride_ = 1;
};

static_assert(std::random_access_iterator<AxisView<double>::iterator>);
static_assert(std::ranges::random_access_range<AxisView<float>>);

/// Positions of N particles in `Dim` dimensions, one view per coordinate (AxisView: a plain
/// array per axis, an interleaved array, or records of any stride), owned by the caller and only
/// borrowed by the search. Every method gives the same lists, bit for bit, whatever the layout.
///
/// The paper's two blocks (Section 2.1): particles [0, moving()) are the moving (fluid)
/// particles, the queries; particles [moving(), size()) are fixed boundary particles that are
/// only sources. Every particle, moving or fixed, is a potential neighbour of a moving one.
/// `n_moving` defaults to all_moving, every particle a query (`Positions<2, double> p{{x, y}}`
/// gives a row for every point); 0 makes them all sources (no rows), as for a point set that
/// searches nothing.
///
/// `radii`, when not empty, gives every particle its own radius r_i (size() values, each finite
/// and in [0, SearchParams::radius]); the pair's radius then follows SearchParams::radius_rule
/// (RadiusRule) and SearchParams::radius is the upper bound the grids are sized by. Empty: every
/// pair has the radius SearchParams::radius.
template <int Dim, std::floating_point Real>
struct Positions {
  static_assert(Dim == 2 || Dim == 3, "sphns supports 2D and 3D");
  static constexpr int dimension = Dim;
  using real_type = Real;

  /// coord[k][i]: coordinate k of particle i.
  std::array<AxisView<Real>, std::size_t{Dim}> coord{};
  /// Number of query (moving) particles, the first ones; all_moving: every particle. Read it
  /// through moving().
  std::size_t n_moving = all_moving;
  /// A radius per particle, or empty (one radius for all: SearchParams::radius).
  std::span<const Real> radii{};

  [[nodiscard]] std::size_t size() const noexcept { return coord[0].size(); }
  /// The number of query (moving) particles: n_moving, or size() for all_moving.
  [[nodiscard]] std::size_t moving() const noexcept {
    return n_moving == all_moving ? size() : n_moving;
  }
  [[nodiscard]] Real operator()(int k, std::size_t i) const noexcept {
    return coord[static_cast<std::size_t>(k)][i];
  }
};

/// Positions of the n = xyz.size() / Dim particles of an interleaved array x0 y0 [z0] x1 y1 ...
/// (NumPy's C order of an (n, Dim) array), borrowed without a copy; `n_moving` and `radii` as in
/// Positions. Throws InvalidInput if xyz.size() is not a multiple of Dim.
template <int Dim, std::floating_point Real>
[[nodiscard]] Positions<Dim, Real> interleaved_positions(std::span<const Real> xyz,
                                                         std::size_t n_moving = all_moving,
                                                         std::span<const Real> radii = {});

/// Throws InvalidInput if the view is inconsistent (axes of different length, moving() > size,
/// more than 2^32 - 1 particles, radii neither empty nor of size()) or any coordinate is NaN or
/// infinite, or any radius is NaN, infinite or negative; the message names the particle index
/// and the axis. (A radius above the search's bound is checked by the search: detail::check_radii.)
template <int Dim, std::floating_point Real>
void check_positions(const Positions<Dim, Real>& positions);

/// Squared distance of particles i and j in the working precision. This is *the* distance of the
/// neighbour contract: every method decides with exactly this expression (same operations, same
/// order), so that all methods agree bit for bit on pairs at the cut-off.
template <int Dim, std::floating_point Real>
[[nodiscard]] inline Real squared_distance(const Positions<Dim, Real>& p, std::size_t i,
                                           std::size_t j) noexcept {
  Real d2 = 0;
  for (std::size_t k = 0; k < std::size_t{Dim}; ++k) {
    const Real d = p.coord[k][i] - p.coord[k][j];
    d2 += d * d;
  }
  return d2;
}

/// The minimum-image convention of a box with periodic axes (see Domain in params.hpp):
/// on a periodic axis of length L, a displacement d becomes d - L if d > L/2, d + L if
/// d < -L/2, and stays d otherwise. Non-periodic axes have L = +infinity, so nothing wraps.
/// The wrap is odd (wrap(-d) == -wrap(d) exactly, rounding being symmetric), so the squared
/// distance is the same whether d is taken as x_j - x_i or x_i - x_j.
template <int Dim, std::floating_point Real>
struct MinimumImage {
  std::array<Real, std::size_t{Dim}> length = filled(std::numeric_limits<Real>::infinity());
  std::array<Real, std::size_t{Dim}> half = filled(std::numeric_limits<Real>::infinity());
  bool any = false;  ///< Some axis is periodic.

  void set_length(int k, Real L) noexcept {
    length[axis(k)] = L;
    half[axis(k)] = L / 2;
    any = true;
  }
  [[nodiscard]] Real wrap(int k, Real d) const noexcept {
    if (d > half[axis(k)])
      return d - length[axis(k)];
    if (d < -half[axis(k)])
      return d + length[axis(k)];
    return d;
  }

 private:
  static constexpr std::size_t axis(int k) noexcept { return static_cast<std::size_t>(k); }
  static constexpr std::array<Real, std::size_t{Dim}> filled(Real v) noexcept {
    std::array<Real, std::size_t{Dim}> a{};
    a.fill(v);
    return a;
  }
};

/// The squared minimum-image distance of particles i and j: squared_distance with each axis
/// displacement wrapped by `image`, same operations and order. Equal to squared_distance when
/// no axis is periodic.
template <int Dim, std::floating_point Real>
[[nodiscard]] inline Real squared_distance(const Positions<Dim, Real>& p, std::size_t i,
                                           std::size_t j,
                                           const MinimumImage<Dim, Real>& image) noexcept {
  Real d2 = 0;
  for (int k = 0; k < Dim; ++k) {
    const auto axis = static_cast<std::size_t>(k);
    const Real d = image.wrap(k, p.coord[axis][i] - p.coord[axis][j]);
    d2 += d * d;
  }
  return d2;
}

}  // namespace sphns
