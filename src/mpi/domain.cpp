// The distributed domain (include/sphns/mpi/domain.hpp): recursive coordinate bisection on cell
// borders, migration, the halo plan and the halo exchange.
//
// The bisection (docs/mpi.md, "Decomposition"): cuts lie on the borders of cells of side
// cell_size counted from box.lower, each border box.lower + j * cell_size computed in double and
// rounded to Real; histograms and owner() compare points with the same rounded borders. With
// fewer cells than ranks along the cut axes a cut may give an empty subdomain: allowed, it owns
// nothing and receives no ghosts. Counts are exchanged as MPI ints: at most 2^31 - 1 values in
// one message (ResourceLimit beyond).
//
// Every collective first agrees on errors (agree_on_error): a rank that finds bad input still
// takes part in the reduction, and then every rank throws the same message, which names the
// failing rank. No rank is ever left waiting in a collective that another rank skipped.
#include "sphns/mpi/domain.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/mpi/detail/collectives.hpp"

namespace sphns::mpi {

template <int Dim, std::floating_point Real>
struct Domain<Dim, Real>::Node {
  int axis = -1;  ///< -1: a leaf, owned by `rank`.
  Real cut = 0;   ///< x[axis] < cut: the left child.
  int left = -1, right = -1;
  int rank = 0;
};

template <int Dim, std::floating_point Real>
struct Domain<Dim, Real>::Range {
  int first_rank = 0, end_rank = 1;
  std::array<std::int64_t, Dim> lo{}, hi{};  ///< Cells [lo, hi) of the global grid per axis.
  Box<Dim, Real> box;                        ///< The subdomain, +-infinity on outer faces.
  std::vector<std::size_t> points;           ///< This rank's owned points inside it.
};

namespace {

constexpr int halo_tag = 1;
/// Histograms of a bisection have at most this many slabs; wider nodes group cells.
constexpr std::int64_t max_slabs = std::int64_t{1} << 20;
constexpr double infinity = std::numeric_limits<double>::infinity();

template <class T>
std::string str(T v) {
  std::ostringstream s;
  s.precision(std::numeric_limits<double>::max_digits10);
  s << v;
  return s.str();
}

using detail::broadcast_text;
using detail::mpi_type;

// ---- errors agreed by all ranks -----------------------------------------------------------

enum class ErrorKind : int { invalid_input = 1, invalid_parameter = 2, resource_limit = 3 };

struct LocalError {
  ErrorKind kind;
  std::string message;
};

[[noreturn]] void throw_error(ErrorKind kind, const std::string& message) {
  switch (kind) {
    case ErrorKind::invalid_parameter:
      throw InvalidParameter(message);
    case ErrorKind::resource_limit:
      throw ResourceLimit(message);
    case ErrorKind::invalid_input:
      break;
  }
  throw InvalidInput(message);
}

/// Collective. Each rank brings its own error (if any) and `values` to minimise over all ranks
/// (returned in place). When any rank has an error, the lowest such rank's message is sent to
/// every rank and every rank throws it.
void agree_on_error(MPI_Comm comm, int rank, const std::optional<LocalError>& local,
                    std::vector<int>& values) {
  std::vector<int> mine(values.size() + 1);
  mine[0] = local ? rank : INT_MAX;
  std::copy(values.begin(), values.end(), mine.begin() + 1);
  std::vector<int> least(mine.size());
  MPI_Allreduce(mine.data(), least.data(), static_cast<int>(mine.size()), MPI_INT, MPI_MIN, comm);
  std::copy(least.begin() + 1, least.end(), values.begin());
  const int failed = least[0];
  if (failed == INT_MAX)
    return;
  int kind = local ? static_cast<int>(local->kind) : 0;
  MPI_Bcast(&kind, 1, MPI_INT, failed, comm);
  const std::string message = broadcast_text(comm, failed, rank, local ? local->message : "");
  throw_error(static_cast<ErrorKind>(kind), message);
}

void agree_on_error(MPI_Comm comm, int rank, const std::optional<LocalError>& local) {
  std::vector<int> none;
  agree_on_error(comm, rank, local, none);
}

/// The number of fields must be the same on every rank (a collective error otherwise).
void agree_on_field_count(MPI_Comm comm, int rank, const std::optional<LocalError>& local,
                          std::size_t fields, std::string_view operation, ErrorKind kind) {
  const int count = static_cast<int>(std::min<std::size_t>(fields, INT_MAX - 1));
  std::vector<int> values{count, -count};
  agree_on_error(comm, rank, local, values);
  if (values[0] != -values[1]) {
    throw_error(kind, std::string(operation) + ": the ranks hold different numbers of fields (" +
                          str(values[0]) + " to " + str(-values[1]) + ")");
  }
}

/// An MPI count: refuses more than INT_MAX values in one message.
std::optional<LocalError> count_error(std::size_t values, int rank, std::string_view operation) {
  if (values <= static_cast<std::size_t>(INT_MAX))
    return std::nullopt;
  return LocalError{ErrorKind::resource_limit,
                    "rank " + str(rank) + ": " + std::string(operation) + ": " + str(values) +
                        " values in one message exceed MPI's limit of " + str(INT_MAX)};
}

std::vector<int> exclusive_scan(const std::vector<int>& counts) {
  std::vector<int> offsets(counts.size() + 1, 0);
  for (std::size_t r = 0; r < counts.size(); ++r)
    offsets[r + 1] = offsets[r] + counts[r];
  return offsets;
}

std::vector<int> scaled(const std::vector<int>& counts, std::size_t factor) {
  std::vector<int> out(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    out[r] = counts[r] * static_cast<int>(factor);
  return out;
}

/// Collective. Alltoallv of `per_point` values per point, counts in points.
template <class T>
std::vector<T> all_to_all(MPI_Comm comm, const std::vector<T>& send, const std::vector<int>& sent,
                          const std::vector<int>& received, std::size_t per_point) {
  const std::vector<int> send_counts = scaled(sent, per_point);
  const std::vector<int> recv_counts = scaled(received, per_point);
  const std::vector<int> send_offsets = exclusive_scan(send_counts);
  const std::vector<int> recv_offsets = exclusive_scan(recv_counts);
  std::vector<T> out(static_cast<std::size_t>(recv_offsets.back()));
  MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), mpi_type<T>(), out.data(),
                recv_counts.data(), recv_offsets.data(), mpi_type<T>(), comm);
  return out;
}

/// Collective. Points per destination rank in, points per source rank out.
std::vector<int> exchange_counts(MPI_Comm comm, const std::vector<int>& sent) {
  std::vector<int> received(sent.size());
  MPI_Alltoall(sent.data(), 1, MPI_INT, received.data(), 1, MPI_INT, comm);
  return received;
}

std::size_t total(const std::vector<int>& counts) {
  std::size_t n = 0;
  for (const int c : counts)
    n += static_cast<std::size_t>(c);
  return n;
}

// ---- the cell grid of the bisection -------------------------------------------------------

/// Cells of side `cell` counted from box.lower; the borders the cuts may use.
template <int Dim, std::floating_point Real>
struct CellGrid {
  const DomainParams<Dim, Real>* params;
  double cell;
  std::array<std::int64_t, Dim> cells;

