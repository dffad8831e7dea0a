// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the CSV point reader (common/csv.h through io/points.h) (read_point_file on a .csv
// file, io/points.h).
#include "fuzz_common.h"
#include "io/points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".csv");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_point_file(path); });
}
