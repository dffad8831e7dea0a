// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

namespace workspan {

/// The library's version, "MAJOR.MINOR.PATCH" (the project's CMake version).
std::string version();

}  // namespace workspan
