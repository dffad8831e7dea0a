// SPDX-License-Identifier: GPL-3.0-or-later
// What every fuzz target (tests/fuzz/README.md) shares: the input written to a file with the
// reader's extension in a per-process scratch folder, and the errors a reader may throw.
//
// A target compiles twice: with clang's libFuzzer (build-fuzz/, `make fuzz`) and with GCC into a
// replay program (replay_main.cpp) that the normal test suite runs on the corpus and on the
// committed crash reproducers.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/error.h"

namespace workspan::fuzz {

/// A scratch folder of this process, in /dev/shm when it exists (no disk writes per input),
/// removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = "/dev/shm";
    if (!std::filesystem::is_directory(base)) base = std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("workspan-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  static const bool registered = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return true;
  }();
  (void)registered;
  return dir;
}

/// Write `data` to the scratch file input<ext> (".ply", ...) and return its path.
inline std::filesystem::path write_input(const std::uint8_t* data, std::size_t size,
                                         const char* ext) {
  const std::filesystem::path path = scratch_dir() / (std::string("input") + ext);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the scratch folder must be writable: not a finding
  return path;
}

/// Run `f`; the errors a reader is allowed to throw on bad input (common/error.h) are
/// swallowed. Anything else -- another exception, a crash, a sanitizer report -- is a finding.
template <class F>
int expect_input_errors(F&& f) {
  try {
    f();
  } catch (const workspan::InputError&) {
  } catch (const workspan::ComputeError&) {
  }
  return 0;
}

}  // namespace workspan::fuzz
