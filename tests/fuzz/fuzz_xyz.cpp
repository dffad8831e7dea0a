// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the XYZ point reader (read_point_file on a .xyz file, io/points.h).
#include "fuzz_common.h"
#include "io/points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".xyz");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_point_file(path); });
}
