#include "sphns/search/sparse_cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/search/detail/grid_geometry.hpp"

namespace sphns {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
// Spare slots given to a cell's block when binning, so that a few arrivals need no move.
std::uint32_t spare_for(std::uint32_t count) {
  return count / 8 + 2;
}

// The box to lay the grid over: the fixed domain, or the particles' bounding box padded by an
// eighth of its extent and one cell on each side, so that a spreading flow does not force a
// re-lay every step.
template <int Dim, std::floating_point Real>
void grid_box(const Positions<Dim, Real>& positions, const Domain<Dim, Real>& domain,
              double requested, std::array<double, Dim>& lower, std::array<double, Dim>& upper) {
  if (domain.box) {
    detail::fixed_domain_bounds<Dim, Real>(positions, domain, lower, upper);
    return;
  }
  for (int k = 0; k < Dim; ++k) {
    double lo = 0, hi = 0;
    if (positions.size() > 0) {
      const auto [mn, mx] =
          std::minmax_element(positions.coord[k].begin(), positions.coord[k].end());
      lo = *mn;
      hi = *mx;
    }
    const double pad = std::max(requested, 0.125 * (hi - lo));
    lower[k] = lo - pad;
    upper[k] = hi + pad;
  }
}

// Throws ResourceLimit when the laid grid has more cells than a 32-bit cell index can number,
// or would need more than the memory limit for `n` particles.
template <int Dim, std::floating_point Real>
void check_grid_size(const detail::GridGeometry<Dim>& geometry, std::size_t n, double requested,
                     const GridOptions<Dim, Real>& options) {
  const auto& n_axis = geometry.n_axis;
  const double cells = geometry.cells;
  const double m = geometry.reach;
  double stencil = 1;
  for (int k = 0; k < Dim; ++k)
    stencil *= std::min(2.0 * m + 1.0, double(n_axis[k]));
  // PosCel (4 B) and PoNeiCel (8 B) per grid cell, NeiCel for at most min(cells, n) filled
  // cells, and five 32-bit arrays per particle.
  const double table_cells = std::min(cells, double(std::max<std::size_t>(n, 1)));
  const double bytes_needed = cells * 12.0 + table_cells * stencil * 4.0 + double(n) * 20.0;
  std::string shape;
  for (int k = 0; k < Dim; ++k)
    shape += (k ? " x " : "") + num(double(n_axis[k]));
  if (cells >= double(SparseCellGrid<Dim, Real>::empty)) {
    throw ResourceLimit("cell grid: cell size " + num(requested) + " over the box gives " + shape +
                        " cells, beyond the 32-bit cell index");
  }
  if (bytes_needed > double(options.memory_limit_bytes)) {
    throw ResourceLimit("cell grid: cell size " + num(requested) + " gives " + shape + " = " +
                        num(cells) + " cells needing about " + num(bytes_needed / 1048576.0) +
                        " MiB, above the memory limit of " +
                        num(double(options.memory_limit_bytes) / 1048576.0) + " MiB");
  }
}
}  // namespace

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::build(const Positions<Dim, Real>& positions, Real reach_radius,
                                      const GridOptions<Dim, Real>& options,
                                      const Domain<Dim, Real>& domain) {
  options.validate();
  check_positions(positions);
  if (!std::isfinite(reach_radius) || reach_radius <= 0) {
    throw InvalidParameter("cell grid: reach radius must be finite and > 0 (got " +
                           num(reach_radius) + ")");
  }
  const std::size_t n = positions.size();
  const double reach = reach_radius;
  const double requested = options.cell_size > 0 ? double(options.cell_size) : reach;
  std::array<double, Dim> lower{}, upper{};
  grid_box<Dim, Real>(positions, domain, requested, lower, upper);

  // Stencil reach and effective side: exact under rounding (docs/design.md); periodic axes get
  // n = floor(L / side) cells of side L / n.
  geometry_ = detail::lay_grid<Dim>(lower, upper, requested, reach,
                                    double(std::numeric_limits<Real>::epsilon()), domain.periodic);
  accept_upper_ = geometry_.upper;
  for (int k = 0; k < Dim; ++k) {
    if (domain.periodic[k])
      accept_upper_[k] = double(domain.box->upper[k]);
  }
  check_grid_size(geometry_, n, requested, options);
  memory_limit_ = options.memory_limit_bytes;
  fixed_bytes_ = static_cast<std::size_t>(geometry_.cells * 12.0 + double(n) * 20.0);

  const std::size_t n_cells = static_cast<std::size_t>(geometry_.cells);
  pos_cel_.assign(n_cells, empty);
  po_nei_cel_.assign(n_cells, CellRange{});
  nei_cel_.clear();
  tabulated_ = 0;

  filled_.clear();
  particle_cell_.assign(n, empty);
  particle_slot_.assign(n, 0);
  if (!bin_all(positions)) {
    // Unreachable: the box contains every particle by construction or by the check above.
    throw std::logic_error("cell grid: a particle fell outside a freshly laid box");
  }
}

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::ensure_adjoining(std::uint32_t grid_cell) {
  CellRange& range = po_nei_cel_[grid_cell];
  if (range.end != range.begin)
    return;
  const auto& n_axis = geometry_.n_axis;
  const std::int64_t m = geometry_.reach;
  std::array<std::int64_t, Dim> idx{};
  std::size_t rem = grid_cell;
  for (int k = Dim - 1; k >= 0; --k) {
    idx[k] = static_cast<std::int64_t>(rem % static_cast<std::size_t>(n_axis[k]));
    rem /= static_cast<std::size_t>(n_axis[k]);
  }
  // Per axis the cells first, first + 1, ..., first + count - 1, taken modulo n_axis: clamped
  // into the grid on an open axis; on a periodic one idx - m .. idx + m around the seam, or all
  // n cells once when the stencil is as wide as the axis (no cell, hence no candidate, twice).
  std::array<std::int64_t, Dim> first{}, count{};
  std::size_t total = 1;
  for (int k = 0; k < Dim; ++k) {
    if (!geometry_.periodic[k]) {
      first[k] = std::max<std::int64_t>(0, idx[k] - m);
      count[k] = std::min<std::int64_t>(n_axis[k] - 1, idx[k] + m) - first[k] + 1;
    } else if (2 * m + 1 >= n_axis[k]) {
      first[k] = 0;
      count[k] = n_axis[k];
    } else {
      first[k] = (idx[k] - m + n_axis[k]) % n_axis[k];
      count[k] = 2 * m + 1;
    }
    total *= static_cast<std::size_t>(count[k]);
  }
  const std::size_t after = nei_cel_.size() + total;
  if (after >= empty || fixed_bytes_ + after * sizeof(std::uint32_t) > memory_limit_) {
    throw ResourceLimit("cell grid: the adjoining-cell table would exceed the memory limit of " +
                        num(double(memory_limit_) / 1048576.0) + " MiB (" +
                        std::to_string(tabulated_) + " cells tabulated); use larger cells");
  }
  auto at = [&](int k, std::int64_t t) { return (first[k] + t) % n_axis[k]; };
  const auto begin = static_cast<std::uint32_t>(nei_cel_.size());
  if constexpr (Dim == 2) {
    for (std::int64_t a = 0; a < count[0]; ++a)
      for (std::int64_t b = 0; b < count[1]; ++b)
        nei_cel_.push_back(static_cast<std::uint32_t>(at(0, a) * n_axis[1] + at(1, b)));
  } else {
    for (std::int64_t a = 0; a < count[0]; ++a)
      for (std::int64_t b = 0; b < count[1]; ++b)
        for (std::int64_t d = 0; d < count[2]; ++d)
          nei_cel_.push_back(
              static_cast<std::uint32_t>((at(0, a) * n_axis[1] + at(1, b)) * n_axis[2] + at(2, d)));
  }
  range.begin = begin;
  range.end = static_cast<std::uint32_t>(nei_cel_.size());
  ++tabulated_;
}

