// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the mapping file reader (mapping/mapping_file.h), in memory: parse_map (every
// model and version), parse_mapping (version 1 only) and parse_mapping_boundary; and the writer
// on whatever the reader accepts: the written text reads back (nothing thrown) and is written
// again to the same text.
#include <cstdlib>
#include <optional>
#include <string>

#include "fuzz_common.h"
#include "mapping/mapping_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using workspan::fuzz::expect_input_errors;
  std::optional<workspan::Mapping> read;
  expect_input_errors([&] { read = workspan::parse_map(text, "fuzz.json"); });
  if (read) {
    const std::string written = workspan::mapping_json(*read);
    if (workspan::mapping_json(workspan::parse_map(written, "written.json")) != written)
      std::abort();
  }
  expect_input_errors([&] { (void)workspan::parse_mapping(text, "fuzz.json"); });
  return expect_input_errors([&] { (void)workspan::parse_mapping_boundary(text, "fuzz.json"); });
}
