// SPDX-License-Identifier: GPL-3.0-or-later
// The two error channels of workspan (see docs/command-line.md, exit status).
//
// Programmer errors (a matrix of the wrong shape passed by our own code) are asserts.
// Everything a user can cause -- a file, a value, data a computation cannot handle -- is an
// exception whose message names the input at fault and the fix, in one line. The command
// line prints it as `workspan: error: <message>` and exits 1.
//
// The library speaks of its own parameters, not of flags: a message marks a parameter with
// param("scope.field"), the options struct's scope (boundary, landmarks, spline, map,
// simulate, hulls for the radial model's RadialHulls) and the field that holds it. what()
// prints the mark as that name ("landmarks.count 9 is too small"); the command line, which
// knows which of its flags sets which parameter, prints the flag instead ("--count 9 is too
// small", cli/main.cpp), through raw() and render_message(). A caller that wraps an error in its
// own message and throws again takes raw() (raw_message()), so that the marks survive.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace workspan {

/// The mark of parameter `name` ("scope.field": [a-z0-9_.]+) in an error message.
std::string param(std::string_view name);

/// `raw` with each param() mark replaced by rename(name) (a mark that is not well formed is
/// left as it is).
std::string render_message(std::string_view raw,
                           const std::function<std::string(std::string_view)>& rename);

/// `raw` with each param() mark replaced by the parameter's name: what the library says.
std::string plain_message(std::string_view raw);

/// What InputError and ComputeError share: what() is plain_message(raw()).
class MarkedError : public std::runtime_error {
 public:
  explicit MarkedError(const std::string& raw)
      : std::runtime_error(plain_message(raw)), raw_(raw) {}
  /// The message with its parameter marks, for a caller that names parameters otherwise (the
  /// command line's flags), or that adds context and throws again.
  const std::string& raw() const { return raw_; }

 private:
  std::string raw_;
};

/// raw() of a MarkedError, what() of any other exception: for a caller that wraps an error
/// in its own message and throws again.
std::string raw_message(const std::exception& e);

/// Bad input: a file that cannot be read or parsed, a value out of range, data of the wrong
/// kind. The message names the file (with line and column where there is one) or the value,
/// and says what to do about it.
class InputError : public MarkedError {
 public:
  explicit InputError(const std::string& raw) : MarkedError(raw) {}
  explicit InputError(const char* raw) : MarkedError(raw) {}
};

/// A computation that cannot give a trustworthy answer on this input (a singular system,
/// a shape that falls apart). The message says why and what parameter to change.
class ComputeError : public MarkedError {
 public:
  explicit ComputeError(const std::string& raw) : MarkedError(raw) {}
  explicit ComputeError(const char* raw) : MarkedError(raw) {}
};

}  // namespace workspan