template <int Dim, std::floating_point Real>
std::uint32_t SparseCellGrid<Dim, Real>::locate(
    const std::array<Real, std::size_t{Dim}>& x) const noexcept {
  std::uint64_t c = 0;
  for (int k = 0; k < Dim; ++k) {
    const double v = x[k];
    const bool inside = v >= geometry_.lower[k] &&
                        (geometry_.periodic[k] ? v < accept_upper_[k] : v <= accept_upper_[k]);
    if (!inside)
      return empty;  // NaN lands here too
    // Eq. 4: INT((x - x_lo) / D_cell), computed in double, clamped on an open axis (a point on
    // the upper face, or rounding, can give n_axis), on a periodic one too (cell_coordinate).
    const std::int64_t i = detail::cell_coordinate(geometry_, k, v);
    c = c * static_cast<std::uint64_t>(geometry_.n_axis[k]) + static_cast<std::uint64_t>(i);
  }
  return static_cast<std::uint32_t>(c);
}

template <int Dim, std::floating_point Real>
std::uint32_t SparseCellGrid<Dim, Real>::locate_particle(const Positions<Dim, Real>& positions,
                                                         std::size_t i) const {
  std::array<Real, Dim> x;
  for (int k = 0; k < Dim; ++k)
    x[k] = positions.coord[k][i];
  const std::uint32_t c = locate(x);
  if (c == empty) {
    for (int k = 0; k < Dim; ++k) {
      if (!std::isfinite(x[k])) {
        throw InvalidInput("positions: particle " + std::to_string(i) +
                           " has a non-finite coordinate on axis " + std::to_string(k));
      }
    }
  }
  return c;
}

