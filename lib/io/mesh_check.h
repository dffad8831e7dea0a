// SPDX-License-Identifier: GPL-3.0-or-later
// Where a mesh file goes wrong, before assimp reads it. assimp reads OFF, OBJ, STL and glTF,
// but its errors name no position, and some malformed files get through its importers (an OFF
// face index past the vertex list aborts the process in its triangulation; a glTF index past
// the vertex count comes out as a silently different mesh). This pass runs first and names
// the first fault by line and column (text) or byte offset (binary).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "common/error.h"

namespace workspan {

/// Throws InputError at the first fault of an .off, .obj, .stl, .gltf or .glb file:
///   "<file>:<line>:<column>: <what>" for text (OFF, OBJ, ASCII STL, glTF JSON);
///   "<file>: byte <offset>: <what>" for binary (binary STL, the GLB container), and
///   "<file>: JSON chunk <line>:<column>: <what>" inside a GLB's JSON.
/// Returns when it finds nothing wrong; a variant it does not check (COFF, glTF 1.0) is left
/// to assimp.
void locate_mesh_error(const std::filesystem::path& path);

/// The glTF 2.0 part of locate_mesh_error: JSON syntax, then what a triangle mesh needs
/// (asset version, meshes, accessors, buffer views, buffers and their data, index ranges,
/// nodes and scenes).
void check_gltf(const std::filesystem::path& path);

namespace detail {
inline constexpr const char* kMeshFix = "fix the file or re-export the mesh";

/// Throws InputError "<file>:<line>:<column>: <what>; <fix>".
[[noreturn]] inline void fail_at(const std::filesystem::path& path, std::size_t line,
                                 std::size_t column, const std::string& what,
                                 const std::string& fix = kMeshFix) {
  throw InputError(path.string() + ":" + std::to_string(line) + ":" + std::to_string(column) +
                   ": " + what + "; " + fix);
}
}  // namespace detail

}  // namespace workspan
