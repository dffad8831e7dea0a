// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the glTF 2.0 mesh reader (nlohmann-json, our checks and decoder, io/gltf.h)
// (read_mesh on a .gltf file, io/mesh_io.h).
#include "fuzz_common.h"
#include "io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = workspan::fuzz::write_input(data, size, ".gltf");
  return workspan::fuzz::expect_input_errors([&] { (void)workspan::read_mesh(path); });
}
