// SPDX-License-Identifier: GPL-3.0-or-later
// The mapping file: a fitted spline as JSON, read by `workspan apply` and robot controllers.
//
// Schema (version 1; unknown fields are ignored, so later versions may add fields such as a
// slave boundary without breaking readers of version 1):
//
//   { "format": "workspan-mapping", "version": 1, "units": "m",
//     "kernel": "paper" | "biharmonic" | "wendland", "support": R, "lambda": L,
//     "normalisation": { "centre": [cx, cy, cz], "scale": s },
//     "landmarks": { "source": [[x, y, z], ...], "target": [[x, y, z], ...] },
//     "centres": [[x, y, z], ...], "weights": [[wx, wy, wz], ...],
//     "affine": [[b0x, b0y, b0z], [b1x, ...], [b2x, ...], [b3x, ...]],
//     "condition": c, "bending_energy": e }
//
// The fields mean what SplineParts (tps/spline.h) says. Doubles are written in the shortest
// form that reads back to the same double, so a write/read round trip is bit-exact and the
// re-read spline evaluates to the same bits.
//
// Optional members (still version 1: readers of the spline ignore them):
//
//   "slave_boundary": { "vertices": [[x, y, z], ...], "faces": [[i, j, k], ...] }
//       the closed, outward-oriented slave boundary (metres; faces index vertices from 0),
//       written by `workspan map` so that `workspan apply --clamp` needs no --boundary.
//       Same writer conventions as the rest (exact doubles). read_mapping_boundary reads it.
//   "pipeline": { "preset": ..., "filter": ..., "boundary": {...}, "landmarks": {...},
//                 "kernel": ..., "lambda": ..., "counts": {...} }
//       what `workspan map` did to make the spline (pipeline/pipeline.h, README "The whole
//       pipeline"); a record for people and scripts, not read back by workspan.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "common/mesh.h"
#include "tps/spline.h"

namespace workspan {

/// The mapping file's JSON text for `spline`. `extra_json`, when not empty, is a JSON object
/// whose members are added at the top level (e.g. a slave boundary for clamping); it may not
/// redefine the schema's own fields.
std::string mapping_json(const ThinPlateSpline& spline, const std::string& extra_json = {});

/// Write `spline` to `path` (directly: wrap in an OutputTransaction for all-or-nothing output).
void write_mapping(const std::filesystem::path& path, const ThinPlateSpline& spline,
                   const std::string& extra_json = {});

/// Parse a mapping file's text; `name` (the file) is used in error messages.
ThinPlateSpline parse_mapping(const std::string& text, const std::string& name);

/// Read a mapping file. Throws InputError naming the file when it cannot be read, is not
/// JSON (a truncated file says so), is not a workspan mapping, has another version, or has
/// fields of the wrong shape or non-finite numbers.
ThinPlateSpline read_mapping(const std::filesystem::path& path);

/// The value of the optional "slave_boundary" member for `boundary`: the JSON text
/// {"vertices": [[x, y, z], ...], "faces": [[i, j, k], ...]}, doubles exact. Pass it inside
/// `extra_json` of write_mapping.
std::string slave_boundary_json(const TriangleMesh& boundary);

/// The "slave_boundary" of a mapping file's text, or nullopt when it has none (absent or
/// null). Checks the shapes, that every coordinate is finite and every index is a whole
/// number naming a vertex; whether the mesh is closed is left to its user (BoundaryClamp).
/// Throws InputError naming `name` and the field at fault.
std::optional<TriangleMesh> parse_mapping_boundary(const std::string& text,
                                                   const std::string& name);

/// A mapping file's spline and, when it carries one, its slave boundary.
struct MappingFile {
  ThinPlateSpline spline;
  std::optional<TriangleMesh> slave_boundary;
};

/// Read a mapping file whole (one read and parse): read_mapping's checks, then
/// parse_mapping_boundary's.
MappingFile read_mapping_file(const std::filesystem::path& path);

/// Only the slave boundary of a mapping file (nullopt when it has none). Throws InputError
/// like read_mapping when the file cannot be read or is not a workspan mapping.
std::optional<TriangleMesh> read_mapping_boundary(const std::filesystem::path& path);

}  // namespace workspan
