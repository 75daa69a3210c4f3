// The solver's state: the particles in input order, and the checkpoint of every field
// (save_state / restore_state) on the binary codec of sphns/core.
#include "sphns/sph/solver.hpp"

#include <algorithm>
#include <cstring>
#include <istream>
#include <iterator>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include "solver_detail.hpp"
#include "sphns/core/binary_codec.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

using detail::distinct_below;

namespace {

// The solver's state (docs/design.md, "Interrupt, resume and checkpoints"): the magic, dimension
// and precision, the counts, time and step size, then every particle field, on the codec of every
// binary file sphns reads back (sphns/core/binary_codec.hpp).
constexpr char checkpoint_magic[8] = {'S', 'P', 'H', 'N', 'S', 'C', 'K', '2'};

template <class T>
void put_field(detail::BinaryWriter& w, const std::vector<T>& v) {
  if (!v.empty())
    w.bytes().append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
void get_field(detail::BinaryReader& r, std::vector<T>& v, std::size_t n, const char* what) {
  v.resize(n);
  const std::string_view bytes = r.take(std::uint64_t{n} * sizeof(T), what);
  if (!bytes.empty())
    std::memcpy(v.data(), bytes.data(), bytes.size());
}

}  // namespace

template <int Dim, std::floating_point Real>
ParticleSet<Dim, Real> Solver<Dim, Real>::particles_in_input_order() const {
  if (distribution_)
    return distribution_->gather(particles_);  // in that order already
  const std::size_t n = particles_.size();
  // Each block sorted by id on its own: the fluid block stays first whatever ids were given.
  std::vector<std::uint32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), std::uint32_t{0});
  const auto by_input = [&](std::uint32_t a, std::uint32_t b) {
    return particles_.id[a] < particles_.id[b];
  };
  const auto fluid_end = by_id.begin() + static_cast<std::ptrdiff_t>(particles_.n_fluid);
  std::sort(by_id.begin(), fluid_end, by_input);
  std::sort(fluid_end, by_id.end(), by_input);
  ParticleSet<Dim, Real> out = particles_;
  out.for_each_field([&](auto& field) {
    std::remove_reference_t<decltype(field)> gathered(n);
    for (std::size_t s = 0; s < n; ++s)
      gathered[s] = field[by_id[s]];
    field.swap(gathered);
  });
  return out;
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::save_state(std::ostream& out) const {
  // A distributed run writes the whole set, as a serial run without reordering holds it.
  ParticleSet<Dim, Real> gathered;
  if (distribution_) {
    gathered = distribution_->gather(particles_);
    if (distribution_->rank() != 0)
      return;
  }
  const ParticleSet<Dim, Real>& set = distribution_ ? gathered : particles_;
  detail::BinaryWriter w;
  w.bytes().append(checkpoint_magic, sizeof checkpoint_magic);
  w.put(std::uint32_t{Dim});
  w.put(std::uint32_t{sizeof(Real)});
  w.put(std::uint64_t{set.size()});
  w.put(std::uint64_t{set.n_fluid});
  w.put(std::uint64_t{steps_});
  w.put(std::uint64_t{lost_});
  w.put(std::uint64_t{initial_fluid_});
  w.put(time_);
  w.put(dt_next_);
  for (int k = 0; k < Dim; ++k)
    put_field(w, set.position[k]);
  for (int k = 0; k < Dim; ++k)
    put_field(w, set.velocity[k]);
  put_field(w, set.density);
  put_field(w, set.pressure);
  put_field(w, set.id);
  out.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
  if (!out)
    throw InvalidInput("checkpoint: write failed");
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::restore_state(std::istream& in) {
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  detail::BinaryReader r(bytes, "checkpoint", bytes.size());
  if (r.take(sizeof checkpoint_magic, "magic") !=
      std::string_view(checkpoint_magic, sizeof checkpoint_magic)) {
    r.fail("not an sphns checkpoint (bad magic)");
  }
  const auto dim = r.get<std::uint32_t>("dimension");
  const auto real_size = r.get<std::uint32_t>("precision");
  if (dim != Dim) {
    r.fail("dimension " + std::to_string(dim) + " but the solver is " + std::to_string(Dim) + "D");
  }
  if (real_size != sizeof(Real)) {
    r.fail(std::to_string(real_size) + "-byte reals but the solver uses " +
           std::to_string(sizeof(Real)));
  }
  const auto n = r.get<std::uint64_t>("particle count");
  const auto nf = r.get<std::uint64_t>("fluid count");
  const auto steps = r.get<std::uint64_t>("step count");
  const auto lost = r.get<std::uint64_t>("lost count");
  const auto initial = r.get<std::uint64_t>("initial fluid count");
  const auto t = r.get<double>("time");
  const auto dt = r.get<double>("step size");
  if (nf > n || n > (std::uint64_t{1} << 32))
    r.fail("bad particle counts");
  ParticleSet<Dim, Real> set;
  for (int k = 0; k < Dim; ++k)
    get_field(r, set.position[k], n, "positions");
  for (int k = 0; k < Dim; ++k)
    get_field(r, set.velocity[k], n, "velocities");
  get_field(r, set.density, n, "densities");
  get_field(r, set.pressure, n, "pressures");
  get_field(r, set.id, n, "particle ids");
  if (!distinct_below(set.id, n + lost))
    r.fail("the particle ids repeat or exceed the particle count");
  set.n_fluid = nf;
  particles_ = distribution_ ? distribution_->distribute(set) : std::move(set);
  steps_ = steps;
  lost_ = lost;
  initial_fluid_ = initial;
  time_ = t;
  dt_next_ = dt;
  renumbered();
}

#define SPHNS_INST(D, R)                                                     \
  template ParticleSet<D, R> Solver<D, R>::particles_in_input_order() const; \
  template void Solver<D, R>::save_state(std::ostream&) const;               \
  template void Solver<D, R>::restore_state(std::istream&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
