// SPDX-License-Identifier: GPL-3.0-or-later
// Numbers as text: the one formatting of doubles in errors, summaries, table cells and CSV
// files across the stages, the command line, the experiments and the benchmarks. The printf
// forms (%g, %f, %e) go through one snprintf, the shortest exact form through std::to_chars.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>

namespace workspan {

namespace detail {
/// `v` as printf's "%.*g", "%.*f" or "%.*e" (`conversion` 'g', 'f' or 'e') with precision
/// `digits`, whole however long it is.
inline std::string printf_number(char conversion, int digits, double v) {
  const auto print = [&](char* out, std::size_t size) {
    switch (conversion) {
      case 'f':
        return std::snprintf(out, size, "%.*f", digits, v);
      case 'e':
        return std::snprintf(out, size, "%.*e", digits, v);
      default:
        return std::snprintf(out, size, "%.*g", digits, v);
    }
  };
  char buf[64];
  const int n = print(buf, sizeof buf);
  if (n < 0) return {};
  const auto length = static_cast<std::size_t>(n);
  if (length < sizeof buf) return std::string(buf, length);
  std::string s(length + 1, '\0');  // "%.*f" of a large number: more than 63 characters
  print(s.data(), s.size());
  s.resize(length);
  return s;
}
}  // namespace detail

/// `v` as "%.*g" with `digits` significant digits (1 to 17): 0.00123, 1.5e+06, inf, nan.
inline std::string format_g(double v, int digits = 3) {
  return detail::printf_number('g', digits, v);
}

/// `v` as "%.*f" with `digits` decimals: 12.35, -0.0, inf, nan.
inline std::string format_fixed(double v, int digits) {
  return detail::printf_number('f', digits, v);
}

/// A fraction as a percentage with `digits` decimals: 0.1234 -> "12.3 %".
inline std::string format_percent(double fraction, int digits = 1) {
  return format_fixed(100.0 * fraction, digits) + " %";
}

/// `v` as "%.*e" with `digits` decimals in scientific notation: 1.23e-04, inf, nan.
inline std::string format_sci(double v, int digits = 2) {
  return detail::printf_number('e', digits, v);
}

/// Append the shortest decimal text that reads back to exactly `v` (std::to_chars) to `out`,
/// without a string per number (CSV files of many numbers).
inline void append_double(std::string& out, double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  (void)ec;  // 32 characters always hold the shortest form of a double
  out.append(buffer, end);
}

/// Shortest decimal text that reads back to exactly `v` (std::to_chars): 0.1, 1e+20, nan.
inline std::string format_double(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

}  // namespace workspan