  explicit CellGrid(const DomainParams<Dim, Real>& p)
      : params(&p), cell(p.cell_size > 0 ? p.cell_size : p.halo_width) {
    for (int k = 0; k < Dim; ++k) {
      const double length = double(p.box.upper[k]) - double(p.box.lower[k]);
      cells[k] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(length / cell)));
    }
  }
  /// Border i on axis k: box.lower + i * cell computed in double, then rounded to Real. Border
  /// 0 and border cells[k] are the outer faces: the box's on a periodic axis, +-infinity on the
  /// others (points outside the box belong to the outer cells there).
  [[nodiscard]] Real border(int k, std::int64_t i) const {
    const bool periodic = params->periodic[k];
    if (i <= 0)
      return periodic ? params->box.lower[k] : -std::numeric_limits<Real>::infinity();
    if (i >= cells[k])
      return periodic ? params->box.upper[k] : std::numeric_limits<Real>::infinity();
    return static_cast<Real>(double(params->box.lower[k]) + double(i) * cell);
  }
  /// The cell c in [lo, hi) with border(c) <= x < border(c + 1), clamped to the range: decided
  /// by the same comparisons with the rounded borders that owner() makes with the cuts, so that
  /// the histograms count exactly what the cuts will assign.
  [[nodiscard]] std::int64_t cell_of(int k, Real x, std::int64_t lo, std::int64_t hi) const {
    const double guess = std::floor((double(x) - double(params->box.lower[k])) / cell);
    std::int64_t c = static_cast<std::int64_t>(
        std::clamp(guess, static_cast<double>(lo), static_cast<double>(hi - 1)));
    while (c > lo && x < border(k, c))
      --c;
    while (c < hi - 1 && x >= border(k, c + 1))
      ++c;
    return c;
  }
};

