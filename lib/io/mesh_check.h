// SPDX-License-Identifier: GPL-3.0-or-later
// The text and binary mesh formats workspan reads itself (OFF, ASCII and binary STL; glTF is in
// io/gltf.h), and where an OBJ file goes wrong before assimp reads it. Every fault is named by
// line and column (text) or byte offset (binary). The OFF and STL readers keep the
// rules assimp's readers needed (counts on one line, no comments among the data, at most 9
// corners a face), so that a file read before reads the same; they read coordinates as
// doubles (assimp read single precision).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"

namespace workspan {

/// Positions and polygons as a file lists them, before triangulation and merging: one point
/// per face corner, in the order of the faces.
struct MeshSoup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
};

/// An OFF file ([ST][C][N][4]OFF; colours, normals and texture coordinates after a vertex are
/// skipped, a homogeneous vertex divided by its w). Throws InputError "<file>:<line>:<column>:
/// <what>; <fix>" at the first fault.
MeshSoup read_off_soup(const std::filesystem::path& path);

/// An STL file, binary when its size matches the triangle count at byte 80, else ASCII. Throws
/// InputError naming the byte (binary) or the line and column (ASCII) at fault.
MeshSoup read_stl_soup(const std::filesystem::path& path);

/// Throws InputError "<file>:<line>:<column>: <what>" at the first fault of an .obj file.
/// Returns when it finds nothing wrong (or for any other extension).
void locate_mesh_error(const std::filesystem::path& path);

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
