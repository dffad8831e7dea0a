// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/slave_clamp.h"

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/check.h"

namespace workspan::cli {

SlaveClamp slave_clamp(bool clamp, const std::string& boundary, const MappingFile& file,
                       const std::string& mapping) {
  if (!boundary.empty() && !clamp) {
    throw InputError("--boundary '" + boundary + "' is only used with --clamp; add --clamp");
  }
  SlaveClamp out;
  if (!clamp) return out;
  // The mesh named with --boundary wins over the one a mapping file from `workspan map`
  // carries.
  if (!boundary.empty()) {
    const TriangleMesh mesh = read_mesh(boundary);
    try {
      require_enclosing_boundary(mesh);
    } catch (const InputError& e) {
      throw InputError("--boundary '" + boundary + "': " + e.raw());
    }
    out.clamp.emplace(mesh);
    out.source = "'" + boundary + "'";
  } else if (file.slave_boundary) {
    try {
      require_enclosing_boundary(*file.slave_boundary);
      out.clamp.emplace(*file.slave_boundary);
      // The landmarks were cast on it: one moved or swapped for another mesh clamped onto
      // wherever it was put (5 m away, and every point went there).
      require_landmarks_on(*out.clamp, file.mapping.target(), "it");
    } catch (const InputError& e) {
      throw InputError(mapping + ": its \"slave_boundary\": " + e.raw() +
                       "; write the mapping again with 'workspan map' or name a mesh with "
                       "--boundary SB.ply");
    }
    out.source = "in '" + mapping + "'";
  } else {
    throw InputError("--clamp needs the slave boundary, and '" + mapping +
                     "' carries none (a mapping from 'tps fit' has none; one from 'map' does): "
                     "name its mesh with --boundary SB.ply");
  }
  return out;
}

}  // namespace workspan::cli
