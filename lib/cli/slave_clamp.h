// SPDX-License-Identifier: GPL-3.0-or-later
// The slave boundary that `apply --clamp` and `replay --clamp` clamp onto.
#pragma once

#include <optional>
#include <string>

#include "mapping/clamp.h"
#include "mapping/mapping_file.h"

namespace workspan::cli {

struct SlaveClamp {
  std::optional<BoundaryClamp> clamp;  ///< empty without --clamp
  std::string source;                  ///< where the boundary came from, for messages
};

/// With `clamp` set: the mesh named by --boundary (`boundary`), else the slave boundary the
/// mapping file `mapping` carries; each checked to enclose a volume. Throws InputError naming
/// the file and the fix when neither is there or the one chosen is not a closed boundary, and
/// when --boundary is given without --clamp.
SlaveClamp slave_clamp(bool clamp, const std::string& boundary, const MappingFile& file,
                       const std::string& mapping);

}  // namespace workspan::cli
