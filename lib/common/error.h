// SPDX-License-Identifier: GPL-3.0-or-later
// The two error channels of workspan (see docs/command-line.md, exit status).
//
// Programmer errors (a matrix of the wrong shape passed by our own code) are asserts.
// Everything a user can cause -- a file, a value, data a computation cannot handle -- is an
// exception whose message names the input at fault and the fix, in one line. The command
// line prints it as `workspan: error: <message>` and exits 1.
#pragma once

#include <stdexcept>
#include <string>

namespace workspan {

/// Bad input: a file that cannot be read or parsed, a value out of range, data of the wrong
/// kind. The message names the file (with line and column where there is one) or the value,
/// and says what to do about it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A computation that cannot give a trustworthy answer on this input (a singular system,
/// a shape that falls apart). The message says why and what parameter to change.
class ComputeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace workspan
