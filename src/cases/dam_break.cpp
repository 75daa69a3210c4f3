#include "sphns/cases/dam_break.hpp"

#include <cmath>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

void DamBreakGeometry::validate() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0) {
      throw InvalidParameter(std::string("dam break: ") + name + " must be finite and > 0 (got " +
                             std::to_string(v) + ")");
    }
  };
  positive(column_width, "column_width");
  positive(column_height, "column_height");
  positive(channel_length, "channel_length");
  positive(wall_height, "wall_height");
  positive(channel_width, "channel_width");
  positive(spacing, "spacing");
  if (column_width > channel_length * (1 + 1e-12)) {
    throw InvalidParameter("dam break: column_width exceeds channel_length");
  }
  if (wall_layout == WallLayout::lattice) {
    const auto whole = [&](double length, const char* name) {
      const double n = length / spacing;
      if (std::abs(n - std::round(n)) > 1e-6 * n) {
        throw InvalidParameter(std::string("dam break: ") + name +
                               " / spacing = " + std::to_string(n) +
                               " must be a whole number for the lattice wall layout");
      }
    };
    whole(channel_length, "channel_length");
    whole(channel_width, "channel_width");
  }
  if (column_height > wall_height) {
    throw InvalidParameter("dam break: column_height exceeds wall_height");
  }
  if (boundary_layers < 1 || boundary_layers > 8) {
    throw InvalidParameter("dam break: boundary_layers must be in [1, 8] (got " +
                           std::to_string(boundary_layers) + ")");
  }
  const double cells = (channel_length / spacing) * (wall_height / spacing);
  if (cells > 1e9)
    throw InvalidParameter("dam break: spacing too small for the channel");
}

namespace {
// Number of lattice points of step d in [0, length] (a guard against rounding of length / d).
long steps(double length, double d) {
  return static_cast<long>(std::floor(length / d + 1e-9));
}
}  // namespace

