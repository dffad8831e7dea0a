// SPDX-License-Identifier: GPL-3.0-or-later
// The benchmarks' command lines: flags (--quick) and options with one value (--out DIR),
// registered in the order the usage line lists them. An unknown argument or an option
// without its value prints "usage: PROGRAM [--flag] [--option VALUE] ..." to stderr.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace workspan::bench {

class Args {
 public:
  explicit Args(std::string program) : program_(std::move(program)) {}

  /// `name` (e.g. "--quick") sets `value` to true.
  Args& flag(const std::string& name, bool& value);
  /// `name` calls `on`.
  Args& flag(const std::string& name, std::function<void()> on);
  /// `name VALUE` stores VALUE.
  Args& option(const std::string& name, const std::string& metavar, std::string& value);
  Args& option(const std::string& name, const std::string& metavar, std::filesystem::path& value);
  /// `name VALUE` calls `on(VALUE)`.
  Args& option(const std::string& name, const std::string& metavar,
               std::function<void(const std::string&)> on);
  /// An option left out of the usage line (e.g. a benchmark's call of itself in a child).
  Args& hidden_option(const std::string& name, std::function<void(const std::string&)> on);

  /// Parses argv[1..]; false, with the usage line on stderr, on an unknown argument or an
  /// option without its value.
  bool parse(int argc, char** argv) const;

  /// "usage: PROGRAM [--quick] [--out DIR]".
  std::string usage() const;

 private:
  struct Entry {
    std::string name, metavar;  // metavar empty: a flag
    std::function<void(const std::string&)> on;
    bool hidden = false;
  };
  std::string program_;
  std::vector<Entry> entries_;
};

}  // namespace workspan::bench
