// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the PLY point reader (read_point_file on a .ply file, io/points.h) and the PLY
// header check (check_ply_header) that every PLY reader runs first.
#include "fuzz_common.h"
#include "io/points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".ply");
  workspan::fuzz::expect_input_errors([&] { workspan::check_ply_header(path); });
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_point_file(path); });
}
