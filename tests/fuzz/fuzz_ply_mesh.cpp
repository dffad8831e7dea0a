// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the PLY mesh reader (workspan's PLY parser, read_ply_soup) (read_mesh on a .ply
// file, io/mesh_io.h).
#include "fuzz_common.h"
#include "io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".ply");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_mesh(path); });
}