/// The longest axis of a node in cells; ties go to the lowest axis.
template <std::size_t Dim>
int longest_axis(const std::array<std::int64_t, Dim>& lo, const std::array<std::int64_t, Dim>& hi) {
  int best = 0;
  for (int k = 1; k < static_cast<int>(Dim); ++k) {
    if (hi[k] - lo[k] > hi[best] - lo[best])
      best = k;
  }
  return best;
}

/// The cut s in [0, slabs] (left: slabs below s) whose left count is closest to
/// total * left_ranks / ranks; ties go to the smaller s. Compared as integers, exactly
/// (counts times ranks stay far below 2^64 for any point count a rank can hold).
std::size_t choose_cut(const std::vector<std::uint64_t>& histogram, int left_ranks, int ranks) {
  std::uint64_t all = 0;
  for (const std::uint64_t h : histogram)
    all += h;
  const std::uint64_t target = all * static_cast<std::uint64_t>(left_ranks);
  const auto n = static_cast<std::uint64_t>(ranks);
  std::uint64_t left = 0, best_error = target;  // s = 0: left * n = 0
  std::size_t best = 0;
  for (std::size_t s = 1; s <= histogram.size(); ++s) {
    left += histogram[s - 1];
    const std::uint64_t scaled_left = left * n;
    const std::uint64_t error = scaled_left > target ? scaled_left - target : target - scaled_left;
    if (error < best_error) {
      best_error = error;
      best = s;
    }
  }
  return best;
}

template <int Dim, std::floating_point Real>
bool is_empty(const Box<Dim, Real>& b) noexcept {
  for (int k = 0; k < Dim; ++k) {
    if (!(b.lower[k] < b.upper[k]))
      return true;
  }
  return false;
}

/// Distance from v to [lo, hi] along one axis (0 inside; infinite bounds are never reached).
double axis_distance(double v, double lo, double hi) noexcept {
  if (v < lo)
    return lo - v;
  if (v > hi)
    return v - hi;
  return 0;
}

/// Rounding allowance of near(): a few units in the last place of Real at the coordinates'
/// magnitude, so that a pair whose distance in Real (as the search computes it) is below
/// halo_width is never dropped because the distance in double came out slightly above.
template <int Dim, std::floating_point Real>
double rounding_allowance(const DomainParams<Dim, Real>& p, const std::array<Real, Dim>& x) {
  double magnitude = p.halo_width;
  for (int k = 0; k < Dim; ++k) {
    magnitude = std::max({magnitude, std::abs(double(x[k])), std::abs(double(p.box.lower[k])),
                          std::abs(double(p.box.upper[k]))});
  }
  return 8 * double(std::numeric_limits<Real>::epsilon()) * magnitude;
}

template <int Dim, std::floating_point Real>
std::array<Real, Dim> point(const PointData<Dim, Real>& p, std::size_t i) {
  std::array<Real, Dim> x{};
  for (int k = 0; k < Dim; ++k)
    x[k] = p.position[k][i];
  return x;
}

/// The first bad point or array of `p` (this rank's part of a collective), or nothing.
template <int Dim, std::floating_point Real>
std::optional<LocalError> check_points(const PointData<Dim, Real>& p,
                                       const DomainParams<Dim, Real>& params, int rank,
                                       std::string_view operation, bool with_fields) {
  const std::string where = "rank " + str(rank) + ": " + std::string(operation) + ": ";
  const std::size_t n = p.size();
  for (int k = 0; k < Dim; ++k) {
    if (p.position[k].size() != n) {
      return LocalError{ErrorKind::invalid_input, where + "position axis " + str(k) + " has " +
                                                      str(p.position[k].size()) + " values for " +
                                                      str(n) + " ids"};
    }
  }
  for (std::size_t f = 0; with_fields && f < p.fields.size(); ++f) {
    if (p.fields[f].size() != n) {
      return LocalError{ErrorKind::invalid_input, where + "field " + str(f) + " has " +
                                                      str(p.fields[f].size()) + " values for " +
                                                      str(n) + " ids"};
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k) {
      const Real x = p.position[k][i];
      // Named only on failure: this loop runs over every point at every migration.
      const auto which = [&] { return "point " + str(i) + " (id " + str(p.id[i]) + ")"; };
      if (!std::isfinite(x)) {
        return LocalError{
            ErrorKind::invalid_input,
            where + which() + " has a non-finite coordinate " + str(x) + " on axis " + str(k)};
      }
      if (params.periodic[k] && !(x >= params.box.lower[k] && x < params.box.upper[k])) {
        return LocalError{ErrorKind::invalid_input,
                          where + which() + " lies outside the periodic box on axis " + str(k) +
                              ": " + str(x) + " is not in [" + str(params.box.lower[k]) + ", " +
                              str(params.box.upper[k]) + ")"};
      }
    }
  }
  return std::nullopt;
}

