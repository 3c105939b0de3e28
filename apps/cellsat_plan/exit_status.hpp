// cellsat_plan's exit statuses, the same for every subcommand, and the one way a
// diagnostic is reported.
#pragma once

#include <iostream>

#include "cellsat/io.hpp"

namespace cellsat_plan {

constexpr int kOk = 0;
constexpr int kInvalid = 1;        // no plan, or an invalid plan (batch: some problem got none)
constexpr int kBadInput = 2;       // arguments, files, or a file that cannot be written
constexpr int kInternalError = 3;  // a bug in cellsat: never expected

// Prints `FILE:LINE:COL: message` on stderr; the status for bad input.
inline int bad_input(const cellsat::io::Diagnostic& d) {
  std::cerr << d.to_string() << "\n";
  return kBadInput;
}

}  // namespace cellsat_plan
