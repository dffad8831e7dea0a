// SPDX-License-Identifier: GPL-3.0-or-later
// The text and binary mesh formats workspan reads itself (PLY, OFF, OBJ, ASCII and binary
// STL; glTF is in io/gltf.h). Every fault is named by line and column (text) or byte offset
// (binary). The OFF, OBJ and STL readers keep the rules assimp's readers needed when assimp
// read these formats (OFF counts on one line, no comments among the data, at most 9 corners a
// face; OBJ indices of every f, p and l line defined), so that a file read before reads the
// same; they read coordinates as doubles (assimp read single precision).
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

/// An OBJ file: the `v` lines (x y z; x y z w, divided by w; or x y z r g b, the colour
/// skipped) and the `f` lines (corners v, v/vt, v//vn or v/vt/vn, negative indices counting back
/// from the latest defined); `p` and `l` lines (and any line whose first word starts with f, p
/// or l) must name defined vertices, texture coordinates and normals but add no triangle.
/// Throws InputError "<file>:<line>:<column>: <what>; <fix>" at the first fault.
MeshSoup read_obj_soup(const std::filesystem::path& path);

/// An STL file, binary when its size matches the triangle count at byte 80, else ASCII. Throws
/// InputError naming the byte (binary) or the line and column (ASCII) at fault.
MeshSoup read_stl_soup(const std::filesystem::path& path);

/// A PLY mesh: the vertices of every `vertex` (or `vertices`) element and the `vertex_indices`
/// (or `vertex_index`) lists of every `face` (or `faces`) element, in file order; ascii, binary
/// little or big endian. The rules of CGAL's PLY reader, which read PLY meshes before, are kept
/// so that every file reads as it did: x, y, z float (read as float, then widened) or double,
/// a coordinate the vertices lack 0; an ascii value is a token `>>` reads whole as its
/// property's type; colour channels all uchar. Indices of any integer type are read, int and
/// uint first, each checked against the file's vertices; a face lists 3 corners or more
/// (CGAL's reader dropped one of 0 to 2 unsaid, as OFF and OBJ refuse it), and nothing but
/// blanks follows the last element (ascii), no byte (binary). Defined in io/points.cpp,
/// whose PLY parser the point reader shares. Throws InputError "<file>:<line>:<column>: ..."
/// (ascii body), "<file>: byte <offset> (...)" (binary body) or "<file>:<line>: ..." (header).
MeshSoup read_ply_soup(const std::filesystem::path& path);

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
