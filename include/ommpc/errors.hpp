#pragma once
/// \file errors.hpp
/// The exception types ommpc throws. All derive from ommpc::Error (itself a std::runtime_error),
/// so `catch (const ommpc::Error&)` catches every error the library reports; the message names the
/// offending quantity and value.
///
/// | type              | thrown when                                                           |
/// |-------------------|-----------------------------------------------------------------------|
/// | NonFiniteError    | a NaN or infinity is given as a point, tangent vector, flow or input  |
/// | NotOnManifoldError| a value is not a point of the manifold (non-orthonormal rotation,     |
/// |                   | non-unit quaternion, zero or non-unit S^2 vector, z != F(x, y))        |
/// | DomainError       | a point or step leaves the domain of a surface z = F(x, y)            |
/// | ConfigError       | settings or parameters are malformed (sizes, signs, definiteness)     |
/// | IoError           | a file or directory cannot be created, written or renamed (disk full, |
/// |                   | permissions), or a helper process cannot be started                   |
#include <cmath>
#include <stdexcept>
#include <string>

namespace ommpc {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NonFiniteError : public Error {
 public:
  using Error::Error;
};

class NotOnManifoldError : public Error {
 public:
  using Error::Error;
};

class DomainError : public Error {
 public:
  using Error::Error;
};

class ConfigError : public Error {
 public:
  using Error::Error;
};
class IoError : public Error {
 public:
  using Error::Error;
};

namespace detail {
/// The throw of requireFinite, kept out of line so that the check itself inlines.
[[noreturn, gnu::cold, gnu::noinline]] inline void throwNonFinite(const char* what) {
  throw NonFiniteError(std::string(what) + " contains a non-finite value (NaN or infinity)");
}

/// Throws NonFiniteError("<what> contains a non-finite value") unless all coefficients are finite.
template <class Derived>
inline void requireFinite(const Derived& v, const char* what) {
  if (!v.allFinite()) [[unlikely]]
    throwNonFinite(what);
}
/// The throw of requireFiniteNorm.
[[noreturn, gnu::cold, gnu::noinline]] inline void throwNonFiniteNorm(const char* what) {
  throw NonFiniteError(std::string(what) +
                       " is not finite or too large: its squared norm overflows (|v| > ~1e154)");
}

/// Throws NonFiniteError unless |v|² is finite: one test that rejects NaN, ±inf and vectors too
/// large for an exponential map (whose angle |v| is then not representable through |v|²).
template <class Derived>
inline void requireFiniteNorm(const Derived& v, const char* what) {
  if (!std::isfinite(v.squaredNorm())) [[unlikely]]
    throwNonFiniteNorm(what);
}
}  // namespace detail

}  // namespace ommpc
