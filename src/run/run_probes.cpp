#include "run_probes.hpp"

#include <fmt/format.h>

#include <utility>
#include <vector>

#include "sphns/core/text.hpp"

namespace sphns::detail {

template <int Dim>
RunProbes<Dim>::RunProbes(const RunConfig& c, const Solver<Dim, double>& solver) {
  if (c.case_kind() == CaseKind::taylor_green) {
    kind_ = Kind::taylor_green;
    taylor_green_ = c.taylor_green_flow();
  } else if (c.case_kind() == CaseKind::poiseuille) {
    kind_ = Kind::poiseuille;
    poiseuille_ = c.poiseuille_flow();
  } else if (c.output.sensors) {
    kind_ = Kind::sensors;
    std::vector<typename WallPressureSensors<Dim, double>::Sensor> sensors;
    for (const PressureSensorSpec& s : c.pressure_sensors()) {
      typename WallPressureSensors<Dim, double>::Sensor sensor;
      sensor.name = s.name;
      for (int k = 0; k < Dim; ++k)
        sensor.position[k] = s.position[static_cast<std::size_t>(k)];
      sensors.push_back(std::move(sensor));
    }
    // A distributed run chooses and reads the sensors' wall particles in the whole set, which
    // rank 0 gathers (collective; the other ranks write no probes).
    const Distribution<Dim, double>* d = solver.distribution();
    const ParticleSet<Dim, double> gathered =
        d ? solver.particles_in_input_order() : ParticleSet<Dim, double>{};
    if (!d || d->rank() == 0) {
      sensors_.emplace(d ? gathered : solver.particles(), std::move(sensors),
                       c.output.sensor_radius.value_or(c.geometry.spacing));
    }
  }
}

template <int Dim>
std::string RunProbes<Dim>::header() const {
  switch (kind_) {
    case Kind::none:
      return "";
    case Kind::taylor_green:
      return "time,max_speed,exact_max_speed,l1_velocity_error\n";
    case Kind::poiseuille:
      return "time,max_velocity,exact_max_velocity,l2_error\n";
    case Kind::sensors:
      break;
  }
  std::string h = "time";
  for (const auto& s : sensors_->sensors())
    h.append(",").append(s.name);  // (GCC 12 warns falsely on "," + name: -Wrestrict)
  return h + "\n";
}

template <int Dim>
std::string RunProbes<Dim>::row(const Solver<Dim, double>& solver) const {
  const auto g = [](double v) { return significant(v, 10, "nan"); };
  const double t = solver.time();
  std::string line = g(t);
  // A distributed run measures the whole set, on rank 0 (collective; the others' rows are
  // not written).
  const ParticleSet<Dim, double> gathered =
      solver.distribution() ? solver.particles_in_input_order() : ParticleSet<Dim, double>{};
  const ParticleSet<Dim, double>& particles = solver.distribution() ? gathered : solver.particles();
  if (kind_ == Kind::sensors && sensors_) {
    for (const double p : sensors_->read(particles))
      line.append(",").append(g(p));
  }
  if constexpr (Dim == 2) {
    if (kind_ == Kind::taylor_green) {
      const TaylorGreenErrors e = measure_taylor_green(particles, taylor_green_, t);
      line +=
          fmt::format(",{},{},{}", g(e.max_speed), g(e.exact_max_speed), g(e.l1_velocity_error));
    } else if (kind_ == Kind::poiseuille) {
      const PoiseuilleErrors e = measure_poiseuille(particles, poiseuille_, t);
      line += fmt::format(",{},{},{}", g(e.max_velocity), g(e.exact_max_velocity), g(e.l2_error));
    }
  }
  return line + "\n";
}

template class RunProbes<2>;
template class RunProbes<3>;

}  // namespace sphns::detail
