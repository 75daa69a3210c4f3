#pragma once
/// \file
/// Beyond the paper: an ordering of particles along a space-filling curve, so that
/// particles close in space are close in memory. A solver applies it to all its fields through
/// one permutation; the neighbour rows and pair loops then read memory nearly in order.

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "sphns/search/positions.hpp"

namespace sphns {

/// The Morton (Z-order) code of integer cell coordinates: the bits of the axes interleaved,
/// axis 0 in the lowest bit. Each coordinate must be below 2^21 (3D) or 2^32 (2D).
template <int Dim>
[[nodiscard]] std::uint64_t morton_code(const std::uint32_t (&cell)[std::size_t{Dim}]) noexcept;

/// The orders spatial_order() can produce.
enum class SpatialCurve : std::uint8_t {
  /// Morton (Z-order) curve over the cells.
  z_order,
  /// Cells in row-major order, last axis fastest (the order of the paper's Eq. 4 and of the
  /// sorted-cells grid): along the last axis the cells of a column follow each other.
  cell_rows,
};
[[nodiscard]] std::string_view to_string(SpatialCurve c) noexcept;
/// "z-order" | "cells"; nullopt for any other name.
[[nodiscard]] std::optional<SpatialCurve> parse_spatial_curve(std::string_view name) noexcept;

/// Writes to `order` the particles first .. last-1 of `positions` sorted along `curve` over a
/// grid of side `cell_side` laid from their bounding box: order[s] is the particle that goes to
/// place first + s. Particles of one cell keep their relative order (the sort is stable), so
/// the result depends only on the coordinates and the input order, never on threads. Cells
/// beyond the code's range (more than 2^21 cells along an axis in 3D, 2^32 in 2D) are clamped
/// to the last one: the order is then less local, never wrong.
/// Throws InvalidParameter for first > last, last > positions.size() or a cell side that is not
/// finite and > 0, and InvalidInput for NaN/infinite coordinates.
template <int Dim, std::floating_point Real>
void spatial_order(const Positions<Dim, Real>& positions, std::size_t first, std::size_t last,
                   Real cell_side, SpatialCurve curve, std::vector<Index>& order);

}  // namespace sphns