namespace {

// WallLayout::lattice: fluid and walls on one lattice of spacing d, points at (k + 1/2) d.
template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> make_lattice_dam_break(const DamBreakGeometry& g) {
  const double d = g.spacing;
  const long nx = std::lround(g.column_width / d), nv = std::lround(g.column_height / d);
  const long nl = std::lround(g.channel_length / d), ns = std::lround(g.channel_width / d);
  const long nh = steps(g.wall_height, d), b = g.boundary_layers;
  PointCloud<Dim, Real> cloud;
  // Lattice site (i, s, j) -> ((i + 1/2) d, (s + 1/2) d, (j + 1/2) d), span s in 3D only.
  auto put = [&](long i, [[maybe_unused]] long s, long j) {
    std::array<Real, Dim> p{};
    p[0] = static_cast<Real>((double(i) + 0.5) * d);
    if constexpr (Dim == 3)
      p[1] = static_cast<Real>((double(s) + 0.5) * d);
    p[Dim - 1] = static_cast<Real>((double(j) + 0.5) * d);
    cloud.push_back(p);
  };
  const long s_lo = Dim == 3 ? -b : 0, s_hi = Dim == 3 ? ns + b : 1;  // span with side walls
  const long s_in = Dim == 3 ? ns : 1;
  for (long i = 0; i < nx; ++i)
    for (long s = 0; s < s_in; ++s)
      for (long j = 0; j < nv; ++j)
        put(i, s, j);
  cloud.n_moving = cloud.size();
  for (long i = -b; i < nl + b; ++i)  // floor, corners included
    for (long s = s_lo; s < s_hi; ++s)
      for (long j = -b; j < 0; ++j)
        put(i, s, j);
  for (long j = 0; j < nh; ++j) {
    for (long s = s_lo; s < s_hi; ++s) {  // end walls, over the span and the side walls
      for (long l = 1; l <= b; ++l) {
        put(-l, s, j);
        put(nl - 1 + l, s, j);
      }
    }
    if constexpr (Dim == 3) {
      for (long i = 0; i < nl; ++i) {  // side walls
        for (long l = 1; l <= b; ++l) {
          put(i, -l, j);
          put(i, ns - 1 + l, j);
        }
      }
    }
  }
  return cloud;
}

}  // namespace

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> make_dam_break(const DamBreakGeometry& g) {
  g.validate();
  if (g.wall_layout == WallLayout::lattice)
    return make_lattice_dam_break<Dim, Real>(g);
  const double d = g.spacing;
  PointCloud<Dim, Real> cloud;
  const long nx = std::lround(g.column_width / d);
  const long nv = std::lround(g.column_height / d);
  // A particle at (x, y) in 2D, (x, y, z) in 3D: the vertical axis is the last one (y in 2D,
  // z in 3D, where y is the span).
  auto put = [&](double x, double y, [[maybe_unused]] double z) {
    std::array<Real, Dim> p{};
    p[0] = static_cast<Real>(x);
    p[1] = static_cast<Real>(y);
    if constexpr (Dim == 3)
      p[2] = static_cast<Real>(z);
    cloud.push_back(p);
  };
  if constexpr (Dim == 2) {
    for (long i = 0; i < nx; ++i)
      for (long j = 0; j < nv; ++j)
        put(double(i + 1) * d, double(j + 1) * d, 0);
  } else {
    const long ns = std::lround(g.channel_width / d) - 1;
    for (long i = 0; i < nx; ++i)
      for (long s = 0; s < ns; ++s)
        for (long j = 0; j < nv; ++j)
          put(double(i + 1) * d, double(s + 1) * d, double(j + 1) * d);
  }
  cloud.n_moving = cloud.size();

  const double L = g.channel_length, H = g.wall_height, W = g.channel_width;
  for (int l = 0; l < g.boundary_layers; ++l) {
    const double o = 0.5 * d * l;  // behind the face, and the stagger along it
    const long kl = steps(L + 2 * o, d);
    const long kh = steps(H + o, d);
    if constexpr (Dim == 2) {
      for (long k = 0; k <= kl; ++k)
        put(-o + double(k) * d, -o, 0);  // floor
      for (long k = 1; k <= kh; ++k) {   // end walls
        put(-o, -o + double(k) * d, 0);
        put(L + o, -o + double(k) * d, 0);
      }
    } else {
      const long kw = steps(W + 2 * o, d);
      for (long k = 0; k <= kl; ++k)
        for (long m = 0; m <= kw; ++m)
          put(-o + double(k) * d, -o + double(m) * d, -o);
      for (long k = 1; k <= kh; ++k) {
        const double z = -o + double(k) * d;
        for (long m = 0; m <= kw; ++m) {  // end walls
          put(-o, -o + double(m) * d, z);
          put(L + o, -o + double(m) * d, z);
        }
        for (long q = 1; q < kl; ++q) {  // side walls
          put(-o + double(q) * d, -o, z);
          put(-o + double(q) * d, W + o, z);
        }
      }
    }
  }
  return cloud;
}

namespace {
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double uniform_pm1(std::uint64_t& state) {
  return double(splitmix64(state) >> 11) * 0x1.0p-53 * 2.0 - 1.0;
}
}  // namespace

template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> make_jittered_lattice(const std::array<std::size_t, Dim>& n, Real spacing,
                                            Real jitter, std::uint64_t seed) {
  PointCloud<Dim, Real> cloud;
  std::uint64_t state = seed;
  std::size_t total = 1;
  for (int k = 0; k < Dim; ++k)
    total *= n[k];
  for (int k = 0; k < Dim; ++k)
    cloud.coord[k].reserve(total);
  std::array<std::size_t, Dim> idx{};
  for (std::size_t c = 0; c < total; ++c) {
    std::size_t rem = c;
    for (int k = Dim - 1; k >= 0; --k) {
      idx[k] = rem % n[k];
      rem /= n[k];
    }
    std::array<Real, Dim> p{};
    for (int k = 0; k < Dim; ++k) {
      p[k] = static_cast<Real>((double(idx[k]) + double(jitter) * uniform_pm1(state)) *
                               double(spacing));
    }
    cloud.push_back(p);
  }
  cloud.n_moving = cloud.size();
  return cloud;
}

#define SPHNS_INST(D, R)                                                                         \
  template PointCloud<D, R> make_dam_break<D, R>(const DamBreakGeometry&);                       \
  template PointCloud<D, R> make_jittered_lattice<D, R>(const std::array<std::size_t, D>&, R, R, \
                                                        std::uint64_t);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
