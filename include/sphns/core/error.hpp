#pragma once
/// \file
/// The exceptions sphns throws. Every message names the offending parameter, particle or file
/// position so that a user can find and fix it; tools turn them into exit status 2.

#include <stdexcept>
#include <string>

namespace sphns {

/// Base of every sphns error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter struct failed `validate()`: the message names the parameter and its value.
class InvalidParameter : public Error {
 public:
  using Error::Error;
};

/// Input data that cannot be searched or simulated: NaN or infinite coordinates, a particle
/// outside a bounded domain, a malformed file. The message names the particle or file position.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A request that would exceed a stated resource limit (for example more grid cells than the
/// memory cap allows). Thrown before anything is allocated.
class ResourceLimit : public Error {
 public:
  using Error::Error;
};

/// An output file could not be written or replaced: a full disk, a file size limit, a missing or
/// read-only directory. The message names the file and the operating system's reason.
class OutputError : public Error {
 public:
  using Error::Error;
};

}  // namespace sphns