template <int Dim, std::floating_point Real>
bool SparseCellGrid<Dim, Real>::bin_all(const Positions<Dim, Real>& positions) {
  const std::size_t n = positions.size();
  scratch_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    scratch_[i] = locate_particle(positions, i);
    if (scratch_[i] == empty)
      return false;
  }
  // Clear PosCel only where it is set (sparse: O(filled cells), not O(grid cells)).
  for (const FilledCell& f : filled_)
    pos_cel_[f.grid_cell] = empty;
  filled_.clear();
  // Counting sort: filled cells in order of first appearance, counts in `end`.
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t& k = pos_cel_[scratch_[i]];
    if (k == empty) {
      k = static_cast<std::uint32_t>(filled_.size());
      filled_.push_back(FilledCell{scratch_[i], 0, 0, 0});
      ensure_adjoining(scratch_[i]);
    }
    ++filled_[k].end;
  }
  std::uint32_t cursor = 0;
  for (FilledCell& f : filled_) {
    const std::uint32_t count = f.end;
    f.start = cursor;
    f.end = cursor;
    f.capacity = cursor + count + spare_for(count);
    cursor = f.capacity;
  }
  slots_.assign(cursor, 0);
  for (std::size_t i = 0; i < n; ++i) {
    FilledCell& f = filled_[pos_cel_[scratch_[i]]];
    slots_[f.end] = static_cast<Index>(i);
    particle_slot_[i] = f.end++;
    particle_cell_[i] = scratch_[i];
  }
  holes_ = 0;
  last_migrations_ = 0;
  return true;
}

template <int Dim, std::floating_point Real>
bool SparseCellGrid<Dim, Real>::rebin(const Positions<Dim, Real>& positions) {
  if (positions.size() != particle_cell_.size()) {
    throw std::logic_error("cell grid: rebin with a particle count different from build()");
  }
  // Locate first so that the grid is unchanged when a particle is outside.
  const std::size_t n = positions.size();
  std::size_t moved = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = locate_particle(positions, i);
    if (c == empty)
      return false;
    moved += c != particle_cell_[i];
  }
  const bool ok = bin_all(positions);
  last_migrations_ = moved;
  return ok;
}