/// The indices i with dest[i] != rank grouped by destination, each group in ascending index
/// order (a counting sort); sent[r] of them go to rank r.
std::vector<std::size_t> leaving_by_rank(const std::vector<int>& dest, const std::vector<int>& sent,
                                         int rank) {
  std::vector<int> next = exclusive_scan(sent);
  std::vector<std::size_t> order(total(sent));
  for (std::size_t i = 0; i < dest.size(); ++i) {
    if (dest[i] != rank)
      order[static_cast<std::size_t>(next[static_cast<std::size_t>(dest[i])]++)] = i;
  }
  return order;
}

/// exchange()'s spans against the plan: this rank's part of the collective check.
template <std::floating_point Real>
std::optional<LocalError> check_exchange(const HaloPlan& plan,
                                         std::span<const std::span<const Real>> owned,
                                         std::span<const std::span<Real>> ghost, int rank,
                                         int ranks) {
  const std::string where = "rank " + str(rank) + ": exchange: ";
  const auto bad = [&](const std::string& what) {
    return LocalError{ErrorKind::invalid_parameter, where + what};
  };
  const auto entries = static_cast<std::size_t>(ranks) + 1;
  if (plan.send_offset.size() != entries || plan.recv_offset.size() != entries)
    return bad("the plan was not made by plan_halo on this domain (" + str(ranks) + " ranks)");
  if (!std::is_sorted(plan.send_offset.begin(), plan.send_offset.end()) ||
      !std::is_sorted(plan.recv_offset.begin(), plan.recv_offset.end()) ||
      plan.send_offset.front() != 0 || plan.recv_offset.front() != 0 ||
      plan.send_offset.back() != plan.send_index.size()) {
    return bad("the plan's offsets are not those of a plan made by plan_halo");
  }
  if (owned.size() != ghost.size()) {
    return bad(str(owned.size()) + " owned fields but " + str(ghost.size()) + " ghost fields");
  }
  std::size_t needed = 0;  // owned values the plan reads: its largest index + 1
  for (const std::size_t i : plan.send_index)
    needed = std::max(needed, i + 1);
  for (std::size_t f = 0; f < owned.size(); ++f) {
    if (owned[f].size() < needed) {
      return bad("owned field " + str(f) + " has " + str(owned[f].size()) +
                 " values, but the plan sends point " + str(needed - 1));
    }
    if (ghost[f].size() != plan.ghosts()) {
      return bad("ghost field " + str(f) + " has " + str(ghost[f].size()) +
                 " values for the plan's " + str(plan.ghosts()) + " ghosts");
    }
  }
  const std::size_t most = std::max(plan.sent(), plan.ghosts()) * owned.size();
  return count_error(most, rank, "exchange");
}

template <int Dim, std::floating_point Real>
std::vector<Real> pack_points(const PointData<Dim, Real>& p, std::span<const std::size_t> order) {
  const std::size_t width = Dim + p.fields.size();
  std::vector<Real> out(order.size() * width);
  for (std::size_t n = 0; n < order.size(); ++n) {
    Real* row = out.data() + n * width;
    for (int k = 0; k < Dim; ++k)
      row[k] = p.position[k][order[n]];
    for (std::size_t f = 0; f < p.fields.size(); ++f)
      row[Dim + f] = p.fields[f][order[n]];
  }
  return out;
}

