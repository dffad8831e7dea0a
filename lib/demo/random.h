// SPDX-License-Identifier: GPL-3.0-or-later
// The simulator's random numbers: the same draws on every platform for a given seed.
//
// std::mt19937_64 is specified bit for bit by the standard, but std::uniform_real_distribution
// and std::normal_distribution are not (libstdc++, libc++ and MSVC give different values), so
// the draws below are written out here.
#pragma once

#include <cstdint>
#include <random>

namespace workspan::demo {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on [0, 1): the top 53 bits of one engine output.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (rejection sampling, no modulo bias).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller, both values used).
  double normal();
  /// A seed for an independent stream (so that adding draws to one part of the simulator
  /// leaves the others unchanged).
  std::uint64_t fork() { return engine_() ^ 0x9e3779b97f4a7c15ULL; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace workspan::demo
