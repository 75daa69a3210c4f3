#pragma once
/// \file
/// The paper's dam-break initial state (Section 4, Fig. 11).

#include <cstddef>

#include "sphns/cases/point_cloud.hpp"

namespace sphns {

/// How make_dam_break lays out the fluid and the wall particles.
enum class WallLayout {
  /// The paper's Fig. 11 (Monaghan 1994), for the repulsive walls: fluid at (i + 1) d0 from
  /// the faces, boundary layer 0 on the faces, layer l l d0 / 2 behind them and shifted by
  /// l d0 / 2 along them.
  staggered,
  /// The fluid lattice continued through the walls, for dummy walls (Adami et al. 2012):
  /// fluid at (i + 1/2) d0 from the faces, `boundary_layers` full layers at (l + 1/2) d0
  /// behind them, corners filled. The channel length (and in 3D its width) must then be a
  /// whole number of spacings, and the column may fill the channel (a still tank).
  lattice,
};

/// Geometry of the dam break: a water column against the upstream wall of a channel with walls
/// at both ends. Lengths in metres. Defaults are the paper's: a 10 m x 7 m column at
/// d0 = 0.04 m (250 x 175 = 43,750 fluid particles) in a 25 m channel with 10 m walls. The
/// vertical axis is the last one: y in 2D, z in 3D (where y is the span).
struct DamBreakGeometry {
  double column_width = 10.0;    ///< Along x, from the inner face of the upstream wall.
  double column_height = 7.0;    ///< Vertical: along y in 2D, along z in 3D.
  double channel_length = 25.0;  ///< Distance between the inner faces of the two end walls.
  double wall_height = 10.0;     ///< Height of both end walls.
  double channel_width = 1.0;    ///< 3D only: span of the channel (and of the column) along y.
  double spacing = 0.04;         ///< d0, the initial particle spacing.
  int boundary_layers = 2;       ///< Layers of fixed particles (staggered by d0 / 2, or d0 apart).
  WallLayout wall_layout = WallLayout::staggered;
  /// Throws InvalidParameter naming the first bad field (non-positive or non-finite lengths, a
  /// column wider than the channel or higher than the walls, fewer than 1 layer).
  void validate() const;
};

/// Builds the initial particles: the fluid block first (moving, n_moving of them), then the
/// boundary particles (fixed).
///
/// Layout `staggered` (lengths in units of d0 = spacing): fluid particles on a square lattice at
/// x = (i + 1) d0, y = (j + 1) d0, so that every fluid particle is at least d0 (the repulsive
/// force's r0) from the first boundary layer. Boundary layer 0 lies on the wall faces (floor
/// y = 0 from x = 0 to channel_length; end walls x = 0 and x = channel_length up to
/// wall_height) with spacing d0; layer l lies l d0 / 2 behind the face and is shifted by l d0 / 2
/// along it: the staggered grid of the paper's Fig. 11 (Monaghan 1994). In 3D the floor and the
/// end walls extend over the span and side walls close the channel at y = 0 and channel_width,
/// with the vertical coordinate in z. Layout `lattice`: see WallLayout.
template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> make_dam_break(const DamBreakGeometry& geometry);

}  // namespace sphns
