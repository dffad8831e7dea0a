// SPDX-License-Identifier: GPL-3.0-or-later
// Loading a plugin: a shared module of the project's own, opened with dlopen when a rarely used
// library behind it (PCL) is first needed, so that the program does not bind that library at
// every start.
#pragma once

#include <string>

namespace workspan {

/// Open the plugin file `name` beside the program or shared module that holds `anchor` (the
/// address of a function of the caller's), else at `built_path` (where the build put it), and
/// look up `symbol`. nullptr when none loads, with the loader's reasons in `errors`.
void* find_plugin_symbol(const char* name, const char* built_path, const char* symbol,
                         const void* anchor, std::string& errors);

}  // namespace workspan
