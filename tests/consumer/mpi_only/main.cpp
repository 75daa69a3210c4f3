// Uses the installed mpi component: its header compiles with the consumer's warnings and the
// library links. The consumer test runs without mpirun, so nothing here calls MPI_Init; the
// domain itself is tested under mpirun in tests/mpi.
#include <string>

#include "consumer_checks.hpp"
#include "sphns/core/error.hpp"
#include "sphns/mpi/domain.hpp"

int main() {
  return consumer::run("mpi consumer", [] {
    sphns::mpi::DomainParams<3, double> params;
    params.box.upper = {1, 1, 1};
    params.halo_width = 0.1;
    params.validate();
    params.halo_width = 0;
    bool refused = false;
    try {
      params.validate();
    } catch (const sphns::InvalidParameter& e) {
      refused = std::string(e.what()).find("halo_width") != std::string::npos;
    }
    consumer::check(refused, "a zero halo_width is refused, naming the field");
  });
}
