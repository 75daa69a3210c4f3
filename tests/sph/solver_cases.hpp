#pragma once
// Small solver cases shared by the sph tests.

#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/solver.hpp"

namespace sphns::test {

using Solver2 = Solver<2, double>;

/// A small dam break: column w x 2w in a channel of 4w (d0 = w / 15: 450 fluid particles).
inline RunConfig small_dam_break() {
  RunConfig c;
  c.geometry.column_width = 0.6;
  c.geometry.column_height = 1.2;
  c.geometry.channel_length = 2.4;
  c.geometry.wall_height = 1.5;
  c.geometry.spacing = 0.04;
  c.time.step = 1e-4;
  c.output.interval = 0.01;
  c.validate();
  return c;
}

/// A still tank: the column fills the channel (one spacing left to the far wall), 780 fluid
/// particles at d0 = 0.02 m in hydrostatic balance.
inline RunConfig still_tank() {
  RunConfig c;
  c.geometry.channel_length = 0.8;
  c.geometry.column_width = 0.78;
  c.geometry.column_height = 0.4;
  c.geometry.wall_height = 0.5;
  c.geometry.spacing = 0.02;
  c.time.step = 2e-4;
  c.sph.viscosity = 0.1;
  c.output.interval = 0.1;
  c.validate();
  return c;
}

inline void run_steps(Solver2& s, int n) {
  for (int i = 0; i < n; ++i)
    s.step();
}

}  // namespace sphns::test
