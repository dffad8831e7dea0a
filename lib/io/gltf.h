// SPDX-License-Identifier: GPL-3.0-or-later
// glTF 2.0 meshes (.gltf, .glb), read by workspan in one pass: nlohmann-json parses the JSON
// (json_sax, with the byte position of every value kept), the parts of the schema a triangle
// mesh depends on are checked, each fault named by its line and column, and the mesh is decoded
// from what the checks walked.
#pragma once

#include <filesystem>

#include "io/mesh_check.h"

namespace workspan {

/// The triangles of a glTF 2.0 file's scene ("scene", or the first of "scenes"), in world
/// coordinates, as io/mesh_io.cpp's from_soup welds them.
///
/// For every node instance of the scene, in the order of a depth-first walk (a node before its
/// children), each primitive of its mesh: the POSITION accessor (float VEC3; byteStride,
/// byteOffset and sparse substitutions applied) through the node's world transform (its
/// "matrix", or translation * rotation * scale, times its parents', in double precision), and
/// the faces its mode makes of the indices (unsigned byte, short or int; none: 0, 1, 2, ...):
/// triangles, strips (every other triangle turned, so that all face the same way) and fans;
/// points and lines add their vertices but no face. A world transform that mirrors (negative
/// determinant) turns the triangles over, as the glTF specification says. The primitives are
/// grouped by material (in the order assimp's reader met them) and by the vertex attributes
/// they carry, and each contributes only the vertices its faces use, in index order: the order
/// in which assimp 5.2 (aiProcess_PreTransformVertices | aiProcess_JoinIdenticalVertices)
/// listed them, so that a mesh read before reads with the same vertices and faces.
///
/// Throws InputError at the first fault: "<file>:<line>:<column>: <what>; <fix>" in a .gltf,
/// "<file>: byte <offset>: <what>" in a GLB container and "<file>: JSON chunk
/// <line>:<column>: <what>; <fix>" inside a GLB's JSON. glTF 1.0 is refused.
MeshSoup read_gltf_soup(const std::filesystem::path& path);

}  // namespace workspan
