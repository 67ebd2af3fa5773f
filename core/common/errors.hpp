#pragma once
// The two kinds of failure a run reports (docs/architecture.md): invalid
// input (exit code 2) and a run that became numerically invalid (exit
// code 3). Both carry a message that says what happened, where, and what to
// change.
#include <stdexcept>

namespace dpm {

// Invalid input: a bad scene (the message names file, line and key), a bad
// option, a placement that does not fit.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The run became numerically invalid: overlap, NaN, a solver that did not
// converge, an unstable time step. The message says what happened, where,
// when and what to change.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace dpm
