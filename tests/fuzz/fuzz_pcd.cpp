// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the PCD point reader (workspan's own: ascii, binary and binary_compressed with its
// LZF decoder) (read_point_file on a .pcd file, io/points.h).
#include "fuzz_common.h"
#include "io/points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".pcd");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_point_file(path); });
}
