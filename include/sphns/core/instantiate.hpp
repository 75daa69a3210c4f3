#pragma once
// Explicit instantiation for the four supported (dimension, precision) combinations.
#define SPHNS_INSTANTIATE_DIM_REAL(MACRO) \
  MACRO(2, float)                         \
  MACRO(2, double)                        \
  MACRO(3, float)                         \
  MACRO(3, double)
