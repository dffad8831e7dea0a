// SPDX-License-Identifier: GPL-3.0-or-later
// The mapping file: a fitted mapping as JSON, read by `workspan apply` and robot controllers.
//
// A thin plate spline is written as version 1, which every workspan reads; the fold-free
// models (mapping/mapping.h) as version 2, which a version-1 reader refuses by its version
// check instead of evaluating something else, and the radial hull map with its shell profile
// (mapping/radial.h) as version 3, which a version-2 reader refuses the same way (it would
// evaluate the core profile), or as version 4 when its end slope is below 1 (a version-3
// reader would take it as 1). Version 1 (unknown fields are ignored, so
// optional members such as a slave boundary do not break readers of version 1):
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
// Version 2 has the same "format" and "units" and a "model" member:
//
//   { "format": "workspan-mapping", "version": 2, "model": "radial", "units": "m",
//     "master_frame": { "origin": [x, y, z], "scale": [ax, ay, az] }, "slave_frame": {...},
//     "core": { "radius": eps, "scale": s0 },
//     "directions": [[ux, uy, uz], ...], "weights": [c, ...], "polynomial": [p0, p1, p2, p3],
//     "hulls": { "master_planes": [[ax, ay, az], ...], "slave_planes": [...],
//                "sharpness": beta, "margin": m, "correction_support": R }
//                (the hull variant only; the weights are then the Wendland bumps')
//     "landmarks": { "source": [...], "target": [...] } }
//   { "format": "workspan-mapping", "version": 2, "model": "flow", "units": "m",
//     "steps": [ { "kernel", "support", "lambda", "normalisation", "centres", "weights",
//                  "affine", "condition" } (as in version 1, without landmarks), ... ],
//     "landmarks": { "source": [...], "target": [...] } }
//
// with the fields of RadialParts (mapping/radial.h) and FlowMap (mapping/flow.h).
//
// Optional members of either version (readers of the mapping ignore them):
//
//   "slave_boundary": { "vertices": [[x, y, z], ...], "faces": [[i, j, k], ...] }
//       the closed, outward-oriented slave boundary (metres; faces index vertices from 0),
//       written by `workspan map` so that `workspan apply --clamp` needs no --boundary.
//       Same writer conventions as the rest (exact doubles). read_mapping_boundary reads it.
//   "pipeline": { "preset": ..., "filter": ..., "boundary": {...}, "landmarks": {...},
//                 "kernel": ..., "lambda": ..., "counts": {...} }
//       what `workspan map` did to make the spline (pipeline/pipeline.h, docs/mapping.md,
//       "What it writes"); a record for people and scripts, not read back by workspan.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "mapping/mapping.h"
#include "mesh/mesh.h"
#include "tps/spline.h"

namespace workspan {

/// The mapping file's JSON text for `mapping` (a ThinPlateSpline converts: version 1).
/// `extra_json`, when not empty, is a JSON object whose members are added at the top level;
/// it may not redefine the schema's own fields. `slave_boundary`, when given, is written as
/// the member "slave_boundary" (for apply --clamp), the text slave_boundary_json gives, but
/// straight from the mesh (a JSON tree of a mesh of millions of faces is gigabytes).
std::string mapping_json(const Mapping& mapping, const std::string& extra_json = {},
                         const TriangleMesh* slave_boundary = nullptr);

/// Write `mapping` to `path` (directly: wrap in an OutputTransaction for all-or-nothing
/// output); `extra_json` and `slave_boundary` as for mapping_json.
void write_mapping(const std::filesystem::path& path, const Mapping& mapping,
                   const std::string& extra_json = {},
                   const TriangleMesh* slave_boundary = nullptr);

/// Parse a mapping file's text, any model; `name` (the file) is used in error messages.
Mapping parse_map(const std::string& text, const std::string& name);

/// Read a mapping file of any model. Throws InputError naming the file when it cannot be
/// read, is not JSON (a truncated file says so), is not a workspan mapping, has a version or
/// model this reader does not know, or has fields of the wrong shape or non-finite numbers.
Mapping read_map(const std::filesystem::path& path);

/// The thin plate spline of a version-1 mapping file's text. A file of another model is
/// refused (InputError) with a message that names its model and read_map.
ThinPlateSpline parse_mapping(const std::string& text, const std::string& name);

/// Read a thin plate spline mapping file (read_map's checks; other models are refused).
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

/// A mapping file's mapping and, when it carries one, its slave boundary.
struct MappingFile {
  Mapping mapping;
  std::optional<TriangleMesh> slave_boundary;
};

/// Read a mapping file whole (one read and parse): read_map's checks, then
/// parse_mapping_boundary's.
MappingFile read_mapping_file(const std::filesystem::path& path);

/// Only the slave boundary of a mapping file (nullopt when it has none). Throws InputError
/// like read_mapping when the file cannot be read or is not a workspan mapping.
std::optional<TriangleMesh> read_mapping_boundary(const std::filesystem::path& path);

}  // namespace workspan