/// Keeps the points that stay (in their order), then appends the received ones.
template <int Dim, std::floating_point Real>
void keep_and_append(PointData<Dim, Real>& p, const std::vector<int>& dest, int rank,
                     const std::vector<Real>& values, const std::vector<std::uint32_t>& ids) {
  const std::size_t width = Dim + p.fields.size();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < dest.size(); ++i) {
    if (dest[i] != rank)
      continue;
    for (int k = 0; k < Dim; ++k)
      p.position[k][kept] = p.position[k][i];
    for (auto& field : p.fields)
      field[kept] = field[i];
    p.id[kept++] = p.id[i];
  }
  const std::size_t n = kept + ids.size();
  for (int k = 0; k < Dim; ++k)
    p.position[k].resize(n);
  for (auto& field : p.fields)
    field.resize(n);
  p.id.resize(n);
  for (std::size_t g = 0; g < ids.size(); ++g) {
    const Real* row = values.data() + g * width;
    for (int k = 0; k < Dim; ++k)
      p.position[k][kept + g] = row[k];
    for (std::size_t f = 0; f < p.fields.size(); ++f)
      p.fields[f][kept + g] = row[Dim + f];
    p.id[kept + g] = ids[g];
  }
}

/// `p` becomes the points of `values` (Dim coordinates per point) with `ids`, without fields.
template <int Dim, std::floating_point Real>
void set_points(PointData<Dim, Real>& p, const std::vector<Real>& values,
                std::vector<std::uint32_t> ids) {
  p.id = std::move(ids);
  p.fields.clear();
  for (int k = 0; k < Dim; ++k) {
    p.position[k].resize(p.id.size());
    for (std::size_t g = 0; g < p.id.size(); ++g)
      p.position[k][g] = values[g * Dim + static_cast<std::size_t>(k)];
  }
}

}  // namespace

// ---- parameters ---------------------------------------------------------------------------

template <int Dim, std::floating_point Real>
void DomainParams<Dim, Real>::validate() const {
  box.validate("box");
  if (!(std::isfinite(halo_width) && halo_width > 0))
    throw InvalidParameter("halo_width must be finite and > 0, got " + str(halo_width));
  if (!(std::isfinite(cell_size) && cell_size >= 0))
    throw InvalidParameter("cell_size must be finite and >= 0, got " + str(cell_size));
  if (!(std::isfinite(rebalance_threshold) && rebalance_threshold >= 0)) {
    throw InvalidParameter("rebalance_threshold must be finite and >= 0, got " +
                           str(rebalance_threshold));
  }
  const double cell = cell_size > 0 ? cell_size : halo_width;
  for (int k = 0; k < Dim; ++k) {
    const double length = double(box.upper[k]) - double(box.lower[k]);
    if (periodic[k] && !(length > 0)) {
      throw InvalidParameter("box: periodic axis " + str(k) +
                             " has zero length; it must hold at least one cell");
    }
    if (length / cell > 0x1p52) {
      throw InvalidParameter("cell_size " + str(cell) + " gives more than 2^52 cells on axis " +
                             str(k) + " of the box");
    }
  }
}

std::size_t HaloPlan::neighbours() const noexcept {
  std::size_t n = 0;
  for (std::size_t r = 0; r + 1 < send_offset.size() && r + 1 < recv_offset.size(); ++r) {
    if (send_offset[r + 1] > send_offset[r] || recv_offset[r + 1] > recv_offset[r])
      ++n;
  }
  return n;
}

// ---- construction, subdomains, ownership --------------------------------------------------

template <int Dim, std::floating_point Real>
Domain<Dim, Real>::Domain(MPI_Comm comm, const DomainParams<Dim, Real>& params) : params_(params) {
  params_.validate();
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  // Before the first partition: rank 0 owns everything, the other subdomains are empty.
  Box<Dim, Real> empty;
  empty.lower = params_.box.lower;
  empty.upper = params_.box.lower;
  subdomains_.assign(static_cast<std::size_t>(size_), empty);
  const CellGrid<Dim, Real> grid(params_);
  for (int k = 0; k < Dim; ++k) {
    subdomains_[0].lower[k] = grid.border(k, 0);
    subdomains_[0].upper[k] = grid.border(k, grid.cells[k]);
  }
  tree_.assign(1, Node{});
}

template <int Dim, std::floating_point Real>
Domain<Dim, Real>::~Domain() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && comm_ != MPI_COMM_NULL)
    MPI_Comm_free(&comm_);
}

