#pragma once
/// \file
/// A distributed domain over MPI (component sphns::mpi, built when MPI is found): recursive
/// coordinate bisection on cell boundaries, migration of points that leave their rank, and a
/// halo of ghost points one halo width deep around each subdomain, periodic images included.
/// A distributed search is a local search plus a halo: each rank searches its owned points
/// against owned + ghost points with the ordinary NeighbourSearch (docs/design.md, "MPI").
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <mpi.h>

#include "sphns/search/params.hpp"

namespace sphns::mpi {

/// Decomposition parameters. Throws InvalidParameter from validate() naming the field.
template <int Dim, std::floating_point Real>
struct DomainParams {
  /// The global box: the cells of the bisection are counted from box.lower; on a periodic axis
  /// points lie in [lower, upper) and images are taken with L = upper - lower (the search's
  /// MinimumImage). On a non-periodic axis points may lie outside it: the outer subdomains
  /// reach to infinity there.
  Box<Dim, Real> box;
  std::array<bool, Dim> periodic{};
  /// Ghosts: every point within this distance of a subdomain (any image on periodic axes) is a
  /// ghost of that subdomain's rank. The cut-off plus the skin; > 0.
  double halo_width = 0;
  /// Subdomain borders lie on box.lower + k * cell_size on every axis. 0: halo_width.
  double cell_size = 0;
  /// rebalance() re-partitions when max_rank_count / mean_count - 1 exceeds this. >= 0.
  double rebalance_threshold = 0.1;
  void validate() const;
};

/// Points that travel between ranks: positions, a global id per point, and any number of
/// further fields (velocity, density, ...), all structure of arrays of the same length.
template <int Dim, std::floating_point Real>
struct PointData {
  std::array<std::vector<Real>, Dim> position{};
  std::vector<std::uint32_t> id;
  std::vector<std::vector<Real>> fields;
  [[nodiscard]] std::size_t size() const noexcept { return id.size(); }
};

/// Who sends which owned points to whom as ghosts, and how many ghosts come from each rank.
/// Made by Domain::plan_halo; valid until the owned points change (migration, reordering).
struct HaloPlan {
  /// send_index[send_offset[r] .. send_offset[r + 1]): owned point indices sent to rank r, in
  /// ascending order. send_offset has size() + 1 entries.
  std::vector<std::size_t> send_offset;
  std::vector<std::size_t> send_index;
  /// Ghosts from rank r occupy [recv_offset[r], recv_offset[r + 1]) of the ghost arrays, in
  /// the sender's order.
  std::vector<std::size_t> recv_offset;
  [[nodiscard]] std::size_t ghosts() const noexcept {
    return recv_offset.empty() ? 0 : recv_offset.back();
  }
  [[nodiscard]] std::size_t sent() const noexcept { return send_index.size(); }
  /// Ranks this rank sends to or receives from (the halo's messages per exchange / 2).
  [[nodiscard]] std::size_t neighbours() const noexcept;
};

/// Seconds and volumes spent communicating, summed over calls (this rank).
struct CommStats {
  double partition_seconds = 0, migration_seconds = 0, halo_seconds = 0;
  std::uint64_t partitions = 0, migrations = 0, migrated_points = 0, halo_exchanges = 0,
                halo_values = 0;
};

/// The distributed domain. Every member function marked collective must be called by every
/// rank of the communicator in the same order. Results are deterministic: they depend only on
/// the global set of points and their ids, never on timing.
template <int Dim, std::floating_point Real>
class Domain {
 public:
  /// Duplicates `comm` (the domain's messages never mix with the caller's). Validates params.
  Domain(MPI_Comm comm, const DomainParams<Dim, Real>& params);
  ~Domain();
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;

  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] MPI_Comm communicator() const noexcept { return comm_; }
  [[nodiscard]] const DomainParams<Dim, Real>& params() const noexcept { return params_; }

  /// Collective. Recursive coordinate bisection of all ranks' points: the ranks are split in
  /// two groups of sizes floor(P/2), ceil(P/2) at a cell border of the current box's longest
  /// axis (in cells), chosen so that the point counts are as close to proportional to the group
  /// sizes as the cells allow (a global histogram of cell slabs); then each half recursively.
  /// Before the first call every point belongs to rank 0 (one subdomain, everything).
  /// Throws InvalidInput naming the rank, point and axis for a non-finite position, or a
  /// position outside [lower, upper) on a periodic axis.
  void partition(const PointData<Dim, Real>& owned);

  /// Subdomain of rank r: [lower, upper) per axis; +-infinity on the outer faces of
  /// non-periodic axes.
  [[nodiscard]] const Box<Dim, Real>& subdomain(int r) const;
  /// The rank whose subdomain contains x (a point outside the box on a non-periodic axis goes
  /// to the outer subdomain there).
  [[nodiscard]] int owner(const std::array<Real, Dim>& x) const;
  /// True when x (or an image of x on the periodic axes) lies within halo_width of rank r's
  /// subdomain, or inside it: what rank r must hold to search its own points exactly.
  [[nodiscard]] bool near(const std::array<Real, Dim>& x, int r) const;

  /// Collective. Sends every owned point whose owner() is another rank there, with its id and
  /// fields; points that stay keep their order and the received ones follow, by source rank,
  /// each in its sender's order. Throws InvalidInput as partition() does.
  void migrate(PointData<Dim, Real>& owned);

  /// Collective. max over ranks of the owned count / mean - 1.
  [[nodiscard]] double imbalance(std::size_t owned_count) const;
  /// Collective. partition() + migrate() when imbalance() > rebalance_threshold; returns
  /// whether it did.
  bool rebalance(PointData<Dim, Real>& owned);

  /// Collective. The halo of the owned points: every owned point near() another rank is sent
  /// to it (once per rank, whatever the number of images). `ghosts` receives the ghosts'
  /// positions and ids (fields are left empty; exchange() fills them).
  [[nodiscard]] HaloPlan plan_halo(const PointData<Dim, Real>& owned, PointData<Dim, Real>& ghosts);
  /// Collective. For each field f: ghost[f][g] = owned[f][i] of the point that ghost g copies,
  /// in one message per neighbour rank for all fields together. owned[f] spans cover the owned
  /// points and ghost[f] spans hold plan.ghosts() values. Throws InvalidParameter when the
  /// numbers of fields or their lengths do not match the plan.
  void exchange(const HaloPlan& plan, std::span<const std::span<const Real>> owned,
                std::span<const std::span<Real>> ghost);

  [[nodiscard]] const CommStats& stats() const noexcept { return stats_; }

 private:
  struct Node;   // a bisection: axis, cut, children (or a rank at a leaf)
  struct Range;  // a node being bisected: its ranks, cells, box and the points in it
  int bisect(Range range, const PointData<Dim, Real>& owned);
  [[nodiscard]] bool deep_inside(const std::array<Real, Dim>& x) const;
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  DomainParams<Dim, Real> params_;
  std::vector<Box<Dim, Real>> subdomains_;
  std::vector<Node> tree_;
  CommStats stats_;
};

}  // namespace sphns::mpi
