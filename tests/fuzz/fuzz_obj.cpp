// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the OBJ mesh reader (workspan's own, read_obj_soup) (read_mesh on a .obj file,
// io/mesh_io.h).
#include "fuzz_common.h"
#include "io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".obj");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_mesh(path); });
}