template <int Dim, std::floating_point Real>
const Box<Dim, Real>& Domain<Dim, Real>::subdomain(int r) const {
  if (r < 0 || r >= size_) {
    throw InvalidParameter("subdomain: rank " + str(r) + " is not in [0, " + str(size_) + ")");
  }
  return subdomains_[static_cast<std::size_t>(r)];
}

template <int Dim, std::floating_point Real>
int Domain<Dim, Real>::owner(const std::array<Real, Dim>& x) const {
  std::size_t n = 0;
  while (tree_[n].axis >= 0) {
    const Node& node = tree_[n];
    n = static_cast<std::size_t>(x[node.axis] < node.cut ? node.left : node.right);
  }
  return tree_[n].rank;
}

template <int Dim, std::floating_point Real>
bool Domain<Dim, Real>::near(const std::array<Real, Dim>& x, int r) const {
  const Box<Dim, Real>& b = subdomain(r);
  if (is_empty(b))
    return false;  // owns nothing, needs no ghosts
  double d2 = 0;
  for (int k = 0; k < Dim; ++k) {
    const double lo = b.lower[k], hi = b.upper[k], v = x[k];
    double d = axis_distance(v, lo, hi);
    if (params_.periodic[k]) {
      // The images x +- L, with L in Real as the search's MinimumImage takes it; each axis's
      // nearest image independently (the box distance is a sum over axes).
      const double length = static_cast<Real>(params_.box.upper[k] - params_.box.lower[k]);
      d = std::min({d, axis_distance(v - length, lo, hi), axis_distance(v + length, lo, hi)});
    }
    d2 += d * d;
  }
  const double reach = params_.halo_width + rounding_allowance<Dim, Real>(params_, x);
  return d2 < reach * reach;
}

/// Whether x lies deeper than the halo width (with twice near()'s rounding allowance) inside
/// this rank's subdomain, so that no other subdomain is near it: the distance to the other
/// subdomains, and to all their periodic images, is at least the distance to this subdomain's
/// faces on the axes where it does not span the whole periodic box.
template <int Dim, std::floating_point Real>
bool Domain<Dim, Real>::deep_inside(const std::array<Real, Dim>& x) const {
  const Box<Dim, Real>& own = subdomains_[static_cast<std::size_t>(rank_)];
  double depth = infinity;
  for (int k = 0; k < Dim; ++k) {
    const bool whole_axis = params_.periodic[k] && own.lower[k] <= params_.box.lower[k] &&
                            own.upper[k] >= params_.box.upper[k];
    if (!whole_axis) {
      depth = std::min(
          {depth, double(x[k]) - double(own.lower[k]), double(own.upper[k]) - double(x[k])});
    }
  }
  return depth > params_.halo_width + 2 * rounding_allowance<Dim, Real>(params_, x);
}

// ---- partition ----------------------------------------------------------------------------

template <int Dim, std::floating_point Real>
void Domain<Dim, Real>::partition(const PointData<Dim, Real>& owned) {
  const Stopwatch watch;
  agree_on_error(comm_, rank_, check_points(owned, params_, rank_, "partition", false));
  const CellGrid<Dim, Real> grid(params_);
  Range root;
  root.end_rank = size_;
  root.hi = grid.cells;
  for (int k = 0; k < Dim; ++k) {
    root.box.lower[k] = grid.border(k, 0);
    root.box.upper[k] = grid.border(k, grid.cells[k]);
  }
  root.points.resize(owned.size());
  for (std::size_t i = 0; i < owned.size(); ++i)
    root.points[i] = i;
  tree_.clear();
  bisect(std::move(root), owned);
  ++stats_.partitions;
  stats_.partition_seconds += watch.seconds();
}

