#pragma once
/// \file
/// The run-time choice of a compiled (dimension, precision): the one place where a dimension and
/// a precision known only at run time (an input file's columns, a NumPy array's dtype, a
/// configuration's case.dimension) become the template arguments of the library.

#include <cstdint>
#include <string>

#include "sphns/core/error.hpp"

namespace sphns {

/// The floating-point types the library is compiled for.
enum class Precision : std::uint8_t { single, double_ };

/// Calls f.template operator()<Dim, Real>() for `dimension` (2 or 3) and `precision`, and
/// returns what it returns (every instantiation must return the same type). The four
/// combinations are those of SPHNS_INSTANTIATE_DIM_REAL (sphns/core/instantiate.hpp). Throws
/// InvalidParameter for any other dimension.
template <class F>
decltype(auto) visit_dim_real(int dimension, Precision precision, F&& f) {
  const bool single = precision == Precision::single;
  if (dimension == 2)
    return single ? f.template operator()<2, float>() : f.template operator()<2, double>();
  if (dimension == 3)
    return single ? f.template operator()<3, float>() : f.template operator()<3, double>();
  throw InvalidParameter("dimension " + std::to_string(dimension) + " is not supported (2 or 3)");
}

/// visit_dim_real for a computation in one precision: f.template operator()<Dim>() for
/// `dimension` (2 or 3). Throws InvalidParameter for any other dimension.
template <class F>
decltype(auto) visit_dim(int dimension, F&& f) {
  if (dimension == 2)
    return f.template operator()<2>();
  if (dimension == 3)
    return f.template operator()<3>();
  throw InvalidParameter("dimension " + std::to_string(dimension) + " is not supported (2 or 3)");
}

}  // namespace sphns
