// SPDX-License-Identifier: GPL-3.0-or-later
// Where a text mesh file (OFF, OBJ) goes wrong. assimp reads these formats, but its errors
// name no position and some malformed files crash it, so this pass runs first and names the
// first malformed line and column.
#pragma once

#include <filesystem>

namespace workspan {

/// Throws InputError "<file>:<line>:<column>: ..." at the first malformed number, count or
/// face index of an .off or .obj file; returns when it finds nothing wrong (or the file is
/// of another format).
void locate_text_mesh_error(const std::filesystem::path& path);

}  // namespace workspan