template <int Dim, std::floating_point Real>
bool SparseCellGrid<Dim, Real>::update(const Positions<Dim, Real>& positions) {
  if (positions.size() != particle_cell_.size()) {
    throw std::logic_error("cell grid: update with a particle count different from build()");
  }
  const std::size_t n = positions.size();
  scratch_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    scratch_[i] = locate_particle(positions, i);
    if (scratch_[i] == empty)
      return false;
  }
  // Fig. 10: move only the migrants.
  std::size_t moved = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (scratch_[i] != particle_cell_[i]) {
      remove_from_cell(static_cast<Index>(i));
      insert_into_cell(static_cast<Index>(i), scratch_[i]);
      ++moved;
    }
  }
  last_migrations_ = moved;
  if (holes_ > 64 && 2 * holes_ > slots_.size())
    compact();
  return true;
}

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::remove_from_cell(Index particle) {
  const std::uint32_t c = particle_cell_[particle];
  const std::uint32_t k = pos_cel_[c];
  FilledCell& f = filled_[k];
  const std::uint32_t s = particle_slot_[particle];
  const std::uint32_t last = f.end - 1;
  const Index moved = slots_[last];
  slots_[s] = moved;
  particle_slot_[moved] = s;
  f.end = last;
  if (f.end == f.start) {
    // The cell emptied: drop it from the filled list; the last filled cell takes its place.
    holes_ += f.capacity - f.start;
    pos_cel_[c] = empty;
    const std::uint32_t back = static_cast<std::uint32_t>(filled_.size() - 1);
    if (k != back) {
      filled_[k] = filled_[back];
      pos_cel_[filled_[k].grid_cell] = k;
    }
    filled_.pop_back();
  }
  particle_cell_[particle] = empty;
}

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::insert_into_cell(Index particle, std::uint32_t grid_cell) {
  std::uint32_t k = pos_cel_[grid_cell];
  if (k == empty) {
    // A newly occupied cell: appended to the filled list with a small block at the end.
    k = static_cast<std::uint32_t>(filled_.size());
    const auto start = static_cast<std::uint32_t>(slots_.size());
    slots_.resize(slots_.size() + 4);
    filled_.push_back(FilledCell{grid_cell, start, start, start + 4});
    pos_cel_[grid_cell] = k;
    ensure_adjoining(grid_cell);
  }
  FilledCell& f = filled_[k];
  if (f.end == f.capacity) {
    // Block full: move it to the end of the array with twice the room.
    const std::uint32_t size = f.end - f.start;
    const auto start = static_cast<std::uint32_t>(slots_.size());
    const std::uint32_t room = 2 * size + 2;
    slots_.resize(slots_.size() + room);
    for (std::uint32_t q = 0; q < size; ++q) {
      const Index p = slots_[f.start + q];
      slots_[start + q] = p;
      particle_slot_[p] = start + q;
    }
    holes_ += f.capacity - f.start;
    f.start = start;
    f.end = start + size;
    f.capacity = start + room;
  }
  slots_[f.end] = particle;
  particle_slot_[particle] = f.end;
  ++f.end;
  particle_cell_[particle] = grid_cell;
}

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::compact() {
  std::vector<Index> packed;
  std::size_t total = 0;
  for (const FilledCell& f : filled_) {
    total += (f.end - f.start) + spare_for(f.end - f.start);
  }
  packed.resize(total);
  std::uint32_t cursor = 0;
  for (FilledCell& f : filled_) {
    const std::uint32_t size = f.end - f.start;
    for (std::uint32_t q = 0; q < size; ++q) {
      const Index p = slots_[f.start + q];
      packed[cursor + q] = p;
      particle_slot_[p] = cursor + q;
    }
    f.start = cursor;
    f.end = cursor + size;
    f.capacity = cursor + size + spare_for(size);
    cursor = f.capacity;
  }
  slots_.swap(packed);
  holes_ = 0;
}

template <int Dim, std::floating_point Real>
std::size_t SparseCellGrid<Dim, Real>::bytes() const noexcept {
  return pos_cel_.capacity() * sizeof(std::uint32_t) + filled_.capacity() * sizeof(FilledCell) +
         slots_.capacity() * sizeof(Index) + po_nei_cel_.capacity() * sizeof(CellRange) +
         (particle_cell_.capacity() + particle_slot_.capacity() + nei_cel_.capacity() +
          scratch_.capacity()) *
             sizeof(std::uint32_t);
}

template <int Dim, std::floating_point Real>
void SparseCellGrid<Dim, Real>::check_invariants() const {
  auto fail = [](const std::string& what) { throw std::logic_error("cell grid: " + what); };
  std::size_t members = 0;
  for (std::uint32_t k = 0; k < filled_.size(); ++k) {
    const FilledCell& f = filled_[k];
    if (pos_cel_[f.grid_cell] != k)
      fail("PosCel does not point back to filled cell");
    if (f.end <= f.start)
      fail("an empty cell is in the filled list");
    if (f.capacity < f.end || f.capacity > slots_.size())
      fail("block beyond the slot array");
    for (std::uint32_t s = f.start; s < f.end; ++s) {
      const Index p = slots_[s];
      if (p >= particle_cell_.size())
        fail("slot holds an invalid particle");
      if (particle_cell_[p] != f.grid_cell)
        fail("particle binned in the wrong cell");
      if (particle_slot_[p] != s)
        fail("particle slot out of date");
    }
    members += f.end - f.start;
  }
  if (members != particle_cell_.size())
    fail("particles missing from or repeated in cells");
  std::size_t set = 0;
  for (const std::uint32_t k : pos_cel_)
    set += k != empty;
  if (set != filled_.size())
    fail("PosCel marks cells that are not in the filled list");
  // Blocks must not overlap.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> blocks;
  for (const FilledCell& f : filled_)
    blocks.emplace_back(f.start, f.capacity);
  std::sort(blocks.begin(), blocks.end());
  for (std::size_t b = 1; b < blocks.size(); ++b) {
    if (blocks[b].first < blocks[b - 1].second)
      fail("blocks overlap");
  }
}

#define SPHNS_INST(D, R) template class SparseCellGrid<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