/// Collective (one histogram reduction per inner node, in the same pre-order on every rank).
/// Appends the node of `range` and its subtree to tree_; returns its index.
template <int Dim, std::floating_point Real>
int Domain<Dim, Real>::bisect(Range range, const PointData<Dim, Real>& owned) {
  const int index = static_cast<int>(tree_.size());
  tree_.push_back(Node{});
  const int ranks = range.end_rank - range.first_rank;
  if (ranks == 1) {
    tree_.back().rank = range.first_rank;
    subdomains_[static_cast<std::size_t>(range.first_rank)] = range.box;
    return index;
  }
  const CellGrid<Dim, Real> grid(params_);
  const int axis = longest_axis(range.lo, range.hi);
  const std::int64_t lo = range.lo[axis], hi = range.hi[axis];
  const std::int64_t group = (hi - lo + max_slabs - 1) / max_slabs;  // cells per slab
  const auto slabs = static_cast<std::size_t>(hi > lo ? (hi - lo + group - 1) / group : 0);
  std::vector<std::uint64_t> histogram(slabs, 0);
  for (const std::size_t i : range.points) {
    const std::int64_t c = grid.cell_of(axis, owned.position[axis][i], lo, hi);
    ++histogram[static_cast<std::size_t>((c - lo) / group)];
  }
  if (slabs > 0) {
    MPI_Allreduce(MPI_IN_PLACE, histogram.data(), static_cast<int>(slabs), MPI_UINT64_T, MPI_SUM,
                  comm_);
  }
  const int left_ranks = ranks / 2;
  const std::int64_t border = std::min(
      hi, lo + static_cast<std::int64_t>(choose_cut(histogram, left_ranks, ranks)) * group);
  const Real cut = grid.border(axis, border);

  const std::vector<std::size_t> points = std::exchange(range.points, {});
  Range left = range, right = range;
  left.end_rank = right.first_rank = left.first_rank + left_ranks;
  left.hi[axis] = right.lo[axis] = border;
  left.box.upper[axis] = right.box.lower[axis] = cut;
  for (const std::size_t i : points)
    (owned.position[axis][i] < cut ? left.points : right.points).push_back(i);
  const int l = bisect(std::move(left), owned);
  const int r = bisect(std::move(right), owned);
  Node& node = tree_[static_cast<std::size_t>(index)];
  node.axis = axis;
  node.cut = cut;
  node.left = l;
  node.right = r;
  return index;
}

// ---- migration and balance ----------------------------------------------------------------

template <int Dim, std::floating_point Real>
void Domain<Dim, Real>::migrate(PointData<Dim, Real>& owned) {
  const Stopwatch watch;
  std::optional<LocalError> error = check_points(owned, params_, rank_, "migrate", true);
  std::vector<int> dest(error ? 0 : owned.size());
  std::vector<int> sent(static_cast<std::size_t>(size_), 0);
  for (std::size_t i = 0; i < dest.size(); ++i) {
    dest[i] = owner(point(owned, i));
    if (dest[i] != rank_)
      ++sent[static_cast<std::size_t>(dest[i])];
  }
  const std::vector<int> received = exchange_counts(comm_, sent);
  const std::size_t width = Dim + owned.fields.size();
  if (!error)
    error = count_error(std::max(total(sent), total(received)) * width, rank_, "migrate");
  agree_on_field_count(comm_, rank_, error, owned.fields.size(), "migrate",
                       ErrorKind::invalid_input);

  const std::vector<std::size_t> leaving = leaving_by_rank(dest, sent, rank_);
  std::vector<std::uint32_t> ids(leaving.size());
  for (std::size_t n = 0; n < leaving.size(); ++n)
    ids[n] = owned.id[leaving[n]];
  const std::vector<Real> values =
      all_to_all(comm_, pack_points(owned, leaving), sent, received, width);
  const std::vector<std::uint32_t> new_ids = all_to_all(comm_, ids, sent, received, 1);
  keep_and_append(owned, dest, rank_, values, new_ids);
  ++stats_.migrations;
  stats_.migrated_points += leaving.size();
  stats_.migration_seconds += watch.seconds();
}

template <int Dim, std::floating_point Real>
double Domain<Dim, Real>::imbalance(std::size_t owned_count) const {
  const auto mine = static_cast<std::uint64_t>(owned_count);
  std::vector<std::uint64_t> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, comm_);
  std::uint64_t sum = 0, most = 0;
  for (const std::uint64_t c : counts) {
    sum += c;
    most = std::max(most, c);
  }
  if (sum == 0)
    return 0;
  const double mean = double(sum) / double(size_);
  return double(most) / mean - 1;
}

template <int Dim, std::floating_point Real>
bool Domain<Dim, Real>::rebalance(PointData<Dim, Real>& owned) {
  if (!(imbalance(owned.size()) > params_.rebalance_threshold))
    return false;
  partition(owned);
  migrate(owned);
  return true;
}

// ---- the halo -----------------------------------------------------------------------------

