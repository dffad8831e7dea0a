// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/args.h"

#include <iostream>
#include <utility>

namespace workspan::bench {

Args& Args::flag(const std::string& name, bool& value) {
  return flag(name, [&value] { value = true; });
}

Args& Args::flag(const std::string& name, std::function<void()> on) {
  entries_.push_back({name, "", [on = std::move(on)](const std::string&) { on(); }});
  return *this;
}

Args& Args::option(const std::string& name, const std::string& metavar, std::string& value) {
  return option(name, metavar, [&value](const std::string& v) { value = v; });
}

Args& Args::option(const std::string& name, const std::string& metavar,
                   std::filesystem::path& value) {
  return option(name, metavar, [&value](const std::string& v) { value = v; });
}

Args& Args::option(const std::string& name, const std::string& metavar,
                   std::function<void(const std::string&)> on) {
  entries_.push_back({name, metavar, std::move(on)});
  return *this;
}

Args& Args::hidden_option(const std::string& name, std::function<void(const std::string&)> on) {
  entries_.push_back({name, "VALUE", std::move(on), true});
  return *this;
}

bool Args::parse(int argc, char** argv) const {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const Entry* match = nullptr;
    for (const Entry& e : entries_)
      if (e.name == a) match = &e;
    if (match == nullptr || (!match->metavar.empty() && i + 1 >= argc)) {
      std::cerr << usage() << "\n";
      return false;
    }
    match->on(match->metavar.empty() ? std::string() : std::string(argv[++i]));
  }
  return true;
}

std::string Args::usage() const {
  std::string u = "usage: " + program_;
  for (const Entry& e : entries_)
    if (!e.hidden) u += " [" + e.name + (e.metavar.empty() ? "" : " " + e.metavar) + "]";
  return u;
}

}  // namespace workspan::bench
