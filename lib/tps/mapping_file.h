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
#pragma once

#include <filesystem>
#include <string>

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

}  // namespace workspan
