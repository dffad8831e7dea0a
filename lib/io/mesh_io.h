// SPDX-License-Identifier: GPL-3.0-or-later
// Triangle mesh files: reading the formats of docs/file-formats.md, "Meshes", and writing PLY.
//
// Every format is read by workspan's own reader, each file parsed once: PLY, OFF, OBJ and STL
// (ASCII and binary) by io/mesh_check.h's (the PLY parser is the point reader's, io/points.cpp),
// glTF by io/gltf.h's. PLY coordinates come as the file stores them (float widened to double,
// double kept, as CGAL's reader read them before), OFF, OBJ and STL in double precision, glTF's
// float positions through node transforms applied in double precision. Every reader's polygons
// are fan-triangulated and exactly equal positions merged. PLY is written by our own writer:
// ASCII numbers are printed in the shortest form that reads back to the same double, binary
// files hold little-endian doubles.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>

#include "mesh/mesh.h"

namespace workspan {

/// Read a triangle mesh from .ply, .off, .obj, .stl, .gltf or .glb (chosen by extension,
/// case-insensitive), each by workspan's own parser (io/mesh_check.h, io/gltf.h; PLY by the
/// point reader's, io/points.h). Polygons are triangulated (fans; glTF strips and fans as the
/// glTF specification orders them), points and lines dropped; glTF node transforms are applied.
/// Throws InputError naming the file (and the line and column or byte) when it is missing,
/// cannot be parsed, holds no triangle, a non-finite coordinate or an index out of range. The
/// mesh need not be closed: check_mesh (mesh/check.h) says.
TriangleMesh read_mesh(const std::filesystem::path& path);

struct PlyWriteOptions {
  bool binary = false;  ///< binary_little_endian instead of ASCII
  /// Empty, or #V by 3 per-vertex colours (0..255), written as uchar red, green, blue.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3> vertex_colors;
};

/// Write `mesh` as PLY: vertex x,y,z as double, face vertex_indices as list uchar int.
/// Writes `path` directly (use an OutputTransaction for all-or-nothing output); throws
/// InputError when the file cannot be written.
void write_mesh_ply(const std::filesystem::path& path, const TriangleMesh& mesh,
                    const PlyWriteOptions& options = {});

/// Write a PLY line set (for rays): vertices x,y,z as double and an `edge` element with int
/// vertex1, vertex2, ASCII.
/// @param[in] V  #V by 3 vertex positions
/// @param[in] E  #E by 2 indices into V, one segment a row
void write_ply_lines(const std::filesystem::path& path, const Eigen::MatrixX3d& V,
                     const Eigen::MatrixX2i& E);

/// Where a line set's tubes go: `lines.ply` -> `lines_tubes.ply`, beside it.
std::filesystem::path tubes_path(const std::filesystem::path& lines);

/// A line set twice: `lines` as write_ply_lines writes it, and `tubes` as a triangle PLY of
/// line_tubes (common/tubes.h) at tube_radius, which MeshLab, ParaView and Blender draw as
/// lines (they show a PLY edge element as bare points).
void write_line_set(const std::filesystem::path& lines, const std::filesystem::path& tubes,
                    const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E);

}  // namespace workspan