template <int Dim, std::floating_point Real>
HaloPlan Domain<Dim, Real>::plan_halo(const PointData<Dim, Real>& owned,
                                      PointData<Dim, Real>& ghosts) {
  const Stopwatch watch;
  std::optional<LocalError> error = check_points(owned, params_, rank_, "plan_halo", false);
  std::vector<std::vector<std::size_t>> to(static_cast<std::size_t>(size_));
  for (std::size_t i = 0; !error && i < owned.size(); ++i) {
    const std::array<Real, Dim> x = point(owned, i);
    if (deep_inside(x))
      continue;
    for (int r = 0; r < size_; ++r) {
      if (r != rank_ && near(x, r))
        to[static_cast<std::size_t>(r)].push_back(i);
    }
  }
  HaloPlan plan;
  plan.send_offset.assign(1, 0);
  std::vector<int> sent(static_cast<std::size_t>(size_));
  for (std::size_t r = 0; r < to.size(); ++r) {
    plan.send_index.insert(plan.send_index.end(), to[r].begin(), to[r].end());
    plan.send_offset.push_back(plan.send_index.size());
    sent[r] = static_cast<int>(std::min<std::size_t>(to[r].size(), INT_MAX));
  }
  const std::vector<int> received = exchange_counts(comm_, sent);
  if (!error)
    error = count_error(std::max(plan.sent(), total(received)) * Dim, rank_, "plan_halo");
  agree_on_error(comm_, rank_, error);

  plan.recv_offset.assign(1, 0);
  for (const int c : received)
    plan.recv_offset.push_back(plan.recv_offset.back() + static_cast<std::size_t>(c));
  PointData<Dim, Real> sending;
  for (int k = 0; k < Dim; ++k)
    sending.position[k] = owned.position[k];
  const std::vector<Real> values =
      all_to_all(comm_, pack_points(sending, plan.send_index), sent, received, Dim);
  std::vector<std::uint32_t> ids(plan.sent());
  for (std::size_t n = 0; n < ids.size(); ++n)
    ids[n] = owned.id[plan.send_index[n]];
  set_points(ghosts, values, all_to_all(comm_, ids, sent, received, 1));
  stats_.halo_values += values.size();
  stats_.halo_seconds += watch.seconds();
  return plan;
}

template <int Dim, std::floating_point Real>
void Domain<Dim, Real>::exchange(const HaloPlan& plan, std::span<const std::span<const Real>> owned,
                                 std::span<const std::span<Real>> ghost) {
  const Stopwatch watch;
  std::optional<LocalError> error = check_exchange(plan, owned, ghost, rank_, size_);
  agree_on_field_count(comm_, rank_, error, owned.size(), "exchange", ErrorKind::invalid_parameter);
  const std::size_t fields = owned.size();
  if (fields == 0)
    return;
  std::vector<Real> send(plan.sent() * fields), recv(plan.ghosts() * fields);
  for (std::size_t n = 0; n < plan.sent(); ++n) {
    for (std::size_t f = 0; f < fields; ++f)
      send[n * fields + f] = owned[f][plan.send_index[n]];
  }
  std::vector<MPI_Request> requests;
  for (int r = 0; r < size_; ++r) {
    const auto u = static_cast<std::size_t>(r);
    if (const std::size_t n = plan.recv_offset[u + 1] - plan.recv_offset[u]; n > 0) {
      MPI_Irecv(recv.data() + plan.recv_offset[u] * fields, static_cast<int>(n * fields),
                mpi_type<Real>(), r, halo_tag, comm_, &requests.emplace_back());
    }
  }
  for (int r = 0; r < size_; ++r) {
    const auto u = static_cast<std::size_t>(r);
    if (const std::size_t n = plan.send_offset[u + 1] - plan.send_offset[u]; n > 0) {
      MPI_Isend(send.data() + plan.send_offset[u] * fields, static_cast<int>(n * fields),
                mpi_type<Real>(), r, halo_tag, comm_, &requests.emplace_back());
    }
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (std::size_t g = 0; g < plan.ghosts(); ++g) {
    for (std::size_t f = 0; f < fields; ++f)
      ghost[f][g] = recv[g * fields + f];
  }
  ++stats_.halo_exchanges;
  stats_.halo_values += recv.size();
  stats_.halo_seconds += watch.seconds();
}

#define SPHNS_INSTANTIATE(D, R)       \
  template struct DomainParams<D, R>; \
  template class Domain<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INSTANTIATE)
#undef SPHNS_INSTANTIATE

}  // namespace sphns::mpi
