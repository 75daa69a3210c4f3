#pragma once
// A search header that includes the solver: the layer check must refuse it.
#include "sphns/sph/solver.hpp"
