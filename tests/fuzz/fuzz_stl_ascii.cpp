// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the STL mesh reader, seeded with ASCII STL (workspan's own, read_stl_soup)
// (read_mesh on a .stl file, io/mesh_io.h).
#include "fuzz_common.h"
#include "io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".stl");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_mesh(path); });
}
