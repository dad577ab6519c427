#pragma once
// For tests of refusals: the InputError an action throws, to check its path and reason.
#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace etdmpc::test_support {

/// Runs `action`, which must throw InputError, and returns it (a test failure if it throws none).
template <typename F>
InputError error_of(F action) {
  try {
    action();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "");
}

}  // namespace etdmpc::test_support
