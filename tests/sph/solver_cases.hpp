#pragma once
// Small solver cases shared by the sph tests.

#include "sphns/sph/run.hpp"
#include "sphns/sph/run_config.hpp"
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

inline void run_steps(Solver2& s, int n) {
  for (int i = 0; i < n; ++i)
    s.step();
}

}  // namespace sphns::test
