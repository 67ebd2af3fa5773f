#pragma once
#include <stdexcept>

namespace dpm {

// The run became numerically invalid (exit code 3): overlap, NaN, a solver
// that did not converge, an unstable time step. The message says what
// happened, where, when and what to change.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace dpm
