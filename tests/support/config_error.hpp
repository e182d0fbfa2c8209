#pragma once
// The message of the ConfigError that f() throws: a test failure (and "") when it throws
// nothing or another exception.
#include <gtest/gtest.h>

#include <exception>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::testing_support {

template <class F>
std::string configError(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConfigError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

}  // namespace ommpc::testing_support
